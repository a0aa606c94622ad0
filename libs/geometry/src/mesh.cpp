// Triangle-mesh walls: welding, topology, AABB tree, exact closest points with the
// feature they lie on, and the dedup rule of mesh.hpp.
#include "wurster/geometry/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>

namespace wurster::geometry {

using Eigen::Vector3d;

namespace {

constexpr int kLeafSize = 4;

double box_distance2(const Vector3d& x, const Vector3d& lo, const Vector3d& hi) {
  double s = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double e = std::max({lo[d] - x[d], 0.0, x[d] - hi[d]});
    s += e * e;
  }
  return s;
}

// Slab test: does the segment a + t dir, t in [0, tmax], meet the box?
bool segment_meets_box(const Vector3d& a, const Vector3d& dir, double tmax, const Vector3d& lo,
                       const Vector3d& hi) {
  double t0 = 0.0;
  double t1 = tmax;
  for (int d = 0; d < 3; ++d) {
    if (dir[d] == 0.0) {
      if (a[d] < lo[d] || a[d] > hi[d]) return false;
      continue;
    }
    double ta = (lo[d] - a[d]) / dir[d];
    double tb = (hi[d] - a[d]) / dir[d];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

TriangleMesh::TriangleMesh(std::string name, const std::vector<Triangle>& triangles)
    : RigidSurface(std::move(name), Eigen::Isometry3d::Identity()) {
  // Weld by exact coordinates: STL repeats each shared vertex bit for bit (binary float32,
  // ASCII as printed), and a tolerance would merge genuinely distinct close vertices.
  std::map<std::array<double, 3>, int> index;
  auto vertex_id = [&](const Vector3d& v) {
    const std::array<double, 3> key{v.x(), v.y(), v.z()};
    auto [it, fresh] = index.try_emplace(key, static_cast<int>(vertices_.size()));
    if (fresh) vertices_.push_back(v);
    return it->second;
  };
  for (const auto& t : triangles) {
    const std::array<int, 3> f{vertex_id(t[0]), vertex_id(t[1]), vertex_id(t[2])};
    const Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]);
    const double longest2 = std::max(
        {(t[1] - t[0]).squaredNorm(), (t[2] - t[1]).squaredNorm(), (t[0] - t[2]).squaredNorm()});
    // Zero area (relative to the longest edge squared, 1e-14 ~ 100 ulps): the closest-point
    // algorithm would divide by ~0. Its edges are covered by the neighbours.
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0] || n.norm() <= 1e-14 * longest2) {
      ++dropped_;
      continue;
    }
    faces_.push_back(f);
    face_normals_.push_back(n.normalized());
  }
  if (faces_.empty()) {
    throw GeometryError("geometry: mesh '" + this->name() + "': no triangle with non-zero area");
  }
  // Topology: edges with their faces, vertices with their faces.
  std::map<std::pair<int, int>, int> edge_index;
  vertex_faces_.resize(vertices_.size());
  face_edges_.resize(faces_.size());
  for (std::size_t fi = 0; fi < faces_.size(); ++fi) {
    const auto& f = faces_[fi];
    for (std::size_t k = 0; k < 3; ++k) {
      vertex_faces_[static_cast<std::size_t>(f[k])].push_back(static_cast<int>(fi));
      const int a = f[k];
      const int b = f[(k + 1) % 3];
      const auto key = std::minmax(a, b);
      auto [it, fresh] =
          edge_index.try_emplace({key.first, key.second}, static_cast<int>(edge_faces_.size()));
      if (fresh) edge_faces_.emplace_back();
      edge_faces_[static_cast<std::size_t>(it->second)].push_back(static_cast<int>(fi));
      face_edges_[fi][k] = it->second;
    }
  }
  closed_ = std::all_of(edge_faces_.begin(), edge_faces_.end(),
                        [](const std::vector<int>& e) { return e.size() == 2; });
  lower_ = upper_ = vertices_[static_cast<std::size_t>(faces_[0][0])];
  for (const auto& f : faces_) {
    for (int v : f) {
      lower_ = lower_.cwiseMin(vertices_[static_cast<std::size_t>(v)]);
      upper_ = upper_.cwiseMax(vertices_[static_cast<std::size_t>(v)]);
    }
  }
  merge_tolerance_ = 1e-9 * (upper_ - lower_).norm();
  order_.resize(faces_.size());
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(2 * faces_.size() / kLeafSize + 2);
  build(0, static_cast<int>(faces_.size()));
}

std::unique_ptr<TriangleMesh> TriangleMesh::from_stl(std::string name, const std::string& path,
                                                     double scale) {
  return std::make_unique<TriangleMesh>(std::move(name), read_stl(path, scale));
}

