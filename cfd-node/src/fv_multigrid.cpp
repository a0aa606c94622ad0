#include "wurster/cfd/fv_multigrid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wurster::cfd {

namespace {

constexpr std::size_t kMaxCoarsestCells = 256;  // dense Cholesky below this (setup ~ 1 ms)
constexpr int kDotBlocks = 64;                  // fixed blocks: sums independent of threads

std::size_t face_index(const std::array<int, 3>& n, int d, int i, int j, int k) {
  const std::size_t nx = static_cast<std::size_t>(n[0] + (d == 0 ? 1 : 0));
  const std::size_t ny = static_cast<std::size_t>(n[1] + (d == 1 ? 1 : 0));
  return static_cast<std::size_t>(i) +
         nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k));
}

// The couplings of one row of cells (fixed j, k) in y and z: weight row and neighbour row
// (nullptr for a boundary side, whose weight then enters the diagonal only).
struct RowCoupling {
  const double* w[4] = {nullptr, nullptr, nullptr, nullptr};  // y-, y+, z-, z+ weights (index i)
  long off[4] = {0, 0, 0, 0};  // cell-index offset to the neighbour row
  bool has[4] = {false, false, false, false};
};

RowCoupling row_coupling(const MgLevel& L, int j, int k) {
  RowCoupling rc;
  const long nx = L.n[0];
  const long plane = nx * L.n[1];
  auto side = [&](int slot, int dir, int idx, int nd, long stride, bool upper) {
    const int other = dir == 1 ? k : j;
    auto fidx = [&](int m) {
      return dir == 1 ? face_index(L.n, 1, 0, m, other) : face_index(L.n, 2, 0, other, m);
    };
    if (!upper) {
      if (idx > 0) {
        rc.w[slot] = &L.w[dir][fidx(idx)];
        rc.off[slot] = -stride;
        rc.has[slot] = true;
      } else if (L.periodic[dir]) {
        if (nd > 1) {
          rc.w[slot] = &L.w[dir][fidx(0)];
          rc.off[slot] = static_cast<long>(nd - 1) * stride;
          rc.has[slot] = true;
        }
      } else {
        rc.w[slot] = &L.w[dir][fidx(0)];  // boundary: diagonal only
      }
    } else {
      if (idx < nd - 1) {
        rc.w[slot] = &L.w[dir][fidx(idx + 1)];
        rc.off[slot] = stride;
        rc.has[slot] = true;
      } else if (L.periodic[dir]) {
        if (nd > 1) {
          rc.w[slot] = &L.w[dir][fidx(0)];
          rc.off[slot] = -static_cast<long>(nd - 1) * stride;
          rc.has[slot] = true;
        }
      } else {
        rc.w[slot] = &L.w[dir][fidx(nd)];
      }
    }
  };
  side(0, 1, j, L.n[1], nx, false);
  side(1, 1, j, L.n[1], nx, true);
  side(2, 2, k, L.n[2], plane, false);
  side(3, 2, k, L.n[2], plane, true);
  return rc;
}

// Sum over the couplings of cell (i, row) of w * x_neighbour (x direction included).
inline double neighbour_sum(const MgLevel& L, const RowCoupling& rc, const double* wx,
                            const double* x, long c, int i) {
  const int nx = L.n[0];
  double s = 0.0;
  if (i > 0) {
    s += wx[i] * x[c - 1];
  } else if (L.periodic[0] && nx > 1) {
    s += wx[0] * x[c + nx - 1];
  }
  if (i < nx - 1) {
    s += wx[i + 1] * x[c + 1];
  } else if (L.periodic[0] && nx > 1) {
    s += wx[0] * x[c - (nx - 1)];
  }
  for (int q = 0; q < 4; ++q) {
    if (rc.has[q]) s += rc.w[q][i] * x[c + rc.off[q]];
  }
  return s;
}

}  // namespace

double MultigridPcg::dot(const std::vector<double>& a, const std::vector<double>& b) const {
  const std::size_t n = a.size();
  double part[kDotBlocks];
#pragma omp parallel for schedule(static) num_threads(threads_) if (n >= par_min_)
  for (int blk = 0; blk < kDotBlocks; ++blk) {
    const std::size_t lo = n * static_cast<std::size_t>(blk) / kDotBlocks;
    const std::size_t hi = n * static_cast<std::size_t>(blk + 1) / kDotBlocks;
    double s = 0.0;
    for (std::size_t q = lo; q < hi; ++q) s += a[q] * b[q];
    part[blk] = s;
  }
  double s = 0.0;
  for (int blk = 0; blk < kDotBlocks; ++blk) s += part[blk];
  return s;
}

