// Meshes of the analytic walls (tessellate.hpp): vertices on the surfaces, the mesh within
// the chordal tolerance of them and covering them, watertight and consistently oriented
// where the surface is closed, normals into the gas side, and read back from STL.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>

#include "wurster/geometry/mesh.hpp"
#include "wurster/geometry/tessellate.hpp"
#include "wurster/geometry/vessel.hpp"

namespace wg = wurster::geometry;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

Vector3d centroid(const wg::Triangle& t) { return (t[0] + t[1] + t[2]) / 3.0; }

Vector3d unit_normal(const wg::Triangle& t) {
  return (t[1] - t[0]).cross(t[2] - t[0]).normalized();
}

std::vector<wg::Triangle> all_triangles(const std::vector<wg::MeshPart>& parts) {
  std::vector<wg::Triangle> t;
  for (const auto& p : parts) t.insert(t.end(), p.triangles.begin(), p.triangles.end());
  return t;
}

// Each directed edge (by exact vertex coordinates) of a closed, consistently oriented
// mesh appears once and its reverse once: returns the number of edges that break this.
int orientation_defects(const std::vector<wg::Triangle>& tris) {
  using Key = std::array<double, 3>;
  auto key = [](const Vector3d& v) { return Key{v.x(), v.y(), v.z()}; };
  std::map<std::pair<Key, Key>, int> directed;
  for (const auto& t : tris) {
    for (int e = 0; e < 3; ++e) ++directed[{key(t[e]), key(t[(e + 1) % 3])}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto rev = directed.find({edge.second, edge.first});
    if (count != 1 || rev == directed.end() || rev->second != 1) ++bad;
  }
  return bad;
}

double surface_distance(const wg::Vessel& v, const Vector3d& x) {
  double d = 1e300;
  for (const auto& s : v.surfaces()) {
    if (auto c = s->nearest(x, 1.0)) d = std::min(d, c->distance);
  }
  return d;
}

std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             (std::string("wurster_tessellate_") + info->test_suite_name() + "_" + info->name());
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST(Tessellate, SectorCountIsTheSmallestWithinTheTolerance) {
  const double r = 0.125, tol = 1e-5;
  const int n = wg::angular_sectors(r, {tol, 0.0});
  EXPECT_LE(r * (1.0 - std::cos(std::numbers::pi / n)), tol);
  EXPECT_GT(r * (1.0 - std::cos(std::numbers::pi / (n - 1))), tol);
  // A max edge of 1 mm needs 2 pi r / 1 mm = 785.4 -> 786 sectors.
  EXPECT_EQ(wg::angular_sectors(r, {tol, 1e-3}), 786);
  EXPECT_THROW((void)wg::angular_sectors(r, {0.0, 0.0}), wg::GeometryError);
  EXPECT_THROW((void)wg::angular_sectors(r, {1e-5, -1.0}), wg::GeometryError);
  try {
    (void)wg::angular_sectors(r, {-2e-5, 0.0});
    FAIL() << "no error";
  } catch (const wg::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("chordal tolerance = -2e-05"), std::string::npos)
        << e.what();
  }
}

TEST(Tessellate, Strea1PartsNamedAsTheProfile) {
  const wg::Strea1Params p;
  const auto parts = wg::tessellate_vessel(p, {});
  std::vector<std::string> names;
  names.reserve(parts.size());
  for (const auto& part : parts) names.push_back(part.name);
  EXPECT_EQ(names, (std::vector<std::string>{"base", "bowl", "connection", "cone", "chamber", "top",
                                             "wurster_tube"}));
  EXPECT_EQ(wg::wall_part_names(p).size(), wg::wall_profile(p).size() - 1);
  wg::LabCcParams l;
  EXPECT_EQ(wg::wall_part_names(l), (std::vector<std::string>{"plate", "cone", "chamber", "top"}));
  l.closed_top = false;
  l.h_0 = 0.01;
  EXPECT_EQ(wg::wall_part_names(l),
            (std::vector<std::string>{"plate", "connection", "cone", "chamber"}));
  EXPECT_EQ(wg::tessellate_vessel(l, {}).size(), 5u);
}

TEST(Tessellate, Strea1VerticesOnTheSurfaceMeshWithinTolerance) {
  const wg::Strea1Params p;
  const wg::Vessel v = wg::build_strea1(p);
  const double tol = 2e-5;
  for (double max_edge : {0.0, 4e-3}) {
    const auto tris = all_triangles(wg::tessellate_vessel(p, {tol, max_edge}));
    double worst_vertex = 0.0, worst_centroid = 0.0;
    for (const auto& t : tris) {
      for (const auto& x : t) worst_vertex = std::max(worst_vertex, surface_distance(v, x));
      worst_centroid = std::max(worst_centroid, surface_distance(v, centroid(t)));
    }
    // Vertices are (rho cos, rho sin, z) of profile points: on the surface up to the
    // rounding of cos/sin and of the row interpolation (~1e-17 m at 0.1 m); 1e-12 m would
    // catch any misplaced vertex (the smallest feature is the 1 mm tube wall).
    EXPECT_LT(worst_vertex, 1e-12) << "max_edge " << max_edge;
    // A flat triangle between vertices on a surface of revolution leaves it by at most the
    // sagitta of its sector, which angular_sectors keeps below tol.
    EXPECT_LE(worst_centroid, tol) << "max_edge " << max_edge;
    // And the bound is not loose by orders of magnitude: centroids of the chamber's
    // sectors sit 2/3 of the way in, at ~2/3 of the sagitta.
    EXPECT_GT(worst_centroid, 0.3 * tol) << "max_edge " << max_edge;
  }
}

