// The multigrid-preconditioned CG of the pressure equation (fv_multigrid.hpp) on its own:
// a 7-point operator with a thin wall (zero face weights) that cuts the 2 x 2 x 2 blocks of
// the first coarsening in two, as the Wurster tube's blocked faces do on the coater grid.
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "wurster/cfd/fv_multigrid.hpp"

namespace wc = wurster::cfd;

namespace {

constexpr int kN = 24;  // cells per direction

std::size_t face_index(int d, int i, int j, int k) {
  const std::size_t nx = kN + (d == 0 ? 1 : 0);
  const std::size_t ny = kN + (d == 1 ? 1 : 0);
  return static_cast<std::size_t>(i) + nx * (static_cast<std::size_t>(j) + ny * k);
}

struct Problem {
  std::array<std::vector<double>, 3> w;
  std::vector<std::uint8_t> active;
  std::vector<double> b;
};

// Unit weights inside, Dirichlet (outlet) weights 2 on the top side z = kN, walls elsewhere;
// a square "tube" of zero weights on the x- and y-faces at index 9 and 15 (odd: inside a
// 2 x 2 block of the first coarsening), from z-face 4 to 20 (open at both ends); the gas
// fraction's square eps^2 of a packed zone (0.42^2) in the lowest 6 layers outside it.
// Source inside the tube, the same sink outside: the pressure jump across the wall.
Problem make(bool wall) {
  Problem p;
  for (int d = 0; d < 3; ++d) {
    std::array<int, 3> fn{kN, kN, kN};
    fn[d] += 1;
    p.w[d].assign(static_cast<std::size_t>(fn[0]) * fn[1] * fn[2], 0.0);
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          const std::array<int, 3> f{i, j, k};
          double v = 1.0;
          if (f[d] == 0 || f[d] == kN) v = (d == 2 && f[d] == kN) ? 2.0 : 0.0;
          const bool inside_x = i >= 9 && i <= 15;
          const bool inside_y = j >= 9 && j <= 15;
          if (wall && d < 2 && k >= 4 && k < 20) {
            const int m = f[d];
            const bool other_in = d == 0 ? inside_y && j < 15 : inside_x && i < 15;
            if ((m == 9 || m == 15) && other_in) v = 0.0;
          }
          const bool packed = k < 6 && !(inside_x && inside_y);
          if (packed && v > 0.0) v *= 0.42 * 0.42;
          p.w[d][face_index(d, i, j, k)] = v;
        }
      }
    }
  }
  p.active.assign(static_cast<std::size_t>(kN) * kN * kN, 1);
  p.b.assign(p.active.size(), 0.0);
  const std::size_t n = kN;
  for (std::size_t k = 8; k < 16; ++k) {
    p.b[12 + n * (12 + n * k)] = 1.0;
    p.b[3 + n * (3 + n * k)] = -1.0;
  }
  return p;
}

// The same operator as a sparse matrix (MultigridPcg::apply on the unit vectors would do,
// but an independent assembly checks the operator too).
Eigen::VectorXd direct(const Problem& p) {
  const int n = kN * kN * kN;
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> diag(static_cast<std::size_t>(n), 0.0);
  for (int d = 0; d < 3; ++d) {
    std::array<int, 3> fn{kN, kN, kN};
    fn[d] += 1;
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          const double v = p.w[d][face_index(d, i, j, k)];
          if (v == 0.0) continue;
          std::array<int, 3> cm{i, j, k};
          cm[d] -= 1;
          const std::array<int, 3> cp{i, j, k};
          const bool hm = cm[d] >= 0;
          const bool hp = cp[d] < kN;
          const int a = cm[0] + kN * (cm[1] + kN * cm[2]);
          const int b = cp[0] + kN * (cp[1] + kN * cp[2]);
          if (hm) diag[static_cast<std::size_t>(a)] += v;
          if (hp) diag[static_cast<std::size_t>(b)] += v;
          if (hm && hp) {
            t.emplace_back(a, b, -v);
            t.emplace_back(b, a, -v);
          }
        }
      }
    }
  }
  for (int c = 0; c < n; ++c) t.emplace_back(c, c, diag[static_cast<std::size_t>(c)]);
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> llt(a);
  Eigen::VectorXd rhs(n);
  for (int c = 0; c < n; ++c) rhs[c] = p.b[static_cast<std::size_t>(c)];
  return llt.solve(rhs);
}

struct Solved {
  wc::MgSolveStats st;
  std::vector<double> x;
  std::size_t level1 = 0;
};

Solved solve(const Problem& p, int threads, double tol) {
  wc::MultigridPcg mg;
  const std::size_t n = p.active.size();
  // parallel_min_cells 1: every fine loop threaded (the bitwise check below means it).
  mg.setup({kN, kN, kN}, {false, false, false}, p.w, std::vector<double>(n, 0.0), p.active, threads,
           1);
  Solved s;
  s.x.assign(n, 0.0);
  s.st = mg.solve(p.b, s.x, tol, 500);
  s.level1 = mg.level_nodes(1);
  return s;
}

}  // namespace

