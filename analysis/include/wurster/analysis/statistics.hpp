#pragma once
// Descriptive statistics with bootstrap confidence intervals, and histograms.
//
// The bootstrap resamples clusters, not single values: in a simulation the cycles of one
// particle are one cluster (they are not independent of each other), in a single-tracer
// PEPT run each cycle is its own cluster. Each replicate draws as many clusters as there
// are, with replacement, from std::mt19937_64 seeded with statistics.seed (its output
// sequence is fixed by the C++ standard, so intervals are the same on every platform);
// intervals are percentile intervals at statistics.confidence.

#include <cstdint>
#include <span>
#include <vector>

#include "wurster/analysis/params.hpp"

namespace wurster::analysis {

/// Summary of a sample; the *_lo/_hi members are bootstrap intervals (NaN without).
struct Summary {
  std::size_t n = 0;         ///< values
  std::size_t clusters = 0;  ///< clusters resampled by the bootstrap
  double mean = 0.0;         ///< arithmetic mean
  double std = 0.0;          ///< sample standard deviation (n - 1)
  double rsd = 0.0;          ///< std / mean
  double median = 0.0;       ///< 50 % quantile
  double min = 0.0;          ///< smallest value
  double max = 0.0;          ///< largest value
  double mean_lo = 0.0;      ///< lower bound of the mean
  double mean_hi = 0.0;      ///< upper bound of the mean
  double std_lo = 0.0;       ///< lower bound of std
  double std_hi = 0.0;       ///< upper bound of std
  double rsd_lo = 0.0;       ///< lower bound of rsd
  double rsd_hi = 0.0;       ///< upper bound of rsd
};

/// Summarises `values`; `cluster[i]` names the cluster of value i (empty: one each).
Summary summarize(std::span<const double> values, std::span<const std::uint32_t> cluster,
                  const StatisticsParams& params);

/// Summarises several quantities with one (paired) bootstrap: every replicate draws one
/// set of clusters from the union of the cluster ids and evaluates every quantity on it.
/// Cost: replicates x clusters draws once, plus replicates x clusters x quantities
/// sequential multiply-adds. clusters[q] must be as long as values[q] (or empty: value i
/// is cluster i).
std::vector<Summary> summarize_paired(const std::vector<std::span<const double>>& values,
                                      const std::vector<std::span<const std::uint32_t>>& clusters,
                                      const StatisticsParams& params);

/// Linear-interpolation quantile (type 7) of a sorted sample, q in [0, 1].
double quantile_sorted(std::span<const double> sorted, double q);

/// Counts per equal-width bin over [lo, hi]; values outside go to under/over.
struct Histogram {
  double lo = 0.0;                    ///< left edge of the first bin
  double hi = 1.0;                    ///< right edge of the last bin
  std::vector<std::uint64_t> counts;  ///< one per bin
  std::uint64_t under = 0;            ///< values < lo
  std::uint64_t over = 0;             ///< values > hi
  /// Width of one bin.
  [[nodiscard]] double width() const { return (hi - lo) / static_cast<double>(counts.size()); }
  /// Total in the bins.
  [[nodiscard]] std::uint64_t total() const;
};

/// Builds a histogram of `bins` bins over [lo, hi] (hi > lo; else [lo, lo + 1]).
Histogram make_histogram(std::span<const double> values, int bins, double lo, double hi);

}  // namespace wurster::analysis
