// Meshes of the analytic walls: see tessellate.hpp.
#include "wurster/geometry/tessellate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace wurster::geometry {

using Eigen::Vector2d;
using Eigen::Vector3d;

int angular_sectors(double rho_max, const TessellationOptions& o) {
  if (!(o.chordal_tolerance > 0.0) || !std::isfinite(o.chordal_tolerance)) {
    std::ostringstream os;
    os << "tessellation: chordal tolerance = " << o.chordal_tolerance
       << " m must be a finite number > 0";
    throw GeometryError(os.str());
  }
  if (!(o.max_edge >= 0.0) || !std::isfinite(o.max_edge)) {
    std::ostringstream os;
    os << "tessellation: max edge = " << o.max_edge << " m must be >= 0 (0: no limit)";
    throw GeometryError(os.str());
  }
  constexpr int kMin = 3;  // a triangle's worth of sectors: the coarsest closed ring
  if (!(rho_max > 0.0)) return kMin;
  // Sagitta of one sector at radius r: r (1 - cos(pi / N)) <= tol.
  double n = kMin;
  if (o.chordal_tolerance < rho_max) {
    n = std::max(n, std::ceil(std::numbers::pi / std::acos(1.0 - o.chordal_tolerance / rho_max)));
  }
  // The arc edge 2 r sin(pi / N) <= 2 pi r / N <= max_edge.
  if (o.max_edge > 0.0) n = std::max(n, std::ceil(2.0 * std::numbers::pi * rho_max / o.max_edge));
  if (n > 1e6) {
    std::ostringstream os;
    os << "tessellation: " << n << " sectors for radius " << rho_max << " m (chordal tolerance "
       << o.chordal_tolerance << " m, max edge " << o.max_edge << " m): more than 10^6, "
       << "choose a larger tolerance";
    throw GeometryError(os.str());
  }
  return static_cast<int>(n);
}

std::vector<std::vector<Triangle>> tessellate_segments(const RevolvedProfile& profile,
                                                       const TessellationOptions& o) {
  const auto& pts = profile.points();
  double rho_max = 0.0;
  for (const auto& p : pts) rho_max = std::max(rho_max, p.x());
  const int n = angular_sectors(rho_max, o);
  // One cos/sin per sector boundary; sector n is sector 0 again, bit for bit, so the seam
  // is welded like every other edge.
  std::vector<double> c(n + 1), s(n + 1);
  for (int j = 0; j < n; ++j) {
    const double a = 2.0 * std::numbers::pi * j / n;
    c[j] = std::cos(a);
    s[j] = std::sin(a);
  }
  c[n] = c[0];
  s[n] = s[0];
  const Eigen::Isometry3d& pose = profile.pose();
  // A point of the meridian (rho, z) at sector boundary j; rho = 0 is the one axis point
  // (+0, not -0, so it is the same vertex for every j).
  auto vertex = [&](const Vector2d& q, int j) -> Vector3d {
    if (q.x() == 0.0) return pose * Vector3d(0.0, 0.0, q.y());
    return pose * Vector3d(q.x() * c[j], q.x() * s[j], q.y());
  };
  std::vector<std::vector<Triangle>> out;
  for (std::size_t seg = 0; seg < profile.segment_count(); ++seg) {
    const Vector2d& a = pts[seg];
    const Vector2d& b = pts[(seg + 1) % pts.size()];
    const double len = (b - a).norm();
    const int rows =
        o.max_edge > 0.0 ? std::max(1, static_cast<int>(std::ceil(len / o.max_edge))) : 1;
    // Row boundaries along the segment; the ends are a and b exactly, so neighbouring
    // segments share their rim vertices bit for bit.
    auto at = [&](int k) -> Vector2d {
      if (k == 0) return a;
      if (k == rows) return b;
      return a + (b - a) * (static_cast<double>(k) / rows);
    };
    std::vector<Triangle> tris;
    tris.reserve(2 * static_cast<std::size_t>(rows) * static_cast<std::size_t>(n));
    for (int k = 0; k < rows; ++k) {
      const Vector2d p0 = at(k);
      const Vector2d p1 = at(k + 1);
      for (int j = 0; j < n; ++j) {
        // Quad A (p0, j), B (p0, j+1), C (p1, j+1), D (p1, j). (D - A) runs along the
        // profile direction t, (B - A) along e_theta, and t x e_theta is the left normal
        // of t revolved, so A, D, B and B, D, C have it by the right-hand rule. A ring on
        // the axis (rho = 0) collapses its two corners into one: one triangle.
        const Vector3d va = vertex(p0, j), vb = vertex(p0, j + 1);
        const Vector3d vc = vertex(p1, j + 1), vd = vertex(p1, j);
        if (p0.x() > 0.0) tris.push_back({va, vd, vb});
        if (p1.x() > 0.0) tris.push_back({vb, vd, vc});
      }
    }
    out.push_back(std::move(tris));
  }
  return out;
}

std::vector<std::string> wall_part_names(const VesselParams& p) {
  // The same branches as wall_profile (vessel.cpp), one name per segment.
  std::vector<std::string> names;
  double z = 0.0;
  if (p.distributor == Distributor::kBowl) {
    names = {"base", "bowl"};
    z = p.h_d;
  } else {
    names = {"plate"};
  }
  if (p.h_0 > z) names.emplace_back("connection");
  names.emplace_back("cone");
  names.emplace_back("chamber");
  if (p.closed_top) names.emplace_back("top");
  return names;
}

std::vector<MeshPart> tessellate_vessel(const VesselParams& p, const TessellationOptions& o) {
  const Vessel v = build_wurster_vessel(p);
  std::vector<MeshPart> parts;
  const auto names = wall_part_names(p);
  for (const auto& surface : v.surfaces()) {
    const auto* profile = dynamic_cast<const RevolvedProfile*>(surface.get());
    if (profile == nullptr) {
      throw GeometryError("tessellation: wall '" + surface->name() + "' is no revolved profile");
    }
    auto segments = tessellate_segments(*profile, o);
    if (surface->name() == "vessel_wall") {
      if (segments.size() != names.size()) {
        throw GeometryError("tessellation: vessel_wall has " + std::to_string(segments.size()) +
                            " segments but " + std::to_string(names.size()) + " part names");
      }
      for (std::size_t i = 0; i < segments.size(); ++i) {
        parts.push_back({names[i], std::move(segments[i])});
      }
    } else {
      MeshPart whole{surface->name(), {}};
      for (auto& seg : segments) {
        whole.triangles.insert(whole.triangles.end(), seg.begin(), seg.end());
      }
      parts.push_back(std::move(whole));
    }
  }
  return parts;
}

}  // namespace wurster::geometry
