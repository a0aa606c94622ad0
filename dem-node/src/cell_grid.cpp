#include "wurster/dem/cell_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace wurster::dem {

void CellGrid::build(std::span<const Eigen::Vector3d> x, std::span<const double> diameter,
                     double cutoff, double max_cells) {
  const std::size_t n = x.size();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (std::size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
  }
  if (n == 0) {
    lo.setZero();
    hi.setZero();
  }
  cx_.resize(n);
  cy_.resize(n);
  cz_.resize(n);
  double cell = std::max(cutoff, 1e-12);
  std::array<int, 3> ax{0, 1, 2};  // grid axis -> coordinate
  std::size_t rows = 1;
  for (;;) {
    // Cells of edge (extent / count) >= cell along each coordinate.
    std::array<std::int64_t, 3> nc{};
    for (int a = 0; a < 3; ++a) {
      const double k = std::floor((hi[a] - lo[a]) / cell);
      nc[static_cast<std::size_t>(a)] =
          std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(k, 1e6)));
    }
    // The coordinate with the most cells runs fastest: the fewest rows (a dense array).
    ax = {0, 1, 2};
    std::stable_sort(ax.begin(), ax.end(), [&](int a, int b) {
      return nc[static_cast<std::size_t>(a)] > nc[static_cast<std::size_t>(b)];
    });
    for (int a = 0; a < 3; ++a) {
      const int c = ax[static_cast<std::size_t>(a)];
      n_[a] = nc[static_cast<std::size_t>(c)];
      size_[a] = (hi[c] - lo[c]) / static_cast<double>(n_[a]);
    }
    rows = static_cast<std::size_t>(n_[1] * n_[2]);
    if (static_cast<double>(rows) <= max_cells) {
      row_lo_.assign(rows, 0xffffffffu);
      row_hi_.assign(rows, 0);
      double inv[3];
      for (int a = 0; a < 3; ++a) {
        inv[a] = size_[a] > 0.0 ? 1.0 / size_[a] : 0.0;
      }
      for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t* c[3] = {&cx_[i], &cy_[i], &cz_[i]};
        for (int a = 0; a < 3; ++a) {
          const int d = ax[static_cast<std::size_t>(a)];
          const auto k = static_cast<std::int64_t>((x[i][d] - lo[d]) * inv[a]);
          *c[a] = static_cast<std::uint32_t>(std::clamp<std::int64_t>(k, 0, n_[a] - 1));
        }
        const std::size_t row = cy_[i] + static_cast<std::size_t>(n_[1]) * cz_[i];
        row_lo_[row] = std::min(row_lo_[row], cx_[i]);
        row_hi_[row] = std::max(row_hi_[row], cx_[i] + 1);
      }
      double stored = 0.0;
      for (std::size_t q = 0; q < rows; ++q) {
        stored += row_hi_[q] > row_lo_[q] ? row_hi_[q] - row_lo_[q] : 0.0;
      }
      if (stored <= max_cells) {
        break;
      }
    }
    cell *= 1.25;
  }
  row_cell_.resize(rows);
  std::uint32_t total = 0;
  for (std::size_t q = 0; q < rows; ++q) {
    if (row_hi_[q] <= row_lo_[q]) {  // empty row: lo > hi - 1, never visited
      row_lo_[q] = 0;
      row_hi_[q] = 0;
    }
    row_cell_[q] = total;
    total += row_hi_[q] - row_lo_[q];
  }
  // Counting sort of the spheres by cell, stable (storage order within a cell).
  cell_start_.assign(static_cast<std::size_t>(total) + 1, 0);
  fill_.resize(n);  // per sphere: its cell, then its slot
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t row = cy_[i] + static_cast<std::size_t>(n_[1]) * cz_[i];
    fill_[i] = row_cell_[row] + (cx_[i] - row_lo_[row]);
    ++cell_start_[fill_[i] + 1];
  }
  for (std::uint32_t c = 0; c < total; ++c) {
    cell_start_[c + 1] += cell_start_[c];
  }
  item_.resize(n);
  xs_.resize(n);
  ys_.resize(n);
  zs_.resize(n);
  rs_.resize(n);
  // Slots: the next free one of each cell, counted from its start (cell_start_ is restored
  // by subtracting the counts again below).
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = cell_start_[fill_[i]]++;
    item_[k] = static_cast<std::uint32_t>(i);
    xs_[k] = x[i].x();
    ys_[k] = x[i].y();
    zs_[k] = x[i].z();
    rs_[k] = 0.5 * diameter[i];
  }
  // cell_start_[c] now holds the start of cell c + 1: shift back by one cell.
  for (std::uint32_t c = total; c > 0; --c) {
    cell_start_[c] = cell_start_[c - 1];
  }
  cell_start_[0] = 0;
}

std::int64_t CellGrid::cells_within(int a, double distance) const {
  return size_[a] > 0.0 ? static_cast<std::int64_t>(std::ceil(distance / size_[a])) : 0;
}

}  // namespace wurster::dem
