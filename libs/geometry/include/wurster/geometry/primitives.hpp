#pragma once
// Exact analytic walls. Each is defined in its own frame (axis = local z) and placed by a
// pose; a prescribed Motion moves the pose. The axisymmetric ones (disk/annulus, cylinder,
// cone frustum, thin tube, a vessel's outer wall) are one class, RevolvedProfile: a
// polyline in the meridian half-plane (rho >= 0, z) revolved about the axis. The closest
// point of a surface of revolution to x lies in x's own meridian half-plane, so every
// closest-point query is an exact 2D segment problem.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "wurster/geometry/surface.hpp"

namespace wurster::geometry {

/// Pose whose local z axis is `axis` (normalised) and whose origin is `origin`.
[[nodiscard]] Eigen::Isometry3d frame(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis);

/// Base of every wall: a shape in its local frame, placed by a pose, moved by a Motion.
class RigidSurface : public Surface {
 public:
  [[nodiscard]] const std::string& name() const override { return name_; }
  [[nodiscard]] std::optional<SurfaceContact> nearest(const Eigen::Vector3d& x,
                                                      double max_distance) const override;
  [[nodiscard]] bool crosses(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override;
  void advance(double dt) override;
  std::size_t contacts(const Eigen::Vector3d& x, double max_distance,
                       std::vector<SurfaceContact>& out) const override;

  /// Sets the prescribed motion (from now on; the pose is where the wall is now).
  void set_motion(const Motion& m);
  /// The prescribed motion; `center` is where the rotation axis passes now.
  [[nodiscard]] const Motion& motion() const { return motion_; }
  /// Current pose, local to world.
  [[nodiscard]] const Eigen::Isometry3d& pose() const { return pose_; }
  /// Velocity of the (rigidly moving) wall material at world point p, m/s.
  [[nodiscard]] Eigen::Vector3d velocity_at(const Eigen::Vector3d& p) const;

 protected:
  /// A wall called `name` placed by `pose`.
  RigidSurface(std::string name, const Eigen::Isometry3d& pose);
  /// Closest point in the local frame (velocity left zero).
  [[nodiscard]] virtual std::optional<SurfaceContact> local_nearest(const Eigen::Vector3d& x,
                                                                    double max_distance) const = 0;
  /// All distinct contacts in the local frame; default: local_nearest.
  virtual std::size_t local_contacts(const Eigen::Vector3d& x, double max_distance,
                                     std::vector<SurfaceContact>& out) const;
  /// Segment test in the local frame.
  [[nodiscard]] virtual bool local_crosses(const Eigen::Vector3d& a,
                                           const Eigen::Vector3d& b) const = 0;
  /// A world point in the local frame.
  [[nodiscard]] Eigen::Vector3d to_local(const Eigen::Vector3d& x) const { return inverse_ * x; }
  /// Maps a local contact to the world and fills in the wall velocity.
  void to_world(SurfaceContact& c) const;

 private:
  std::string name_;
  Eigen::Isometry3d pose_;
  Eigen::Isometry3d inverse_;
  Motion motion_;
};

/// Infinite plane through `point` with normal `normal`; two-sided.
class Plane final : public RigidSurface {
 public:
  /// Plane through `point`, perpendicular to `normal` (any length > 0).
  Plane(std::string name, const Eigen::Vector3d& point, const Eigen::Vector3d& normal);

 protected:
  [[nodiscard]] std::optional<SurfaceContact> local_nearest(const Eigen::Vector3d& x,
                                                            double max_distance) const override;
  [[nodiscard]] bool local_crosses(const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) const override;
};

/// A polyline in the meridian half-plane (x = rho >= 0, y = z) revolved about local z.
///
/// Contacts: each segment gives its closest point (interior = Feature::kFace, end = the
/// rim circle, Feature::kEdge, or Feature::kVertex on the axis). Dedup rule, the same as
/// for meshes: a contact at a shared end point is kept only if EVERY segment meeting
/// there also has its closest point there (then it is reported once); otherwise one of
/// them has a closer point, the end is no local minimum and is dropped.
/// A query exactly on the surface gets the normal on the LEFT of the profile direction:
/// list a vessel wall counter-clockwise (gas on the left) and a solid clockwise.
class RevolvedProfile : public RigidSurface {
 public:
  /// `points` in (rho, z), local frame; `closed` joins the last point to the first;
  /// `solid` (closed only) makes the enclosed area a solid wall (contacts report
  /// inside_solid for queries in it). Throws GeometryError for rho < 0 or < 2 points.
  RevolvedProfile(std::string name, const Eigen::Isometry3d& pose,
                  std::vector<Eigen::Vector2d> points, bool closed = false, bool solid = false);
  /// Profile points (rho, z), local frame, m.
  [[nodiscard]] const std::vector<Eigen::Vector2d>& points() const { return points_; }
  /// Number of segments.
  [[nodiscard]] std::size_t segment_count() const { return segments_; }
  /// True if the last point joins the first (a closed profile, e.g. the tube).
  [[nodiscard]] bool closed() const { return closed_; }
  /// True if (rho, z) lies inside the closed profile (even-odd rule); false if open.
  [[nodiscard]] bool encloses(double rho, double z) const;

