#pragma once
// The coupler's part of a checkpoint (node/checkpoint.hpp): every node writes its state
// into the folder, then the coupler writes coupler.state (the clock, the output marks, the
// balances' totals, the timings, the last exchanged state) and the manifest, last, so the
// checkpoint exists only once all of it does. And the way back: coupler.state read for a
// restart.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/coupler/run_balances.hpp"
#include "wurster/coupler/run_output.hpp"
#include "wurster/coupler/session.hpp"

namespace wurster::coupler {

/// What coupler.state holds.
struct CouplerState {
  std::uint64_t step = 0;
  double time = 0;
  OutputMarks output;
  std::size_t warned_clamp = 0;
  DryingTotals totals;
  std::vector<double> timings;  ///< timings_state()
  /// The last exchanged particles and gas, serialized (what the nodes must restore).
  std::string particles, gas;
  v1::DryingState drying;
};

/// Coupling steps between checkpoints (0: none), from run.checkpoint_interval.
[[nodiscard]] std::uint64_t checkpoint_steps(const config::Config& cfg, double dt);

/// Asks every node to checkpoint into the folder of `state.step` under `run_dir`, then
/// writes coupler.state and the manifest, and prunes to run.checkpoint_keep. Returns the
/// folder.
std::string write_checkpoint(const config::Config& cfg, const std::string& run_dir,
                             RunSession& session, const CouplerState& state,
                             const std::atomic<bool>& stop);

/// Reads coupler.state of the checkpoint folder `dir` (RunFailure "cannot restart: ...").
[[nodiscard]] CouplerState read_coupler_state(const std::string& dir);

}  // namespace wurster::coupler
