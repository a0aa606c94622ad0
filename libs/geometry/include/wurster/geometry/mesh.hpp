#pragma once
// Triangle-mesh walls from STL (binary or ASCII), with exact face, edge and vertex
// contacts and an AABB tree so a query visits O(log n) triangles.
//
// Contact dedup rule (one contact per touching feature): every triangle within range
// gives its closest point and the feature it lies on (its interior, one of its edges, one
// of its vertices; vertices are welded by exact coordinates, so neighbours share edges).
//  1. A contact on an edge or vertex is kept only if EVERY triangle sharing that edge or
//     vertex has its closest point at the same place. Otherwise that triangle has a
//     strictly closer point (a triangle's closest point is unique), so the edge/vertex is
//     no local minimum of the distance: its contact is dropped, the triangle reports its own.
//  2. Contacts at the same place are merged into one (the closest, first found): the two
//     faces of a shared edge, the fan of faces at a vertex.
// "The same place" is within 1e-9 x the mesh's bounding-box diagonal, so that rounding
// at a feature boundary (one neighbour says "vertex", the other "edge at t = 1e-17")
// neither duplicates nor loses a contact. Result: a sphere on a convex edge or vertex, or
// above the shared edge of two coplanar faces, gets one contact; one in a concave corner
// gets one per face it touches.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "wurster/geometry/primitives.hpp"

namespace wurster::geometry {

/// One triangle as read from a file, m (after scaling).
using Triangle = std::array<Eigen::Vector3d, 3>;

/// Reads an STL file, binary or ASCII (binary when the size is exactly 84 + 50 n for
/// the n in its header, else ASCII if it starts with "solid"), coordinates times
/// `scale`. Throws GeometryError naming the file and the line (ASCII) or the triangle
/// index and byte offset (binary) and what is wrong.
[[nodiscard]] std::vector<Triangle> read_stl(const std::string& path, double scale = 1.0);
/// Parses STL bytes; `source` names them in errors.
[[nodiscard]] std::vector<Triangle> parse_stl(const std::string& bytes, const std::string& source,
                                              double scale = 1.0);
/// Writes a binary STL (float32, normals from the vertex order); throws GeometryError.
void write_stl_binary(const std::string& path, const std::vector<Triangle>& triangles);
/// Writes an ASCII STL; throws GeometryError.
void write_stl_ascii(const std::string& path, const std::vector<Triangle>& triangles,
                     const std::string& solid_name = "wurster");

/// A triangle mesh wall (two-sided), optionally moving like any RigidSurface.
class TriangleMesh final : public RigidSurface {
 public:
  /// Builds the mesh from triangles (local = world coordinates at t = 0); zero-area
  /// triangles are dropped (counted in dropped_degenerate()). Throws GeometryError if
  /// no triangle is left.
  TriangleMesh(std::string name, const std::vector<Triangle>& triangles);
  /// Reads `path` (see read_stl) into a mesh called `name`.
  [[nodiscard]] static std::unique_ptr<TriangleMesh> from_stl(std::string name,
                                                              const std::string& path,
                                                              double scale = 1.0);

  /// Number of triangles kept.
  [[nodiscard]] std::size_t triangle_count() const { return faces_.size(); }
  /// Number of welded vertices.
  [[nodiscard]] std::size_t vertex_count() const { return vertices_.size(); }
  /// Number of distinct edges.
  [[nodiscard]] std::size_t edge_count() const { return edge_faces_.size(); }
  /// Zero-area triangles dropped at construction.
  [[nodiscard]] std::size_t dropped_degenerate() const { return dropped_; }
  /// True if every edge is shared by exactly two triangles (a watertight surface).
  [[nodiscard]] bool closed() const { return closed_; }
  /// For a closed mesh: true if world point x is inside it (ray parity); false if open.
  [[nodiscard]] bool encloses(const Eigen::Vector3d& x) const;
  /// Lower corner of the local-frame bounding box, m.
  [[nodiscard]] const Eigen::Vector3d& box_lower() const { return lower_; }
  /// Upper corner of the local-frame bounding box, m.
  [[nodiscard]] const Eigen::Vector3d& box_upper() const { return upper_; }

 protected:
  [[nodiscard]] std::optional<SurfaceContact> local_nearest(const Eigen::Vector3d& x,
                                                            double max_distance) const override;
  std::size_t local_contacts(const Eigen::Vector3d& x, double max_distance,
                             std::vector<SurfaceContact>& out) const override;
  [[nodiscard]] bool local_crosses(const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) const override;

 private:
  // Closest point of one triangle: the point, squared distance and feature key.
  struct Hit {
    Eigen::Vector3d point;
    double distance2;
    int face;
    Feature feature;
    int id;  // face index, edge index or vertex index, by feature
  };
  // AABB tree node: a box, and either two children or a range of faces_ order.
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children (internal node)
    int first = 0, count = 0;   // range in order_ (leaf)
  };
  [[nodiscard]] Hit face_hit(int f, const Eigen::Vector3d& x) const;
  [[nodiscard]] SurfaceContact to_contact(const Hit& h, const Eigen::Vector3d& x) const;
  int build(int first, int count);
  template <class Visit>
  void for_faces_near(const Eigen::Vector3d& x, double r2, Visit&& visit) const;
  [[nodiscard]] bool segment_hits_face(int f, const Eigen::Vector3d& a, const Eigen::Vector3d& d,
                                       double tmax) const;

  std::vector<Eigen::Vector3d> vertices_;
  std::vector<std::array<int, 3>> faces_;
  std::vector<std::array<int, 3>> face_edges_;  // edge k joins corner k and k+1
  std::vector<std::vector<int>> edge_faces_;
  std::vector<std::vector<int>> vertex_faces_;
  std::vector<Eigen::Vector3d> face_normals_;
  std::vector<int> order_;  // face indices in tree-leaf order
  std::vector<Node> nodes_;
  Eigen::Vector3d lower_, upper_;
  double merge_tolerance_ = 0.0;
  std::size_t dropped_ = 0;
  bool closed_ = false;
};

}  // namespace wurster::geometry
