// Analytic walls: pose and motion handling (RigidSurface), the plane, and the revolved
// profiles (disk/annulus, cylinder, cone frustum, thin tube, vessel walls).
#include "wurster/geometry/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace wurster::geometry {

using Eigen::Vector2d;
using Eigen::Vector3d;

Eigen::Isometry3d frame(const Vector3d& origin, const Vector3d& axis) {
  const double n = axis.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw GeometryError("geometry: an axis must be a finite non-zero vector");
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() =
      Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis / n).toRotationMatrix();
  pose.translation() = origin;
  return pose;
}

// ---------------------------------------------------------------- RigidSurface

RigidSurface::RigidSurface(std::string name, const Eigen::Isometry3d& pose)
    : name_(std::move(name)), pose_(pose), inverse_(pose.inverse(Eigen::Isometry)) {}

void RigidSurface::set_motion(const Motion& m) { motion_ = m; }

Vector3d RigidSurface::velocity_at(const Vector3d& p) const {
  return motion_.velocity + motion_.angular_velocity.cross(p - motion_.center);
}

void RigidSurface::to_world(SurfaceContact& c) const {
  c.point = pose_ * c.point;
  c.normal = pose_.linear() * c.normal;
  c.velocity = velocity_at(c.point);
}

std::optional<SurfaceContact> RigidSurface::nearest(const Vector3d& x, double max_distance) const {
  auto c = local_nearest(inverse_ * x, max_distance);
  if (c) to_world(*c);
  return c;
}

std::size_t RigidSurface::contacts(const Vector3d& x, double max_distance,
                                   std::vector<SurfaceContact>& out) const {
  const std::size_t first = out.size();
  local_contacts(inverse_ * x, max_distance, out);
  for (std::size_t i = first; i < out.size(); ++i) to_world(out[i]);
  return out.size() - first;
}

std::size_t RigidSurface::local_contacts(const Vector3d& x, double max_distance,
                                         std::vector<SurfaceContact>& out) const {
  if (auto c = local_nearest(x, max_distance)) {
    out.push_back(*c);
    return 1;
  }
  return 0;
}

bool RigidSurface::crosses(const Vector3d& a, const Vector3d& b) const {
  return local_crosses(inverse_ * a, inverse_ * b);
}

void RigidSurface::advance(double dt) {
  // Exact for constant velocities: x(t + dt) = c + R(w dt) (x - c) + v dt, with the axis
  // point c moving with the translation.
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  const double w = motion_.angular_velocity.norm();
  if (w > 0.0) {
    step = Eigen::Translation3d(motion_.center) *
           Eigen::AngleAxisd(w * dt, motion_.angular_velocity / w) *
           Eigen::Translation3d(-motion_.center);
  }
  step.pretranslate(motion_.velocity * dt);
  pose_ = step * pose_;
  // Re-orthonormalise so that millions of small rotations do not shear the wall.
  pose_.linear() = Eigen::Quaterniond(pose_.linear()).normalized().toRotationMatrix();
  inverse_ = pose_.inverse(Eigen::Isometry);
  motion_.center += motion_.velocity * dt;
}

// ---------------------------------------------------------------- Plane

Plane::Plane(std::string name, const Vector3d& point, const Vector3d& normal)
    : RigidSurface(std::move(name), frame(point, normal)) {}

std::optional<SurfaceContact> Plane::local_nearest(const Vector3d& x, double max_distance) const {
  const double d = std::abs(x.z());
  if (d > max_distance) return std::nullopt;
  SurfaceContact c;
  c.point = Vector3d(x.x(), x.y(), 0.0);
  // On the plane itself the side is arbitrary: take +normal.
  c.normal = x.z() >= 0.0 ? Vector3d::UnitZ() : Vector3d(-Vector3d::UnitZ());
  c.distance = d;
  return c;
}

bool Plane::local_crosses(const Vector3d& a, const Vector3d& b) const {
  return (a.z() <= 0.0 && b.z() >= 0.0) || (a.z() >= 0.0 && b.z() <= 0.0);
}