void MultigridPcg::apply_level(const MgLevel& L, const std::vector<double>& x,
                               std::vector<double>& y) const {
  const int nx = L.n[0];
  const int ny = L.n[1];
  const int nz = L.n[2];
  y.resize(L.cells());
#pragma omp parallel for schedule(static) num_threads(threads_) if (L.cells() >= par_min_)
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      const RowCoupling rc = row_coupling(L, j, k);
      const double* wx = &L.w[0][face_index(L.n, 0, 0, j, k)];
      const long c0 = static_cast<long>(nx) * (j + static_cast<long>(ny) * k);
      for (int i = 0; i < nx; ++i) {
        const long c = c0 + i;
        if (!L.active[static_cast<std::size_t>(c)]) {
          y[static_cast<std::size_t>(c)] = x[static_cast<std::size_t>(c)];
          continue;
        }
        y[static_cast<std::size_t>(c)] =
            L.diag[static_cast<std::size_t>(c)] * x[static_cast<std::size_t>(c)] -
            neighbour_sum(L, rc, wx, x.data(), c, i);
      }
    }
  }
}

void MultigridPcg::apply(const std::vector<double>& x, std::vector<double>& y) const {
  apply_level(levels_.front(), x, y);
}

// One Gauss-Seidel half-sweep per colour, colours in the order given; `reverse` runs every
// loop backwards (the adjoint sweep, so pre- and post-smoothing together are symmetric).
void MultigridPcg::smooth(MgLevel& L, int colour_first, int sweeps) const {
  const int nx = L.n[0];
  const int ny = L.n[1];
  const int nz = L.n[2];
  const bool reverse = colour_first == 1;
  double* x = L.x.data();
  const double* b = L.b.data();
  for (int sw = 0; sw < sweeps; ++sw) {
    for (int half = 0; half < 2; ++half) {
      const int colour = reverse ? 1 - half : half;
#pragma omp parallel for schedule(static) \
    num_threads(threads_) if (L.red_black && L.cells() >= par_min_)
      for (int kk = 0; kk < nz; ++kk) {
        const int k = reverse ? nz - 1 - kk : kk;
        for (int jj = 0; jj < ny; ++jj) {
          const int j = reverse ? ny - 1 - jj : jj;
          const RowCoupling rc = row_coupling(L, j, k);
          const double* wx = &L.w[0][face_index(L.n, 0, 0, j, k)];
          const long c0 = static_cast<long>(nx) * (j + static_cast<long>(ny) * k);
          const int start = (j + k + colour) & 1;
          if (!reverse) {
            for (int i = start; i < nx; i += 2) {
              const long c = c0 + i;
              const auto cu = static_cast<std::size_t>(c);
              if (!L.active[cu]) continue;
              x[cu] = (b[cu] + neighbour_sum(L, rc, wx, x, c, i)) / L.diag[cu];
            }
          } else if (start < nx) {
            const int last = start + ((nx - 1 - start) / 2) * 2;
            for (int i = last; i >= start; i -= 2) {
              const long c = c0 + i;
              const auto cu = static_cast<std::size_t>(c);
              if (!L.active[cu]) continue;
              x[cu] = (b[cu] + neighbour_sum(L, rc, wx, x, c, i)) / L.diag[cu];
            }
          }
        }
      }
    }
  }
}

