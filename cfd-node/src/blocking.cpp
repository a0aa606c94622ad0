#include "wurster/cfd/blocking.hpp"

#include <algorithm>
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

double CylinderBlocking::wall_fraction(const Point3& a, const Point3& b) const {
  if (vessel_radius_ <= 0.0 || blocks_cell(a) || !blocks_cell(b)) return 0.5;
  // |a + t (b - a)|^2 = R^2 in the x-y plane, the root in (0, 1].
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double qa = dx * dx + dy * dy;
  const double qb = 2.0 * (a[0] * dx + a[1] * dy);
  const double qc = a[0] * a[0] + a[1] * a[1] - vessel_radius_ * vessel_radius_;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (!(qa > 0.0) || disc < 0.0) return 0.5;
  return std::clamp((-qb + std::sqrt(disc)) / (2.0 * qa), 0.0, 1.0);
}

}  // namespace wurster::cfd
