#pragma once
// The DEM over one rank or several (dem-node under mpirun, docs/parallel-dem.md): every rank
// is a peer of its own that sends the particles it owns and gets the forces of exactly those.
// The coupler works on one state, the union of the ranks' particles in increasing id, so
// the mapping, the drag and the output do not depend on the order the replies arrive in,
// nor on which rank owns what. No gather through a rank: each rank's message goes straight
// between it and the coupler.

#include <atomic>
#include <cstdint>
#include <span>
#include <vector>

#include "wurster/coupler/session.hpp"

namespace wurster::coupler {

class DemLink {
 public:
  explicit DemLink(RunSession& session) : session_(session) {}

  /// Ranks of the DEM (as its hellos said).
  [[nodiscard]] std::uint32_t ranks() const { return session_.rank_count(v1::ROLE_DEM); }

  /// The particles of the ranks' Ready states (by rank), as one state; one rank: its state.
  v1::ParticleState start(std::vector<v1::ParticleState> ready);

  /// Room for the forces of the state's n particles [3n], in its order. One rank: the
  /// channel's room for the next DemAdvance (the forces go straight where dem-node reads
  /// them); several: a buffer that send() deals out.
  std::span<double> force_room(std::size_t n);

  /// Sends `request` (a dem_advance for the whole state, forces in force_room, ids as the
  /// last state) to the DEM: with several ranks each gets the forces (and force_end) of the
  /// particles its last state held, in that order.
  void send(v1::Envelope request);

  /// The ranks' particle_state replies (by rank) as one: one rank, its reply untouched (the
  /// caller completes its properties, complete_state); several, the union in increasing id
  /// with every property filled, the largest busy_seconds and per phase the largest time
  /// of the ranks (the step waits for the slowest).
  v1::Envelope merge(std::vector<v1::Envelope> replies);

  /// For each particle of the merged state: (rank, index in that rank's state).
  [[nodiscard]] const std::vector<std::pair<std::uint32_t, std::uint32_t>>& owners() const {
    return owner_;
  }

 private:
  // The union of the ranks' states (properties from last_), in increasing id.
  v1::ParticleState unite(const std::vector<const v1::ParticleState*>& motion, std::uint64_t step);

  RunSession& session_;
  std::vector<v1::ParticleState> last_;  // per rank: id, diameter, density of its last state
  std::vector<std::pair<std::uint32_t, std::uint32_t>> owner_;  // per particle of the union
  std::vector<std::vector<std::uint32_t>> slot_;  // per rank, per particle: its union index
  std::vector<double> force_;                     // several ranks: the forces to deal out
};

}  // namespace wurster::coupler
