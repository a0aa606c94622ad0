#pragma once
// The coupler: owns the clock, runs the handshake with every enabled node, advances them
// in the coupling scheme of run.scheme (coupling_scheme.hpp), computes the exchange terms,
// and writes the output. Any node that fails, refuses a message
// or goes silent stops the run with a message naming it and its last step.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>

#include "wurster/config/schema.hpp"
#include "wurster/coupler/timings.hpp"
#include "wurster/transport/channel.hpp"

namespace wurster::coupler {

/// Where the coupler reports progress and the outcome, one line each (the launcher reads
/// these from a pipe). Lines: "progress step=N time=T end=E", "failed process=NAME step=N
/// message=TEXT", "done step=N time=T".
using StatusSink = std::function<void(const std::string& line)>;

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

  /// Messages dropped so far from peers that had not completed the handshake.
  [[nodiscard]] std::uint64_t dropped_messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wurster::coupler
