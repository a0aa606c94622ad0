#pragma once
// A pressure solver from outside the fv kernel (FvSetup::pressure_solver): the kernel hands
// it the pressure operator of its projection and the right-hand side, and takes back the
// solution on the whole grid. The kernel knows nothing of how it is solved (hypre over MPI
// ranks: fv_hypre.cpp, docs/parallel-cfd.md); std only.
//
// The operator is the one FvSolver's own solvers use (fv_multigrid.hpp), symmetric and
// 7-point on the cells of the grid, cell c at i + n0 (j + n1 k):
//
//   (A x)_c = sum_faces k_f (x_c - x_nb) + sum_boundary_faces k_f x_c + extra_c x_c
//
// where a face between two open cells couples them and a face with k_f > 0 between an open
// cell and a closed one or the outside (an outlet) is a Dirichlet coupling to x = 0; a
// closed cell is a decoupled row x = 0, as is an open cell whose diagonal is zero.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace wurster::cfd {

class PressureSolver {
 public:
  PressureSolver() = default;
  PressureSolver(const PressureSolver&) = delete;
  PressureSolver& operator=(const PressureSolver&) = delete;
  virtual ~PressureSolver() = default;

  struct Result {
    long iterations = 0;             ///< Krylov iterations
    double relative_residual = 0.0;  ///< |b - A x| / |b| at the end (2-norm)
  };

  /// (Re)sets the operator: n cells per direction of size spacing (m); k[d] the weights of
  /// the d-faces, (n_d + 1) x n_e x n_f, x fastest; extra (one per cell) the extra diagonal;
  /// open (one per cell) 1 for an unknown, 0 for a closed cell. Called again whenever a
  /// weight changed.
  virtual void set_operator(const std::array<int, 3>& n, const std::array<double, 3>& spacing,
                            const std::array<bool, 3>& periodic,
                            const std::array<std::vector<double>, 3>& k,
                            const std::vector<double>& extra,
                            const std::vector<std::uint8_t>& open) = 0;
  /// Solves A x = b from x = 0 until |b - A x| <= tolerance |b| or max_iterations; b and x
  /// hold one value per cell of the whole grid (b zero on closed cells), on every caller.
  virtual Result solve(const std::vector<double>& b, std::vector<double>& x, double tolerance,
                       int max_iterations) = 0;
  /// What it is, for the log (e.g. "hypre PCG + PFMG on 2 ranks").
  [[nodiscard]] virtual std::string name() const = 0;
};

}  // namespace wurster::cfd
