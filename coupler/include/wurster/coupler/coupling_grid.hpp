#pragma once
// The coupling grid ("particle mesh"): uniform Cartesian cells, cell (i,j,k) at flat index
// i + nx*(j + ny*k). Gas fields live at cell centres. Eigen and std only.

#include <Eigen/Core>
#include <array>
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
  [[nodiscard]] std::optional<std::size_t> cell_of(const Eigen::Vector3d& x) const;

  /// Trilinear interpolation of a cell-centred field with `components` values per cell
  /// (interleaved) at point x; writes `components` values to out. Between the outermost
  /// cell centres and the grid faces the field is held at its boundary-cell value (the
  /// interpolation weights are limited to the grid, the field values are not altered).
  void interpolate(std::span<const double> field, int components, const Eigen::Vector3d& x,
                   std::span<double> out) const;

  /// The same interpolation for several fields at one point: the eight corner cells and
  /// weights are found once (the coupler's hottest loop interpolates gas velocity,
  /// pressure gradient and temperature at every particle). Each pair is a field with 3
  /// values per cell and its output, then `scalar` (1 value per cell, may be empty) and
  /// its output; bitwise the same results as separate interpolate() calls.
  void interpolate3(const Eigen::Vector3d& x, std::span<const double> a, double* out_a,
                    std::span<const double> b, double* out_b, std::span<const double> scalar,
                    double* out_scalar) const;

 private:
  void corners(const Eigen::Vector3d& x, std::size_t (&cell)[8], double (&wt)[8]) const;

  Eigen::Vector3d lo_, hi_, h_;
  std::array<std::size_t, 3> n_;
};

}  // namespace wurster::coupler