void MultigridPcg::build_coarse(const MgLevel& f, MgLevel& c) const {
  for (int d = 0; d < 3; ++d) {
    c.n[d] = f.coarsen[d] == 2 ? (f.n[d] + 1) / 2 : f.n[d];
    c.periodic[d] = f.periodic[d];
  }
  const std::size_t nc = c.cells();
  c.extra.assign(nc, 0.0);
  c.active.assign(nc, 0);
  for (int k = 0; k < f.n[2]; ++k) {
    for (int j = 0; j < f.n[1]; ++j) {
      for (int i = 0; i < f.n[0]; ++i) {
        const std::size_t fc =
            static_cast<std::size_t>(i) +
            static_cast<std::size_t>(f.n[0]) *
                (static_cast<std::size_t>(j) + static_cast<std::size_t>(f.n[1]) * k);
        if (!f.active[fc]) continue;
        const std::size_t cc = static_cast<std::size_t>(i / f.coarsen[0]) +
                               static_cast<std::size_t>(c.n[0]) *
                                   (static_cast<std::size_t>(j / f.coarsen[1]) +
                                    static_cast<std::size_t>(c.n[1]) * (k / f.coarsen[2]));
        c.active[cc] = 1;
        c.extra[cc] += f.extra[fc];
      }
    }
  }
  for (int d = 0; d < 3; ++d) {
    std::array<int, 3> fnc = c.n;
    fnc[d] += 1;
    c.w[d].assign(static_cast<std::size_t>(fnc[0]) * fnc[1] * fnc[2], 0.0);
    const double scale = 1.0 / f.coarsen[d];
    std::array<int, 3> fnf = f.n;
    fnf[d] += 1;
    for (int k = 0; k < fnf[2]; ++k) {
      for (int j = 0; j < fnf[1]; ++j) {
        for (int i = 0; i < fnf[0]; ++i) {
          const std::array<int, 3> q{i, j, k};
          const double wf = f.w[d][face_index(f.n, d, i, j, k)];
          if (wf == 0.0) continue;
          std::array<int, 3> cq{};
          bool keep = true;
          for (int e = 0; e < 3; ++e) {
            if (e == d) {
              if (f.coarsen[d] == 1) {
                cq[e] = q[e];
              } else if (q[e] == f.n[d]) {
                cq[e] = c.n[d];  // upper boundary face (odd counts included)
              } else if (q[e] % 2 == 0) {
                cq[e] = q[e] / 2;
              } else {
                keep = false;  // inside an aggregate
              }
            } else {
              cq[e] = q[e] / f.coarsen[e];
            }
          }
          if (!keep) continue;
          c.w[d][face_index(c.n, d, cq[0], cq[1], cq[2])] += scale * wf;
        }
      }
    }
  }
}

