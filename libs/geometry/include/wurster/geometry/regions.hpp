#pragma once
// Residence-time regions of a Wurster coater (docs/cases.md, Regions and cycles), for analysis.
// Pure functions of a position; the vessel builders fill them from the same dimensions
// as the walls, so the analysis and the DEM agree on where the tube is.

#include <Eigen/Core>

#include "wurster/geometry/spray_cone.hpp"

namespace wurster::geometry {

/// The regions of the study's schematic, numbered as there (0: not in the vessel).
enum class Region {
  kOutside = 0,
  kSprayZone = 1,
  kTube = 2,
  kFountain = 3,
  kDownbed = 4,
  kHorizontalTransport = 5
};

/// Tube dimensions and the spray cone, m; z = 0 at the top of the distributor plate, axis = z.
struct WursterRegions {
  double tube_radius = 0.025;  ///< D_t / 2 (external radius, as the study's region 2)
  double tube_bottom = 0.015;  ///< H_p: lower edge of the tube
  double tube_top = 0.165;     ///< H_p + H_t: upper edge of the tube
  SprayCone spray;             ///< region 1: the spray cone (geometry.spray_cone.*)

  /// Region 2 test: r < D_t/2 and H_p < z < H_p + H_t.
  [[nodiscard]] bool in_tube(const Eigen::Vector3d& x) const;
  /// Region 1 test: centre inside the spray cone (SprayCone::contains).
  [[nodiscard]] bool in_spray_zone(const Eigen::Vector3d& x) const { return spray.contains(x); }
  /// Under the tube: r < D_t/2 and 0 <= z <= H_p (part of region 5 unless in the spray).
  [[nodiscard]] bool in_gap(const Eigen::Vector3d& x) const;
  /// Region 3 test: above the tube top.
  [[nodiscard]] bool in_fountain(const Eigen::Vector3d& x) const;
  /// Region of a point known to be in the vessel, given the bed-surface height (the
  /// downbed/horizontal-transport boundary, a case parameter). Spray zone wins over tube.
  [[nodiscard]] Region classify(const Eigen::Vector3d& x, double bed_surface_z) const;
};

}  // namespace wurster::geometry
