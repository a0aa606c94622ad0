#pragma once
// The spray cone (docs/cases.md, Geometry; docs/models/spray-cone.md): the one definition
// used by the drying node (which pellets the nozzle wets) and by the analysis (the spray
// zone of the residence-time regions), configured by the geometry.spray_cone.* keys.
//
// A solid right circular cone with its apex at the nozzle orifice, opening along `axis`.
// In the cone frame (e1, e2, axis) with the origin at the apex, a point with axial
// coordinate z and distance r = sqrt(u^2 + v^2) from the axis is inside when
//   0 <= z <= height  and  r <= z tan(theta).
// Grown by a margin m (m < 0 shrinks it) the cone's lateral surface moves outward by m
// along its normal, which widens it by m / cos(theta) at every height, and both ends move
// by m: -m <= z <= height + m and r <= max(z, 0) tan(theta) + m / cos(theta).

#include <Eigen/Core>

namespace wurster::geometry {

/// A solid spray cone; immutable, with its frame and tan(theta) precomputed.
class SprayCone {
 public:
  /// The defaults of docs/cases.md, Geometry: apex at the origin, pointing up (+z),
  /// 45 mm high, 30 deg half-angle.
  SprayCone();
  /// apex: nozzle position, m; axis: spray direction (any length > 0, normalised here);
  /// height: along the axis, m (> 0); half_angle: rad, in (0, pi/2). Throws
  /// GeometryError naming the bad value.
  SprayCone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double height,
            double half_angle);

  [[nodiscard]] const Eigen::Vector3d& apex() const { return apex_; }
  /// Unit spray direction.
  [[nodiscard]] const Eigen::Vector3d& axis() const { return axis_; }
  /// Unit vectors across the axis (e1, e2, axis is right-handed).
  [[nodiscard]] const Eigen::Vector3d& e1() const { return e1_; }
  [[nodiscard]] const Eigen::Vector3d& e2() const { return e2_; }
  [[nodiscard]] double height() const { return height_; }
  [[nodiscard]] double half_angle() const { return half_angle_; }
  [[nodiscard]] double tan_half_angle() const { return tan_theta_; }

  /// Coordinates (u, v, z) of x in the cone frame: u, v along e1, e2, z along the axis,
  /// origin at the apex.
  [[nodiscard]] Eigen::Vector3d local(const Eigen::Vector3d& x) const;
  /// Is the point x (m) inside the cone grown by `margin` (m; 0: the cone itself)?
  [[nodiscard]] bool contains(const Eigen::Vector3d& x, double margin = 0.0) const {
    return contains_local(local(x), margin);
  }
  /// contains() for a point already in the cone frame (local()).
  [[nodiscard]] bool contains_local(const Eigen::Vector3d& q, double margin = 0.0) const;
  /// Distance from the apex to x, m.
  [[nodiscard]] double distance_from_apex(const Eigen::Vector3d& x) const;
  /// Radius of the cross-section at axial distance z from the apex, m (0 outside [0, height]).
  [[nodiscard]] double radius_at(double z) const;
  /// Solid angle of the cone, sr: 2 pi (1 - cos theta).
  [[nodiscard]] double solid_angle() const;

  /// Where the straight segment a -> b first leaves the side a is on (inside or outside):
  /// bisection with `steps` halvings from [0, 1]; returns the fraction f of the first point
  /// found on b's side, x = a + f (b - a), within 2^-steps of the crossing. If a and b lie
  /// on the same side the result is 1.
  [[nodiscard]] double crossing(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                int steps) const;
  /// Entrance distance of a centre moving from a (outside) to b (inside): the distance from
  /// the apex of the crossing point of crossing(a, b, steps).
  [[nodiscard]] double entrance_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                         int steps) const;

 private:
  Eigen::Vector3d apex_;
  Eigen::Vector3d axis_;
  Eigen::Vector3d e1_;
  Eigen::Vector3d e2_;
  double height_;
  double half_angle_;
  double tan_theta_;
  double inv_cos_theta_;
};

/// Solid angle a sphere of radius R subtends at distance r from its centre, sr:
/// 2 pi (1 - cos alpha), sin alpha = R / r; 2 pi when r <= R (the point is inside).
[[nodiscard]] double sphere_solid_angle(double radius, double distance);

}  // namespace wurster::geometry
