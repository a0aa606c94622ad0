#pragma once
// Streaming detection of region visits, spray passes and cycles.
//
// Frames go in one at a time (time ascending), so a run of any length is analysed in
// the memory of its particle states plus the records found. Per particle:
//   * Visits. The committed region changes only when the centre is further than
//     detection.hysteresis outside the current region (grown on every side) and the new
//     region has been held for detection.min_dwell. The visit boundary is the last time
//     the centre crossed the nominal boundary of the old region before that, found by
//     bisection on the straight segment between two samples (to 2^-20 of the sample
//     interval), so jitter inside the hysteresis band neither creates visits nor shifts
//     boundaries. The first (entered before the data starts) visit is not recorded.
//   * Spray passes: the same rule for inside/outside the spray cone. A pass belongs to the
//     cycle that is open when it ends; its entrance distance is the nozzle distance of the
//     (interpolated) point where the centre crossed into the cone.
//   * Cycles (docs/cases.md, Regions and cycles): a cycle starts when the particle enters the
//     tube from below (horizontal transport -> tube, through the bottom edge) and ends at
//     the next such entry after a visit to the downbed. An entry from below with no
//     downbed visit since the cycle started is a recirculation; it is "under the edge"
//     when the particle went radially outside the tube (r > D_t/2 + hysteresis) while
//     out of it. Entries into the tube from the fountain are counted as drop-backs.
//     A cycle with no recirculation is ideal.
//   * A particle missing from the data for more than detection.max_gap starts afresh:
//     its open cycle is dropped (counted in `restarts`).

#include <array>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "wurster/analysis/params.hpp"
#include "wurster/analysis/regions.hpp"

namespace wurster::analysis {

/// One frame of particle data; spans are views the caller keeps alive during add_frame.
struct FrameView {
  double time = 0.0;                     ///< s
  std::span<const std::uint64_t> id;     ///< [n] particle ids
  std::span<const double> position;      ///< [3n] xyz interleaved, m
  std::span<const double> velocity;      ///< [3n] m/s, or empty
  std::span<const double> diameter;      ///< [n] m, or empty (then 0)
  std::span<const double> coating_mass;  ///< [n] kg, or empty
};

/// A completed visit to a base region inside a complete cycle.
struct Visit {
  double t_in = 0.0;              ///< entry time, s
  double duration = 0.0;          ///< s
  std::uint32_t particle = 0;     ///< index into AnalysisResult::particles
  std::uint32_t cycle = 0;        ///< index into AnalysisResult::cycles
  Region region = Region::kTube;  ///< which region
};

/// A pass through the spray cone.
struct SprayPass {
  double t_in = 0.0;               ///< s
  double duration = 0.0;           ///< s
  double entrance_distance = 0.0;  ///< nozzle to entry point, m
  std::uint32_t particle = 0;      ///< index into AnalysisResult::particles
  std::int64_t cycle = -1;         ///< index into cycles, -1 outside complete cycles
};

/// A complete cycle.
struct Cycle {
  double t_start = 0.0;                            ///< tube entry from below, s
  double t_end = 0.0;                              ///< next entry after the downbed, s
  std::array<double, kRegionCount> region_time{};  ///< time in each base region, s
  double spray_time = 0.0;                      ///< time in the spray zone (passes ending here), s
  std::uint32_t particle = 0;                   ///< index into particles
  std::uint16_t spray_passes = 0;               ///< passes ending in this cycle
  std::uint16_t recirculations = 0;             ///< re-entries from below without downbed
  std::uint16_t recirculations_under_edge = 0;  ///< of which went outside r = D_t/2
  std::uint16_t dropbacks = 0;                  ///< entries into the tube from the fountain
  /// Cycle time, s.
  [[nodiscard]] double duration() const { return t_end - t_start; }
  /// True if the cycle has no recirculation.
  [[nodiscard]] bool ideal() const { return recirculations == 0; }
};

/// A change of base region (every one, inside cycles or not), for the flow estimators
/// (Little's law, estimators.hpp). Recorded at the visit boundary time.
struct Transition {
  /// Flags: the entry into the tube from below; the entry opened a cycle (none was open);
  /// the entry closed a cycle (and opened the next).
  enum : std::uint8_t { kFromBelow = 1, kCycleOpened = 2, kCycleClosed = 4 };
  double t = 0.0;                     ///< boundary time, s
  std::uint32_t particle = 0;         ///< index into AnalysisResult::particles
  Region from = Region::kHorizontal;  ///< region left
  Region to = Region::kHorizontal;    ///< region entered
  std::uint8_t flags = 0;             ///< kFromBelow | kCycleOpened | kCycleClosed
};

/// A stretch of one particle's data without a gap (from its first sample, or the first
/// after a gap, to its last sample before a gap or the end).
struct TrackSegment {
  double t_start = 0.0;                ///< first sample, s
  double t_end = 0.0;                  ///< last sample, s
  std::uint32_t particle = 0;          ///< index into particles
  Region first = Region::kHorizontal;  ///< region at t_start
  Region last = Region::kHorizontal;   ///< region at t_end
};

/// A cycle still open when its particle's data ends (at a gap or at the end of the data):
/// its duration is right-censored at t_censor - t_start.
struct OpenCycle {
  double t_start = 0.0;        ///< tube entry from below, s
  double t_censor = 0.0;       ///< last sample of the particle before the gap or end, s
  std::uint32_t particle = 0;  ///< index into particles
};

/// What is known of one particle.
struct ParticleInfo {
  std::uint64_t id = 0;        ///< id in the input
  double diameter = 0.0;       ///< m (last seen)
  double t_first = 0.0;        ///< first sample, s
  double t_last = 0.0;         ///< last sample, s
  double coating_first = 0.0;  ///< coating mass at t_first, kg
  double coating_last = 0.0;   ///< coating mass at t_last, kg
  bool has_coating = false;    ///< coating_mass was present
};

/// Azimuthally averaged particle velocity in the (r, z) plane.
struct VelocityField {
  double bin = 0.0;            ///< m
  int nr = 0;                  ///< bins in r
  int nz = 0;                  ///< bins in z
  std::vector<double> count;   ///< samples per bin [nz * nr], r fastest
  std::vector<double> sum_vr;  ///< sum of radial velocity, m/s
  std::vector<double> sum_vz;  ///< sum of vertical velocity, m/s
};

/// Everything found in one data set.
struct AnalysisResult {
  std::vector<ParticleInfo> particles;    ///< by index
  std::vector<Cycle> cycles;              ///< complete cycles
  std::vector<Visit> visits;              ///< visits inside complete cycles
  std::vector<SprayPass> passes;          ///< all complete spray passes
  std::vector<Transition> transitions;    ///< every region change (not in time order)
  std::vector<TrackSegment> segments;     ///< gap-free stretches of each particle
  std::vector<OpenCycle> open_cycles;     ///< cycles open at a gap or at the end (censored)
  VelocityField field;                    ///< velocity map
  std::uint64_t samples = 0;              ///< particle samples read
  std::uint64_t frames = 0;               ///< frames read
  std::uint64_t restarts = 0;             ///< particle tracks broken by a gap
  std::uint64_t open_cycles_dropped = 0;  ///< cycles open at a gap or at the end
  double t_first = 0.0;                   ///< first frame time, s
  double t_last = 0.0;                    ///< last frame time, s
  double bed_surface = 0.0;               ///< bed surface used, m
};

/// Streaming analyser: add frames in time order, then finish().
class Analyzer {
 public:
  /// Prepares for data with the given parameters and bed-surface height (m).
  Analyzer(const AnalysisParams& params, double bed_surface);
  ~Analyzer();
  Analyzer(const Analyzer&) = delete;
  Analyzer& operator=(const Analyzer&) = delete;