void MultigridPcg::setup(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                         std::array<std::vector<double>, 3> w, std::vector<double> extra,
                         std::vector<std::uint8_t> active, int threads,
                         std::size_t parallel_min_cells) {
  threads_ = std::max(1, threads);
  par_min_ = parallel_min_cells;
  levels_.clear();
  MgLevel fine;
  fine.n = n;
  fine.periodic = periodic;
  for (int d = 0; d < 3; ++d) {
    std::array<int, 3> fn = n;
    fn[d] += 1;
    if (w[d].size() != static_cast<std::size_t>(fn[0]) * fn[1] * fn[2]) {
      throw std::invalid_argument("multigrid: face weight array of wrong size");
    }
  }
  fine.w = std::move(w);
  fine.extra = std::move(extra);
  fine.active = std::move(active);
  if (fine.extra.size() != fine.cells() || fine.active.size() != fine.cells()) {
    throw std::invalid_argument("multigrid: cell array of wrong size");
  }
  levels_.push_back(std::move(fine));
  for (;;) {
    MgLevel& L = levels_.back();
    bool any = false;
    for (int d = 0; d < 3; ++d) {
      const bool can = L.n[d] >= 4 && !(L.periodic[d] && (L.n[d] % 2 != 0));
      L.coarsen[d] = can ? 2 : 1;
      any = any || can;
    }
    if (L.cells() <= kMaxCoarsestCells || !any) {
      L.coarsen = {1, 1, 1};
      break;
    }
    MgLevel c;
    build_coarse(L, c);
    levels_.push_back(std::move(c));
  }
  // Diagonals, colouring, work vectors.
  for (auto& L : levels_) {
    const std::size_t nc = L.cells();
    L.diag.assign(nc, 0.0);
    for (int k = 0; k < L.n[2]; ++k) {
      for (int j = 0; j < L.n[1]; ++j) {
        const RowCoupling rc = row_coupling(L, j, k);
        const double* wx = &L.w[0][face_index(L.n, 0, 0, j, k)];
        const std::size_t c0 = static_cast<std::size_t>(L.n[0]) *
                               (static_cast<std::size_t>(j) + static_cast<std::size_t>(L.n[1]) * k);
        for (int i = 0; i < L.n[0]; ++i) {
          const std::size_t c = c0 + static_cast<std::size_t>(i);
          double s = L.extra[c];
          // x: lower face i, upper face i + 1 (periodic wrap: face 0); self-coupling skipped
          if (i > 0 || !L.periodic[0] || L.n[0] > 1) s += wx[i];
          if (i < L.n[0] - 1) {
            s += wx[i + 1];
          } else if (L.periodic[0]) {
            if (L.n[0] > 1) s += wx[0];
          } else {
            s += wx[i + 1];
          }
          for (int q = 0; q < 4; ++q) {
            if (rc.w[q] != nullptr) s += rc.w[q][i];
          }
          if (!L.active[c] || !(s > 0.0)) s = 1.0;
          L.diag[c] = s;
        }
      }
    }
    L.red_black = !(L.periodic[2] && L.n[2] > 1 && L.n[2] % 2 != 0);
    L.x.assign(nc, 0.0);
    L.b.assign(nc, 0.0);
    L.r.assign(nc, 0.0);
  }
  // Coarsest: dense Cholesky of the active rows.
  const MgLevel& C = levels_.back();
  coarse_row_.assign(C.cells(), -1);
  coarse_rows_ = 0;
  for (std::size_t c = 0; c < C.cells(); ++c) {
    if (C.active[c]) coarse_row_[c] = coarse_rows_++;
  }
  const auto m = static_cast<std::size_t>(coarse_rows_);
  std::vector<double> a(m * m, 0.0);
  {
    std::vector<double> e(C.cells(), 0.0), y;
    for (std::size_t c = 0; c < C.cells(); ++c) {
      if (coarse_row_[c] < 0) continue;
      e[c] = 1.0;
      apply_level(C, e, y);
      e[c] = 0.0;
      for (std::size_t r = 0; r < C.cells(); ++r) {
        if (coarse_row_[r] >= 0 && y[r] != 0.0) {
          a[static_cast<std::size_t>(coarse_row_[r]) * m +
            static_cast<std::size_t>(coarse_row_[c])] = y[r];
        }
      }
    }
  }
  // In-place Cholesky (lower); a singular block (a pocket with no outlet and no pin) gets
  // a relative regularisation of its pivot so the preconditioner stays defined.
  for (std::size_t j = 0; j < m; ++j) {
    double s = a[j * m + j];
    for (std::size_t q = 0; q < j; ++q) s -= a[j * m + q] * a[j * m + q];
    const double ref = std::max(std::abs(a[j * m + j]), 1e-300);
    if (!(s > 1e-12 * ref)) s = 1e-12 * ref + std::max(0.0, s);
    const double ljj = std::sqrt(s);
    a[j * m + j] = ljj;
    for (std::size_t i = j + 1; i < m; ++i) {
      double t = a[i * m + j];
      for (std::size_t q = 0; q < j; ++q) t -= a[i * m + q] * a[j * m + q];
      a[i * m + j] = t / ljj;
    }
  }
  coarse_llt_ = std::move(a);
  const std::size_t nf = levels_.front().cells();
  r_.assign(nf, 0.0);
  z_.assign(nf, 0.0);
  p_.assign(nf, 0.0);
  q_.assign(nf, 0.0);
}

// V-cycle on level l for L.b with zero initial guess; result in L.x.
void MultigridPcg::vcycle(std::size_t l) {
  MgLevel& L = levels_[l];
  if (l + 1 == levels_.size()) {
    const auto m = static_cast<std::size_t>(coarse_rows_);
    std::vector<double> y(m);
    for (std::size_t c = 0; c < L.cells(); ++c) {
      if (coarse_row_[c] >= 0) y[static_cast<std::size_t>(coarse_row_[c])] = L.b[c];
    }
    for (std::size_t i = 0; i < m; ++i) {
      double t = y[i];
      for (std::size_t q = 0; q < i; ++q) t -= coarse_llt_[i * m + q] * y[q];
      y[i] = t / coarse_llt_[i * m + i];
    }
    for (std::size_t ii = m; ii-- > 0;) {
      double t = y[ii];
      for (std::size_t q = ii + 1; q < m; ++q) t -= coarse_llt_[q * m + ii] * y[q];
      y[ii] = t / coarse_llt_[ii * m + ii];
    }
    for (std::size_t c = 0; c < L.cells(); ++c) {
      L.x[c] = coarse_row_[c] >= 0 ? y[static_cast<std::size_t>(coarse_row_[c])] : 0.0;
    }
    return;
  }
  std::fill(L.x.begin(), L.x.end(), 0.0);
  smooth(L, 0, 1);
  apply_level(L, L.x, L.r);
  MgLevel& C = levels_[l + 1];
  std::fill(C.b.begin(), C.b.end(), 0.0);
  const int nx = L.n[0];
  const int ny = L.n[1];
  // Restriction (sum over the aggregate, P^T) of the residual of the active cells.
  for (int k = 0; k < L.n[2]; ++k) {
    for (int j = 0; j < ny; ++j) {
      const std::size_t c0 = static_cast<std::size_t>(nx) *
                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k);
      const std::size_t cc0 = static_cast<std::size_t>(C.n[0]) *
                              (static_cast<std::size_t>(j / L.coarsen[1]) +
                               static_cast<std::size_t>(C.n[1]) * (k / L.coarsen[2]));
      for (int i = 0; i < nx; ++i) {
        const std::size_t c = c0 + static_cast<std::size_t>(i);
        if (!L.active[c]) continue;
        C.b[cc0 + static_cast<std::size_t>(i / L.coarsen[0])] += L.b[c] - L.r[c];
      }
    }
  }
  vcycle(l + 1);
  // Prolongation (piecewise constant, P) to the active cells.