int TriangleMesh::build(int first, int count) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity());
  Vector3d hi = -lo;
  Vector3d clo = lo;
  Vector3d chi = hi;
  auto corner = [&](int f, int k) -> const Vector3d& {
    return vertices_[static_cast<std::size_t>(
        faces_[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)])];
  };
  auto centroid = [&](int f) -> Vector3d {
    return (corner(f, 0) + corner(f, 1) + corner(f, 2)) / 3.0;
  };
  for (int i = first; i < first + count; ++i) {
    const int f = order_[static_cast<std::size_t>(i)];
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(corner(f, k));
      hi = hi.cwiseMax(corner(f, k));
    }
    const Vector3d c = centroid(f);
    clo = clo.cwiseMin(c);
    chi = chi.cwiseMax(c);
  }
  nodes_[static_cast<std::size_t>(id)].lo = lo;
  nodes_[static_cast<std::size_t>(id)].hi = hi;
  if (count <= kLeafSize) {
    nodes_[static_cast<std::size_t>(id)].first = first;
    nodes_[static_cast<std::size_t>(id)].count = count;
    return id;
  }
  // Median split on the longest axis of the centroids: balanced, depth log2(n / 4).
  int axis = 0;
  const Vector3d ext = chi - clo;
  if (ext[1] > ext[axis]) axis = 1;
  if (ext[2] > ext[axis]) axis = 2;
  const int half = count / 2;
  auto begin = order_.begin() + first;
  std::nth_element(begin, begin + half, begin + count,
                   [&](int a, int b) { return centroid(a)[axis] < centroid(b)[axis]; });
  const int left = build(first, half);
  const int right = build(first + half, count - half);
  nodes_[static_cast<std::size_t>(id)].left = left;
  nodes_[static_cast<std::size_t>(id)].right = right;
  return id;
}

template <class Visit>
void TriangleMesh::for_faces_near(const Vector3d& x, double r2, Visit&& visit) const {
  int stack[64];  // depth is log2(n / 4) + 1: 64 covers any mesh that fits in memory
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    if (box_distance2(x, n.lo, n.hi) > r2) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) visit(order_[static_cast<std::size_t>(i)]);
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
}

TriangleMesh::Hit TriangleMesh::face_hit(int f, const Vector3d& p) const {
  // Closest point on a triangle by its Voronoi regions (vertex, edge, face), after the
  // classic barycentric derivation; the region tells the feature.
  const auto& fv = faces_[static_cast<std::size_t>(f)];
  const auto& fe = face_edges_[static_cast<std::size_t>(f)];
  const Vector3d& a = vertices_[static_cast<std::size_t>(fv[0])];
  const Vector3d& b = vertices_[static_cast<std::size_t>(fv[1])];
  const Vector3d& c = vertices_[static_cast<std::size_t>(fv[2])];
  Hit h{};
  h.face = f;
  auto done = [&](const Vector3d& q, Feature feat, int id) {
    h.point = q;
    h.feature = feat;
    h.id = id;
    h.distance2 = (p - q).squaredNorm();
    return h;
  };
  const Vector3d ab = b - a;
  const Vector3d ac = c - a;
  const Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return done(a, Feature::kVertex, fv[0]);
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return done(b, Feature::kVertex, fv[1]);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return done(a + (d1 / (d1 - d3)) * ab, Feature::kEdge, fe[0]);
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return done(c, Feature::kVertex, fv[2]);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return done(a + (d2 / (d2 - d6)) * ac, Feature::kEdge, fe[2]);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    return done(b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), Feature::kEdge, fe[1]);
  }
  const double denom = 1.0 / (va + vb + vc);
  return done(a + ab * (vb * denom) + ac * (vc * denom), Feature::kFace, f);
}

SurfaceContact TriangleMesh::to_contact(const Hit& h, const Vector3d& x) const {
  SurfaceContact c;
  c.point = h.point;
  c.distance = std::sqrt(h.distance2);
  c.normal = c.distance > 0.0 ? Vector3d((x - h.point) / c.distance)
                              : face_normals_[static_cast<std::size_t>(h.face)];
  c.feature = h.feature;
  c.part = h.face;
  return c;
}

std::optional<SurfaceContact> TriangleMesh::local_nearest(const Vector3d& x,
                                                          double max_distance) const {
  // Branch and bound: the nearer child first, boxes beyond the best so far skipped.
  double best2 = max_distance * max_distance;
  Hit best{};
  best.face = -1;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    if (box_distance2(x, n.lo, n.hi) > best2) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const Hit h = face_hit(order_[static_cast<std::size_t>(i)], x);
        if (h.distance2 <= best2) {
          best2 = h.distance2;
          best = h;
        }
      }
    } else {
      const Node& l = nodes_[static_cast<std::size_t>(n.left)];
      const Node& r = nodes_[static_cast<std::size_t>(n.right)];
      const bool left_first = box_distance2(x, l.lo, l.hi) <= box_distance2(x, r.lo, r.hi);
      stack[top++] = left_first ? n.right : n.left;
      stack[top++] = left_first ? n.left : n.right;
    }
  }
  if (best.face < 0) return std::nullopt;
  return to_contact(best, x);
}