TEST(Tessellate, Strea1MeshCoversTheSurface) {
  // Random points of the analytic walls are within the tolerance of the mesh: it has no
  // hole and leaves out no part.
  const wg::Strea1Params p;
  const double tol = 2e-5;
  const wg::Vessel v = wg::build_strea1(p);
  const wg::TriangleMesh mesh("all", all_triangles(wg::tessellate_vessel(p, {tol, 5e-3})));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& s : v.surfaces()) {
    const auto& prof = dynamic_cast<const wg::RevolvedProfile&>(*s);
    const auto& pts = prof.points();
    for (std::size_t seg = 0; seg < prof.segment_count(); ++seg) {
      const Vector2d a = pts[seg], b = pts[(seg + 1) % pts.size()];
      for (int k = 0; k < 200; ++k) {
        const Vector2d q = a + (b - a) * u(rng);
        const double th = 2.0 * std::numbers::pi * u(rng);
        const Vector3d x =
            prof.pose() * Vector3d(q.x() * std::cos(th), q.x() * std::sin(th), q.y());
        const auto c = mesh.nearest(x, 1.0);
        ASSERT_TRUE(c.has_value());
        // The analytic surface is at most the sagitta (<= tol) from the mesh.
        EXPECT_LE(c->distance, tol) << s->name() << " segment " << seg << " at " << x.transpose();
      }
    }
  }
}

TEST(Tessellate, ClosedWhereTheSurfaceIsAndOriented) {
  const wg::Strea1Params p;
  const auto parts = wg::tessellate_vessel(p, {1e-5, 3e-3});
  std::vector<wg::Triangle> wall;
  for (const auto& part : parts) {
    const wg::TriangleMesh m(part.name, part.triangles);
    EXPECT_EQ(m.dropped_degenerate(), 0u) << part.name;
    if (part.name == "wurster_tube") {
      // The tube is a closed solid by itself.
      EXPECT_TRUE(m.closed());
      EXPECT_EQ(orientation_defects(part.triangles), 0);
    } else {
      // A single band is open; the outer wall's parts together close it (base and top
      // meet the axis), which needs their rims to share vertices exactly.
      EXPECT_FALSE(m.closed()) << part.name;
      wall.insert(wall.end(), part.triangles.begin(), part.triangles.end());
    }
  }
  const wg::TriangleMesh whole("vessel_wall", wall);
  EXPECT_TRUE(whole.closed());
  EXPECT_EQ(orientation_defects(wall), 0);
  // Open top: no longer closed.
  wg::Strea1Params open = p;
  open.closed_top = false;
  std::vector<wg::Triangle> open_wall;
  for (const auto& part : wg::tessellate_vessel(open, {1e-5, 0.0})) {
    if (part.name != "wurster_tube") {
      open_wall.insert(open_wall.end(), part.triangles.begin(), part.triangles.end());
    }
  }
  EXPECT_FALSE(wg::TriangleMesh("open", open_wall).closed());
}

TEST(Tessellate, NormalsPointIntoTheGas) {
  for (const bool lab : {false, true}) {
    const wg::VesselParams p =
        lab ? static_cast<wg::VesselParams>(wg::LabCcParams()) : wg::Strea1Params();
    const wg::Vessel v = wg::build_wurster_vessel(p);
    for (const auto& part : wg::tessellate_vessel(p, {1e-5, 4e-3})) {
      int wrong = 0;
      for (const auto& t : part.triangles) {
        // 0.1 mm off the centroid: beyond its chordal offset (<= 1e-5 m) and well inside
        // the thinnest feature (the 1 mm tube wall).
        const Vector3d c = centroid(t), n = unit_normal(t);
        if (!v.contains(c + 1e-4 * n) || v.contains(c - 1e-4 * n)) ++wrong;
      }
      EXPECT_EQ(wrong, 0) << (lab ? "LAB CC " : "STREA-1 ") << part.name << " of "
                          << part.triangles.size();
    }
  }
}

TEST(Tessellate, StlRoundTripBinaryAndAscii) {
  const auto parts = wg::tessellate_vessel(wg::Strea1Params(), {2e-5, 0.0});
  const auto dir = temp_dir();
  for (const auto& part : parts) {
    const auto bin = (dir / (part.name + ".bin.stl")).string();
    const auto txt = (dir / (part.name + ".stl")).string();
    wg::write_stl_binary(bin, part.triangles);
    wg::write_stl_ascii(txt, part.triangles, part.name);
    const auto b = wg::read_stl(bin);
    const auto a = wg::read_stl(txt);
    ASSERT_EQ(b.size(), part.triangles.size());
    ASSERT_EQ(a.size(), part.triangles.size());
    double err_b = 0.0, err_a = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        err_b = std::max(err_b, (b[i][k] - part.triangles[i][k]).norm());
        err_a = std::max(err_a, (a[i][k] - part.triangles[i][k]).norm());
      }
    }
    // ASCII is written with 17 digits: exact. Binary is float32: half an ulp of 0.4 m is
    // 1.5e-8 m per coordinate.
    EXPECT_EQ(err_a, 0.0) << part.name;
    EXPECT_LT(err_b, 3e-8) << part.name;
    // Read back as a wall, the tube is still closed (float32 keeps shared vertices equal).
    if (part.name == "wurster_tube") {
      EXPECT_TRUE(wg::TriangleMesh::from_stl("t", bin)->closed());
    }
  }
}
