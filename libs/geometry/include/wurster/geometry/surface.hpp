#pragma once
// Geometry shared by dem-node (particle-wall contacts) and cfd-node (blocked cells/faces)
// and analysis (regions): exact analytic surfaces and triangle meshes, assembled into a
// vessel from one description. Eigen and std only.
//
// THIS HEADER IS THE CONTRACT between libs/geometry (which implements it) and its users
// (dem-node, cfd-node). Extend it; do not change what is declared here without updating
// every user.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "wurster/geometry/regions.hpp"

namespace wurster::geometry {

/// A geometry input error (malformed STL, impossible dimensions); the message names the
/// file and where in it, or the parameter, and what is wrong.
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which feature of a surface the closest point lies on.
enum class Feature { kFace, kEdge, kVertex };

/// Closest point of a surface to a query point.
struct SurfaceContact {
  Eigen::Vector3d point;   ///< closest point on the surface, m
  Eigen::Vector3d normal;  ///< unit normal at `point`, pointing from the surface to the query point
  double distance = 0.0;   ///< |query - point| >= 0, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< surface velocity at `point`, m/s
  /// True when the query lies inside a solid wall (only the thin tube has one): then
  /// `normal` points out of the solid, from the query towards `point`'s outside, and the
  /// penetration of a sphere of radius R is R + distance instead of R - distance.
  bool inside_solid = false;
  /// Face interior, edge (also a revolved profile's rim circle) or vertex (on the axis).
  Feature feature = Feature::kFace;
  /// Triangle index of a mesh, or segment index of a revolved profile; -1 for a plane.
  int part = -1;
};

/// Prescribed rigid motion of a wall: translation at `velocity` plus rotation at
/// `angular_velocity` about an axis through `center` (which moves with the translation).
/// Constant in time, so advance() is exact for any dt.
struct Motion {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          ///< translation, m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< rad/s, right-handed
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< point on the rotation axis at t = 0, m
};

/// One wall: a plane, disk/annulus, cylinder, cone frustum, thin tube, or a triangle mesh.
/// Surfaces are two-sided unless stated: a particle may touch either face.
class Surface {
 public:
  virtual ~Surface() = default;
  /// Name for messages and output, e.g. "wurster_tube".
  [[nodiscard]] virtual const std::string& name() const = 0;
  /// Closest point within max_distance of x, or nullopt if the surface is farther.
  [[nodiscard]] virtual std::optional<SurfaceContact> nearest(const Eigen::Vector3d& x,
                                                              double max_distance) const = 0;
  /// True if the segment a-b crosses the surface (used to block grid faces).
  [[nodiscard]] virtual bool crosses(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const = 0;
  /// Advances a moving surface (translation/rotation) by dt; static surfaces ignore it.
  virtual void advance(double /*dt*/) {}
  /// Every distinct contact within max_distance of x, appended to `out` (a sphere in a
  /// concave corner touches two faces; one touching a shared edge gets ONE contact).
  /// Default: the nearest one. Returns the number appended.
  virtual std::size_t contacts(const Eigen::Vector3d& x, double max_distance,
                               std::vector<SurfaceContact>& out) const {
    if (auto c = nearest(x, max_distance)) {
      out.push_back(*c);
      return 1;
    }
    return 0;
  }
};

/// A vessel: its walls, and the region the gas and particles may occupy.
class Vessel {
 public:
  /// Walls of the vessel.
  [[nodiscard]] const std::vector<std::unique_ptr<Surface>>& surfaces() const { return surfaces_; }
  /// Adds a wall.
  void add(std::unique_ptr<Surface> s) { surfaces_.push_back(std::move(s)); }
  /// Axis-aligned box enclosing the vessel, m.
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d upper = Eigen::Vector3d::Constant(1e300);

  /// True if x is in the gas/particle region (inside the walls, above the distributor,
  /// not inside a solid wall). Without a region set: inside [lower, upper].
  [[nodiscard]] bool contains(const Eigen::Vector3d& x) const;
  /// Sets the gas/particle region test (builders do this).
  void set_region(std::function<bool(const Eigen::Vector3d&)> inside) {
    inside_ = std::move(inside);
  }
  /// Analysis regions of a Wurster coater (tube, spray zone, ...); absent for plain vessels.
  [[nodiscard]] const std::optional<WursterRegions>& regions() const { return regions_; }
  /// Sets the analysis regions (builders do this).
  void set_regions(const WursterRegions& r) { regions_ = r; }
  /// The wall with this name, or nullptr.
  [[nodiscard]] const Surface* find(const std::string& name) const;
  /// Advances every moving wall by dt.
  void advance(double dt);
  /// Contacts of every wall within max_distance of x, appended to `out`; contacts of two
  /// walls at the same point (a shared rim) are kept once (the first wall's). Returns the
  /// number appended.
  std::size_t contacts(const Eigen::Vector3d& x, double max_distance,
                       std::vector<SurfaceContact>& out) const;

 private:
  std::vector<std::unique_ptr<Surface>> surfaces_;
  std::function<bool(const Eigen::Vector3d&)> inside_;
  std::optional<WursterRegions> regions_;
};

}  // namespace wurster::geometry
