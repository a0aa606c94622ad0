#pragma once
// Conjugate gradients preconditioned by one geometric-multigrid V-cycle, for the
// symmetric 7-point pressure operator of the staggered fv grid (fv_solver.hpp):
//
//   (A x)_c = sum_faces w_f (x_c - x_nb) + sum_boundary_faces w_f x_c + extra_c x_c
//
// with face weights w_f >= 0 (zero on blocked faces and on faces next to a solid cell,
// the Dirichlet coupling phi = 0 outside on outlet faces) and a diagonal extra term (the
// pin of a pure-Neumann problem). Cells marked inactive (solid) are decoupled rows x = 0.
//
// Hierarchy: cells are agglomerated 2 x 2 x 2 (a direction is left uncoarsened when it
// has fewer than 4 cells, or an odd count and is periodic); a coarse face's weight is the
// sum of the fine weights across it times 1/c_d (c_d = coarsening factor normal to it),
// which is the re-discretised 7-point operator on the coarse grid for uniform weights
// (Galerkin P^T A P with piecewise-constant P is c_d times too stiff) and keeps blocked
// faces blocked: a thin wall stays a zero weight on every level. The pin is carried with
// weight 1 (exact Galerkin for the constant mode). Smoother: red-black Gauss-Seidel
// (symmetric: red-black before, black-red after the coarse correction), weighted Jacobi on
// levels whose periodic wrap would join two cells of one colour; coarsest level (at most
// 512 cells) solved exactly by a dense Cholesky factorisation. The V-cycle is a fixed
// symmetric positive-definite linear operator, so it is a valid CG preconditioner.
//
// Determinism: every loop writes disjoint cells and every dot product is summed in a
// fixed number of fixed blocks, so results are bitwise the same for any thread count.
// Eigen and std only (OpenMP when compiled with it).

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace wurster::cfd {

/// One level of the hierarchy (grid and operator).
struct MgLevel {
  std::array<int, 3> n{};                ///< cells
  std::array<bool, 3> periodic{};        ///< periodic directions
  std::array<std::vector<double>, 3> w;  ///< face weights, (n_d + 1) x n_e x n_f, x fastest
  std::vector<double> extra;             ///< extra diagonal per cell
  std::vector<std::uint8_t> active;      ///< 1: unknown, 0: decoupled (x = 0)
  std::vector<double> diag;              ///< diagonal (derived)
  std::array<int, 3> coarsen{1, 1, 1};   ///< factor to the next level (1 or 2 per direction)
  bool red_black = true;                 ///< red-black colouring is valid on this level
  std::vector<double> x, b, r;           ///< work vectors
  [[nodiscard]] std::size_t cells() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) *
           static_cast<std::size_t>(n[2]);
  }
};

/// Result of one solve.
struct MgSolveStats {
  int iterations = 0;              ///< CG iterations
  double relative_residual = 0.0;  ///< |b - A x| / |b| at the end
};

/// PCG with a multigrid V-cycle preconditioner on a uniform Cartesian cell grid.
class MultigridPcg {
 public:
  /// Sets up the hierarchy for the fine operator (face weights per direction, indexed as
  /// the fv solver's faces; extra diagonal; active cells). Throws std::invalid_argument on
  /// inconsistent sizes.
  void setup(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
             std::array<std::vector<double>, 3> w, std::vector<double> extra,
             std::vector<std::uint8_t> active, int threads, std::size_t parallel_min_cells = 32768);
  /// Solves A x = b to |r| <= tol |b| (x: initial guess in, solution out).
  MgSolveStats solve(const std::vector<double>& b, std::vector<double>& x, double tol,
                     int max_iterations);
  /// Levels in the hierarchy (1 = no coarsening).
  [[nodiscard]] std::size_t levels() const { return levels_.size(); }
  /// Cells of the coarsest level.
  [[nodiscard]] std::size_t coarsest_cells() const {
    return levels_.empty() ? 0 : levels_.back().cells();
  }
  /// y = A x on the fine level.
  void apply(const std::vector<double>& x, std::vector<double>& y) const;

 private:
  void apply_level(const MgLevel& L, const std::vector<double>& x, std::vector<double>& y) const;
  void smooth(MgLevel& L, int colour_first, int sweeps) const;
  void vcycle(std::size_t l);
  void build_coarse(const MgLevel& f, MgLevel& c) const;
  double dot(const std::vector<double>& a, const std::vector<double>& b) const;

  std::vector<MgLevel> levels_;
  std::vector<double> coarse_llt_;  // dense Cholesky factor of the coarsest level (row major)
  std::vector<long> coarse_row_;    // row of each coarsest cell (-1: inactive)
  int coarse_rows_ = 0;
  int threads_ = 1;
  std::size_t par_min_ = 32768;        // loops over fewer cells run on one thread
  std::vector<double> r_, z_, p_, q_;  // CG work vectors
};

}  // namespace wurster::cfd