// ---------------------------------------------------------------- RevolvedProfile

RevolvedProfile::RevolvedProfile(std::string name, const Eigen::Isometry3d& pose,
                                 std::vector<Vector2d> points, bool closed, bool solid)
    : RigidSurface(std::move(name), pose),
      points_(std::move(points)),
      closed_(closed),
      solid_(closed && solid) {
  if (points_.size() < 2) {
    throw GeometryError("geometry: wall '" + this->name() + "': a profile needs at least 2 points");
  }
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!(points_[i].x() >= 0.0) || !points_[i].allFinite()) {
      std::ostringstream os;
      os << "geometry: wall '" << this->name() << "': profile point " << i
         << " (rho = " << points_[i].x() << ", z = " << points_[i].y()
         << ") must be finite with rho >= 0";
      throw GeometryError(os.str());
    }
  }
  for (std::size_t i = 0; i + 1 < points_.size() + (closed_ ? 1 : 0); ++i) {
    if (points_[i] == points_[(i + 1) % points_.size()]) {
      throw GeometryError("geometry: wall '" + this->name() + "': profile segment " +
                          std::to_string(i) + " has zero length");
    }
  }
  segments_ = closed_ ? points_.size() : points_.size() - 1;
  for (std::size_t i = 0; i < segments_; ++i) {
    const Vector2d& a = points_[i];
    const Vector2d& b = points_[(i + 1) % points_.size()];
    box_lo_.push_back(a.cwiseMin(b));
    box_hi_.push_back(a.cwiseMax(b));
  }
}

RevolvedProfile::Hit2 RevolvedProfile::segment_hit(int s, const Vector2d& q) const {
  const std::size_t i0 = static_cast<std::size_t>(s);
  const std::size_t i1 = (i0 + 1) % points_.size();
  const Vector2d& a = points_[i0];
  const Vector2d d = points_[i1] - a;
  const double t = (q - a).dot(d) / d.squaredNorm();
  Hit2 h{};
  h.segment = s;
  if (t <= 0.0) {
    h.point = a;
    h.vertex = static_cast<int>(i0);
  } else if (t >= 1.0) {
    h.point = points_[i1];
    h.vertex = static_cast<int>(i1);
  } else {
    h.point = a + t * d;
    h.vertex = -1;
  }
  h.distance = (q - h.point).norm();
  return h;
}

bool RevolvedProfile::encloses(double rho, double z) const {
  if (!closed_) return false;
  bool in = false;
  const std::size_t n = points_.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vector2d& pi = points_[i];
    const Vector2d& pj = points_[j];
    if ((pi.y() > z) != (pj.y() > z)) {
      const double x = pj.x() + (z - pj.y()) * (pi.x() - pj.x()) / (pi.y() - pj.y());
      if (rho < x) in = !in;
    }
  }
  return in;
}

SurfaceContact RevolvedProfile::lift(const Hit2& h, const Vector3d& x, const Vector2d& q,
                                     bool inside) const {
  const double rho = q.x();
  // On the axis every azimuth is equally close (e.g. the centre of a cylinder): take +x.
  const Vector2d e = rho > 0.0 ? Vector2d(x.x() / rho, x.y() / rho) : Vector2d(1.0, 0.0);
  Vector2d n2;
  if (h.distance > 0.0) {
    // Outside: from the surface to the query. Inside a solid: towards the surface, i.e.
    // out of the solid along the shortest way.
    n2 = inside ? Vector2d((h.point - q) / h.distance) : Vector2d((q - h.point) / h.distance);
  } else {
    const std::size_t i0 = static_cast<std::size_t>(h.segment);
    const Vector2d d = points_[(i0 + 1) % points_.size()] - points_[i0];
    n2 = Vector2d(-d.y(), d.x()).normalized();
  }
  SurfaceContact c;
  c.point = Vector3d(h.point.x() * e.x(), h.point.x() * e.y(), h.point.y());
  c.normal = Vector3d(n2.x() * e.x(), n2.x() * e.y(), n2.y());
  c.distance = h.distance;
  c.inside_solid = inside;
  c.part = h.segment;
  if (h.vertex < 0) {
    c.feature = Feature::kFace;
  } else {
    c.feature =
        points_[static_cast<std::size_t>(h.vertex)].x() > 0.0 ? Feature::kEdge : Feature::kVertex;
  }
  return c;
}

