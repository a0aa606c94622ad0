#pragma once
// Helpers shared by the files of FvSolver (fv_solver.cpp, fv_topology.cpp, fv_jet.cpp,
// fv_momentum.cpp, fv_projection.cpp, fv_scalars.cpp, fv_exchange.cpp); not installed.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>

#include "fv_team.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd::fv_detail {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// van Leer-limited correction to the upwind value (van Leer 1974, J. Comput. Phys. 14:361):
/// phi_f = phi_U + 0.5 psi(r) (phi_D - phi_U), psi = (r + |r|)/(1 + |r|),
/// r = (phi_U - phi_UU)/(phi_D - phi_U); written as the harmonic mean of the two slopes.
inline double van_leer_face(double uu, double u, double d) {
  const double a = u - uu;
  const double b = d - u;
  if (a * b <= 0.0) return u;
  return u + a * b / (a + b);
}

}  // namespace wurster::cfd::fv_detail

namespace wurster::cfd {

// The face and cell loops of the staggered grid (FvSolver::for_each_face / for_each_cell):
// the k-planes on threads_ threads when parallel_ and `threaded` (dynamic schedule, one
// plane at a time: blocked cells make the planes' costs uneven), j and i in order within a
// plane. A body writes only the entries of its own face or cell, or of its own plane
// (f[2]), so what it computes does not depend on the thread count.
// On a slab (FvSetup::slabs) the loops run over the own planes: the cells of the own
// planes, and the faces of those cells (z-faces own_lo_ to own_hi_ inclusive: the one at a
// cut above is the next rank's, which this rank computes alike and the exchange then
// overwrites); `held`: every plane held (the topology). Without slabs: the whole grid.
template <class Body>
void FvSolver::for_each_face(int d, Body&& body, bool threaded, bool held) const {
  std::array<int, 3> fn = n_;
  fn[d] += 1;
  const auto nx = static_cast<std::size_t>(fn[0]);
  const auto ny = static_cast<std::size_t>(fn[1]);
  const int k0 = held ? 0 : own_lo_;
  const int k1 = held ? fn[2] : own_hi_ + (d == 2 ? 1 : 0);
  fv_detail::for_each_dynamic(k1 - k0, threads_, parallel_ && threaded, [&](int kk) {
    const int k = k0 + kk;
    for (int j = 0; j < fn[1]; ++j) {
      const std::size_t row = nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k));
      for (int i = 0; i < fn[0]; ++i)
        body(row + static_cast<std::size_t>(i), std::array<int, 3>{i, j, k});
    }
  });
}

template <class Body>
void FvSolver::for_each_cell(Body&& body) const {
  const auto nx = static_cast<std::size_t>(n_[0]);
  const auto ny = static_cast<std::size_t>(n_[1]);
  fv_detail::for_each_dynamic(own_hi_ - own_lo_, threads_, parallel_, [&](int kk) {
    const int k = own_lo_ + kk;
    for (int j = 0; j < n_[1]; ++j) {
      const std::size_t row = nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k));
      for (int i = 0; i < n_[0]; ++i)
        body(row + static_cast<std::size_t>(i), std::array<int, 3>{i, j, k});
    }
  });
}

// The largest body(c, f) over the (own) cells (0 when none is larger), threaded as
// for_each_cell (max is exact: the same for any thread count).
template <class Body>
double FvSolver::max_over_cells(Body&& body) const {
  const auto nx = static_cast<std::size_t>(n_[0]);
  const auto ny = static_cast<std::size_t>(n_[1]);
  return fv_detail::for_each_dynamic(own_hi_ - own_lo_, threads_, parallel_, [&](int kk) {
    const int k = own_lo_ + kk;
    double worst = 0.0;
    for (int j = 0; j < n_[1]; ++j) {
      const std::size_t row = nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k));
      for (int i = 0; i < n_[0]; ++i) {
        worst =
            std::max(worst, body(row + static_cast<std::size_t>(i), std::array<int, 3>{i, j, k}));
      }
    }
    return worst;
  });
}

// The cells either side of the d-face at f, wrapped where d is periodic (the alias face
// n_d joins cells n_d - 1 and 0).
inline FvSolver::FaceCells FvSolver::face_cells(int d, std::array<int, 3> f) const {
  std::array<int, 3> cm = f;
  cm[d] -= 1;
  if (periodic_[d]) {
    if (cm[d] < 0) cm[d] = n_[d] - 1;
    if (f[d] == n_[d]) f[d] = 0;
  }
  FaceCells fc;
  fc.has_m = cm[d] >= 0;
  fc.has_p = f[d] < n_[d];
  if (fc.has_m) fc.m = cell(cm[0], cm[1], cm[2]);
  if (fc.has_p) fc.p = cell(f[0], f[1], f[2]);
  return fc;
}

}  // namespace wurster::cfd
