#pragma once
// The walls inside the gas box as the gas solver reports them (its Ready message: the solid
// cells and the faces a wall blocks), for the coarse mapping (coupling.coarsening): whether
// the straight segment between two points crosses a blocked face or a solid cell. The
// coupler knows no solver's geometry; it sees exactly the walls the gas sees. std + Eigen.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "wurster/coupler/coupling_grid.hpp"

namespace wurster::coupler {

class GasWalls {
 public:
  /// `open`: [cells] 1 = gas (empty: all gas); `wall_faces`: 3 c + d for the face between
  /// cell c and its neighbour along axis d (as GasFields.wall_face). Throws
  /// std::invalid_argument naming a face outside the grid.
  GasWalls(const CouplingGrid& grid, std::vector<std::uint8_t> open,
           std::span<const std::uint32_t> wall_faces);

  /// Whether the segment from a to b (both inside the grid) crosses a blocked face or
  /// passes through a solid cell: the cells it passes are walked face by face in order
  /// along the segment (Amanatides and Woo 1987, "A fast voxel traversal algorithm for ray
  /// tracing", Eurographics '87, 3-10).
  [[nodiscard]] bool between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  /// Whether the gas box has any wall (solid cells or blocked faces).
  [[nodiscard]] bool any() const { return any_; }
  [[nodiscard]] const std::vector<std::uint8_t>& open() const { return open_; }

 private:
  const CouplingGrid& grid_;
  std::vector<std::uint8_t> open_;  // [cells]
  std::vector<std::uint8_t> wall_;  // [3 cells] 1 = the face 3 c + d is blocked
  bool any_ = false;
};

}  // namespace wurster::coupler
