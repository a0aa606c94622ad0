#pragma once
// The coupling grid ("particle mesh"): uniform Cartesian cells, cell (i,j,k) at flat index
// i + nx*(j + ny*k). Gas fields live at cell centres. Eigen and std only.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace wurster::coupler {

/// Uniform grid geometry and the particle<->grid operations on it.
class CouplingGrid {
 public:
  /// Grid spanning [lower, upper] with `cells` cells per direction (each >= 1).
  CouplingGrid(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
               const std::array<std::uint32_t, 3>& cells);

  /// Number of cells.
  [[nodiscard]] std::size_t size() const { return n_[0] * n_[1] * n_[2]; }
  /// Cell volume, m3.
  [[nodiscard]] double cell_volume() const { return h_.prod(); }
  /// Cells per direction.
  [[nodiscard]] const std::array<std::size_t, 3>& cells() const { return n_; }
  [[nodiscard]] const Eigen::Vector3d& lower() const { return lo_; }
  [[nodiscard]] const Eigen::Vector3d& upper() const { return hi_; }
  [[nodiscard]] const Eigen::Vector3d& spacing() const { return h_; }

  /// Flat index of the cell holding x, or nullopt if x is outside the grid. A point on
  /// the upper face belongs to the last cell.
  [[nodiscard]] std::optional<std::size_t> cell_of(const Eigen::Vector3d& x) const {
    // Inline (the pcm mapping calls it per particle). Written as !(lo <= x <= hi): NaN is
    // outside, and so is +-inf (the box is finite).
    bool inside = true;
    // Bitwise & on purpose: no branch per comparison in the per-particle loop.
    // NOLINTNEXTLINE(clang-diagnostic-bitwise-instead-of-logical)
    for (int d = 0; d < 3; ++d) inside &= (x[d] >= lo_[d]) & (x[d] <= hi_[d]);
    if (!inside) return std::nullopt;
    return index_along(0, x[0]) + n_[0] * (index_along(1, x[1]) + n_[1] * index_along(2, x[2]));
  }

  /// The cell index along direction d of a coordinate inside [lower, upper] (what cell_of
  /// combines; the upper face belongs to the last cell).
  [[nodiscard]] std::size_t index_along(int d, double x) const {
    // >= 0 and finite: int64 truncation is floor, as the size_t one (without its branches).
    const auto i = static_cast<std::int64_t>((x - lo_[d]) / h_[d]);
    return std::min(static_cast<std::size_t>(i), n_[d] - 1);
  }

  /// Trilinear interpolation of a cell-centred field with `components` values per cell
  /// (interleaved) at point x; writes `components` values to out. Between the outermost
  /// cell centres and the grid faces the field is held at its boundary-cell value (the
  /// interpolation weights are limited to the grid, the field values are not altered).
  void interpolate(std::span<const double> field, int components, const Eigen::Vector3d& x,
                   std::span<double> out) const;

  /// The same interpolation of a field with 2P values per cell (interleaved), all at once:
  /// bitwise what interpolate(field, 2P, x, out) gives. For compute_forces, which interleaves
  /// gas velocity, pressure gradient and the temperature (P = 3 without it, 4 with it and a
  /// pad) so that each of the eight corners is one gather of adjacent values; the values are
  /// summed in pairs (two-lane vectors: each lane is the same product and sum, corners in
  /// order 0..7 from 0, as interpolate()'s). Inline, so the per-particle loop around it
  /// keeps several particles in flight.
  template <int P>
  [[gnu::always_inline]] void interpolate_pairs(const Eigen::Vector3d& x, const double* field,
                                                double* out) const {
    using Pair = double __attribute__((vector_size(16)));
    std::size_t cell[8];
    double wt[8];
    corners(x, cell, wt);
    Pair acc[P];
#pragma GCC unroll 4
    for (int k = 0; k < P; ++k) acc[k] = Pair{0.0, 0.0};
#pragma GCC unroll 8
    for (int corner = 0; corner < 8; ++corner) {
      const double* f = field + static_cast<std::size_t>(2 * P) * cell[corner];
      const Pair wc = {wt[corner], wt[corner]};
#pragma GCC unroll 4
      for (std::ptrdiff_t k = 0; k < P; ++k) {
        Pair v;
        __builtin_memcpy(&v, f + 2 * k, sizeof v);
        acc[k] += wc * v;
      }
    }
#pragma GCC unroll 4
    for (std::ptrdiff_t k = 0; k < P; ++k) {
      out[2 * k] = acc[k][0];
      out[2 * k + 1] = acc[k][1];
    }
  }

 private:
  /// The eight cells and weights of the trilinear stencil at x (always inlined: the hot
  /// loops). The conversions go through int64 (0 <= sc <= n - 1 < 2^53: the same values as
  /// size_t, without the unsigned-conversion branches).
  [[gnu::always_inline]] void corners(const Eigen::Vector3d& x, std::size_t (&cell)[8],
                                      double (&wt)[8]) const {
    std::size_t i0[3], i1[3];
    double w[3];
    for (int d = 0; d < 3; ++d) {
      // Position in units of cells, measured from the first cell centre.
      const double s =
          (x[d] - lo_[d]) * inv_h_[d] - 0.5;  // (a product: 3 divisions were 7 % of compute_forces)
      const double sc = std::clamp(s, 0.0, smax_[d]);
      const auto base = static_cast<std::int64_t>(sc);  // sc >= 0: truncation is floor
      i0[d] = std::min(static_cast<std::size_t>(base), n_[d] - 1);
      i1[d] = std::min(i0[d] + 1, n_[d] - 1);
      w[d] = sc - static_cast<double>(static_cast<std::int64_t>(i0[d]));
    }
    const double ax[2] = {1.0 - w[0], w[0]}, ay[2] = {1.0 - w[1], w[1]}, az[2] = {1.0 - w[2], w[2]};
    const std::size_t cx[2] = {i0[0], i1[0]}, cy[2] = {n_[0] * i0[1], n_[0] * i1[1]},
                      cz[2] = {n_[0] * n_[1] * i0[2], n_[0] * n_[1] * i1[2]};
    // Unrolled (the corner bits become constants): weights multiplied x, y, z in that order.
#pragma GCC unroll 8
    for (int corner = 0; corner < 8; ++corner) {
      const int bx = corner & 1, by = (corner >> 1) & 1, bz = (corner >> 2) & 1;
      wt[corner] = ax[bx] * ay[by] * az[bz];
      cell[corner] = cx[bx] + cy[by] + cz[bz];
    }
  }

  Eigen::Vector3d lo_, hi_, h_, inv_h_;  ///< inv_h_: 1 / h_ (the interpolation stencil)
  std::array<std::size_t, 3> n_;
  std::array<double, 3> smax_;  ///< n_ - 1 per direction, as a double
};

}  // namespace wurster::coupler
