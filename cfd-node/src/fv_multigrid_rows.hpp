#pragma once
// The fine multigrid level's row loops (fv_multigrid.cpp): face indices and the couplings of
// one row of cells; not installed.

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

inline RowCoupling row_coupling(const MgLevel& L, int j, int k) {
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

}  // namespace wurster::cfd::mg_detail
