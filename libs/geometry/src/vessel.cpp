// The Wurster vessels of docs/cases.md, Geometry; the interpretation of the bowl
// distributor is stated in vessel.hpp and README.md.
#include "wurster/geometry/vessel.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "wurster/geometry/mesh.hpp"

namespace wurster::geometry {

using Eigen::Vector2d;
using Eigen::Vector3d;

Strea1Params::Strea1Params() {
  d_e = 0.250;
  d_t = 0.050;
  d_c = 0.114;
  d_b = 0.052;
  d_i = 0.012;
  d_n = 0.005;
  h_e = 0.160;
  h_c = 0.220;
  h_t = 0.150;  // base case (100 and 200 in runs 6 and 7)
  h_0 = 0.020;
  h_d = 0.017;
  h_p = 0.015;  // base case (10 and 20 in runs 1 and 3)
  distributor = Distributor::kBowl;
}

LabCcParams::LabCcParams() {
  d_e = 0.250;
  d_t = 0.050;
  d_c = 0.100;
  d_b = 0.0;  // no bowl
  d_i = 0.016;
  d_n = 0.005;  // assumed: the source has a real two-fluid nozzle, no orifice size
  h_e = 0.730;
  h_c = 0.330;
  h_t = 0.060;
  h_0 = 0.0;
  h_d = 0.0;
  h_p = 0.020;
  distributor = Distributor::kFlat;
}

namespace {

[[noreturn]] void bad(const std::string& what) { throw GeometryError("geometry: vessel: " + what); }

std::string mm(double v) {
  std::ostringstream os;
  os << v * 1e3 << " mm";
  return os.str();
}

}  // namespace

double vessel_height(const VesselParams& p) { return p.h_0 + p.h_c + p.h_e; }

std::vector<Vector2d> wall_profile(const VesselParams& p) {
  std::vector<Vector2d> pts;
  pts.emplace_back(0.0, 0.0);
  if (p.distributor == Distributor::kBowl) {
    pts.emplace_back(0.5 * p.d_b, 0.0);
    pts.emplace_back(0.5 * p.d_c, p.h_d);
  } else {
    pts.emplace_back(0.5 * p.d_c, 0.0);
  }
  if (p.h_0 > pts.back().y()) pts.emplace_back(0.5 * p.d_c, p.h_0);
  pts.emplace_back(0.5 * p.d_e, p.h_0 + p.h_c);
  pts.emplace_back(0.5 * p.d_e, vessel_height(p));
  if (p.closed_top) pts.emplace_back(0.0, vessel_height(p));
  return pts;
}

namespace {

// Radius of the wall profile `pts` (as wall_profile builds it) at height z in [0, top].
double radius_on_profile(const std::vector<Vector2d>& pts, bool closed_top, double z) {
  // Points 1 .. last have non-decreasing z; interpolate in the first segment that spans z
  // (at a junction both segments give the same radius).
  const std::size_t last = closed_top ? pts.size() - 2 : pts.size() - 1;
  z = std::clamp(z, 0.0, pts[last].y());
  for (std::size_t i = 1; i < last; ++i) {
    const Vector2d& a = pts[i];
    const Vector2d& b = pts[i + 1];
    if (z >= a.y() && z <= b.y()) {
      if (b.y() == a.y()) return std::max(a.x(), b.x());
      return a.x() + (z - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
    }
  }
  return pts[last].x();
}

}  // namespace

double wall_radius(const VesselParams& p, double z) {
  return radius_on_profile(wall_profile(p), p.closed_top, z);
}

void validate(const VesselParams& p) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) bad(std::string(name) + " = " + mm(v) + " must be > 0");
  };
  positive(p.d_e, "D_e");
  positive(p.d_t, "D_t");
  positive(p.d_c, "D_c");
  positive(p.h_e, "H_e");
  positive(p.h_c, "H_c");
  positive(p.h_t, "H_t");
  positive(p.h_p, "H_p");
  positive(p.tube_wall, "tube wall thickness");
  if (!(p.h_0 >= 0.0)) bad("H_0 = " + mm(p.h_0) + " must be >= 0");
  if (!(p.d_i >= 0.0)) bad("D_i = " + mm(p.d_i) + " must be >= 0");
  if (!(p.d_n >= 0.0 && p.d_n <= p.d_i)) {
    bad("nozzle D_n = " + mm(p.d_n) + " must lie in the central hole D_i = " + mm(p.d_i));
  }
  if (p.distributor == Distributor::kBowl) {
    positive(p.d_b, "D_b");
    positive(p.h_d, "H_d");
    if (!(p.d_i < p.d_b)) bad("D_i = " + mm(p.d_i) + " must be < D_b = " + mm(p.d_b));
    if (!(p.d_b < p.d_c)) bad("bowl base D_b = " + mm(p.d_b) + " must be < D_c = " + mm(p.d_c));
    if (!(p.h_d <= p.h_0)) {
      bad("bowl height H_d = " + mm(p.h_d) + " must not exceed H_0 = " + mm(p.h_0) +
          " (both measured from the base; the cone starts at H_0)");
    }
  } else if (!(p.d_i < p.d_c)) {
    bad("D_i = " + mm(p.d_i) + " must be < D_c = " + mm(p.d_c));
  }
  if (!(p.tube_wall < 0.5 * p.d_t)) {
    bad("tube wall " + mm(p.tube_wall) + " must be thinner than D_t/2 = " + mm(0.5 * p.d_t));
  }
  const double top = vessel_height(p);
  if (!(p.h_p + p.h_t < top)) {
    bad("tube top H_p + H_t = " + mm(p.h_p + p.h_t) + " must be below the vessel top " + mm(top));
  }
  // The tube must stand free of the outer wall over its whole length; the wall radius
  // is piecewise linear, so its minimum over the tube is at an end or a profile point.
  std::vector<double> zs{p.h_p, p.h_p + p.h_t};
  for (const auto& q : wall_profile(p)) {
    if (q.y() > p.h_p && q.y() < p.h_p + p.h_t) zs.push_back(q.y());
  }
  for (double z : zs) {
    if (!(0.5 * p.d_t < wall_radius(p, z))) {
      bad("tube (D_t = " + mm(p.d_t) + ") touches the outer wall at z = " + mm(z) +
          " (wall diameter " + mm(2.0 * wall_radius(p, z)) + ")");
    }
  }
}