std::optional<SurfaceContact> RevolvedProfile::local_nearest(const Vector3d& x,
                                                             double max_distance) const {
  const Vector2d q(std::hypot(x.x(), x.y()), x.z());
  Hit2 best{};
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < segments_; ++s) {
    const Hit2 h = segment_hit(static_cast<int>(s), q);
    if (h.distance < best.distance) best = h;
  }
  const bool inside = solid_ && encloses(q.x(), q.y());
  // A centre inside the solid always touches it, whatever max_distance.
  if (!inside && best.distance > max_distance) return std::nullopt;
  return lift(best, x, q, inside);
}

std::size_t RevolvedProfile::local_contacts(const Vector3d& x, double max_distance,
                                            std::vector<SurfaceContact>& out) const {
  return local_contacts_of(x, max_distance, kAllSegments, out);
}

std::uint64_t RevolvedProfile::segments_near(const Vector3d& world, double distance,
                                             double* closest) const {
  const Vector3d x = to_local(world);
  {
    // Outside the solid and far from every segment's bounding box (nearer than the segment):
    // none. rho by a plain root here; 1e-9 m covers its difference from hypot's (an ulp or
    // two), and a point that only one of them puts inside the solid is on its boundary.
    const double rho = std::sqrt(x.x() * x.x() + x.y() * x.y());
    const double reach = distance + 1e-9;
    bool any = solid_ && encloses(rho, x.z());
    for (std::size_t s = 0; s < segments_ && !any; ++s) {
      any = rho > box_lo_[s].x() - reach && rho < box_hi_[s].x() + reach &&
            x.z() > box_lo_[s].y() - reach && x.z() < box_hi_[s].y() + reach;
    }
    if (!any) {
      if (closest != nullptr) *closest = std::numeric_limits<double>::infinity();
      return 0;
    }
  }
  const Vector2d q(std::hypot(x.x(), x.y()), x.z());
  if (solid_ && encloses(q.x(), q.y())) {
    if (closest != nullptr) *closest = -std::numeric_limits<double>::infinity();
    return kAllSegments;
  }
  std::uint64_t mask = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < segments_; ++s) {
    const double d = segment_hit(static_cast<int>(s), q).distance;
    best = std::min(best, d);
    if (d <= distance && s < kMaskSegments) mask |= std::uint64_t{1} << s;
  }
  if (closest != nullptr) *closest = best;
  if (segments_ > kMaskSegments) return best <= distance ? kAllSegments : 0;
  return mask;
}

std::size_t RevolvedProfile::contacts_of(const Vector3d& x, double max_distance, std::uint64_t mask,
                                         std::vector<SurfaceContact>& out) const {
  const std::size_t first = out.size();
  local_contacts_of(to_local(x), max_distance, mask, out);
  for (std::size_t i = first; i < out.size(); ++i) to_world(out[i]);
  return out.size() - first;
}

