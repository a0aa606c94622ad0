#include "wurster/analysis/regions.hpp"

#include <algorithm>
#include <cmath>

#include "wurster/analysis/errors.hpp"

namespace wurster::analysis {

std::string_view region_name(Region region) {
  switch (region) {
    case Region::kTube:
      return "tube";
    case Region::kFountain:
      return "fountain";
    case Region::kDownbed:
      return "downbed";
    case Region::kHorizontal:
      return "horizontal_transport";
  }
  return "?";
}

RegionMap::RegionMap(const GeometryParams& g, double bed_surface)
    : radius_(0.5 * g.tube_diameter),
      radius2_(radius_ * radius_),
      gap_(g.gap),
      top_(g.gap + g.tube_length),
      bed_(bed_surface),
      nx_(g.nozzle[0]),
      ny_(g.nozzle[1]),
      nz_(g.nozzle[2]),
      spray_height_(g.spray_height),
      tan_theta_(std::tan(g.spray_half_angle)),
      inv_cos_theta_(1.0 / std::cos(g.spray_half_angle)) {
  if (bed_ > top_) {
    throw InputError("geometry.bed_surface_mm: the bed surface (" + std::to_string(1e3 * bed_) +
                     " mm) lies above the tube top (" + std::to_string(1e3 * top_) + " mm)");
  }
}

bool RegionMap::contains(Region region, double x, double y, double z, double m) const {
  const double r = std::sqrt(x * x + y * y);
  switch (region) {
    case Region::kTube:
      return r < radius_ + m && z > gap_ - m && z <= top_ + m;
    case Region::kFountain:
      return z > top_ - m;
    case Region::kDownbed:
      return r >= radius_ - m && z >= bed_ - m && z <= top_ + m;
    case Region::kHorizontal:
      return (r >= radius_ - m && z < bed_ + m) || (r < radius_ + m && z <= gap_ + m);
  }
  return false;
}

bool RegionMap::in_spray(double x, double y, double z, double m) const {
  const double dz = z - nz_;
  if (dz < -m || dz > spray_height_ + m) {
    return false;
  }
  const double dx = x - nx_;
  const double dy = y - ny_;
  // Growing the cone by m moves its lateral surface outward by m along the normal, which
  // widens it by m / cos(theta) at every height.
  const double reach = std::max(dz, 0.0) * tan_theta_ + m * inv_cos_theta_;
  if (reach < 0.0) {
    return false;  // a shrunk cone (m < 0) is empty near its apex
  }
  return dx * dx + dy * dy <= reach * reach;
}

double RegionMap::nozzle_distance(double x, double y, double z) const {
  const double dx = x - nx_;
  const double dy = y - ny_;
  const double dz = z - nz_;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace wurster::analysis
