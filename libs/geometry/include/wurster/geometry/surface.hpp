#pragma once
// Geometry shared by dem-node (particle-wall contacts) and cfd-node (blocked cells/faces)
// and analysis (regions): exact analytic surfaces and triangle meshes, assembled into a
// vessel from one description. Eigen and std only.
//
// THIS HEADER IS THE CONTRACT between libs/geometry (which implements it) and its users
// (dem-node, cfd-node). Extend it; do not change what is declared here without updating
// every user.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace wurster::geometry {

/// Closest point of a surface to a query point.
struct SurfaceContact {
  Eigen::Vector3d point;     ///< closest point on the surface, m
  Eigen::Vector3d normal;    ///< unit normal at `point`, pointing from the surface to the query point
  double distance = 0.0;     ///< |query - point| >= 0, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< surface velocity at `point`, m/s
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

 private:
  std::vector<std::unique_ptr<Surface>> surfaces_;
};

}  // namespace wurster::geometry