std::size_t RevolvedProfile::local_contacts_of(const Vector3d& x, double max_distance,
                                               std::uint64_t mask,
                                               std::vector<SurfaceContact>& out) const {
  const Vector2d q(std::hypot(x.x(), x.y()), x.z());
  if (solid_ && encloses(q.x(), q.y())) {
    out.push_back(*local_nearest(x, max_distance));
    return 1;
  }
  // Every listed segment's hit, in range or not, so the dedup rule can ask each neighbour;
  // a segment left out is farther than max_distance (the caller's promise), so its closest
  // point is not at an end point in range: vertex -2 matches none.
  constexpr std::size_t kStack = 16;
  Hit2 stack[kStack];
  std::vector<Hit2> heap;
  Hit2* hits = stack;
  if (segments_ > kStack) {
    heap.resize(segments_);
    hits = heap.data();
  }
  const bool all = mask == kAllSegments || segments_ > kMaskSegments;
  for (std::size_t s = 0; s < segments_; ++s) {
    if (all || ((mask >> s) & 1u) != 0) {
      hits[s] = segment_hit(static_cast<int>(s), q);
    } else {
      hits[s].distance = std::numeric_limits<double>::infinity();
      hits[s].vertex = -2;
    }
  }
  const std::size_t n = points_.size();
  std::size_t added = 0;
  for (std::size_t s = 0; s < segments_; ++s) {
    const Hit2& h = hits[s];
    if (h.distance > max_distance) continue;
    if (h.vertex >= 0) {
      const std::size_t v = static_cast<std::size_t>(h.vertex);
      // The (up to two) segments meeting at v: s-1 ends there, s starts there.
      const bool has_prev = closed_ || v > 0;
      const bool has_next = closed_ || v + 1 < n;
      const std::size_t prev = (v + n - 1) % n;
      const std::size_t next = v;
      bool all_agree = true;
      if (has_prev && hits[prev].vertex != h.vertex) all_agree = false;
      if (has_next && next < segments_ && hits[next].vertex != h.vertex) all_agree = false;
      if (!all_agree) continue;
      // Report the shared end once: from the first segment that meets there.
      const std::size_t first = has_prev ? std::min(prev, next) : next;
      if (s != first && segments_ > 1) continue;
    }
    out.push_back(lift(h, x, q, false));
    ++added;
  }
  return added;
}

bool RevolvedProfile::segment_crosses(int s, const Vector3d& a, const Vector3d& b) const {
  const std::size_t i0 = static_cast<std::size_t>(s);
  const Vector2d& p0 = points_[i0];
  const Vector2d& p1 = points_[(i0 + 1) % points_.size()];
  const double rlo = std::min(p0.x(), p1.x());
  const double rhi = std::max(p0.x(), p1.x());
  if (p0.y() == p1.y()) {
    // A flat ring at z0.
    const double da = a.z() - p0.y();
    const double db = b.z() - p0.y();
    if ((da > 0.0 && db > 0.0) || (da < 0.0 && db < 0.0)) return false;
    if (da == 0.0 && db == 0.0) {
      // In the ring's plane: the radii along the segment form [closest to axis, farthest end].
      const Vector2d a2 = a.head<2>();
      const Vector2d d2 = b.head<2>() - a2;
      const double l2 = d2.squaredNorm();
      const double t = l2 > 0.0 ? std::clamp(-a2.dot(d2) / l2, 0.0, 1.0) : 0.0;
      const double rmin = (a2 + t * d2).norm();
      const double rmax = std::max(a2.norm(), b.head<2>().norm());
      return rmin <= rhi && rmax >= rlo;
    }
    const double t = da / (da - db);
    const Vector3d p = a + t * (b - a);
    const double r = std::hypot(p.x(), p.y());
    return r >= rlo && r <= rhi;
  }
  // rho(z) = c + k z on z in [zlo, zhi]; points of the segment p(t) = a + t d on the
  // surface solve x^2 + y^2 = (c + k z)^2 with c + k z >= 0 (not the mirror nappe).
  const double k = (p1.x() - p0.x()) / (p1.y() - p0.y());
  const double c0 = p0.x() - k * p0.y();
  const double zlo = std::min(p0.y(), p1.y());
  const double zhi = std::max(p0.y(), p1.y());
  const Vector3d d = b - a;
  const double ra = c0 + k * a.z();
  const double qa = d.x() * d.x() + d.y() * d.y() - k * k * d.z() * d.z();
  const double qb = 2.0 * (a.x() * d.x() + a.y() * d.y() - k * d.z() * ra);
  const double qc = a.x() * a.x() + a.y() * a.y() - ra * ra;
  auto on_segment = [&](double t) {
    if (!(t >= 0.0 && t <= 1.0)) return false;
    const double z = a.z() + t * d.z();
    return z >= zlo && z <= zhi && c0 + k * z >= 0.0;
  };
  if (qa == 0.0) {
    if (qb != 0.0) return on_segment(-qc / qb);
    if (qc == 0.0) {  // the segment lies in the surface: any overlap in z counts
      return std::max(std::min(a.z(), b.z()), zlo) <= std::min(std::max(a.z(), b.z()), zhi);
    }
    return false;
  }
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return false;
  // Cancellation-free roots (the textbook formula loses the small root when qa ~ 0).
  const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
  if (q == 0.0) return on_segment(0.0);
  return on_segment(q / qa) || on_segment(qc / q);
}