Vessel build_wurster_vessel(const VesselParams& p) {
  validate(p);
  Vessel v;
  v.add(std::make_unique<RevolvedProfile>("vessel_wall", Eigen::Isometry3d::Identity(),
                                          wall_profile(p)));
  const double ro = 0.5 * p.d_t;
  const double ri = ro - p.tube_wall;
  v.add(std::make_unique<Tube>("wurster_tube", Vector3d(0.0, 0.0, p.h_p), Vector3d::UnitZ(), ri,
                               p.tube_wall, p.h_t));
  const double top = vessel_height(p);
  const double rmax = std::max({0.5 * p.d_e, 0.5 * p.d_c, 0.5 * p.d_b});
  v.lower = Vector3d(-rmax, -rmax, 0.0);
  v.upper = Vector3d(rmax, rmax, top);
  const double h_lo = p.h_p;
  const double h_hi = p.h_p + p.h_t;
  // The region test keeps its own copy of the profile (no allocation per query).
  v.set_region(
      [pts = wall_profile(p), closed = p.closed_top, ri, ro, h_lo, h_hi, top](const Vector3d& x) {
        const double rho = std::hypot(x.x(), x.y());
        const double z = x.z();
        if (!(z > 0.0 && z < top)) return false;
        if (!(rho < radius_on_profile(pts, closed, z))) return false;
        const bool in_wall = rho >= ri && rho <= ro && z >= h_lo && z <= h_hi;
        return !in_wall;
      });
  WursterRegions r;
  r.tube_radius = ro;
  r.tube_bottom = p.h_p;
  r.tube_top = p.h_p + p.h_t;
  r.spray = p.spray_cone;
  v.set_regions(r);
  return v;
}

Vessel build_strea1(const Strea1Params& p) { return build_wurster_vessel(p); }

Vessel build_lab_cc(const LabCcParams& p) { return build_wurster_vessel(p); }

Vessel build_stl_vessel(const std::string& path, double scale) {
  auto mesh = TriangleMesh::from_stl("stl_wall", path, scale);
  const TriangleMesh* m = mesh.get();
  Vessel v;
  v.lower = mesh->box_lower();
  v.upper = mesh->box_upper();
  if (m->closed()) {
    // The Vessel owns the mesh, and the region test only outlives it inside the Vessel.
    v.set_region([m](const Vector3d& x) { return m->encloses(x); });
  }
  v.add(std::move(mesh));
  return v;
}

}  // namespace wurster::geometry
