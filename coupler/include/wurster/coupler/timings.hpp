#pragma once
// Wall time of a run by part of the coupling step, its breakdown line, and its place in the
// coupler's checkpoint (a restarted run's breakdown spans all its segments).

#include <cstdint>
#include <iosfwd>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace wurster::coupler {

/// Wall time spent per part of the step, s.
struct Timings {
  double dem = 0, cfd = 0, drying = 0, exchange = 0, output = 0, total = 0;
  double checkpoint = 0;  ///< writing checkpoints (all processes), s
  // Parts of the above (the performance breakdown of issue 5): `exchange` holds mapping
  // (particles to cells, gas fraction) and drag (forces and cell terms), the rest of it is
  // packing messages; dem/cfd/drying hold the round trips, of which the nodes report
  // *_busy as their own computing (Envelope.busy_seconds); the remainder is transport.
  double mapping = 0, drag = 0;
  double dem_busy = 0, cfd_busy = 0, drying_busy = 0;
  /// Parallel scheme: the DEM and the gas compute at the same time and `dem` holds the round
  /// trip covering both; per step the longer of the two busy times (dem_busy and cfd_busy
  /// are each side's own), so transport = dem - side_by_side and the overlap is
  /// dem_busy + cfd_busy - side_by_side. 0 in the sequential scheme.
  double side_by_side = 0;
  std::uint64_t steps = 0;  ///< coupling steps timed
  /// Further named phases, s, summed over the run (for instance what the nodes report of
  /// their own phases): one row each in timings.csv after the parts above, by name.
  std::map<std::string, double> phases;
};

/// Every row of timings.csv (part name, wall seconds) in order: the parts above, then the
/// named phases.
[[nodiscard]] std::vector<std::pair<std::string, double>> timing_rows(const Timings& t);

/// Writes the performance breakdown of the coupling steps (DEM, CFD, drying computing in
/// the nodes; mapping, drag and message packing in the coupler; transport = round trips
/// less the nodes' computing) and the share of coupler work + exchanges, one line each.
void log_breakdown(const Timings& t, std::ostream& os);

/// The values the coupler's checkpoint holds of the timings: the totals, the breakdown's
/// parts and the step count they cover (14 values; `checkpoint` and `total` as given,
/// since both run on while the checkpoint is written).
[[nodiscard]] std::vector<double> timings_state(const Timings& t, double checkpoint, double total);

/// Restores what timings_state saved (also the 13- and 7-value layouts of older
/// checkpoints); returns the wall time of the run before the restart, s.
double restore_timings(Timings& t, std::span<const double> saved);

}  // namespace wurster::coupler
