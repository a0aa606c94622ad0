#pragma once
// From an AnalysisResult to the report: statistics per size class, growth model, and the
// report directory (CSV tables, summary.json, SVG plots, index.html). Also the side by
// side comparison of several reports.

#include <string>
#include <vector>

#include "wurster/analysis/analyzer.hpp"
#include "wurster/analysis/estimators.hpp"
#include "wurster/analysis/growth.hpp"
#include "wurster/analysis/params.hpp"
#include "wurster/analysis/statistics.hpp"

namespace wurster::analysis {

/// A size class [lo, hi) of diameters.
struct SizeClass {
  std::string name;  ///< e.g. "1.70-2.20mm"
  double lo = 0.0;   ///< m
  double hi = 0.0;   ///< m
};

/// Classes, and the class of each particle (index into classes).
struct SizeClasses {
  std::vector<SizeClass> classes;  ///< ascending
  std::vector<int> of_particle;    ///< per particle index
};

/// Classes from the edges (m), or automatically: one class unless the sorted diameters
/// have a gap of more than 10 % (then split there; a 1.75 / 2.67 mm mixture splits, the
/// spread of one nominal size does not).
SizeClasses assign_size_classes(const std::vector<ParticleInfo>& particles,
                                const std::vector<double>& edges);

/// One statistic of one class: summary and histogram.
struct QuantityStats {
  std::string quantity;  ///< e.g. "cycle_time", "residence_tube", "entrance_distance"
  std::string set;       ///< "all" or "ideal" (cycles)
  std::string unit;      ///< SI unit
  Summary summary;       ///< statistics
  Histogram histogram;   ///< distribution
};

/// All statistics of one size class ("all" is every particle).
struct ClassReport {
  std::string name;                  ///< class name
  double diameter_mean = 0.0;        ///< m
  std::size_t particles = 0;         ///< particles in the class
  std::size_t cycles = 0;            ///< complete cycles
  std::size_t ideal_cycles = 0;      ///< cycles without recirculation
  std::vector<QuantityStats> stats;  ///< in a fixed order
  KaplanMeier km;                    ///< cycle-time distribution with open cycles censored
  /// The statistic named, or nullptr.
  [[nodiscard]] const QuantityStats* find(const std::string& quantity,
                                          const std::string& set) const;
};

/// Everything the report shows.
struct Report {
  std::string label;                      ///< name of the data set
  std::string input;                      ///< path read
  std::string kind;                       ///< "run", "pept"
  std::uint64_t frames = 0;               ///< frames read
  std::uint64_t samples = 0;              ///< samples read
  std::size_t particles = 0;              ///< particles seen
  double duration = 0.0;                  ///< t_last - t_first, s
  double bed_surface = 0.0;               ///< m
  std::uint64_t restarts = 0;             ///< tracks broken by gaps
  std::uint64_t open_cycles_dropped = 0;  ///< incomplete cycles
  double steady_start = 0.0;              ///< start of the steady window, s (data time)
  bool steady_detected = false;           ///< found by MSER-5 (false: given, or data too short)
  std::size_t steady_batches = 0;         ///< MSER-5 batches of the rate series (0: not run)
  std::size_t steady_truncated = 0;       ///< of which dropped
  std::vector<ClassReport> classes;       ///< "all" first, then each size class if > 1
  GrowthResult growth;                    ///< section 6 model per size class
  std::vector<std::string> notes;         ///< input notes (e.g. PEPT lines dropped)
};

/// The start of the steady window (params.steady): MSER-5 on the rate of tube entries from
/// below in bins of steady.bin_s from the first frame (at least kMinSteadyBatches batches
/// of 5 bins, else the first frame), or steady.start_s (InputError when after the data).
/// Sets the steady_* members of `report`.
void find_steady_start(const AnalysisResult& result, const SteadyParams& params, Report& report);

/// MSER-5 needs this many batches of 5 bins; a shorter series starts the window at the
/// first frame.
inline constexpr std::size_t kMinSteadyBatches = 8;

/// Computes the statistics of a result.
Report build_report(const AnalysisResult& result, const AnalysisParams& params,
                    const std::string& label, const std::string& input, const std::string& kind);

/// Writes the report directory (created if missing); returns the files written.
std::vector<std::string> write_report(const Report& report, const AnalysisResult& result,
                                      const AnalysisParams& params, const std::string& dir);

/// Writes compare.csv, compare_ctd.svg, compare_means.svg and index.html for several reports.
std::vector<std::string> write_comparison(const std::vector<Report>& reports,
                                          const std::string& dir);

}  // namespace wurster::analysis
