#pragma once
// The one reply the coupler makes of a ranked node's replies (dem_link.cpp, cfd_link.cpp):
// the header of the step, the busy time and every phase's time of the slowest rank (the
// ranks work at the same time, so the step took as long as its slowest).

#include <algorithm>
#include <vector>

#include "wurster/messages/protocol.hpp"

namespace wurster::coupler {

/// An envelope with the step, time and run id of `replies[0]`, sender `role`, and the
/// largest busy and phase seconds over `replies`; the payload is the caller's.
inline v1::Envelope slowest_rank_header(const std::vector<v1::Envelope>& replies, v1::Role role) {
  v1::Envelope out;
  out.set_step(replies[0].step());
  out.set_time(replies[0].time());
  out.set_run_id(replies[0].run_id());
  out.set_sender_role(role);
  double busy = 0.0;
  auto& phases = *out.mutable_phase_seconds();
  for (const auto& e : replies) {
    busy = std::max(busy, e.busy_seconds());
    for (const auto& [name, sec] : e.phase_seconds()) {
      phases[name] = std::max(phases[name], sec);
    }
  }
  out.set_busy_seconds(busy);
  return out;
}

}  // namespace wurster::coupler
