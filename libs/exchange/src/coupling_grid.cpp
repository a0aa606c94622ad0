#include "wurster/coupler/coupling_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wurster::coupler {

CouplingGrid::CouplingGrid(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                           const std::array<std::uint32_t, 3>& cells)
    : lo_(lower), hi_(upper) {
  for (int d = 0; d < 3; ++d) {
    if (cells[d] < 1 || !(upper[d] > lower[d]) || !std::isfinite(lower[d]) ||
        !std::isfinite(upper[d])) {
      throw std::invalid_argument(
          "coupling grid needs finite upper > lower and >= 1 cell per direction");
    }
    n_[d] = cells[d];
    h_[d] = (upper[d] - lower[d]) / static_cast<double>(cells[d]);
    inv_h_[d] = 1.0 / h_[d];
    smax_[d] = static_cast<double>(n_[d] - 1);
  }
}

namespace {

// The eight corner weights and cells of a trilinear stencil, then the weighted sum with the
// component count known at compile time: accumulating in registers (not in `out`, which may
// alias the field) is what makes this fast (it was the coupler's hottest loop).
template <int C>
void blend(std::span<const double> field, const std::size_t (&cell)[8], const double (&wt)[8],
           std::span<double> out) {
  // Scalar accumulators, corners in order 0..7 (the summation order of the tests' reference).
  double a0 = 0.0, a1 = 0.0, a2 = 0.0;
  const double* base = field.data();
#pragma GCC unroll 8
  for (int corner = 0; corner < 8; ++corner) {
    const double* f = base + C * cell[corner];
    a0 += wt[corner] * f[0];
    if constexpr (C > 1) {
      a1 += wt[corner] * f[1];
      a2 += wt[corner] * f[2];
    }
  }
  out[0] = a0;
  if constexpr (C > 1) {
    out[1] = a1;
    out[2] = a2;
  }
}

}  // namespace

void CouplingGrid::interpolate(std::span<const double> field, int components,
                               const Eigen::Vector3d& x, std::span<double> out) const {
  std::size_t cell[8];
  double wt[8];
  corners(x, cell, wt);
  if (components == 3) {
    blend<3>(field, cell, wt, out);
  } else if (components == 1) {
    blend<1>(field, cell, wt, out);
  } else {
    const auto c = static_cast<std::size_t>(components);
    for (std::size_t k = 0; k < c; ++k) {
      double acc = 0.0;
      for (int corner = 0; corner < 8; ++corner) {
        acc += wt[corner] * field[c * cell[corner] + k];
      }
      out[k] = acc;
    }
  }
}

}  // namespace wurster::coupler