  /// Adds one frame; throws InputError if time goes backwards or sizes disagree.
  void add_frame(const FrameView& frame);
  /// Ends open visits and returns the records; the analyser is empty afterwards.
  AnalysisResult finish();

 private:
  struct State;
  std::uint32_t index_of(std::uint64_t id);
  void restart(State& s, std::uint32_t index, double t, const double* p);
  void step(State& s, std::uint32_t index, double t, const double* p);
  void commit_region(State& s, std::uint32_t index, Region to);
  void commit_spray(State& s, std::uint32_t index, bool inside);
  void close_cycle(State& s, std::uint32_t index, double t_end);
  void drop_cycle(State& s, std::uint32_t index);

  AnalysisParams params_;
  RegionMap regions_;
  AnalysisResult result_;
  std::vector<State> states_;
  std::vector<std::uint32_t> dense_index_;  // id -> index + 1 for small ids, 0: unseen
  std::unordered_map<std::uint64_t, std::uint32_t> sparse_index_;
  bool any_frame_ = false;
  double last_time_ = 0.0;
};

/// Estimates the bed-surface height from the solids fraction in the annulus outside the
/// tube, averaged over the frames given: the highest level below the tube top where the
/// fraction reaches geometry.bed_solids_fraction.
class BedSurfaceEstimator {
 public:
  /// Prepares 1 mm slices from the distributor to the tube top.
  explicit BedSurfaceEstimator(const GeometryParams& geometry);
  /// Adds the particles of one frame.
  void add_frame(const FrameView& frame);
  /// The estimated height, m; throws InputError if no frame had particles in the annulus.
  [[nodiscard]] double estimate() const;

 private:
  GeometryParams geometry_;
  double slice_ = 0.001;
  std::vector<double> solid_volume_;
  std::uint64_t frames_ = 0;
};

}  // namespace wurster::analysis
