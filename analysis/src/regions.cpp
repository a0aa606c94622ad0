#include "wurster/analysis/regions.hpp"

#include <algorithm>
#include <cmath>

#include "wurster/analysis/errors.hpp"
#include "wurster/geometry/surface.hpp"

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

geometry::SprayCone spray_cone(const GeometryParams& g) {
  try {
    return geometry::SprayCone(Eigen::Vector3d(g.nozzle[0], g.nozzle[1], g.nozzle[2]),
                               Eigen::Vector3d(g.spray_axis[0], g.spray_axis[1], g.spray_axis[2]),
                               g.spray_height, g.spray_half_angle);
  } catch (const geometry::GeometryError& e) {
    throw InputError(std::string("geometry.spray_*: ") + e.what());
  }
}

RegionMap::RegionMap(const GeometryParams& g, double bed_surface)
    : radius_(0.5 * g.tube_diameter),
      radius2_(radius_ * radius_),
      gap_(g.gap),
      top_(g.gap + g.tube_length),
      bed_(bed_surface),
      spray_(analysis::spray_cone(g)) {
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

}  // namespace wurster::analysis