TEST(FvMultigrid, ThinWallAcrossCoarseBlocksKeepsTheConvergence) {
  const Problem open = make(false);
  const Problem tube = make(true);
  const double tol = 1e-10;
  const Solved so = solve(open, 1, tol);
  const Solved st = solve(tube, 1, tol);
  const Solved st2 = solve(tube, 2, tol);
  const Eigen::VectorXd ref = direct(tube);
  double err = 0.0, big = 0.0;
  for (std::size_t c = 0; c < st.x.size(); ++c) {
    err = std::max(err, std::abs(st.x[c] - ref[static_cast<Eigen::Index>(c)]));
    big = std::max(big, std::abs(ref[static_cast<Eigen::Index>(c)]));
  }
  std::printf(
      "multigrid-CG to %.0e: %d iterations without the wall, %d with it; level 1 %zu / %zu "
      "aggregates; max |x - x_direct| %.2e of max |x| %.2f\n",
      tol, so.st.iterations, st.st.iterations, so.level1, st.level1, err, big);
  // The wall at odd face indices splits every block it crosses: more aggregates on level 1
  // than the (kN / 2)^3 blocks.
  EXPECT_EQ(so.level1, static_cast<std::size_t>(kN * kN * kN / 8));
  EXPECT_GT(st.level1, so.level1);
  // The aggregates follow the wall, so it costs few iterations (blocks joined across it,
  // as in the hierarchy before this one: 36 iterations against 18 without the wall).
  EXPECT_LE(st.st.iterations, so.st.iterations + 3);
  // Residual 1e-10 of |b| and a condition number below 1e4 on this grid: the error is
  // below 1e-6 of the solution.
  EXPECT_LT(err, 1e-6 * big);
  EXPECT_EQ(st.x, st2.x);  // bitwise the same on 2 threads
  EXPECT_EQ(st.st.iterations, st2.st.iterations);
}

TEST(FvMultigrid, KeptHierarchyGivesBitwiseTheNewOne) {
  // A second setup with other weights but the same zero pattern keeps the aggregates and
  // sums the coarse weights again: the solution must be bitwise that of a new solver.
  const Problem first = make(true);
  Problem second = make(true);
  for (int d = 0; d < 3; ++d) {
    for (std::size_t q = 0; q < second.w[d].size(); ++q) {
      second.w[d][q] *=
          1.0 + 0.5 * std::sin(0.37 * static_cast<double>(q + 7 * static_cast<std::size_t>(d)));
    }
  }
  const std::size_t n = first.active.size();
  wc::MultigridPcg kept;
  kept.setup({kN, kN, kN}, {false, false, false}, first.w, std::vector<double>(n, 0.0),
             first.active, 1, 1);
  kept.setup({kN, kN, kN}, {false, false, false}, second.w, std::vector<double>(n, 0.0),
             second.active, 1, 1);
  wc::MultigridPcg fresh;
  fresh.setup({kN, kN, kN}, {false, false, false}, second.w, std::vector<double>(n, 0.0),
              second.active, 1, 1);
  std::vector<double> xk(n, 0.0), xf(n, 0.0);
  const auto sk = kept.solve(second.b, xk, 1e-10, 500);
  const auto sf = fresh.solve(second.b, xf, 1e-10, 500);
  std::printf("kept hierarchy: %d iterations, new: %d\n", sk.iterations, sf.iterations);
  EXPECT_EQ(sk.iterations, sf.iterations);
  EXPECT_EQ(xk, xf);
}

TEST(FvMultigrid, UpdateGivesBitwiseANewSetup) {
  // update() with new weights (threaded copy, compare and refresh, on 2 threads) must give
  // bitwise the solution of a new solver set up with them on one thread: with the same
  // zero pattern (hierarchy kept) and with another one (the tube's faces opened: set up
  // anew).
  const Problem tube = make(true);
  const Problem open = make(false);
  Problem scaled = make(true);
  for (int d = 0; d < 3; ++d) {
    for (std::size_t q = 0; q < scaled.w[d].size(); ++q) {
      scaled.w[d][q] *=
          1.0 + 0.5 * std::sin(0.37 * static_cast<double>(q + 7 * static_cast<std::size_t>(d)));
    }
  }
  const std::size_t n = tube.active.size();
  const std::vector<double> extra(n, 0.0);
  wc::MultigridPcg updated;
  updated.setup({kN, kN, kN}, {false, false, false}, tube.w, extra, tube.active, 2, 1);
  for (const Problem* next : std::array<const Problem*, 2>{&scaled, &open}) {
    updated.update(next->w, extra);
    wc::MultigridPcg fresh;
    fresh.setup({kN, kN, kN}, {false, false, false}, next->w, extra, next->active, 1, 1);
    std::vector<double> xu(n, 0.0), xf(n, 0.0);
    const auto su = updated.solve(next->b, xu, 1e-10, 500);
    const auto sf = fresh.solve(next->b, xf, 1e-10, 500);
    EXPECT_EQ(updated.level_nodes(1), fresh.level_nodes(1));
    EXPECT_EQ(su.iterations, sf.iterations);
    EXPECT_EQ(xu, xf);
  }
  EXPECT_THROW(updated.update(tube.w, std::vector<double>(n + 1, 0.0)), std::invalid_argument);
}
