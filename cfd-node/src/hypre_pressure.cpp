// The fv pressure solve through hypre's structured interface over MPI ranks
// (hypre_pressure.hpp, docs/parallel-cfd.md): the one file of cfd-node that includes mpi.h
// and hypre's headers. Debian's libhypre-dev is built with Open MPI (the libmpi of
// openmpi-bin) and 32-bit indices.
#include "wurster/cfd/hypre_pressure.hpp"

#include <HYPRE_struct_ls.h>
#include <HYPRE_utilities.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "wurster/cfd/slab_decomposition.hpp"
#include "wurster/parallel/communicator.hpp"

namespace wurster::cfd {
namespace {

void check_mpi(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, len));
  }
}

void check_hypre(HYPRE_Int rc, const char* what) {
  if (rc != 0) {
    char text[256] = {};
    HYPRE_DescribeError(rc, text);
    HYPRE_ClearAllErrors();
    throw std::runtime_error(std::string("hypre: ") + what + " failed: " + text);
  }
}

// hypre, started once after MPI (libs/parallel's start_mpi, the one MPI start-up of the
// process) and finalised at exit before MPI is (static objects end in reverse order).
class Session {
 public:
  Session() {
    parallel::start_mpi();
    MPI_Comm_rank(MPI_COMM_WORLD, &info_.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &info_.size);
    check_hypre(HYPRE_Init(), "HYPRE_Init");
  }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  ~Session() { HYPRE_Finalize(); }
  [[nodiscard]] RankInfo info() const { return info_; }

 private:
  RankInfo info_;
};

Session& session() {
  static Session s;
  return s;
}

// Stencil entries: the cell, then its -x, +x, -y, +y, -z, +z neighbours.
constexpr int kEntries = 7;

class HyprePressure final : public PressureSolver {
 public:
  // window: the planes the caller holds on a slab of the grid (stage 2), whose own planes
  // are this rank's rows; none: the caller holds the whole grid (stage 1).
  explicit HyprePressure(std::optional<SlabWindow> window)
      : info_(session().info()), window_(window) {}
  HyprePressure(const HyprePressure&) = delete;
  HyprePressure& operator=(const HyprePressure&) = delete;
  ~HyprePressure() override {
    release_operator();
    if (grid_ != nullptr) {
      HYPRE_StructVectorDestroy(b_);
      HYPRE_StructVectorDestroy(x_);
      HYPRE_StructStencilDestroy(stencil_);
      HYPRE_StructGridDestroy(grid_);
    }
  }

