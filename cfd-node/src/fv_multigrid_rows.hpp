#pragma once
// The fine multigrid level's row loops (fv_multigrid.cpp): face indices and the couplings of
// one row of cells; not installed.

#include <algorithm>
#include <array>
#include <cstddef>

#include "wurster/cfd/fv_multigrid.hpp"

namespace wurster::cfd::mg_detail {

inline std::size_t face_index(const std::array<int, 3>& n, int d, int i, int j, int k) {
  const std::size_t nx = static_cast<std::size_t>(n[0]) + (d == 0 ? 1U : 0U);
  const std::size_t ny = static_cast<std::size_t>(n[1]) + (d == 1 ? 1U : 0U);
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

// The couplings of row (j, k) from the weights (MgLevel::Row, made once by build_rows).
inline MgLevel::Row make_row(const MgLevel& L, int j, int k) {
  MgLevel::Row r;
  const long nx = L.n[0];
  const long plane = nx * L.n[1];
  auto side = [&](int slot, int dir, int idx, int nd, long stride, bool upper) {
    const int other = dir == 1 ? k : j;
    auto fidx = [&](int m) {
      return static_cast<long>(dir == 1 ? face_index(L.n, 1, 0, m, other)
                                        : face_index(L.n, 2, 0, other, m));
    };
    if (!upper) {
      if (idx > 0) {
        r.w[slot] = fidx(idx);
        r.off[slot] = -stride;
        r.has[slot] = true;
      } else if (L.periodic[dir]) {
        if (nd > 1) {
          r.w[slot] = fidx(0);
          r.off[slot] = static_cast<long>(nd - 1) * stride;
          r.has[slot] = true;
        }
      } else {
        r.w[slot] = fidx(0);  // boundary: diagonal only
      }
    } else {
      if (idx < nd - 1) {
        r.w[slot] = fidx(idx + 1);
        r.off[slot] = stride;
        r.has[slot] = true;
      } else if (L.periodic[dir]) {
        if (nd > 1) {
          r.w[slot] = fidx(0);
          r.off[slot] = -static_cast<long>(nd - 1) * stride;
          r.has[slot] = true;
        }
      } else {
        r.w[slot] = fidx(nd);
      }
    }
  };
  side(0, 1, j, L.n[1], nx, false);
  side(1, 1, j, L.n[1], nx, true);
  side(2, 2, k, L.n[2], plane, false);
  side(3, 2, k, L.n[2], plane, true);
  const long c0 = nx * (j + static_cast<long>(L.n[1]) * k);
  r.lo = L.n[0];
  r.hi = 0;
  for (int i = 0; i < L.n[0]; ++i) {
    if (!L.active[static_cast<std::size_t>(c0 + i)]) continue;
    r.lo = std::min(r.lo, i);
    r.hi = i + 1;
  }
  if (r.hi == 0) r.lo = 0;
  return r;
}

inline void build_rows(MgLevel& L) {
  L.rows.resize(static_cast<std::size_t>(L.n[1]) * static_cast<std::size_t>(L.n[2]));
  for (int k = 0; k < L.n[2]; ++k) {
    for (int j = 0; j < L.n[1]; ++j) {
      L.rows[static_cast<std::size_t>(j) + static_cast<std::size_t>(L.n[1]) * k] =
          make_row(L, j, k);
    }
  }
}

inline RowCoupling row_coupling(const MgLevel& L, int j, int k) {
  const MgLevel::Row& r =
      L.rows[static_cast<std::size_t>(j) + static_cast<std::size_t>(L.n[1]) * k];
  RowCoupling rc;
  for (int q = 0; q < 4; ++q) {
    rc.w[q] = r.w[q] >= 0 ? L.w[q < 2 ? 1 : 2].data() + r.w[q] : nullptr;
    rc.off[q] = r.off[q];
    rc.has[q] = r.has[q];
  }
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

// neighbour_sum for a cell with both x-neighbours (0 < i < nx - 1) in a row whose four y/z
// neighbour rows exist (inner_row): the same terms in the same order, without the tests.
inline bool inner_row(const RowCoupling& rc) {
  return rc.has[0] && rc.has[1] && rc.has[2] && rc.has[3];
}

inline double neighbour_sum_inner(const RowCoupling& rc, const double* wx, const double* x, long c,
                                  int i) {
  double s = 0.0;
  s += wx[i] * x[c - 1];
  s += wx[i + 1] * x[c + 1];
  s += rc.w[0][i] * x[c + rc.off[0]];
  s += rc.w[1][i] * x[c + rc.off[1]];
  s += rc.w[2][i] * x[c + rc.off[2]];
  s += rc.w[3][i] * x[c + rc.off[3]];
  return s;
}

// Whether cell i of an inner_row (inner) takes neighbour_sum_inner.
inline bool inner_cell(bool inner, int i, int nx) {
  return inner && static_cast<unsigned>(i - 1) < static_cast<unsigned>(nx - 2);
}

}  // namespace wurster::cfd::mg_detail
