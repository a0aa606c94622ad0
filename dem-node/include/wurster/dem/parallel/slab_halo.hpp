#pragma once
// Slab decomposition of a DEM across ranks (docs/parallel-dem.md): at every neighbour
// build the particles are cut into slabs along the longest axis of their bounding box with
// about equal particle counts, each particle goes to the rank of its slab with its contact
// springs (migration), and each rank gets as ghosts every particle of another rank within
// the cutoff of its slab. Between builds the ghosts follow their owners (refresh).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "wurster/dem/dem_solver.hpp"
#include "wurster/parallel/communicator.hpp"

namespace wurster::dem::parallel {

// The ranks' communicator is libs/parallel's (one for both nodes).
using wurster::parallel::Bytes;
using wurster::parallel::Communicator;
using wurster::parallel::SerialCommunicator;
using wurster::parallel::Traffic;

/// Counts of the decomposition, summed over the run on this rank.
struct HaloStats {
  std::uint64_t redistributions = 0;  ///< neighbour builds with migration
  std::uint64_t migrated = 0;         ///< particles this rank sent to a new owner
  std::uint64_t crossed = 0;          ///< of them, after the first build (not the deal)
  std::uint64_t ghosts_sent = 0;      ///< ghost copies this rank sent (all builds)
  std::uint64_t refreshes = 0;        ///< ghost refreshes (one per step)
  std::uint64_t refresh_bytes = 0;    ///< bytes this rank sent in them
  std::uint64_t owned = 0;            ///< particles owned after the last build
  std::uint64_t ghosts = 0;           ///< ghosts held after the last build
  std::uint64_t springs_carried = 0;  ///< non-zero pair springs sent with migrants and ghosts
  std::uint64_t springs_crossed = 0;  ///< of them, with migrants after the first build
  /// What this rank sent (Communicator::traffic) in the redistributions (migration, ghosts,
  /// the reductions of the balance) and in the refreshes (ghost motion and rebuild flag).
  Traffic build_traffic, step_traffic;
  /// Wall seconds in redistribute() and refresh(): packing, the exchanges and the wait for
  /// the slowest rank in them (load imbalance shows here), unpacking.
  double build_seconds = 0.0, step_seconds = 0.0;
  /// CPU seconds of the advancing thread in them (the rest of the wall above is waiting
  /// with the CPU given away: MPI yields when idle, or the machine ran something else).
  double build_cpu = 0.0, step_cpu = 0.0;
};

class SlabHalo final : public Halo {
 public:
  /// `cutoff`: the widest pair reach of the neighbour list (largest diameter + skin, or
  /// + 2 x the largest half skin for per-particle skins), m: a particle within it of a slab
  /// is that slab's ghost.
  SlabHalo(Communicator& comm, double cutoff);
  void redistribute(DemSolver& solver) override;
  bool refresh(DemSolver& solver, bool moved) override;
  [[nodiscard]] const HaloStats& stats() const { return stats_; }
  /// The axis (0, 1, 2) and the slab boundaries of the last build: rank r holds
  /// [cuts[r], cuts[r + 1]) (cuts[0] = -inf, cuts[size] = +inf).
  [[nodiscard]] int axis() const { return axis_; }
  [[nodiscard]] const std::vector<double>& cuts() const { return cuts_; }

 private:
  struct Deal;  // what goes where at a build (slab_halo.cpp)
  /// The cuts of this build; `external` (this rank holds external forces, and end values)
  /// comes back as whether any rank does.
  void balance(const DemState& st, const std::vector<char>& ghost, bool (&external)[2]);
  [[nodiscard]] int owner(double coordinate) const;
  /// The distance along the axis from `coordinate` to rank s's slab (0 inside it).
  [[nodiscard]] double gap(double coordinate, std::size_t s) const;
  /// Each particle this rank owns to its new owner, and as a ghost to the other ranks
  /// within the cutoff of it, with the springs that go along.
  void deal(const DemSolver& solver, const DemState& st, const std::vector<char>& old_ghost,
            Deal& out);
  /// send_idx_ and recv_idx_ of the new local state.
  void index_ghosts(const DemState& local, const std::vector<char>& ghost);

  Communicator& comm_;
  double cutoff_;
  int axis_ = 0;
  std::vector<double> cuts_;
  // Since a build that found every particle at one point (one pellet): rank 0 holds it
  // alone, and the ranks exchange nothing more (refresh and redistribute stay local).
  bool solo_ = false;
  // Refresh: per rank, the local indices of the particles sent to it as ghosts and of the
  // ghosts received from it, both in increasing id (local order).
  std::vector<std::vector<std::uint32_t>> send_idx_, recv_idx_;
  HaloStats stats_;
};

/// Starts a decomposed run: every rank built the whole system (make_solver: the same
/// particles everywhere); this rank keeps those with id % size == rank (the first build
/// moves them to their slabs) and `halo` is set on the solver. One rank: nothing changes.
void decompose(DemSolver& solver, SlabHalo& halo, Communicator& comm);

/// The ghost cutoff of a solver's neighbour list: the largest diameter + the skin, or + 2 x
/// the largest half skin (SkinModel::kPerParticle), m.
[[nodiscard]] double ghost_cutoff(const DemSolver& solver);

/// The complete state of a decomposed system on rank 0 (particles in id order, every
/// spring once); the other ranks get an empty state. One rank: solver.state().
[[nodiscard]] DemState gather_state(const DemSolver& solver, Communicator& comm);

}  // namespace wurster::dem::parallel
