#pragma once
// The cells of the neighbour search (DemSolver's list builds): spheres binned into cubes
// of edge >= the largest pair cutoff, so every pair within the cutoff lies in the 27 cells
// around either sphere. The grid spans the spheres' bounding box but stores only the
// occupied stretch of each row of cells along the fastest axis ("ragged" rows): a coater's
// box (a bed below, a fountain above, empty corners) needs about as many cells as there are
// spheres instead of 20x that, so the cells keep the size of the cutoff where a dense grid
// would have to grow them (27 cells of 2.4x the edge scan 14x the volume).
// The positions and radii are kept in cell order (structure of arrays), so a search reads
// consecutive memory. Buffers are reused between builds.
// Depends on Eigen and the standard library only.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace wurster::dem {

class CellGrid {
 public:
  /// Bins the spheres (centres x, diameters) into cells of edge >= `cutoff` (m), growing the
  /// cells by 1.25x while the grid would hold more than `max_cells` cells.
  void build(std::span<const Eigen::Vector3d> x, std::span<const double> diameter, double cutoff,
             double max_cells);

  /// Calls run(first, last) for the slots [first, last) (in cell order) of the spheres in
  /// the cells within `reach` cells of sphere i's cell along each axis (reach 1: the 27
  /// around): one run per row of cells (slowest axis outermost), whose cells are
  /// consecutive. The same runs in the same order whatever the caller.
  template <class Run>
  void for_each_run(std::uint32_t i, std::int64_t reach, Run&& run) const {
    const std::int64_t c0 = cx_[i], c1 = cy_[i], c2 = cz_[i];
    for (std::int64_t z = std::max<std::int64_t>(c2 - reach, 0);
         z <= std::min<std::int64_t>(c2 + reach, n_[2] - 1); ++z) {
      for (std::int64_t y = std::max<std::int64_t>(c1 - reach, 0);
           y <= std::min<std::int64_t>(c1 + reach, n_[1] - 1); ++y) {
        const auto row = static_cast<std::size_t>(z * n_[1] + y);
        const std::int64_t lo = row_lo_[row], hi = row_hi_[row];  // occupied: [lo, hi)
        const std::int64_t a = std::max(c0 - reach, lo), b = std::min(c0 + reach, hi - 1);
        if (a > b) {
          continue;
        }
        const std::uint32_t first = row_cell_[row] + static_cast<std::uint32_t>(a - lo);
        const std::uint32_t last = row_cell_[row] + static_cast<std::uint32_t>(b - lo);
        if (cell_start_[first] < cell_start_[last + 1]) {
          run(cell_start_[first], cell_start_[last + 1]);
        }
      }
    }
  }

  /// visit(k) for every slot of for_each_run, in that order.
  template <class Visit>
  void for_each_near(std::uint32_t i, std::int64_t reach, Visit&& visit) const {
    for_each_run(i, reach, [&](std::uint32_t first, std::uint32_t last) {
      for (std::uint32_t k = first; k < last; ++k) {
        visit(k);
      }
    });
  }

  /// Cells needed along axis a (0: fastest, 2: slowest) to cover `distance` from a cell.
  [[nodiscard]] std::int64_t cells_within(int a, double distance) const;

  /// Sphere slots in cell order: storage index, centre coordinates, radius (diameter / 2).
  [[nodiscard]] const std::vector<std::uint32_t>& item() const { return item_; }
  [[nodiscard]] const std::vector<double>& xs() const { return xs_; }
  [[nodiscard]] const std::vector<double>& ys() const { return ys_; }
  [[nodiscard]] const std::vector<double>& zs() const { return zs_; }
  [[nodiscard]] const std::vector<double>& rs() const { return rs_; }
  /// Cells stored (the occupied stretches of the rows), and the cell edge along axis a, m.
  [[nodiscard]] std::size_t cells() const {
    return cell_start_.empty() ? 0 : cell_start_.size() - 1;
  }
  [[nodiscard]] double cell_size(int a) const { return size_[a]; }

 private:
  std::int64_t n_[3] = {1, 1, 1};  // cells along the fastest, middle, slowest axis
  double size_[3] = {0.0, 0.0, 0.0};
  // Per sphere: its cell's coordinates along the fastest, middle and slowest axis.
  std::vector<std::uint32_t> cx_, cy_, cz_;
  // Per row (middle + n_[1] * slowest): occupied cells [row_lo_, row_hi_) along the fastest
  // axis, stored from cell row_cell_.
  std::vector<std::uint32_t> row_lo_, row_hi_, row_cell_;
  std::vector<std::uint32_t> cell_start_, fill_;  // CSR of the slots per stored cell
  std::vector<std::uint32_t> item_;
  std::vector<double> xs_, ys_, zs_, rs_;
};

}  // namespace wurster::dem
