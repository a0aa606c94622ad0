// Residence-time regions (docs/cases.md, Regions and cycles).
#include "wurster/geometry/regions.hpp"

#include <cmath>

namespace wurster::geometry {

bool WursterRegions::in_tube(const Eigen::Vector3d& x) const {
  return std::hypot(x.x(), x.y()) < tube_radius && x.z() > tube_bottom && x.z() < tube_top;
}

bool WursterRegions::in_gap(const Eigen::Vector3d& x) const {
  return std::hypot(x.x(), x.y()) < tube_radius && x.z() >= 0.0 && x.z() <= tube_bottom;
}

bool WursterRegions::in_fountain(const Eigen::Vector3d& x) const { return x.z() > tube_top; }

Region WursterRegions::classify(const Eigen::Vector3d& x, double bed_surface_z) const {
  if (x.z() < 0.0) return Region::kOutside;
  if (in_spray_zone(x)) return Region::kSprayZone;
  if (in_tube(x)) return Region::kTube;
  if (in_fountain(x)) return Region::kFountain;
  // Outside the tube radius and above the bed: falling back. Below the bed surface, or
  // in the gap under the tube: the dense bed drawn sideways into the tube.
  if (std::hypot(x.x(), x.y()) >= tube_radius && x.z() > bed_surface_z) return Region::kDownbed;
  return Region::kHorizontalTransport;
}

}  // namespace wurster::geometry
