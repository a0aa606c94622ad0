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
// Hierarchy: the fine grid is kept as it is (structured loops, threaded); every coarser
// level is a graph of aggregates. A coarse aggregate is a connected piece of the active
// cells (or aggregates) of one 2 x 2 x 2 block of the level below (a direction is left
// uncoarsened when it has fewer than 4 blocks, or an odd count and is periodic): a block
// that a thin wall (zero weights: the Wurster tube's blocked faces) or a solid cuts in two
// gives two aggregates, so the coarse levels see the wall as the fine one does (an
// aggregate across the wall would tie the pressure on both sides of it to one value, and
// the V-cycle could not correct the jump across the tube: 20 CG iterations per substep in
// the STREA-1 coater against 9 without the tube's faces). A coarse coupling's weight is
// the sum of the fine weights between the two aggregates times 1/c_d (c_d = coarsening
// factor along the direction d of those faces), which is the re-discretised 7-point
// operator on the coarse grid for uniform weights (Galerkin P^T A P with piecewise-constant
// P is c_d times too stiff); boundary (outlet) weights likewise, the pin of a pure-Neumann
// problem with weight 1 (exact Galerkin for the constant mode). Smoother: red-black
// Gauss-Seidel on the fine level (symmetric: red-black before, black-red after the coarse
// correction), weighted Jacobi where its periodic wrap would join two cells of one colour;
// Gauss-Seidel in aggregate order (forward before, backward after) on the coarse levels;
// the coarsest (at most 256 aggregates unless the grid cannot coarsen) solved exactly by a
// dense Cholesky factorisation. The V-cycle is a fixed symmetric positive-definite linear
// operator, so it is a valid CG preconditioner.
//
// Determinism: every loop writes disjoint cells, every dot product is summed in a fixed
// number of fixed blocks and the coarse levels run on one thread, so results are bitwise
// the same for any thread count.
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
  /// One row of cells (fixed j, k; index j + n1 k): its y-, y+, z-, z+ couplings as face
  /// offsets into w[1], w[1], w[2], w[2] (-1: none), whether each joins a neighbour row (a
  /// box side's weight enters the diagonal only), the cell offset to it, and the first and
  /// one past the last active cell of the row (lo = hi: none). Derived in setup.
  struct Row {
    long w[4] = {-1, -1, -1, -1};
    long off[4] = {0, 0, 0, 0};
    bool has[4] = {false, false, false, false};
    int lo = 0, hi = 0;
  };
  std::vector<Row> rows;
  [[nodiscard]] std::size_t cells() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) *
           static_cast<std::size_t>(n[2]);
  }
};

/// One coarse level: aggregates of the level below and their couplings (symmetric, CSR).
struct MgCoarseLevel {
  std::array<int, 3> nb{};              ///< block grid of this level (cells / 2^l per direction)
  std::array<bool, 3> periodic{};       ///< periodic directions
  std::array<int, 3> coarsen{1, 1, 1};  ///< block factor to the next level
  std::vector<int> block;               ///< block (linear, x fastest) of each aggregate
  std::vector<int> row;                 ///< CSR row starts (size nodes + 1)
  std::vector<int> col;                 ///< neighbour aggregate
  std::vector<double> val;              ///< coupling weight (> 0)
  std::vector<std::uint8_t> dir;        ///< direction of the faces behind the coupling
  std::array<std::vector<double>, 3> boundary;  ///< boundary weight per direction
  std::vector<double> extra;                    ///< extra diagonal
  std::vector<double> diag;                     ///< diagonal (derived)
  std::vector<int> agg;                         ///< aggregate on the next level (-1: none)
  std::vector<int> mstart, members;             ///< the finer level's nodes of each aggregate (CSR)
  std::vector<int> src_row, src;                ///< the finer couplings behind each coupling (CSR)
  std::vector<double> x, b;                     ///< work vectors
  [[nodiscard]] std::size_t nodes() const { return block.size(); }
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
  /// New face weights and extra diagonal on the grid, periodicity, active cells and threads
  /// of the last setup (sizes as there): the hierarchy is kept while the zero pattern holds
  /// and its values are summed again, bitwise what setup() gives (else it is set up anew).
  /// On the kept path every pass is threaded and nothing is allocated.
  void update(const std::array<std::vector<double>, 3>& w, const std::vector<double>& extra);
  /// Solves A x = b to |r| <= tol |b| (x: initial guess in, solution out).
  MgSolveStats solve(const std::vector<double>& b, std::vector<double>& x, double tol,
                     int max_iterations);
  /// Levels in the hierarchy: the fine grid and the coarse levels.
  [[nodiscard]] std::size_t levels() const { return levels_.size() + coarse_.size(); }
  /// Unknowns (aggregates) of the coarsest level.
  [[nodiscard]] std::size_t coarsest_cells() const {
    return coarse_.empty() ? 0 : coarse_.back().nodes();
  }
  /// Aggregates of coarse level l (1 = the first below the fine grid).
  [[nodiscard]] std::size_t level_nodes(std::size_t l) const { return coarse_.at(l - 1).nodes(); }
  /// y = A x on the fine level.
  void apply(const std::vector<double>& x, std::vector<double>& y) const;

 private:
  void apply_level(const MgLevel& L, const std::vector<double>& x, std::vector<double>& y) const;
  void smooth(MgLevel& L, int colour_first, int sweeps, bool x_zero = false) const;
  void vcycle_fine();
  void vcycle_coarse(std::size_t l);
  void build_fine_graph();
  void refresh_fine_graph();
  void build_first_coarse();
  static void build_coarse(MgCoarseLevel& f, MgCoarseLevel& c);
  void factor_coarsest();
  void fine_diagonal(const std::vector<double>* extra);
  void refresh_hierarchy();
  double dot(const std::vector<double>& a, const std::vector<double>& b) const;
  // part(lo, hi) (the sum over [lo, hi) in order) over kDotBlocks fixed blocks of [0, n),
  // threaded, the blocks summed in order: the same for any thread count.
  template <class Part>
  double block_sum(std::size_t n, Part&& part) const;

  std::vector<MgLevel> levels_;        // the fine level
  std::vector<MgCoarseLevel> coarse_;  // coarse levels, finest first
  std::vector<int> fine_agg_;          // aggregate of each fine cell on coarse level 1 (-1)
  // The fine level's active cells as a graph (CSR), the face behind each coupling and each
  // boundary term, and what the hierarchy was built for (kept while the pattern holds).
  struct BoundaryTerm {
    int node = 0;
    int dir = 0;
    long face = 0;
  };
  std::vector<int> g0_cell_, g0_row_, g0_col_;
  std::vector<double> g0_val_, g0_extra_;
  std::vector<std::uint8_t> g0_dir_;
  std::vector<long> g0_face_;
  std::vector<BoundaryTerm> g0_bnd_;
  std::array<std::vector<double>, 3> g0_boundary_;
  std::array<int, 3> first_c_{1, 1, 1};
  std::vector<std::uint8_t> pattern_;
  std::array<int, 3> pattern_n_{};
  std::array<bool, 3> pattern_periodic_{};
  std::vector<double> coarse_llt_;  // dense Cholesky factor of the coarsest level (row major)
  int coarse_rows_ = 0;
  int threads_ = 1;
  std::size_t par_min_ = 32768;        // loops over fewer cells run on one thread
  std::vector<double> r_, z_, p_, q_;  // CG work vectors
};

}  // namespace wurster::cfd