bool RevolvedProfile::local_crosses(const Vector3d& a, const Vector3d& b) const {
  for (std::size_t s = 0; s < segments_; ++s) {
    if (segment_crosses(static_cast<int>(s), a, b)) return true;
  }
  return false;
}

// ---------------------------------------------------------------- the primitives

namespace {

// Checked before the profile is built, so the message names the primitive's parameters.
void require(bool ok, const std::string& wall, const std::string& what) {
  if (!ok) throw GeometryError("geometry: wall '" + wall + "': " + what);
}

std::vector<Vector2d> annulus_profile(const std::string& name, double ri, double ro) {
  require(ri >= 0.0 && ro > ri, name, "annulus needs 0 <= inner_radius < outer_radius");
  return {Vector2d(ri, 0.0), Vector2d(ro, 0.0)};
}

std::vector<Vector2d> cylinder_profile(const std::string& name, double r, double h, bool bottom,
                                       bool top) {
  require(r > 0.0 && h > 0.0, name, "cylinder needs radius > 0 and height > 0");
  std::vector<Vector2d> p;
  if (bottom) p.emplace_back(0.0, 0.0);
  p.emplace_back(r, 0.0);
  p.emplace_back(r, h);
  if (top) p.emplace_back(0.0, h);
  return p;
}

std::vector<Vector2d> cone_profile(const std::string& name, double r0, double r1, double h) {
  require(r0 >= 0.0 && r1 >= 0.0 && h > 0.0 && (r0 > 0.0 || r1 > 0.0), name,
          "cone frustum needs radii >= 0 (not both 0) and height > 0");
  return {Vector2d(r0, 0.0), Vector2d(r1, h)};
}

// Clockwise around the solid, so the left normal (used on the surface) points out of it.
std::vector<Vector2d> tube_profile(const std::string& name, double ri, double w, double h) {
  require(ri > 0.0 && w > 0.0 && h > 0.0, name,
          "tube needs inner_radius > 0, thickness > 0 and height > 0");
  return {Vector2d(ri, 0.0), Vector2d(ri, h), Vector2d(ri + w, h), Vector2d(ri + w, 0.0)};
}

}  // namespace

Annulus::Annulus(const std::string& name, const Vector3d& center, const Vector3d& axis,
                 double inner_radius, double outer_radius)
    : RevolvedProfile(name, frame(center, axis),
                      annulus_profile(name, inner_radius, outer_radius)) {}

Cylinder::Cylinder(const std::string& name, const Vector3d& base_center, const Vector3d& axis,
                   double radius, double height, bool bottom_cap, bool top_cap)
    : RevolvedProfile(name, frame(base_center, axis),
                      cylinder_profile(name, radius, height, bottom_cap, top_cap)) {}

ConeFrustum::ConeFrustum(const std::string& name, const Vector3d& base_center, const Vector3d& axis,
                         double r0, double r1, double height)
    : RevolvedProfile(name, frame(base_center, axis), cone_profile(name, r0, r1, height)) {}

Tube::Tube(const std::string& name, const Vector3d& base_center, const Vector3d& axis,
           double inner_radius, double thickness, double height)
    : RevolvedProfile(name, frame(base_center, axis),
                      tube_profile(name, inner_radius, thickness, height), true, true) {}

}  // namespace wurster::geometry