#pragma omp parallel for schedule(static) num_threads(threads_) if (L.cells() >= par_min_)
  for (int k = 0; k < L.n[2]; ++k) {
    for (int j = 0; j < ny; ++j) {
      const std::size_t c0 = static_cast<std::size_t>(nx) *
                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k);
      const std::size_t cc0 = static_cast<std::size_t>(C.n[0]) *
                              (static_cast<std::size_t>(j / L.coarsen[1]) +
                               static_cast<std::size_t>(C.n[1]) * (k / L.coarsen[2]));
      for (int i = 0; i < nx; ++i) {
        const std::size_t c = c0 + static_cast<std::size_t>(i);
        if (L.active[c]) L.x[c] += C.x[cc0 + static_cast<std::size_t>(i / L.coarsen[0])];
      }
    }
  }
  smooth(L, 1, 1);
}

MgSolveStats MultigridPcg::solve(const std::vector<double>& b, std::vector<double>& x, double tol,
                                 int max_iterations) {
  MgSolveStats st;
  MgLevel& F = levels_.front();
  const std::size_t n = F.cells();
  if (b.size() != n) throw std::invalid_argument("multigrid: rhs of wrong size");
  x.resize(n, 0.0);
  for (std::size_t c = 0; c < n; ++c) {
    if (!F.active[c]) x[c] = 0.0;
  }
  const double bn = std::sqrt(dot(b, b));
  if (!(bn > 0.0)) {
    std::fill(x.begin(), x.end(), 0.0);
    return st;
  }
  apply_level(F, x, q_);
  for (std::size_t c = 0; c < n; ++c) r_[c] = F.active[c] ? b[c] - q_[c] : 0.0;
  double rn = std::sqrt(dot(r_, r_));
  auto precondition = [&]() {
    F.b = r_;
    vcycle(0);
    z_ = F.x;
  };
  if (rn <= tol * bn) {
    st.relative_residual = rn / bn;
    return st;
  }
  precondition();
  p_ = z_;
  double rz = dot(r_, z_);
  int it = 0;
  while (it < max_iterations) {
    apply_level(F, p_, q_);
    const double pq = dot(p_, q_);
    if (!(pq > 0.0)) break;
    const double alpha = rz / pq;
#pragma omp parallel for schedule(static) num_threads(threads_) if (n >= par_min_)
    for (long c = 0; c < static_cast<long>(n); ++c) {
      x[static_cast<std::size_t>(c)] += alpha * p_[static_cast<std::size_t>(c)];
      r_[static_cast<std::size_t>(c)] -= alpha * q_[static_cast<std::size_t>(c)];
    }
    ++it;
    rn = std::sqrt(dot(r_, r_));
    if (rn <= tol * bn) break;
    precondition();
    const double rz_new = dot(r_, z_);
    const double beta = rz_new / rz;
    rz = rz_new;
#pragma omp parallel for schedule(static) num_threads(threads_) if (n >= par_min_)
    for (long c = 0; c < static_cast<long>(n); ++c) {
      p_[static_cast<std::size_t>(c)] =
          z_[static_cast<std::size_t>(c)] + beta * p_[static_cast<std::size_t>(c)];
    }
  }
  st.iterations = it;
  st.relative_residual = rn / bn;
  return st;
}

}  // namespace wurster::cfd
