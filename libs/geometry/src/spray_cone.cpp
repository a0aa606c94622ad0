// The spray cone (docs/models/spray-cone.md).
#include "wurster/geometry/spray_cone.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "wurster/geometry/surface.hpp"

namespace wurster::geometry {

namespace {

// Scalar products written out in a fixed order (not Eigen's reductions), so a cone along
// a coordinate axis gives exact local coordinates.
double dot(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Eigen::Vector3d cross(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Eigen::Vector3d normalised(const Eigen::Vector3d& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

[[noreturn]] void bad(const std::string& what) {
  throw GeometryError("geometry: spray cone: " + what);
}

}  // namespace

SprayCone::SprayCone()
    : SprayCone(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.045, std::numbers::pi / 6.0) {}

SprayCone::SprayCone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double height,
                     double half_angle)
    : apex_(apex), height_(height), half_angle_(half_angle) {
  if (!apex.allFinite()) bad("the apex (nozzle) must be finite");
  if (!axis.allFinite() || !(std::sqrt(dot(axis, axis)) > 0.0)) {
    bad("the axis must be a finite, non-zero vector");
  }
  if (!(height > 0.0) || !std::isfinite(height)) {
    bad("height " + std::to_string(height) + " m must be > 0");
  }
  if (!(half_angle > 0.0 && half_angle < 0.5 * std::numbers::pi)) {
    bad("half-angle " + std::to_string(half_angle * 180.0 / std::numbers::pi) +
        " deg must lie in (0, 90) deg");
  }
  axis_ = normalised(axis);
  // Any vector not parallel to the axis gives the transverse frame.
  const Eigen::Vector3d helper =
      std::abs(axis_[0]) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  e1_ = normalised(cross(helper, axis_));
  e2_ = cross(axis_, e1_);
  tan_theta_ = std::tan(half_angle_);
  inv_cos_theta_ = 1.0 / std::cos(half_angle_);
}

Eigen::Vector3d SprayCone::local(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d q{x[0] - apex_[0], x[1] - apex_[1], x[2] - apex_[2]};
  return {dot(q, e1_), dot(q, e2_), dot(q, axis_)};
}

bool SprayCone::contains_local(const Eigen::Vector3d& q, double margin) const {
  const double z = q[2];
  if (z < -margin || z > height_ + margin) return false;
  // The lateral surface moved outward by the margin along its normal (see the header).
  const double reach = std::max(z, 0.0) * tan_theta_ + margin * inv_cos_theta_;
  if (reach < 0.0) return false;  // a shrunk cone (margin < 0) is empty near its apex
  return q[0] * q[0] + q[1] * q[1] <= reach * reach;
}

double SprayCone::distance_from_apex(const Eigen::Vector3d& x) const {
  const double dx = x[0] - apex_[0];
  const double dy = x[1] - apex_[1];
  const double dz = x[2] - apex_[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

double SprayCone::radius_at(double z) const {
  return z >= 0.0 && z <= height_ ? z * tan_theta_ : 0.0;
}

double SprayCone::solid_angle() const {
  return 2.0 * std::numbers::pi * (1.0 - std::cos(half_angle_));
}

double SprayCone::crossing(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int steps) const {
  const bool side = contains(a);
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < steps; ++i) {
    const double mid = 0.5 * (lo + hi);
    const Eigen::Vector3d x{a[0] + mid * (b[0] - a[0]), a[1] + mid * (b[1] - a[1]),
                            a[2] + mid * (b[2] - a[2])};
    if (contains(x) == side) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return hi;
}

double SprayCone::entrance_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    int steps) const {
  const double f = crossing(a, b, steps);
  return distance_from_apex(
      {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])});
}

double sphere_solid_angle(double radius, double distance) {
  if (distance <= radius) return 2.0 * std::numbers::pi;
  const double s = radius / distance;
  // 2 pi (1 - cos alpha), sin alpha = R/r; written as 2 pi s^2/(1 + cos alpha) to keep digits.
  return 2.0 * std::numbers::pi * s * s / (1.0 + std::sqrt(1.0 - s * s));
}

}  // namespace wurster::geometry
