#pragma once
// The slab halo of the fv gas solver over several ranks (docs/parallel-cfd.md, stage 2):
// SlabComm over libs/parallel's Communicator (the MPI ranks of cfd-node under mpirun, or
// the threads of a test), the same Communicator dem-node's slabs use.

#include <vector>

#include "wurster/cfd/slab_comm.hpp"
#include "wurster/parallel/communicator.hpp"

namespace wurster::cfd {

/// The ghost depth of the fv kernel: the van Leer limited convection of the face
/// velocities and the scalars reads the upwind-upwind value, two planes across a cut.
constexpr int kSlabGhosts = 2;

class CommunicatorSlabs final : public SlabComm {
 public:
  /// The grid's n_z planes cut over comm's ranks (slab_planes), `ghosts` planes each side.
  /// Throws std::invalid_argument for fewer planes than ranks.
  CommunicatorSlabs(parallel::Communicator& comm, int n_z, int ghosts = kSlabGhosts);
  [[nodiscard]] int rank() const override { return comm_.rank(); }
  [[nodiscard]] int size() const override { return comm_.size(); }
  [[nodiscard]] const SlabWindow& window() const override {
    return windows_[static_cast<std::size_t>(comm_.rank())];
  }
  void exchange(std::span<const PlaneField> fields) override;
  [[nodiscard]] std::vector<double> gather(const double* data, std::size_t per_plane) override;
  void sum(std::span<double> values) override { comm_.sum(values); }
  void min(std::span<double> values) override { comm_.min(values); }
  void max(std::span<double> values) override { comm_.max(values); }

 private:
  parallel::Communicator& comm_;
  std::vector<SlabWindow> windows_;  // every rank's
};

}  // namespace wurster::cfd
