#pragma once
// Estimators that do not need long series of closed cycles (docs/models/analysis.md):
//
//   * Flows between regions on a time grid (hold-up and entries per interval), from the
//     region changes and track segments the Analyzer records.
//   * Little's law, L = lambda W (Little, Oper. Res. 9 (1961) 383): the mean residence per
//     visit in a region is its mean hold-up (pellets in it, time-averaged) over its entry
//     rate; the mean cycle time is the mean number of pellets present (each is always in
//     some cycle) over the rate at which cycles start. Interval from non-overlapping batch means
//     over the steady window (Schmeiser, Oper. Res. 30 (1982) 556: 10 to 30 batches) and the
//     variance of a ratio estimator (delta method, Cochran, Sampling Techniques, 3rd ed. 1977,
//     ch. 6) with a lag-1 autocovariance term, and the Student t quantile on B - 1 degrees
//     of freedom.
//   * Kaplan-Meier product-limit estimator of the cycle-time distribution with closed
//     cycles as events and open ones as right-censored (Kaplan & Meier, J. Am. Stat.
//     Assoc. 53 (1958) 457), Greenwood's variance (Greenwood, Rep. Public Health
//     Med. Subj. 33 (1926)) for a pointwise band on the log(-log S) scale (Kalbfleisch &
//     Prentice, The Statistical Analysis of Failure Time Data, 1980), the
//     restricted mean up to the largest observation with its variance (Kaplan & Meier
//     1958; Klein & Moeschberger, Survival Analysis, 2003, eq. 4.5.2) and the
//     median with the Brookmeyer & Crowley interval (Biometrics 38 (1982) 29).
//   * Steady-state detection: MSER-5 (White, Simulation 69 (1997) 323; White, Cobb &
//     Spratt, Proc. Winter Simulation Conf. 2000, 755) on the binned rate of tube entries
//     from below.

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "wurster/analysis/analyzer.hpp"

namespace wurster::analysis {

/// Two-sided Student t quantile: the x with P(T <= x) = p for `dof` degrees of freedom.
double student_t_quantile(double dof, double p);
/// Standard normal quantile.
double normal_quantile(double p);

/// Flows of one set of particles integrated over consecutive intervals [edges[j], edges[j+1]).
struct FlowSeries {
  std::vector<double> edges;                              ///< n + 1 ascending times, s
  std::array<std::vector<double>, kRegionCount> holdup;   ///< particle-seconds in the region
  std::array<std::vector<double>, kRegionCount> entries;  ///< entries into the region
  std::vector<double> present;       ///< particle-seconds of every particle present
  std::vector<double> cycle_starts;  ///< cycles started (opened or closed-and-reopened)
  std::vector<double>
      tube_entries_below;  ///< entries into the tube from below (recirculations too)
  /// Number of intervals.
  [[nodiscard]] std::size_t size() const { return edges.empty() ? 0 : edges.size() - 1; }
};

/// Integrates the result's region changes and track segments over the intervals of
/// `edges` (ascending, at least two), for the particles where `keep(particle)` is true (all
/// when keep is empty). Cost O(transitions + segments + intervals): every change adds a
/// partial interval and a step that a cumulative sum carries to the later intervals.
FlowSeries flow_series(const AnalysisResult& result, std::vector<double> edges,
                       const std::function<bool(std::uint32_t)>& keep = {});

/// A ratio W = mean(L_j) / mean(lambda_j) over batches with its interval.
struct RatioEstimate {
  double value = 0.0;        ///< W, s (NaN when no entries)
  double se = 0.0;           ///< standard error (delta method)
  double lo = 0.0;           ///< lower bound at the confidence level
  double hi = 0.0;           ///< upper bound
  double numerator = 0.0;    ///< mean hold-up, pellets
  double denominator = 0.0;  ///< mean rate, 1/s
  double events = 0.0;       ///< entries counted over all batches
  std::size_t batches = 0;   ///< B
};

/// Little's law on batch means: holdup[j] and entries[j] are integrals over batch j of
/// equal length `length` (s). W = sum(holdup) / sum(entries); se from the batch
/// residuals d_j = L_j - W lambda_j: se = sd(d) / (sqrt(B) mean(lambda)); interval W +-
/// t_{B-1} se. NaN interval for fewer than 2 batches.
RatioEstimate little_ratio(std::span<const double> holdup, std::span<const double> entries,
                           double length, double confidence);

/// One step of the Kaplan-Meier curve.
struct KmPoint {
  double t = 0.0;            ///< time of one or more events, s
  double survival = 1.0;     ///< S(t) just after t
  double lo = 1.0;           ///< pointwise lower bound (Greenwood, log(-log) scale)
  double hi = 1.0;           ///< pointwise upper bound
  std::size_t at_risk = 0;   ///< Y: observations >= t
  std::size_t events = 0;    ///< d: events at t
  std::size_t censored = 0;  ///< censored at t (counted at risk at t)
};

/// Kaplan-Meier estimate with its summaries.
struct KaplanMeier {
  std::vector<KmPoint> curve;  ///< one point per distinct event time, ascending
  std::size_t n = 0;           ///< observations
  std::size_t events = 0;      ///< closed cycles
  std::size_t censored = 0;    ///< open cycles
  double tau = 0.0;            ///< largest observation, s
  bool last_censored = false;  ///< the largest observation is censored: the mean is restricted
  double mean = 0.0;           ///< integral of S from 0 to tau (the mean when S(tau) = 0)
  double mean_se = 0.0;        ///< its standard error
  double mean_lo = 0.0;        ///< normal interval
  double mean_hi = 0.0;        ///< normal interval
  double median = 0.0;         ///< smallest t with S(t) <= 0.5 (NaN if S stays above)
  double median_lo = 0.0;      ///< Brookmeyer-Crowley interval (NaN where not reached)
  double median_hi = 0.0;      ///< Brookmeyer-Crowley interval
};

/// Kaplan-Meier of durations `time` with event[i] true for an observed end and false for a
/// right-censored one. A censoring tied with an event is taken to come after it (the usual
/// convention). Intervals at `confidence`.
KaplanMeier kaplan_meier(std::span<const double> time, std::span<const std::uint8_t> event,
                         double confidence);

/// MSER-5: the series is averaged in consecutive batches of `batch` values (an incomplete
/// last batch is dropped); returns the number d of batches to drop from the start that
/// minimises the squared standard error of the remaining batch means,
///   MSER(d) = sum_{i > d} (Z_i - mean_{>d} Z)^2 / (m - d)^2,
/// over d <= m / 2 (the end of the series is too short to judge). Ties: the smallest d.
std::size_t mser_truncation(std::span<const double> series, std::size_t batch = 5);

}  // namespace wurster::analysis
