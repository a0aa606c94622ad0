#pragma once
// How the parts of the coupler stop a run: a RunFailure names the process that failed, its
// step and the exit code (node_runtime.hpp's ExitCode values); Interrupted is the stop flag.

#include <chrono>
#include <cstdint>
#include <string>

namespace wurster::coupler {

using Clock = std::chrono::steady_clock;

/// Wall seconds of a duration.
inline double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

/// Exit codes of Coupler::run (the same values as node::ExitCode).
constexpr int kOk = 0, kFailure = 1, kPeerLost = 3, kInterrupted = 130;

/// A node failed or broke the protocol, or the coupler's own work failed: carries the
/// process name, its step, the message and the exit code.
struct RunFailure {
  std::string process;
  std::uint64_t step;
  std::string message;
  int code;
};

/// The stop flag was raised.
struct Interrupted {};

}  // namespace wurster::coupler
