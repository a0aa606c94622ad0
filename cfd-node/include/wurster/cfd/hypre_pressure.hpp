#pragma once
// The fv pressure solve through hypre over MPI ranks (docs/parallel-cfd.md): the only
// part of cfd-node that sees MPI or hypre (hypre_pressure.cpp includes their headers; this
// header does not).

#include <memory>

#include "wurster/cfd/pressure_solver.hpp"
#include "wurster/cfd/slab_decomposition.hpp"
#include "wurster/parallel/communicator.hpp"

namespace wurster::cfd {

/// True when this process was started by mpirun as one of several ranks (libs/parallel).
using wurster::parallel::launched_as_ranks;

/// This process among the ranks of MPI_COMM_WORLD. Starts MPI (libs/parallel's start_mpi) and
/// hypre on the first call; both are finalised when the process exits. A process started
/// without mpirun is rank 0 of 1 and starts neither.
struct RankInfo {
  int rank = 0;
  int size = 1;
};
[[nodiscard]] RankInfo rank_info();

/// hypre's conjugate gradients (Struct PCG) preconditioned by one V-cycle of its PFMG
/// (semicoarsening multigrid, Galerkin coarse operators, symmetric red-black Gauss-Seidel),
/// the grid cut into slabs along z over the ranks of MPI_COMM_WORLD (one rank when started
/// without mpirun). Every rank must call set_operator and solve with the same whole-grid
/// arrays (collective calls). Throws std::runtime_error when this build has no hypre or a
/// hypre call fails, std::invalid_argument for a periodic grid or fewer z-cells than ranks.
[[nodiscard]] std::shared_ptr<PressureSolver> make_hypre_pressure_solver();

/// The same for a caller that holds one slab of the grid (FvSetup::slabs, stage 2): the
/// arrays of set_operator and solve are of the planes of `window` (every rank its own), this
/// rank's rows are its own planes, and solve returns x on those only (the caller exchanges
/// its ghost planes).
[[nodiscard]] std::shared_ptr<PressureSolver> make_hypre_pressure_solver(const SlabWindow& window);

}  // namespace wurster::cfd
