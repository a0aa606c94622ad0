#include "wurster/cfd/fv_multigrid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "fv_multigrid_rows.hpp"
#include "fv_team.hpp"

namespace wurster::cfd {

using namespace mg_detail;
using fv_detail::any_index;
using fv_detail::for_each_dynamic;
using fv_detail::for_each_index;

namespace {

constexpr std::size_t kMaxCoarsestCells = 256;  // dense Cholesky below this (setup ~ 1 ms)
constexpr int kDotBlocks = 64;                  // fixed blocks: sums independent of threads

}  // namespace

template <class Part>
double MultigridPcg::block_sum(std::size_t n, Part&& part) const {
  double sums[kDotBlocks];
  for_each_index(kDotBlocks, threads_, n >= par_min_, [&](std::size_t blk) {
    const std::size_t lo = n * blk / kDotBlocks;
    const std::size_t hi = n * (blk + 1) / kDotBlocks;
    sums[blk] = part(lo, hi);
  });
  double s = 0.0;
  for (int blk = 0; blk < kDotBlocks; ++blk) s += sums[blk];
  return s;
}

double MultigridPcg::dot(const std::vector<double>& a, const std::vector<double>& b) const {
  return block_sum(a.size(), [&](std::size_t lo, std::size_t hi) {
    double s = 0.0;
    for (std::size_t q = lo; q < hi; ++q) s += a[q] * b[q];
    return s;
  });
}

void MultigridPcg::apply_level(const MgLevel& L, const std::vector<double>& x,
                               std::vector<double>& y) const {
  const int nx = L.n[0];
  const int ny = L.n[1];
  const int nz = L.n[2];
  y.resize(L.cells());
  for_each_dynamic(nz, threads_, L.cells() >= par_min_, [&](int k) {
    for (int j = 0; j < ny; ++j) {
      const RowCoupling rc = row_coupling(L, j, k);
      const bool inner = inner_row(rc);
      const auto& row = L.rows[static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k];
      const double* wx = &L.w[0][face_index(L.n, 0, 0, j, k)];
      const long c0 = static_cast<long>(nx) * (j + static_cast<long>(ny) * k);
      // Inactive cells (all before row.lo and from row.hi on): y = x.
      for (int i = 0; i < row.lo; ++i)
        y[static_cast<std::size_t>(c0 + i)] = x[static_cast<std::size_t>(c0 + i)];
      auto one = [&](int i) {
        const long c = c0 + i;
        if (!L.active[static_cast<std::size_t>(c)]) {
          y[static_cast<std::size_t>(c)] = x[static_cast<std::size_t>(c)];
          return;
        }
        y[static_cast<std::size_t>(c)] =
            L.diag[static_cast<std::size_t>(c)] * x[static_cast<std::size_t>(c)] -
            (inner_cell(inner, i, nx) ? neighbour_sum_inner(rc, wx, x.data(), c, i)
                                      : neighbour_sum(L, rc, wx, x.data(), c, i));
      };
      // An inner row's cells away from its ends in one loop without tests, vectorised (each
      // y its own expression, in the same order: the same bits; inactive cells select x).
      const int a = inner ? std::min(std::max(row.lo, 1), row.hi) : row.hi;
      const int e = inner ? std::max(a, std::min(row.hi, nx - 1)) : row.hi;
      for (int i = row.lo; i < a; ++i) one(i);
      {
        const double* xp = x.data() + c0;
        double* yp = y.data() + c0;
        const std::uint8_t* act = L.active.data() + c0;
        const double* dg = L.diag.data() + c0;
        const double* w0 = rc.w[0];
        const double* w1 = rc.w[1];
        const double* w2 = rc.w[2];
        const double* w3 = rc.w[3];
        const long o0 = rc.off[0];
        const long o1 = rc.off[1];
        const long o2 = rc.off[2];
        const long o3 = rc.off[3];
#pragma omp simd
        for (int i = a; i < e; ++i) {
          double sum = 0.0;
          sum += wx[i] * xp[i - 1];
          sum += wx[i + 1] * xp[i + 1];
          sum += w0[i] * xp[i + o0];
          sum += w1[i] * xp[i + o1];
          sum += w2[i] * xp[i + o2];
          sum += w3[i] * xp[i + o3];
          const double v = dg[i] * xp[i] - sum;
          yp[i] = act[i] != 0 ? v : xp[i];
        }
      }
      for (int i = e; i < row.hi; ++i) one(i);
      for (int i = row.hi; i < nx; ++i)
        y[static_cast<std::size_t>(c0 + i)] = x[static_cast<std::size_t>(c0 + i)];
    }
  });
}

void MultigridPcg::apply(const std::vector<double>& x, std::vector<double>& y) const {
  apply_level(levels_.front(), x, y);
}

// One Gauss-Seidel half-sweep per colour, colours in the order given; `reverse` runs every
// loop backwards (the adjoint sweep, so pre- and post-smoothing together are symmetric).
// x_zero: L.x is +0 everywhere on entry, so the first half-sweep's neighbour sums are +0
// (products of finite weights and +0, added to 0.0) and it computes (b + 0.0) / diag
// without reading them: the same bits.
void MultigridPcg::smooth(MgLevel& L, int colour_first, int sweeps, bool x_zero) const {
  const int nx = L.n[0];
  const int ny = L.n[1];
  const int nz = L.n[2];
  const bool reverse = colour_first == 1;
  double* x = L.x.data();
  const double* b = L.b.data();
  for (int sw = 0; sw < sweeps; ++sw) {
    for (int half = 0; half < 2; ++half) {
      const int colour = reverse ? 1 - half : half;
      for_each_dynamic(nz, threads_, L.red_black && L.cells() >= par_min_, [&](int kk) {
        const int k = reverse ? nz - 1 - kk : kk;
        for (int jj = 0; jj < ny; ++jj) {
          const int j = reverse ? ny - 1 - jj : jj;
          const auto& row = L.rows[static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k];
          if (row.hi == 0) continue;  // no active cell
          const RowCoupling rc = row_coupling(L, j, k);
          const bool inner = inner_row(rc);
          const double* wx = &L.w[0][face_index(L.n, 0, 0, j, k)];
          const long c0 = static_cast<long>(nx) * (j + static_cast<long>(ny) * k);
          const int first = (j + k + colour) & 1;  // the colour's first cell of the row
          // Its cells from row.lo to row.hi (the others are inactive: not updated).
          const int start = row.lo <= first ? first : row.lo + ((row.lo - first) & 1);
          if (x_zero && sw == 0 && half == 0) {
            for (int i = start; i < row.hi; i += 2) {
              const auto cu = static_cast<std::size_t>(c0 + i);
              if (L.active[cu]) x[cu] = (b[cu] + 0.0) / L.diag[cu];
            }
          } else if (!reverse) {
            for (int i = start; i < row.hi; i += 2) {
              const long c = c0 + i;
              const auto cu = static_cast<std::size_t>(c);
              if (!L.active[cu]) continue;
              const double s = inner_cell(inner, i, nx) ? neighbour_sum_inner(rc, wx, x, c, i)
                                                        : neighbour_sum(L, rc, wx, x, c, i);
              x[cu] = (b[cu] + s) / L.diag[cu];
            }
          } else if (start < row.hi) {
            const int last = start + ((row.hi - 1 - start) / 2) * 2;
            for (int i = last; i >= start; i -= 2) {
              const long c = c0 + i;
              const auto cu = static_cast<std::size_t>(c);
              if (!L.active[cu]) continue;
              const double s = inner_cell(inner, i, nx) ? neighbour_sum_inner(rc, wx, x, c, i)
                                                        : neighbour_sum(L, rc, wx, x, c, i);
              x[cu] = (b[cu] + s) / L.diag[cu];
            }
          }
        }
      });
    }
  }
}

namespace {

// Block factor of a level with `nb` blocks per direction: 2 where the direction has at least
// 4 blocks and is not periodic with an odd count (the wrap would join two blocks of one
// aggregate), else 1.
std::array<int, 3> block_factors(const std::array<int, 3>& nb,
                                 const std::array<bool, 3>& periodic) {
  std::array<int, 3> c{1, 1, 1};
  for (int d = 0; d < 3; ++d) c[d] = (nb[d] >= 4 && !(periodic[d] && nb[d] % 2 != 0)) ? 2 : 1;
  return c;
}

int parent_block(const std::array<int, 3>& nb, const std::array<int, 3>& nbc,
                 const std::array<int, 3>& c, int b) {
  const int i = b % nb[0];
  const int j = (b / nb[0]) % nb[1];
  const int k = b / (nb[0] * nb[1]);
  return i / c[0] + nbc[0] * (j / c[1] + nbc[1] * (k / c[2]));
}

// Aggregates of a graph (CSR row/col, weights > 0) whose nodes carry blocks `block` on the
// grid nb, for block factors c: the connected pieces of each parent block's nodes, numbered
// by parent block, then by their lowest node. Returns the aggregate of each node and fills
// the coarse level's blocks.
std::vector<int> aggregate(const std::vector<int>& block, const std::vector<int>& row,
                           const std::vector<int>& col, const std::array<int, 3>& nb,
                           const std::array<int, 3>& c, MgCoarseLevel& out) {
  const std::size_t n = block.size();
  for (int d = 0; d < 3; ++d) out.nb[d] = c[d] == 2 ? (nb[d] + 1) / 2 : nb[d];
  const int nbc = out.nb[0] * out.nb[1] * out.nb[2];
  std::vector<int> pb(n);
  std::vector<int> count(static_cast<std::size_t>(nbc) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    pb[i] = parent_block(nb, out.nb, c, block[i]);
    ++count[static_cast<std::size_t>(pb[i]) + 1];
  }
  for (int b = 0; b < nbc; ++b) count[b + 1] += count[b];
  std::vector<int> order(n);
  {
    std::vector<int> pos(count.begin(), count.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[pos[pb[i]]++] = static_cast<int>(i);
  }
  std::vector<int> agg(n, -1);
  std::vector<int> stack;
  out.block.clear();
  for (int b = 0; b < nbc; ++b) {
    for (int o = count[b]; o < count[b + 1]; ++o) {
      const int seed = order[o];
      if (agg[seed] >= 0) continue;
      const int id = static_cast<int>(out.block.size());
      out.block.push_back(b);
      agg[seed] = id;
      stack.assign(1, seed);
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        for (int e = row[v]; e < row[v + 1]; ++e) {
          const int u = col[e];
          if (agg[u] < 0 && pb[u] == b) {
            agg[u] = id;
            stack.push_back(u);
          }
        }
      }
    }
  }
  return agg;
}

// Values of the coarse level `out` (structure from assemble) from the fine graph's values:
// weights summed over the fine couplings between two aggregates, in the order of the fine
// nodes and their couplings (deterministic, and the same whether the structure is new or
// reused), times 1/c_d; boundary terms likewise, the extra diagonal with weight 1.
void reassemble(const std::vector<double>& val, const std::vector<std::uint8_t>& dir,
                const std::array<std::vector<double>, 3>& boundary,
                const std::vector<double>& extra, const std::array<int, 3>& c, MgCoarseLevel& out,
                int threads = 1, bool parallel = false) {
  const long nc = static_cast<long>(out.nodes());
  for (int d = 0; d < 3; ++d) out.boundary[d].resize(out.nodes());
  out.extra.resize(out.nodes());
  out.val.resize(out.col.size());
  out.diag.resize(out.nodes());
  // Each aggregate and each coupling its own entries (threads change nothing).
  for_each_index(static_cast<std::size_t>(nc), threads, parallel, [&](std::size_t a) {
    std::array<double, 3> bsum{0.0, 0.0, 0.0};
    double esum = 0.0;
    for (int m = out.mstart[a]; m < out.mstart[a + 1]; ++m) {
      const auto i = static_cast<std::size_t>(out.members[m]);
      for (int d = 0; d < 3; ++d) bsum[d] += boundary[d][i] / c[d];
      esum += extra[i];
    }
    for (int d = 0; d < 3; ++d) out.boundary[d][a] = bsum[d];
    out.extra[a] = esum;
    double sd = esum + bsum[0] + bsum[1] + bsum[2];
    for (int s = out.row[a]; s < out.row[a + 1]; ++s) {
      double v = 0.0;
      for (int q = out.src_row[s]; q < out.src_row[s + 1]; ++q) {
        const int e = out.src[q];
        v += val[e] / c[dir[e]];
      }
      out.val[s] = v;
    }
    for (int s = out.row[a]; s < out.row[a + 1]; ++s) sd += out.val[s];
    out.diag[a] = sd > 0.0 ? sd : 1.0;
  });
}

// Couplings, boundary and extra terms of the coarse level `out` (blocks set) from a fine
// graph and its aggregates: weights summed over the fine couplings between two aggregates
// (in the order of the fine nodes and their couplings: deterministic) times 1/c_d.
void assemble(const std::vector<int>& agg, const std::vector<int>& row, const std::vector<int>& col,
              const std::vector<double>& val, const std::vector<std::uint8_t>& dir,
              const std::array<std::vector<double>, 3>& boundary, const std::vector<double>& extra,
              const std::array<int, 3>& c, MgCoarseLevel& out) {
  const std::size_t nc = out.nodes();
  const std::size_t n = agg.size();
  std::vector<int> mstart(nc + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++mstart[static_cast<std::size_t>(agg[i]) + 1];
  for (std::size_t a = 0; a < nc; ++a) mstart[a + 1] += mstart[a];
  std::vector<int> members(n);
  {
    std::vector<int> pos(mstart.begin(), mstart.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[pos[agg[i]]++] = static_cast<int>(i);
  }
  out.row.assign(nc + 1, 0);
  out.col.clear();
  out.dir.clear();
  // The fine couplings behind each coarse one, in the order they are summed (reassemble).
  std::vector<std::vector<int>> src;
  for (std::size_t a = 0; a < nc; ++a) {
    const std::size_t first = out.col.size();
    for (int m = mstart[a]; m < mstart[a + 1]; ++m) {
      const int i = members[m];
      for (int e = row[i]; e < row[i + 1]; ++e) {
        const int b = agg[col[e]];
        if (b == static_cast<int>(a)) continue;
        std::size_t s = first;
        while (s < out.col.size() && out.col[s] != b) ++s;
        if (s == out.col.size()) {
          out.col.push_back(b);
          out.dir.push_back(dir[e]);
          src.emplace_back();
        }
        src[s].push_back(e);
      }
    }
    out.row[a + 1] = static_cast<int>(out.col.size());
  }
  out.src_row.assign(src.size() + 1, 0);
  out.src.clear();
  for (std::size_t s = 0; s < src.size(); ++s) {
    out.src.insert(out.src.end(), src[s].begin(), src[s].end());
    out.src_row[s + 1] = static_cast<int>(out.src.size());
  }
  out.mstart = std::move(mstart);
  out.members = std::move(members);
  out.x.assign(nc, 0.0);
  out.b.assign(nc, 0.0);
  reassemble(val, dir, boundary, extra, c, out);
}

}  // namespace

// The fine grid's active cells as a graph: couplings of nonzero weight (periodic wraps
// included), box-side weights as boundary terms; the face behind each, for refresh_fine_graph.
void MultigridPcg::build_fine_graph() {
  const MgLevel& F = levels_.front();
  const auto& n = F.n;
  const std::size_t nf = F.cells();
  std::vector<int> node(nf, -1);
  g0_cell_.clear();
  for (std::size_t c = 0; c < nf; ++c) {
    if (!F.active[c]) continue;
    node[c] = static_cast<int>(g0_cell_.size());
    g0_cell_.push_back(static_cast<int>(c));
  }
  const std::size_t m = g0_cell_.size();
  g0_row_.assign(m + 1, 0);
  g0_col_.clear();
  g0_dir_.clear();
  g0_face_.clear();
  g0_bnd_.clear();
  for (std::size_t v = 0; v < m; ++v) {
    const auto c = static_cast<std::size_t>(g0_cell_[v]);
    const int idx[3] = {
        static_cast<int>(c % static_cast<std::size_t>(n[0])),
        static_cast<int>((c / static_cast<std::size_t>(n[0])) % static_cast<std::size_t>(n[1])),
        static_cast<int>(c / (static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1])))};
    for (int d = 0; d < 3; ++d) {
      for (int s = 0; s < 2; ++s) {
        std::array<int, 3> f{idx[0], idx[1], idx[2]};
        f[d] += s;  // the face on side s
        std::array<int, 3> nb{idx[0], idx[1], idx[2]};
        nb[d] += s == 0 ? -1 : 1;
        bool boundary_face = false;
        if (nb[d] < 0 || nb[d] >= n[d]) {
          if (!F.periodic[d]) {
            boundary_face = true;
          } else if (n[d] > 1) {
            nb[d] = (nb[d] + n[d]) % n[d];
            if (f[d] == n[d]) f[d] = 0;
          } else {
            continue;  // one periodic cell: no coupling
          }
        }
        const std::size_t q = face_index(n, d, f[0], f[1], f[2]);
        if (F.w[d][q] == 0.0) continue;
        if (boundary_face) {
          g0_bnd_.push_back({static_cast<int>(v), d, static_cast<long>(q)});
          continue;
        }
        const std::size_t cn =
            static_cast<std::size_t>(nb[0]) +
            static_cast<std::size_t>(n[0]) *
                (static_cast<std::size_t>(nb[1]) + static_cast<std::size_t>(n[1]) * nb[2]);
        if (node[cn] < 0) continue;
        g0_col_.push_back(node[cn]);
        g0_dir_.push_back(static_cast<std::uint8_t>(d));
        g0_face_.push_back(static_cast<long>(q));
      }
    }
    g0_row_[v + 1] = static_cast<int>(g0_col_.size());
  }
  refresh_fine_graph();
}

// The fine graph's values from the fine level's weights (structure unchanged).
void MultigridPcg::refresh_fine_graph() {
  const MgLevel& F = levels_.front();
  const std::size_t m = g0_cell_.size();
  g0_val_.resize(g0_col_.size());
  for_each_index(g0_col_.size(), threads_, F.cells() >= par_min_, [&](std::size_t ue) {
    g0_val_[ue] = F.w[g0_dir_[ue]][static_cast<std::size_t>(g0_face_[ue])];
  });
  for (auto& b : g0_boundary_) b.assign(m, 0.0);
  for (const auto& b : g0_bnd_) {
    g0_boundary_[b.dir][static_cast<std::size_t>(b.node)] +=
        F.w[b.dir][static_cast<std::size_t>(b.face)];
  }
  g0_extra_.resize(m);
  for (std::size_t v = 0; v < m; ++v) g0_extra_[v] = F.extra[static_cast<std::size_t>(g0_cell_[v])];
}

// Coarse level 1: the fine graph aggregated.
void MultigridPcg::build_first_coarse() {
  const MgLevel& F = levels_.front();
  build_fine_graph();
  first_c_ =
      F.cells() <= kMaxCoarsestCells ? std::array<int, 3>{1, 1, 1} : block_factors(F.n, F.periodic);
  MgCoarseLevel L;
  L.periodic = F.periodic;
  const auto agg = aggregate(g0_cell_, g0_row_, g0_col_, F.n, first_c_, L);
  assemble(agg, g0_row_, g0_col_, g0_val_, g0_dir_, g0_boundary_, g0_extra_, first_c_, L);
  fine_agg_.assign(F.cells(), -1);
  for (std::size_t v = 0; v < g0_cell_.size(); ++v) {
    fine_agg_[static_cast<std::size_t>(g0_cell_[v])] = agg[v];
  }
  coarse_.push_back(std::move(L));
}

void MultigridPcg::build_coarse(MgCoarseLevel& f, MgCoarseLevel& c) {
  c.periodic = f.periodic;
  f.agg = aggregate(f.block, f.row, f.col, f.nb, f.coarsen, c);
  assemble(f.agg, f.row, f.col, f.val, f.dir, f.boundary, f.extra, f.coarsen, c);
}

// The fine level's diagonal from its weights and extra term (the latter copied from
// `extra` first when given), threaded by planes.
void MultigridPcg::fine_diagonal(const std::vector<double>* extra) {
  MgLevel& L = levels_.front();
  const std::size_t nc = L.cells();
  for_each_dynamic(L.n[2], threads_, nc >= par_min_, [&](int k) {
    for (int j = 0; j < L.n[1]; ++j) {
      const RowCoupling rc = row_coupling(L, j, k);
      const double* wx = &L.w[0][face_index(L.n, 0, 0, j, k)];
      const std::size_t c0 = static_cast<std::size_t>(L.n[0]) *
                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(L.n[1]) * k);
      for (int i = 0; i < L.n[0]; ++i) {
        const std::size_t c = c0 + static_cast<std::size_t>(i);
        if (extra != nullptr) L.extra[c] = (*extra)[c];
        double s = L.extra[c];
        // x: lower face i, upper face i + 1 (periodic wrap: face 0); self-coupling skipped
        if (i > 0 || !L.periodic[0] || L.n[0] > 1) s += wx[i];
        if (i == L.n[0] - 1 && L.periodic[0]) {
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
  });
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
  // Fine diagonal and colouring, work vectors.
  {
    MgLevel& L = levels_.front();
    const std::size_t nc = L.cells();
    L.diag.assign(nc, 0.0);
    build_rows(L);
    fine_diagonal(nullptr);
    L.red_black = !(L.periodic[2] && L.n[2] > 1 && L.n[2] % 2 != 0);
    L.x.assign(nc, 0.0);
    L.b.assign(nc, 0.0);
    L.r.assign(nc, 0.0);
    r_.assign(nc, 0.0);
    z_.assign(nc, 0.0);
    p_.assign(nc, 0.0);
    q_.assign(nc, 0.0);
  }
  // The aggregates depend only on which weights are zero (the blocked faces, the solid
  // cells): with the pattern of the last setup the hierarchy is kept and only its values
  // are summed again, in the same order (bitwise what a new hierarchy would hold).
  std::vector<std::uint8_t> pattern(levels_.front().active);
  for (int d = 0; d < 3; ++d) {
    for (const double v : levels_.front().w[d]) pattern.push_back(v != 0.0 ? 1 : 0);
  }
  if (!coarse_.empty() && pattern == pattern_ && n == pattern_n_ && periodic == pattern_periodic_) {
    refresh_hierarchy();
    return;
  }
  pattern_ = std::move(pattern);
  pattern_n_ = n;
  pattern_periodic_ = periodic;
  coarse_.clear();
  // Coarse levels: aggregate until the coarsest is small enough for the dense solve, or no
  // direction can coarsen, or a level no longer shrinks (an aggregate per block already).
  build_first_coarse();
  for (;;) {
    MgCoarseLevel& L = coarse_.back();
    L.coarsen = block_factors(L.nb, L.periodic);
    const bool any = L.coarsen[0] * L.coarsen[1] * L.coarsen[2] > 1;
    if (L.nodes() <= kMaxCoarsestCells || !any) {
      L.coarsen = {1, 1, 1};
      break;
    }
    MgCoarseLevel c;
    build_coarse(L, c);
    if (c.nodes() == L.nodes()) {
      L.coarsen = {1, 1, 1};
      L.agg.clear();
      break;
    }
    coarse_.push_back(std::move(c));
  }
  factor_coarsest();
}

// The coarse levels' values summed again from the fine level's (structure kept).
void MultigridPcg::refresh_hierarchy() {
  refresh_fine_graph();
  reassemble(g0_val_, g0_dir_, g0_boundary_, g0_extra_, first_c_, coarse_.front(), threads_,
             levels_.front().cells() >= par_min_);
  for (std::size_t l = 1; l < coarse_.size(); ++l) {
    const MgCoarseLevel& f = coarse_[l - 1];
    reassemble(f.val, f.dir, f.boundary, f.extra, f.coarsen, coarse_[l]);
  }
  factor_coarsest();
}

void MultigridPcg::update(const std::array<std::vector<double>, 3>& w,
                          const std::vector<double>& extra) {
  if (levels_.empty()) throw std::logic_error("multigrid: update before setup");
  MgLevel& F = levels_.front();
  bool sizes = extra.size() == F.cells();
  for (int d = 0; d < 3; ++d) sizes = sizes && w[d].size() == F.w[d].size();
  if (!sizes) throw std::invalid_argument("multigrid: update with arrays of wrong size");
  // The weights copied in, and compared with the zero pattern of the hierarchy (pattern_:
  // the active cells, then the faces of d = 0, 1, 2) in the same threaded pass.
  bool differ = coarse_.empty();
  std::size_t off = F.cells();
  for (int d = 0; d < 3; ++d) {
    const long nf = static_cast<long>(w[d].size());
    const std::uint8_t* pat = pattern_.data() + off;
    const double* src = w[d].data();
    double* dst = F.w[d].data();
    differ = any_index(static_cast<std::size_t>(nf), threads_, F.cells() >= par_min_,
                       [&](std::size_t q) {
                         dst[q] = src[q];
                         return (src[q] != 0.0 ? 1 : 0) != pat[q];
                       }) ||
             differ;
    off += static_cast<std::size_t>(nf);
  }
  if (differ) {
    // Another zero pattern: a new hierarchy (setup takes its arrays by value).
    const std::array<int, 3> n = F.n;
    const std::array<bool, 3> periodic = F.periodic;
    std::vector<std::uint8_t> active = F.active;
    setup(n, periodic, w, extra, std::move(active), threads_, par_min_);
    return;
  }
  fine_diagonal(&extra);
  refresh_hierarchy();
}

// Dense Cholesky of the coarsest level (lower, row major); a singular block (a pocket with
// no outlet and no pin) gets a relative regularisation of its pivot so the preconditioner
// stays defined.
void MultigridPcg::factor_coarsest() {
  const MgCoarseLevel& C = coarse_.back();
  coarse_rows_ = static_cast<int>(C.nodes());
  const auto m = static_cast<std::size_t>(coarse_rows_);
  std::vector<double> a(m * m, 0.0);
  for (std::size_t r = 0; r < m; ++r) {
    a[r * m + r] = C.diag[r];
    for (int e = C.row[r]; e < C.row[r + 1]; ++e) {
      a[r * m + static_cast<std::size_t>(C.col[e])] -= C.val[e];
    }
  }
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
}

// V-cycle on coarse level l (0-based in coarse_) for L.b with zero initial guess; result in L.x.
void MultigridPcg::vcycle_coarse(std::size_t l) {
  MgCoarseLevel& L = coarse_[l];
  const std::size_t n = L.nodes();
  if (l + 1 == coarse_.size()) {
    const auto m = static_cast<std::size_t>(coarse_rows_);
    std::vector<double>& y = L.x;
    y = L.b;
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
    return;
  }
  double* x = L.x.data();
  const double* b = L.b.data();
  auto relax = [&](std::size_t i) {
    double s = b[i];
    for (int e = L.row[i]; e < L.row[i + 1]; ++e) s += L.val[e] * x[L.col[e]];
    x[i] = s / L.diag[i];
  };
  std::fill(L.x.begin(), L.x.end(), 0.0);
  for (std::size_t i = 0; i < n; ++i) relax(i);  // forward Gauss-Seidel
  MgCoarseLevel& C = coarse_[l + 1];
  std::fill(C.b.begin(), C.b.end(), 0.0);
  for (std::size_t i = 0; i < n; ++i) {  // restriction of the residual (P^T)
    double s = b[i] - L.diag[i] * x[i];
    for (int e = L.row[i]; e < L.row[i + 1]; ++e) s += L.val[e] * x[L.col[e]];
    C.b[static_cast<std::size_t>(L.agg[i])] += s;
  }
  vcycle_coarse(l + 1);
  for (std::size_t i = 0; i < n; ++i) x[i] += C.x[static_cast<std::size_t>(L.agg[i])];
  for (std::size_t i = n; i-- > 0;) relax(i);  // backward Gauss-Seidel
}

// V-cycle on the fine level for F.b with zero initial guess (F.x zero on entry); result in
// F.x.
void MultigridPcg::vcycle_fine() {
  MgLevel& L = levels_.front();  // L.x is zero on entry (solve keeps it so)
  smooth(L, 0, 1, true);
  apply_level(L, L.x, L.r);
  MgCoarseLevel& C = coarse_.front();
  const std::size_t nf = L.cells();
  // Restriction (sum over the aggregate, P^T) of the residual of the active cells: each
  // aggregate sums its cells in cell order (whatever the thread count).
  for_each_index(C.nodes(), threads_, nf >= par_min_, [&](std::size_t a) {
    double s = 0.0;
    for (int m = C.mstart[a]; m < C.mstart[a + 1]; ++m) {
      const auto c = static_cast<std::size_t>(g0_cell_[static_cast<std::size_t>(C.members[m])]);
      s += L.b[c] - L.r[c];
    }
    C.b[a] = s;
  });
  vcycle_coarse(0);
  // Prolongation (piecewise constant, P) to the active cells.
  for_each_index(nf, threads_, nf >= par_min_, [&](std::size_t c) {
    const int a = fine_agg_[c];
    if (a >= 0) L.x[c] += C.x[static_cast<std::size_t>(a)];
  });
  smooth(L, 1, 1);
}

MgSolveStats MultigridPcg::solve(const std::vector<double>& b, std::vector<double>& x, double tol,
                                 int max_iterations) {
  MgSolveStats st;
  MgLevel& F = levels_.front();
  const std::size_t n = F.cells();
  if (b.size() != n) throw std::invalid_argument("multigrid: rhs of wrong size");
  x.resize(n, 0.0);
  const bool par = n >= par_min_;
  // Every loop below writes its own cells; F.x is zero whenever a V-cycle starts (here, and
  // in the loops after each V-cycle: vcycle_fine does not clear it).
  for_each_index(n, threads_, par, [&](std::size_t c) {
    if (!F.active[c]) x[c] = 0.0;
    F.x[c] = 0.0;
  });
  const double bn = std::sqrt(dot(b, b));
  if (!(bn > 0.0)) {
    std::fill(x.begin(), x.end(), 0.0);
    return st;
  }
  apply_level(F, x, q_);
  // r = b - A x on the active cells, and |r|^2 summed as dot() sums it.
  double rn = std::sqrt(block_sum(n, [&](std::size_t lo, std::size_t hi) {
    double s = 0.0;
    for (std::size_t c = lo; c < hi; ++c) {
      r_[c] = F.active[c] ? b[c] - q_[c] : 0.0;
      s += r_[c] * r_[c];
    }
    return s;
  }));
  auto precondition = [&]() {
    std::swap(F.b, r_);  // the V-cycle reads the residual as its rhs (no copies)
    vcycle_fine();
    std::swap(F.b, r_);
    std::swap(z_, F.x);  // F.x (the last z) is cleared in the next loop over the cells
  };
  if (rn <= tol * bn) {
    st.relative_residual = rn / bn;
    return st;
  }
  precondition();
  p_.resize(n);
  for_each_index(n, threads_, par, [&](std::size_t c) {
    p_[c] = z_[c];
    F.x[c] = 0.0;
  });
  double rz = dot(r_, z_);
  int it = 0;
  while (it < max_iterations) {
    apply_level(F, p_, q_);
    const double pq = dot(p_, q_);
    if (!(pq > 0.0)) break;
    const double alpha = rz / pq;
    // x += alpha p, r -= alpha q, and |r|^2 as dot() sums it, in one pass.
    rn = std::sqrt(block_sum(n, [&](std::size_t lo, std::size_t hi) {
      double s = 0.0;
      for (std::size_t c = lo; c < hi; ++c) {
        x[c] += alpha * p_[c];
        r_[c] -= alpha * q_[c];
        s += r_[c] * r_[c];
      }
      return s;
    }));
    ++it;
    if (rn <= tol * bn) break;
    precondition();
    const double rz_new = dot(r_, z_);
    const double beta = rz_new / rz;
    rz = rz_new;
    for_each_index(n, threads_, par, [&](std::size_t c) {
      p_[c] = z_[c] + beta * p_[c];
      F.x[c] = 0.0;
    });
  }
  st.iterations = it;
  st.relative_residual = rn / bn;
  return st;
}

}  // namespace wurster::cfd
