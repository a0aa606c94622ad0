#include "wurster/coupler/gas_walls.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace wurster::coupler {

GasWalls::GasWalls(const CouplingGrid& grid, std::vector<std::uint8_t> open,
                   std::span<const std::uint32_t> wall_faces)
    : grid_(grid), open_(std::move(open)), wall_(3 * grid.size(), 0) {
  if (open_.empty()) {
    open_.assign(grid.size(), 1);
  } else if (open_.size() != grid.size()) {
    throw std::invalid_argument("gas walls: open mask has " + std::to_string(open_.size()) +
                                " cells, the grid " + std::to_string(grid.size()));
  }
  for (const auto o : open_) any_ = any_ || o == 0;
  const auto& n = grid.cells();
  for (const std::uint32_t f : wall_faces) {
    const std::size_t c = f / 3, d = f % 3;
    const std::size_t along = d == 0 ? c % n[0] : d == 1 ? (c / n[0]) % n[1] : c / (n[0] * n[1]);
    if (c >= grid.size() || along + 1 >= n[d]) {
      throw std::invalid_argument("gas walls: wall face " + std::to_string(f) +
                                  " has no neighbour cell along axis " + std::to_string(d));
    }
    wall_[f] = 1;
    any_ = true;
  }
}

bool GasWalls::between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const auto& n = grid_.cells();
  const auto& h = grid_.spacing();
  std::size_t at[3], end[3];
  for (int d = 0; d < 3; ++d) {
    at[d] = grid_.index_along(d, a[d]);
    end[d] = grid_.index_along(d, b[d]);
  }
  const std::size_t stride[3] = {1, n[0], n[0] * n[1]};
  auto flat = [&] { return at[0] + stride[1] * at[1] + stride[2] * at[2]; };
  if (open_[flat()] == 0) return true;
  const Eigen::Vector3d dir = b - a;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double t_max[3], t_delta[3];
  int step[3];
  for (int d = 0; d < 3; ++d) {
    step[d] = dir[d] > 0 ? 1 : (dir[d] < 0 ? -1 : 0);
    if (step[d] == 0 || at[d] == end[d]) {
      t_max[d] = kInf;  // no face of this axis to cross
      t_delta[d] = kInf;
      continue;
    }
    const double face =
        grid_.lower()[d] + (static_cast<double>(at[d]) + (step[d] > 0 ? 1.0 : 0.0)) * h[d];
    t_max[d] = (face - a[d]) / dir[d];
    t_delta[d] = h[d] / std::abs(dir[d]);
  }
  // Every step crosses one face towards b's cell; at most the index distance in all.
  std::size_t left = 0;
  for (int d = 0; d < 3; ++d) left += at[d] > end[d] ? at[d] - end[d] : end[d] - at[d];
  for (; left > 0; --left) {
    int d = 0;
    for (int e = 1; e < 3; ++e) {
      if (t_max[e] < t_max[d]) d = e;
    }
    if (t_max[d] == kInf) break;  // (round-off left b's cell behind a face: reached)
    const std::size_t below = step[d] > 0 ? flat() : flat() - stride[d];
    if (wall_[3 * below + static_cast<std::size_t>(d)] != 0) return true;
    at[d] = step[d] > 0 ? at[d] + 1 : at[d] - 1;
    if (open_[flat()] == 0) return true;
    t_max[d] = at[d] == end[d] ? kInf : t_max[d] + t_delta[d];
  }
  return false;
}

}  // namespace wurster::coupler