  /// Segment masks: bit s stands for segment s. Profiles of more than kMaskSegments
  /// segments have no masks (every call gets kAllSegments).
  static constexpr std::size_t kMaskSegments = 64;
  static constexpr std::uint64_t kAllSegments = ~std::uint64_t{0};
  /// The segments within `distance` of the world point x (0: none), for a caller that
  /// lists candidates once and then asks contacts_of() while x moves less than the margin
  /// it added to `distance`. Every segment (kAllSegments) when x is inside the solid or
  /// the profile has more than kMaskSegments segments. `closest`, if given, gets the
  /// distance of the nearest segment (-infinity inside the solid) when the mask is not 0,
  /// else a value > `distance` (a quick test may stop before the exact distances).
  [[nodiscard]] std::uint64_t segments_near(const Eigen::Vector3d& x, double distance,
                                            double* closest = nullptr) const;
  /// contacts(x, max_distance, out) evaluated on the segments of `mask` only, the others
  /// taken as farther than max_distance: the same contacts, bit for bit, whenever they are
  /// (a segment left out can then neither touch nor share a touching end point). Not
  /// virtual, for the contact loop of the DEM.
  std::size_t contacts_of(const Eigen::Vector3d& x, double max_distance, std::uint64_t mask,
                          std::vector<SurfaceContact>& out) const;

 protected:
  [[nodiscard]] std::optional<SurfaceContact> local_nearest(const Eigen::Vector3d& x,
                                                            double max_distance) const override;
  std::size_t local_contacts(const Eigen::Vector3d& x, double max_distance,
                             std::vector<SurfaceContact>& out) const override;
  [[nodiscard]] bool local_crosses(const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) const override;

 private:
  // One segment's closest point in 2D.
  struct Hit2 {
    Eigen::Vector2d point;
    double distance;
    int segment;
    int vertex;  // -1: interior, else the profile point index
  };
  [[nodiscard]] Hit2 segment_hit(int s, const Eigen::Vector2d& q) const;
  [[nodiscard]] SurfaceContact lift(const Hit2& h, const Eigen::Vector3d& x,
                                    const Eigen::Vector2d& q, bool inside) const;
  [[nodiscard]] bool segment_crosses(int s, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b) const;
  // local_contacts on the segments of `mask` (kAllSegments: all).
  std::size_t local_contacts_of(const Eigen::Vector3d& x, double max_distance, std::uint64_t mask,
                                std::vector<SurfaceContact>& out) const;

  std::vector<Eigen::Vector2d> points_;
  std::size_t segments_ = 0;
  // Per segment: its bounding box in (rho, z), lower and upper corners (a quick far test).
  std::vector<Eigen::Vector2d> box_lo_, box_hi_;
  bool closed_ = false;
  bool solid_ = false;
};

/// Flat ring inner_radius <= r <= outer_radius in the plane through `center` normal to
/// `axis`; inner_radius = 0 is a disk.
class Annulus final : public RevolvedProfile {
 public:
  /// Ring (disk if inner_radius = 0), m.
  Annulus(const std::string& name, const Eigen::Vector3d& center, const Eigen::Vector3d& axis,
          double inner_radius, double outer_radius);
};

/// Lateral surface of a finite cylinder (both faces), base at `base_center`, extending
/// `height` along `axis`; optional flat end caps.
class Cylinder final : public RevolvedProfile {
 public:
  /// Cylinder of `radius` and `height`, m.
  Cylinder(const std::string& name, const Eigen::Vector3d& base_center, const Eigen::Vector3d& axis,
           double radius, double height, bool bottom_cap = false, bool top_cap = false);
};

/// Lateral surface of a cone frustum (both faces): radius r0 at the base, r1 at `height`
/// along `axis` (either may be 0: a full cone).
class ConeFrustum final : public RevolvedProfile {
 public:
  /// Frustum from radius r0 (base) to r1 (top), m.
  ConeFrustum(const std::string& name, const Eigen::Vector3d& base_center,
              const Eigen::Vector3d& axis, double r0, double r1, double height);
};

/// Thin-walled tube: a solid ring wall inner_radius <= r <= inner_radius + thickness,
/// 0 <= z <= height, with inner face, outer face and both rims (the Wurster tube; its
/// lower rim is at `base_center`, the partition gap above the distributor).
class Tube final : public RevolvedProfile {
 public:
  /// Tube wall, m.
  Tube(const std::string& name, const Eigen::Vector3d& base_center, const Eigen::Vector3d& axis,
       double inner_radius, double thickness, double height);
};

}  // namespace wurster::geometry
