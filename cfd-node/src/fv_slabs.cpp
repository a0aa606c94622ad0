// FvSolver on one slab of a decomposed grid (FvSetup::slabs, docs/parallel-cfd.md, stage
// 2): the window of planes it holds, and its halo exchanges and reductions through the
// SlabComm interface (the kernel knows nothing of MPI). Without slabs every call here is a
// no-op and the solver is the one-process solver, bitwise.
#include <stdexcept>
#include <string>

#include "fv_internal.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

// The planes held and owned; n_[2] becomes the window's plane count (the spacing h_ is the
// whole grid's, computed before).
void FvSolver::set_window() {
  const int n_z = setup_.cells[2];
  if (!setup_.slabs) {
    window_ = slab_window(n_z, 1, 0, 0);
  } else {
    window_ = setup_.slabs->window();
    if (window_.n_z != n_z) {
      throw std::invalid_argument("fv: slabs of a grid of " + std::to_string(window_.n_z) +
                                  " z-planes for grid.cells z = " + std::to_string(n_z));
    }
    if (periodic_[2]) throw std::invalid_argument("fv: a periodic z side cannot be cut into slabs");
    if (!setup_.jets.empty()) {
      throw std::invalid_argument(
          "fv: the sub-grid jet (cfd.fv.nozzle.model subgrid_jet) is not divided into slabs "
          "yet (docs/parallel-cfd.md)");
    }
    if (!setup_.pressure_solver) {
      throw std::invalid_argument("fv: slabs need an outside pressure solver (hypre)");
    }
  }
  n_[2] = window_.planes();
  own_lo_ = window_.own.z0 - window_.lo;
  own_hi_ = window_.own.z1 - window_.lo;
  top_of_grid_ = window_.hi == n_z;
}

void FvSolver::exchange_faces(std::array<std::vector<double>, 3>& u) const {
  if (!setup_.slabs) return;
  PlaneField f[3];
  for (int d = 0; d < 3; ++d) {
    const std::size_t nx = static_cast<std::size_t>(n_[0]) + (d == 0 ? 1U : 0U);
    const std::size_t ny = static_cast<std::size_t>(n_[1]) + (d == 1 ? 1U : 0U);
    f[d] = {u[d].data(), nx * ny};
  }
  setup_.slabs->exchange(f);
}

void FvSolver::exchange_cells(std::initializer_list<std::vector<double>*> fields) const {
  if (!setup_.slabs) return;
  std::vector<PlaneField> f;
  const auto plane = static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]);
  for (auto* v : fields) f.push_back({v->data(), plane});
  setup_.slabs->exchange(f);
}

void FvSolver::max_over_ranks(std::span<double> values) const {
  if (setup_.slabs) setup_.slabs->max(values);
}

}  // namespace wurster::cfd
