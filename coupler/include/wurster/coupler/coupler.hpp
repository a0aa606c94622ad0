#pragma once
// The coupler: owns the clock, runs the handshake with every enabled node, advances them
// in the sequential scheme (DEM, then CFD, then drying, each coupling step), computes the
// exchange terms, and writes the particle output. Any node that fails, refuses a message
// or goes silent stops the run with a message naming it and its last step.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>

#include "wurster/config/schema.hpp"
#include "wurster/transport/channel.hpp"
#include "wurster/v1/wurster.pb.h"

namespace wurster::coupler {

/// Where the coupler reports progress and the outcome, one line each (the launcher reads
/// these from a pipe). Lines: "progress step=N time=T end=E", "failed process=NAME step=N
/// message=TEXT", "done step=N time=T".
using StatusSink = std::function<void(const std::string& line)>;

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
  /// The nodes' solver phases (Envelope.phase_seconds summed over the steps), keyed
  /// "ROLE.PHASE" with ROLE dem, cfd or drying and PHASE the solver's own name, s. Each
  /// role's phases are parts of its *_busy.
  std::map<std::string, double> phases;
};

/// Adds one reply's phase seconds to t.phases under "role.NAME".
void add_phases(Timings& t, const std::string& role,
                const google::protobuf::Map<std::string, double>& phase_seconds);
/// t.phases as text for the checkpoint ("NAME<TAB>SECONDS" lines, full precision), and back.
std::string encode_phases(const std::map<std::string, double>& phases);
std::map<std::string, double> decode_phases(const std::string& text);

/// Writes timings.csv: columns part, wall_s (the whole run, over all its segments),
/// segment_s (this process's segment: since the start, or since the restart whose
/// checkpoint held `at_start`). Rows: dem, cfd, drying, exchange, output, checkpoint,
/// total, mapping, drag, dem_busy, cfd_busy, drying_busy, dem_cfd_side_by_side, then one
/// row per solver phase ("dem.pairs", "cfd.pressure", ...; docs in the README's run-folder
/// table).
void write_timings_csv(const Timings& t, const Timings& at_start, std::ostream& os);

/// Writes the performance breakdown of the coupling steps (DEM, CFD, drying computing in
/// the nodes; mapping, drag and message packing in the coupler; transport = round trips
/// less the nodes' computing) and the share of coupler work + exchanges, one line each.
void log_breakdown(const Timings& t, std::ostream& os);

/// One run of the coupler.
class Coupler {
 public:
  /// `run_dir` receives particles.h5/.xmf. `run_id` is stamped on every message.
  Coupler(const config::Config& cfg, transport::HubChannel& hub, std::string run_dir,
          std::string run_id, StatusSink status);
  ~Coupler();
  Coupler(const Coupler&) = delete;
  Coupler& operator=(const Coupler&) = delete;

  /// Restart: continue from the complete checkpoint in folder `dir` (the nodes restore
  /// their state from it, the outputs are cut back to it). Call before run().
  void set_restart(std::string dir);

  /// Runs to the end time. Returns an ExitCode of node_runtime.hpp: 0 done, 1 failure,
  /// 3 a node lost, 130 stopped by `stop`.
  int run(const std::atomic<bool>& stop);

  /// Wall-time breakdown of the run so far.
  [[nodiscard]] const Timings& timings() const;
  /// The breakdown as the restart's checkpoint held it (all zero without a restart):
  /// timings() less this is the breakdown of this process's segment.
  [[nodiscard]] const Timings& timings_at_start() const;

  /// Messages dropped so far from peers that had not completed the handshake.
  [[nodiscard]] std::uint64_t dropped_messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wurster::coupler