  void set_operator(const std::array<int, 3>& n, const std::array<double, 3>& spacing,
                    const std::array<bool, 3>& periodic,
                    const std::array<std::vector<double>, 3>& k, const std::vector<double>& extra,
                    const std::vector<std::uint8_t>& open) override {
    for (int d = 0; d < 3; ++d) {
      if (periodic[d]) {
        throw std::invalid_argument(
            "hypre pressure solver: periodic sides are not supported "
            "(docs/parallel-cfd.md)");
      }
    }
    if (grid_ == nullptr || n != n_) make_grid(n);
    release_operator();
    fill_matrix(k, extra, open);
    check_hypre(HYPRE_StructPCGCreate(MPI_COMM_WORLD, &pcg_), "StructPCGCreate");
    HYPRE_StructPCGSetTwoNorm(pcg_, 1);
    HYPRE_StructPCGSetRelChange(pcg_, 0);
    check_hypre(HYPRE_StructPFMGCreate(MPI_COMM_WORLD, &pfmg_), "StructPFMGCreate");
    // One V-cycle as the preconditioner: a fixed symmetric operator, as conjugate gradients
    // needs: Galerkin coarse grids (RAP type 0) and weighted Jacobi, one sweep before and
    // one after on every level. Not red-black Gauss-Seidel (relax type 2): the Galerkin
    // coarse operators of a 7-point one are 19-point (hypre's pfmg3_setup_rap.c), and
    // hypre's red-black sweep is written for 3-, 5- and 7-point stencils only
    // (red_black_gs.c), so on the coarse levels it was no Gauss-Seidel; on the quickstart's
    // coater (configs/default.yaml) the cycle came out indefinite (<b, C b> < 0, 1e13 times
    // the size of a Jacobi cycle's) and PCG broke down in its first iteration of every
    // solve (docs/parallel-cfd.md). The non-Galerkin 7-point coarse grids (RAP type 1) break
    // down there too, with either smoother. Relaxation on every level (skip relax 0, not
    // hypre's default 1): 16 iterations there instead of 24.
    HYPRE_StructPFMGSetMaxIter(pfmg_, 1);
    HYPRE_StructPFMGSetTol(pfmg_, 0.0);
    HYPRE_StructPFMGSetZeroGuess(pfmg_);
    HYPRE_StructPFMGSetRelaxType(pfmg_, 1);
    HYPRE_StructPFMGSetRAPType(pfmg_, 0);
    HYPRE_StructPFMGSetSkipRelax(pfmg_, 0);
    HYPRE_StructPFMGSetNumPreRelax(pfmg_, 1);
    HYPRE_StructPFMGSetNumPostRelax(pfmg_, 1);
    // The direction PFMG coarsens first is the one of the smallest spacing. Given none it
    // estimates spacings from the matrix by sums over the ranks, whose round-off then
    // decides between equal spacings (x and y of the coater), so the preconditioner and the
    // iterates changed with the rank count (1e-10 apart); the cells' own spacing makes the
    // choice the same on any number of ranks.
    std::array<double, 3> dxyz = spacing;
    HYPRE_StructPFMGSetDxyz(pfmg_, dxyz.data());
    HYPRE_StructPCGSetPrecond(pcg_, HYPRE_StructPFMGSolve, HYPRE_StructPFMGSetup, pfmg_);
    set_slab(b_, std::vector<double>(cells(), 0.0));
    set_slab(x_, std::vector<double>(cells(), 0.0));
    check_hypre(HYPRE_StructPCGSetup(pcg_, a_, b_, x_), "StructPCGSetup");
  }

  Result solve(const std::vector<double>& b, std::vector<double>& x, double tolerance,
               int max_iterations) override {
    if (pcg_ == nullptr) throw std::logic_error("hypre pressure solver: solve before set_operator");
    set_slab(b_, b);
    set_slab(x_, std::vector<double>(cells(), 0.0));
    HYPRE_StructPCGSetTol(pcg_, tolerance);
    HYPRE_StructPCGSetMaxIter(pcg_, max_iterations);
    const HYPRE_Int rc = HYPRE_StructPCGSolve(pcg_, a_, b_, x_);
    if ((rc & ~HYPRE_ERROR_CONV) != 0) check_hypre(rc, "StructPCGSolve");
    if (rc != 0) HYPRE_ClearAllErrors();
    Result out;
    HYPRE_Int it = 0;
    HYPRE_StructPCGGetNumIterations(pcg_, &it);
    out.iterations = it;
    HYPRE_StructPCGGetFinalRelativeResidualNorm(pcg_, &out.relative_residual);
    // Not converged within max_iterations is reported through the residual, as the
    // kernel's own CG does. hypre's PCG returns the same code when it stops early because
    // a step length is not positive (the operator or the preconditioned one not positive
    // definite), and then reports a residual of 0: that, or a residual that is not finite,
    // is an error, never an iterate to go on with.
    const bool stopped_early = (rc & HYPRE_ERROR_CONV) != 0 && it < max_iterations;
    if (stopped_early || !std::isfinite(out.relative_residual)) {
      throw std::runtime_error(
          "hypre pressure solver: PCG broke down after " + std::to_string(it) + " of at most " +
          std::to_string(max_iterations) + " iterations (relative residual " +
          std::to_string(out.relative_residual) +
          "): the PFMG-preconditioned pressure operator is not positive definite "
          "(docs/parallel-cfd.md); cfd.fv.pressure_solver: cg solves it in the kernel");
    }
    x.resize(cells());
    gather(x);
    return out;
  }

  [[nodiscard]] std::string name() const override {
    return "hypre PCG + PFMG on " + std::to_string(info_.size) + " rank" +
           (info_.size == 1 ? "" : "s");
  }

