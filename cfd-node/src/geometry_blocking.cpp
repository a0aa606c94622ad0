#include "wurster/cfd/geometry_blocking.hpp"

#include <utility>

#include "wurster/geometry/vessel_config.hpp"

namespace wurster::cfd {

GeometryBlocking::GeometryBlocking(std::shared_ptr<const geometry::Vessel> vessel,
                                   std::shared_ptr<const BlockingGeometry> extra)
    : vessel_(std::move(vessel)), extra_(std::move(extra)) {}

bool GeometryBlocking::blocks_cell(const Point3& centre) const {
  if (extra_ && extra_->blocks_cell(centre)) return true;
  return !vessel_->contains(Eigen::Vector3d(centre[0], centre[1], centre[2]));
}

bool GeometryBlocking::blocks_segment(const Point3& a, const Point3& b) const {
  if (extra_ && extra_->blocks_segment(a, b)) return true;
  const Eigen::Vector3d ea(a[0], a[1], a[2]);
  const Eigen::Vector3d eb(b[0], b[1], b[2]);
  for (const auto& s : vessel_->surfaces()) {
    if (s->crosses(ea, eb)) return true;
  }
  return false;
}

double GeometryBlocking::wall_fraction(const Point3& a, const Point3& b) const {
  const Eigen::Vector3d ea(a[0], a[1], a[2]);
  const Eigen::Vector3d eb(b[0], b[1], b[2]);
  if (!vessel_->contains(ea) || vessel_->contains(eb)) {
    return extra_ ? extra_->wall_fraction(a, b) : 0.5;
  }
  double lo = 0.0, hi = 1.0;  // contains at lo, not at hi
  for (int it = 0; it < 20; ++it) {
    const double mid = 0.5 * (lo + hi);
    (vessel_->contains(ea + mid * (eb - ea)) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::shared_ptr<const BlockingGeometry> geometry_blocking_from_config(
    const config::Config& cfg, std::shared_ptr<const BlockingGeometry> extra) {
  if (cfg.get_string("geometry.vessel") == "none") return nullptr;
  auto vessel = std::make_shared<const geometry::Vessel>(geometry::build_vessel(cfg));
  return std::make_shared<GeometryBlocking>(std::move(vessel), std::move(extra));
}

}  // namespace wurster::cfd
