#include "wurster/cfd/blocking.hpp"

#include <cmath>
#include <utility>

namespace wurster::cfd {

CylinderBlocking::CylinderBlocking(double vessel_radius, std::vector<TubeShell> tubes)
    : vessel_radius_(vessel_radius), tubes_(std::move(tubes)) {}

bool CylinderBlocking::blocks_cell(const Point3& centre) const {
  if (vessel_radius_ <= 0.0) return false;
  return std::hypot(centre[0], centre[1]) > vessel_radius_;
}

bool CylinderBlocking::blocks_segment(const Point3& a, const Point3& b) const {
  const double ra = std::hypot(a[0], a[1]);
  const double rb = std::hypot(b[0], b[1]);
  for (const auto& t : tubes_) {
    if ((ra - t.radius) * (rb - t.radius) >= 0.0) continue;  // same side of the shell
    // Height of the crossing point, linear along the segment.
    const double s = (t.radius - ra) / (rb - ra);
    const double z = a[2] + s * (b[2] - a[2]);
    if (z >= t.z0 && z <= t.z1) return true;
  }
  return false;
}

}  // namespace wurster::cfd