 private:
  [[nodiscard]] std::size_t cells() const {
    return static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]) *
           static_cast<std::size_t>(n_[2]);
  }
  [[nodiscard]] std::size_t plane() const {
    return static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]);
  }
  // The z-planes [z0, z1) of rank r (slab_decomposition.hpp).
  [[nodiscard]] std::array<int, 2> slab(int r) const {
    const SlabPlanes p = slab_planes(n_z(), info_.size, r);
    return {p.z0, p.z1};
  }
  // The grid's planes, and the grid plane of the callers' arrays' first plane.
  [[nodiscard]] int n_z() const { return window_ ? window_->n_z : n_[2]; }
  [[nodiscard]] int lo() const { return window_ ? window_->lo : 0; }

  void make_grid(const std::array<int, 3>& n) {
    if (window_ && n[2] != window_->planes()) {
      throw std::invalid_argument("hypre pressure solver: arrays of " + std::to_string(n[2]) +
                                  " planes for a window of " + std::to_string(window_->planes()));
    }
    if (!window_ && n[2] < info_.size) {
      throw std::invalid_argument("hypre pressure solver: " + std::to_string(n[2]) +
                                  " z-cells for " + std::to_string(info_.size) +
                                  " ranks (each rank needs at least one z-plane)");
    }
    if (grid_ != nullptr) {
      HYPRE_StructVectorDestroy(b_);
      HYPRE_StructVectorDestroy(x_);
      HYPRE_StructStencilDestroy(stencil_);
      HYPRE_StructGridDestroy(grid_);
    }
    n_ = n;
    const auto zs = slab(info_.rank);
    lower_ = {0, 0, zs[0]};
    upper_ = {n[0] - 1, n[1] - 1, zs[1] - 1};
    check_hypre(HYPRE_StructGridCreate(MPI_COMM_WORLD, 3, &grid_), "StructGridCreate");
    HYPRE_StructGridSetExtents(grid_, lower_.data(), upper_.data());
    check_hypre(HYPRE_StructGridAssemble(grid_), "StructGridAssemble");
    HYPRE_StructStencilCreate(3, kEntries, &stencil_);
    HYPRE_Int offsets[kEntries][3] = {{0, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0},
                                      {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (int e = 0; e < kEntries; ++e) HYPRE_StructStencilSetElement(stencil_, e, offsets[e]);
    for (HYPRE_StructVector* v : {&b_, &x_}) {
      check_hypre(HYPRE_StructVectorCreate(MPI_COMM_WORLD, grid_, v), "StructVectorCreate");
      HYPRE_StructVectorInitialize(*v);
    }
  }

  // The 7 entries of every cell of this rank's slab, as pressure_solver.hpp defines them.
  void fill_matrix(const std::array<std::vector<double>, 3>& k, const std::vector<double>& extra,
                   const std::vector<std::uint8_t>& open) {
    check_hypre(HYPRE_StructMatrixCreate(MPI_COMM_WORLD, grid_, stencil_, &a_),
                "StructMatrixCreate");
    HYPRE_StructMatrixInitialize(a_);
    const int nx = n_[0];
    const int ny = n_[1];
    std::vector<double> values;
    values.reserve(static_cast<std::size_t>(kEntries) * plane() *
                   static_cast<std::size_t>(upper_[2] - lower_[2] + 1));
    const int z_lo = lo();
    auto cell = [&](int i, int j, int z) {  // z of the grid, into the callers' planes
      return static_cast<std::size_t>(i) +
             static_cast<std::size_t>(nx) *
                 (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * (z - z_lo));
    };
    for (int z = lower_[2]; z <= upper_[2]; ++z) {
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
          std::array<double, kEntries> e{};
          const std::size_t c = cell(i, j, z);
          if (open[c] != 0) {
            const std::array<int, 3> ijk{i, j, z};
            for (int d = 0; d < 3; ++d) {
              std::array<int, 3> fn = n_;
              fn[d] += 1;
              for (int side = 0; side < 2; ++side) {
                std::array<int, 3> f = ijk;
                f[d] += side;
                f[2] -= z_lo;
                const std::size_t q =
                    static_cast<std::size_t>(f[0]) +
                    static_cast<std::size_t>(fn[0]) *
                        (static_cast<std::size_t>(f[1]) + static_cast<std::size_t>(fn[1]) * f[2]);
                const double w = k[d][q];
                if (w == 0.0) continue;
                std::array<int, 3> nb = ijk;
                nb[d] += side == 0 ? -1 : 1;
                e[0] += w;
                const bool inside = nb[d] >= 0 && nb[d] < (d == 2 ? n_z() : n_[d]);
                if (inside && open[cell(nb[0], nb[1], nb[2])] != 0) {
                  const int entry = 1 + 2 * d + side;  // stencil entry of nb
                  e[static_cast<std::size_t>(entry)] = -w;
                }
              }
            }
            e[0] += extra[c];
          }
          if (e[0] <= 0.0) e[0] = 1.0;  // closed or isolated: x = 0
          values.insert(values.end(), e.begin(), e.end());
        }
      }
    }
    HYPRE_Int entries[kEntries] = {0, 1, 2, 3, 4, 5, 6};
    check_hypre(HYPRE_StructMatrixSetBoxValues(a_, lower_.data(), upper_.data(), kEntries, entries,
                                               values.data()),
                "StructMatrixSetBoxValues");
    check_hypre(HYPRE_StructMatrixAssemble(a_), "StructMatrixAssemble");
  }

  void set_slab(HYPRE_StructVector v, const std::vector<double>& whole) {
    auto* first =
        const_cast<double*>(whole.data()) + static_cast<std::size_t>(lower_[2] - lo()) * plane();
    check_hypre(HYPRE_StructVectorSetBoxValues(v, lower_.data(), upper_.data(), first),
                "StructVectorSetBoxValues");
    check_hypre(HYPRE_StructVectorAssemble(v), "StructVectorAssemble");
  }

  // This rank's slab of the solution into x, then every rank's (x is whole on every rank).
  void gather(std::vector<double>& x) {
    double* mine = x.data() + static_cast<std::size_t>(lower_[2] - lo()) * plane();
    check_hypre(HYPRE_StructVectorGetBoxValues(x_, lower_.data(), upper_.data(), mine),
                "StructVectorGetBoxValues");
    if (info_.size == 1 || window_) return;  // a slab's caller exchanges its ghost planes
    std::vector<int> counts(static_cast<std::size_t>(info_.size));
    std::vector<int> displ(counts.size());
    for (int r = 0; r < info_.size; ++r) {
      const auto zs = slab(r);
      counts[static_cast<std::size_t>(r)] = static_cast<int>(plane()) * (zs[1] - zs[0]);
      displ[static_cast<std::size_t>(r)] = static_cast<int>(plane()) * zs[0];
    }
    check_mpi(MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, x.data(), counts.data(),
                             displ.data(), MPI_DOUBLE, MPI_COMM_WORLD),
              "MPI_Allgatherv");
  }

  void release_operator() {
    if (pcg_ != nullptr) HYPRE_StructPCGDestroy(pcg_);
    if (pfmg_ != nullptr) HYPRE_StructPFMGDestroy(pfmg_);
    if (a_ != nullptr) HYPRE_StructMatrixDestroy(a_);
    pcg_ = nullptr;
    pfmg_ = nullptr;
    a_ = nullptr;
  }

  RankInfo info_;
  std::optional<SlabWindow> window_;
  std::array<int, 3> n_{};
  std::array<HYPRE_Int, 3> lower_{}, upper_{};
  HYPRE_StructGrid grid_ = nullptr;
  HYPRE_StructStencil stencil_ = nullptr;
  HYPRE_StructVector b_ = nullptr, x_ = nullptr;
  HYPRE_StructMatrix a_ = nullptr;
  HYPRE_StructSolver pcg_ = nullptr, pfmg_ = nullptr;
};

}  // namespace

RankInfo rank_info() { return launched_as_ranks() ? session().info() : RankInfo{}; }

std::shared_ptr<PressureSolver> make_hypre_pressure_solver() {
  return std::make_shared<HyprePressure>(std::nullopt);
}

std::shared_ptr<PressureSolver> make_hypre_pressure_solver(const SlabWindow& window) {
  return std::make_shared<HyprePressure>(window);
}

}  // namespace wurster::cfd