std::size_t TriangleMesh::local_contacts(const Vector3d& x, double max_distance,
                                         std::vector<SurfaceContact>& out) const {
  const double r2 = max_distance * max_distance;
  std::vector<Hit> hits;
  for_faces_near(x, r2, [&](int f) {
    const Hit h = face_hit(f, x);
    if (h.distance2 <= r2) hits.push_back(h);
  });
  const double tol2 = merge_tolerance_ * merge_tolerance_;
  // A neighbour's closest point: from the candidates, or computed (it may have fallen
  // just outside the range by rounding).
  // A DEM range holds a handful of triangles: a linear scan; a large range gets a map.
  std::unordered_map<int, std::size_t> by_face;
  if (hits.size() > 32) {
    for (std::size_t i = 0; i < hits.size(); ++i) by_face.emplace(hits[i].face, i);
  }
  auto point_of = [&](int f) -> Vector3d {
    if (!by_face.empty()) {
      const auto it = by_face.find(f);
      if (it != by_face.end()) return hits[it->second].point;
    } else {
      for (const Hit& h : hits) {
        if (h.face == f) return h.point;
      }
    }
    return face_hit(f, x).point;
  };
  std::vector<Hit> kept;
  for (const Hit& h : hits) {
    if (h.feature != Feature::kFace) {
      const auto& sharing = h.feature == Feature::kEdge
                                ? edge_faces_[static_cast<std::size_t>(h.id)]
                                : vertex_faces_[static_cast<std::size_t>(h.id)];
      const bool local_min = std::all_of(sharing.begin(), sharing.end(), [&](int g) {
        return (point_of(g) - h.point).squaredNorm() <= tol2;
      });
      if (!local_min) continue;
    }
    kept.push_back(h);
  }
  std::sort(kept.begin(), kept.end(), [](const Hit& a, const Hit& b) {
    return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.face < b.face);
  });
  std::size_t added = 0;
  const std::size_t first = out.size();
  for (const Hit& h : kept) {
    bool dup = false;
    for (std::size_t i = first; i < out.size(); ++i) {
      if ((out[i].point - h.point).squaredNorm() <= tol2) {
        dup = true;
        break;
      }
    }
    if (dup) continue;
    out.push_back(to_contact(h, x));
    ++added;
  }
  return added;
}

bool TriangleMesh::segment_hits_face(int f, const Vector3d& a, const Vector3d& d,
                                     double tmax) const {
  // Moller-Trumbore: solve a + t d = v0 + u e1 + v e2; hit for t in [0, tmax], u, v >= 0,
  // u + v <= 1. Edges and vertices count as hits.
  const auto& fv = faces_[static_cast<std::size_t>(f)];
  const Vector3d& v0 = vertices_[static_cast<std::size_t>(fv[0])];
  const Vector3d e1 = vertices_[static_cast<std::size_t>(fv[1])] - v0;
  const Vector3d e2 = vertices_[static_cast<std::size_t>(fv[2])] - v0;
  const Vector3d pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (det == 0.0) return false;  // parallel (a segment in the triangle's plane does not cross it)
  const double inv = 1.0 / det;
  const Vector3d tv = a - v0;
  const double u = tv.dot(pv) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vector3d qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(qv) * inv;
  return t >= 0.0 && t <= tmax;
}

bool TriangleMesh::local_crosses(const Vector3d& a, const Vector3d& b) const {
  const Vector3d d = b - a;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    if (!segment_meets_box(a, d, 1.0, n.lo, n.hi)) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        if (segment_hits_face(order_[static_cast<std::size_t>(i)], a, d, 1.0)) return true;
      }
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return false;
}

bool TriangleMesh::encloses(const Vector3d& world_x) const {
  if (!closed_) return false;
  const Vector3d x = pose().inverse(Eigen::Isometry) * world_x;
  if (box_distance2(x, lower_, upper_) > 0.0) return false;
  // Parity of the crossings of a ray in an irrational-looking direction, so that it
  // hits an edge or vertex of a CAD mesh (axis-aligned, regular) only by accident.
  const Vector3d dir = Vector3d(0.5772156649, 0.6180339887, 0.5321024947).normalized();
  const double tmax = 2.0 * (upper_ - lower_).norm() + 1.0;
  int crossings = 0;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    if (!segment_meets_box(x, dir, tmax, n.lo, n.hi)) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        if (segment_hits_face(order_[static_cast<std::size_t>(i)], x, dir, tmax)) ++crossings;
      }
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return crossings % 2 == 1;
}

}  // namespace wurster::geometry
