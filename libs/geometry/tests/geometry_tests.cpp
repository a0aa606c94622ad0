// Geometry kernel tests: closest points of every primitive against hand-computed values,
// segment crossings, moving walls, STL reading (binary, ASCII, malformed), mesh contacts
// with the dedup rule, and the STREA-1 / LAB CC vessels.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>

#include "wurster/geometry/mesh.hpp"
#include "wurster/geometry/primitives.hpp"
#include "wurster/geometry/vessel.hpp"

namespace wg = wurster::geometry;
using Eigen::Vector3d;
using wg::Feature;

namespace {

// Hand-computed values are exact up to a few roundings of O(1) (or O(0.1 m)) numbers:
// 1e-12 is ~10^4 ulps, loose enough for sqrt/trig chains, tight enough to catch any
// wrong formula (errors would be >= 1e-6).
constexpr double kTol = 1e-12;

void expect_vec(const Vector3d& got, const Vector3d& want, double tol = kTol) {
  EXPECT_LE((got - want).norm(), tol) << "got " << got.transpose() << ", want " << want.transpose();
}

std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             (std::string("wurster_geometry_") + info->test_suite_name() + "_" + info->name());
  std::filesystem::create_directories(dir);
  return dir;
}

// Unit cube [0,1]^3 as 12 triangles (two per face, diagonal from corner to corner).
std::vector<wg::Triangle> cube() {
  const Vector3d c[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                         {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::vector<wg::Triangle> t;
  for (const auto& q : quads) {
    t.push_back({c[q[0]], c[q[1]], c[q[2]]});
    t.push_back({c[q[0]], c[q[2]], c[q[3]]});
  }
  return t;
}

std::vector<wg::Triangle> tetrahedron() {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(0, 0, 1);
  return {{a, c, b}, {a, b, d}, {a, d, c}, {b, c, d}};
}

void write_text(const std::filesystem::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The message of the GeometryError thrown by f (fails the test if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const wg::GeometryError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no GeometryError thrown";
  return {};
}

}  // namespace

// ------------------------------------------------------------------ plane

TEST(Plane, ClosestPointNormalAndRange) {
  const wg::Plane p("floor", Vector3d(0, 0, 0.1), Vector3d(0, 0, 2));
  auto c = p.nearest(Vector3d(0.3, -0.2, 0.25), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.3, -0.2, 0.1));
  expect_vec(c->normal, Vector3d(0, 0, 1));
  EXPECT_NEAR(c->distance, 0.15, kTol);
  // Below: the normal points down, towards the query (two-sided).
  c = p.nearest(Vector3d(0, 0, 0.05), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->normal, Vector3d(0, 0, -1));
  EXPECT_NEAR(c->distance, 0.05, kTol);
  EXPECT_FALSE(p.nearest(Vector3d(0, 0, 0.5), 0.3));
  EXPECT_TRUE(p.crosses(Vector3d(0, 0, 0), Vector3d(1, 1, 1)));
  EXPECT_FALSE(p.crosses(Vector3d(0, 0, 0.2), Vector3d(1, 1, 1)));
  EXPECT_TRUE(p.crosses(Vector3d(0, 0, 0.1), Vector3d(1, 1, 1)));  // touching counts
}

TEST(Plane, TiltedPlane) {
  const wg::Plane p("tilted", Vector3d(0, 0, 0), Vector3d(1, 1, 0));
  auto c = p.nearest(Vector3d(1, 0, 5), 10.0);
  ASSERT_TRUE(c);
  // Distance of (1,0,5) to x + y = 0 is 1/sqrt(2); the foot is (0.5, -0.5, 5).
  EXPECT_NEAR(c->distance, std::sqrt(0.5), kTol);
  expect_vec(c->point, Vector3d(0.5, -0.5, 5));
  expect_vec(c->normal, Vector3d(1, 1, 0).normalized());
}

// ------------------------------------------------------------------ annulus

TEST(Annulus, FaceHoleEdgeAndOuterEdge) {
  const wg::Annulus a("ring", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.006, 0.026);
  // Over the ring: straight down.
  auto c = a.nearest(Vector3d(0.01, 0, 0.002), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.01, 0, 0));
  EXPECT_EQ(c->feature, Feature::kFace);
  // Over the hole, at r = 0.003, h = 0.004: closest is the inner edge (0, 0.006, 0),
  // distance sqrt(0.003^2 + 0.004^2) = 0.005.
  c = a.nearest(Vector3d(0, 0.003, 0.004), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0, 0.006, 0));
  EXPECT_NEAR(c->distance, 0.005, kTol);
  expect_vec(c->normal, Vector3d(0, -0.6, 0.8));
  EXPECT_EQ(c->feature, Feature::kEdge);
  // Outside the outer edge, below the plane: r = 0.029, h = -0.004.
  c = a.nearest(Vector3d(-0.029, 0, -0.004), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(-0.026, 0, 0));
  EXPECT_NEAR(c->distance, 0.005, kTol);
  expect_vec(c->normal, Vector3d(-0.6, 0, -0.8));
}

TEST(Annulus, Crosses) {
  const wg::Annulus a("ring", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.006, 0.026);
  EXPECT_TRUE(a.crosses(Vector3d(0.01, 0, -1), Vector3d(0.01, 0, 1)));
  EXPECT_FALSE(a.crosses(Vector3d(0.001, 0, -1), Vector3d(0.001, 0, 1)));  // through the hole
  EXPECT_FALSE(a.crosses(Vector3d(0.03, 0, -1), Vector3d(0.03, 0, 1)));    // outside
  EXPECT_FALSE(a.crosses(Vector3d(0.01, 0, 0.1), Vector3d(0.01, 0, 1)));   // above
  // In the plane, from the hole across the ring.
  EXPECT_TRUE(a.crosses(Vector3d(0, 0, 0), Vector3d(0.02, 0, 0)));
  EXPECT_FALSE(a.crosses(Vector3d(-0.002, 0.001, 0), Vector3d(0.002, 0.001, 0)));
}

TEST(Annulus, DiskCentre) {
  const wg::Annulus d("disk", Vector3d(0, 0, 1), Vector3d(0, 0, 1), 0.0, 0.5);
  auto c = d.nearest(Vector3d(0, 0, 1.25), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0, 0, 1));
  expect_vec(c->normal, Vector3d(0, 0, 1));
  EXPECT_NEAR(c->distance, 0.25, kTol);
}

// ------------------------------------------------------------------ cylinder

TEST(Cylinder, InsideAndOutsideFaces) {
  const wg::Cylinder cyl("wall", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.05, 0.2);
  // Inside at r = 0.03 (azimuth 90 deg): the wall is 0.02 away, normal towards the axis.
  auto c = cyl.nearest(Vector3d(0, 0.03, 0.1), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0, 0.05, 0.1));
  expect_vec(c->normal, Vector3d(0, -1, 0));
  EXPECT_NEAR(c->distance, 0.02, kTol);
  // Outside at r = 0.08 (azimuth 45 deg): 0.03 away, normal outward.
  const double s = std::sqrt(0.5);
  c = cyl.nearest(Vector3d(0.08 * s, 0.08 * s, 0.05), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.05 * s, 0.05 * s, 0.05));
  expect_vec(c->normal, Vector3d(s, s, 0));
  EXPECT_NEAR(c->distance, 0.03, kTol);
  // Above the open top, inside: the rim circle at z = 0.2.
  c = cyl.nearest(Vector3d(0.02, 0, 0.24), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.05, 0, 0.2));
  EXPECT_NEAR(c->distance, 0.05, kTol);  // (0.03, 0.04) -> 0.05
  EXPECT_EQ(c->feature, Feature::kEdge);
  EXPECT_FALSE(cyl.nearest(Vector3d(0, 0.03, 0.1), 0.019));
}

TEST(Cylinder, CapsAndConcaveCorner) {
  const wg::Cylinder cyl("can", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.05, 0.2, true, true);
  // Near the floor, away from the wall: the bottom cap.
  auto c = cyl.nearest(Vector3d(0.01, 0, 0.004), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.01, 0, 0));
  EXPECT_NEAR(c->distance, 0.004, kTol);
  // In the inside corner a sphere of radius 0.003 touches the floor and the wall: two
  // contacts, each a face contact.
  std::vector<wg::SurfaceContact> out;
  EXPECT_EQ(cyl.contacts(Vector3d(0.048, 0, 0.002), 0.003, out), 2U);
  ASSERT_EQ(out.size(), 2U);
  for (const auto& k : out) EXPECT_EQ(k.feature, Feature::kFace);
  // Outside the bottom corner: only the rim circle, once (it ends two segments).
  out.clear();
  EXPECT_EQ(cyl.contacts(Vector3d(0.053, 0, -0.004), 0.01, out), 1U);
  ASSERT_EQ(out.size(), 1U);
  expect_vec(out[0].point, Vector3d(0.05, 0, 0));
  EXPECT_NEAR(out[0].distance, 0.005, kTol);
  EXPECT_EQ(out[0].feature, Feature::kEdge);
}

TEST(Cylinder, Crosses) {
  const wg::Cylinder cyl("wall", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.05, 0.2);
  EXPECT_TRUE(cyl.crosses(Vector3d(0, 0, 0.1), Vector3d(0.1, 0, 0.1)));
  EXPECT_FALSE(cyl.crosses(Vector3d(0, 0, 0.1), Vector3d(0.04, 0, 0.1)));
  EXPECT_FALSE(cyl.crosses(Vector3d(0.01, 0, -0.1), Vector3d(0.01, 0, 0.3)));  // axial, inside
  EXPECT_FALSE(cyl.crosses(Vector3d(0, 0, 0.3), Vector3d(0.1, 0, 0.3)));       // above the top
  // A chord through the cylinder, both ends outside: crosses twice.
  EXPECT_TRUE(cyl.crosses(Vector3d(-0.1, 0.01, 0.1), Vector3d(0.1, 0.01, 0.1)));
  const wg::Cylinder can("can", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.05, 0.2, true, false);
  EXPECT_TRUE(can.crosses(Vector3d(0.01, 0, -0.1), Vector3d(0.01, 0, 0.1)));  // through the floor
}

TEST(Cylinder, TiltedAxis) {
  // Axis along x: a query at (0.1, 0, 0.08) is 0.03 outside the r = 0.05 wall, along +z.
  const wg::Cylinder cyl("wall", Vector3d(0, 0, 0), Vector3d(1, 0, 0), 0.05, 0.2);
  auto c = cyl.nearest(Vector3d(0.1, 0, 0.08), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.1, 0, 0.05));
  expect_vec(c->normal, Vector3d(0, 0, 1));
}

// ------------------------------------------------------------------ cone

TEST(ConeFrustum, SlantFromOutsideAndInside) {
  // r = 1 at z = 0 to r = 2 at z = 1: the slant runs along (1, 1)/sqrt(2) in (rho, z).
  const wg::ConeFrustum cone("cone", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 1.0, 2.0, 1.0);
  // Outside at rho = 2, z = 0 (azimuth 90 deg): foot at t = 0.5 -> (1.5, 0.5), distance
  // |(0.5, -0.5)| = sqrt(0.5), normal (1, -1)/sqrt(2) in (rho, z).
  const double s = std::sqrt(0.5);
  auto c = cone.nearest(Vector3d(0, 2, 0), 10.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0, 1.5, 0.5));
  EXPECT_NEAR(c->distance, s, kTol);
  expect_vec(c->normal, Vector3d(0, s, -s));
  // Inside at rho = 1, z = 1: the same foot, normal (-1, 1)/sqrt(2).
  c = cone.nearest(Vector3d(-1, 0, 1), 10.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(-1.5, 0, 0.5));
  EXPECT_NEAR(c->distance, s, kTol);
  expect_vec(c->normal, Vector3d(s, 0, s));
  // Below the base rim (rho = 0.5, z = -1): the rim at rho = 1, z = 0.
  c = cone.nearest(Vector3d(0.5, 0, -1), 10.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(1, 0, 0));
  EXPECT_NEAR(c->distance, std::sqrt(1.25), kTol);
}

TEST(ConeFrustum, Crosses) {
  const wg::ConeFrustum cone("cone", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 1.0, 2.0, 1.0);
  EXPECT_TRUE(cone.crosses(Vector3d(0, 0, 0.5), Vector3d(3, 0, 0.5)));  // out through rho = 1.5
  EXPECT_FALSE(cone.crosses(Vector3d(0, 0, 0.5), Vector3d(1.4, 0, 0.5)));
  EXPECT_TRUE(cone.crosses(Vector3d(1.2, 0, -1), Vector3d(1.2, 0, 2)));  // vertical, at z = 0.2
  EXPECT_FALSE(cone.crosses(Vector3d(0.5, 0, -1), Vector3d(0.5, 0, 2)));
  // A full cone (apex at the origin, opening upwards) is not hit by a segment through its
  // mirror image below the apex.
  const wg::ConeFrustum full("full", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.0, 1.0, 1.0);
  EXPECT_FALSE(full.crosses(Vector3d(-1, 0, -0.5), Vector3d(1, 0, -0.5)));
  EXPECT_TRUE(full.crosses(Vector3d(-1, 0, 0.5), Vector3d(1, 0, 0.5)));
}

// ------------------------------------------------------------------ tube

class TubeTest : public ::testing::Test {
 protected:
  // The STREA-1 tube: 50 mm outside, 1 mm wall, 150 mm long, lower edge at 15 mm.
  wg::Tube tube_{"wurster_tube", Vector3d(0, 0, 0.015), Vector3d(0, 0, 1), 0.024, 0.001, 0.150};
};

TEST_F(TubeTest, InnerAndOuterFaces) {
  auto c = tube_.nearest(Vector3d(0.020, 0, 0.1), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.024, 0, 0.1));
  expect_vec(c->normal, Vector3d(-1, 0, 0));
  EXPECT_NEAR(c->distance, 0.004, kTol);
  EXPECT_FALSE(c->inside_solid);
  c = tube_.nearest(Vector3d(0, -0.030, 0.1), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0, -0.025, 0.1));
  expect_vec(c->normal, Vector3d(0, -1, 0));
  EXPECT_NEAR(c->distance, 0.005, kTol);
}

TEST_F(TubeTest, RimsAndCorners) {
  // Under the lower rim (in the partition gap): straight up to the rim face.
  auto c = tube_.nearest(Vector3d(0.0245, 0, 0.010), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.0245, 0, 0.015));
  expect_vec(c->normal, Vector3d(0, 0, -1));
  EXPECT_NEAR(c->distance, 0.005, kTol);
  EXPECT_EQ(c->feature, Feature::kFace);
  // Above the top rim.
  c = tube_.nearest(Vector3d(0.0242, 0, 0.167), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.0242, 0, 0.165));
  expect_vec(c->normal, Vector3d(0, 0, 1));
  // Off the outer lower corner (rho 0.028, z 0.011): the corner circle (0.025, 0.015),
  // distance |(0.003, -0.004)| = 0.005; one contact although two faces end there.
  std::vector<wg::SurfaceContact> out;
  EXPECT_EQ(tube_.contacts(Vector3d(0.028, 0, 0.011), 0.006, out), 1U);
  ASSERT_EQ(out.size(), 1U);
  expect_vec(out[0].point, Vector3d(0.025, 0, 0.015));
  EXPECT_NEAR(out[0].distance, 0.005, kTol);
  expect_vec(out[0].normal, Vector3d(0.6, 0, -0.8));
  EXPECT_EQ(out[0].feature, Feature::kEdge);
  // Off the inner upper corner.
  c = tube_.nearest(Vector3d(0.021, 0, 0.169), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.024, 0, 0.165));
  EXPECT_NEAR(c->distance, 0.005, kTol);
}

TEST_F(TubeTest, InsideTheWall) {
  // 0.2 mm inside the outer face: pushed out through it, flagged inside_solid.
  auto c = tube_.nearest(Vector3d(0.0248, 0, 0.1), 1e-6);
  ASSERT_TRUE(c);  // reported whatever max_distance: the centre is in the solid
  EXPECT_TRUE(c->inside_solid);
  expect_vec(c->point, Vector3d(0.025, 0, 0.1));
  EXPECT_NEAR(c->distance, 0.0002, kTol);
  expect_vec(c->normal, Vector3d(1, 0, 0));
}

TEST_F(TubeTest, Crosses) {
  EXPECT_TRUE(tube_.crosses(Vector3d(0, 0, 0.1), Vector3d(0.03, 0, 0.1)));
  EXPECT_FALSE(tube_.crosses(Vector3d(0, 0, 0.010), Vector3d(0.03, 0, 0.010)));    // in the gap
  EXPECT_FALSE(tube_.crosses(Vector3d(0.01, 0, 0.0), Vector3d(0.01, 0, 0.3)));     // up the inside
  EXPECT_TRUE(tube_.crosses(Vector3d(0.0245, 0, 0.0), Vector3d(0.0245, 0, 0.1)));  // into the rim
}

// ------------------------------------------------------------------ motion

TEST(Motion, TranslatingPlane) {
  wg::Plane p("piston", Vector3d(0, 0, 0), Vector3d(0, 0, 1));
  p.set_motion({Vector3d(0, 0, 0.2), Vector3d::Zero(), Vector3d::Zero()});
  p.advance(0.5);
  auto c = p.nearest(Vector3d(0, 0, 0.3), 1.0);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->point.z(), 0.1, kTol);
  EXPECT_NEAR(c->distance, 0.2, kTol);
  expect_vec(c->velocity, Vector3d(0, 0, 0.2));
}

TEST(Motion, RotatingCylinderWallVelocity) {
  // A drum of radius 0.1 spinning at 2 rad/s about z: wall speed omega x r = 0.2 m/s.
  wg::Cylinder drum("drum", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.1, 0.1);
  drum.set_motion({Vector3d::Zero(), Vector3d(0, 0, 2), Vector3d::Zero()});
  auto c = drum.nearest(Vector3d(0.09, 0, 0.05), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->velocity, Vector3d(0, 0.2, 0));
  // Spinning about its own axis leaves the surface where it is.
  drum.advance(0.3);
  c = drum.nearest(Vector3d(0.09, 0, 0.05), 1.0);
  ASSERT_TRUE(c);
  expect_vec(c->point, Vector3d(0.1, 0, 0.05));
}

TEST(Motion, RotationIsExactAndSplitsIntoSteps) {
  // A disk spun about x by pi/2 turns its normal from +z to -y.
  wg::Annulus a("flap", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.0, 1.0);
  wg::Annulus b("flap", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.0, 1.0);
  const wg::Motion m{Vector3d::Zero(), Vector3d(std::numbers::pi, 0, 0), Vector3d::Zero()};
  a.set_motion(m);
  b.set_motion(m);
  a.advance(0.5);
  for (int i = 0; i < 1000; ++i) b.advance(0.0005);
  for (const auto* s : {&a, &b}) {
    auto c = s->nearest(Vector3d(0.2, -0.5, 0.1), 1.0);
    ASSERT_TRUE(c);
    // 1000 composed rotations: ~1000 roundings of O(1) numbers, hence 1e-11.
    EXPECT_NEAR(c->distance, 0.5, 1e-11);
    expect_vec(c->point, Vector3d(0.2, 0, 0.1), 1e-11);
  }
}

TEST(Motion, TranslationCarriesTheRotationAxis) {
  wg::Cylinder c("roller", Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.1, 1.0);
  c.set_motion({Vector3d(1, 0, 0), Vector3d(0, 0, 1), Vector3d(0, 0, 0)});
  c.advance(1.0);
  EXPECT_LE((c.motion().center - Vector3d(1, 0, 0)).norm(), kTol);
  auto k = c.nearest(Vector3d(1.0, 0.05, 0.5), 1.0);
  ASSERT_TRUE(k);
  expect_vec(k->point, Vector3d(1.0, 0.1, 0.5));
  // v + omega x (p - c) = (1, 0, 0) + (0, 0, 1) x (0, 0.1, 0.5) = (0.9, 0, 0).
  expect_vec(k->velocity, Vector3d(0.9, 0, 0));
}

// ------------------------------------------------------------------ STL

TEST(Stl, BinaryAndAsciiRoundTrip) {
  const auto dir = temp_dir();
  wg::write_stl_binary((dir / "cube.stl").string(), cube());
  wg::write_stl_ascii((dir / "tet.stl").string(), tetrahedron(), "tet");
  EXPECT_EQ(std::filesystem::file_size(dir / "cube.stl"), 84U + 50U * 12U);
  const auto tris = wg::read_stl((dir / "cube.stl").string());
  ASSERT_EQ(tris.size(), 12U);
  for (std::size_t i = 0; i < tris.size(); ++i) {
    for (int v = 0; v < 3; ++v)
      expect_vec(tris[i][static_cast<std::size_t>(v)], cube()[i][static_cast<std::size_t>(v)], 0.0);
  }
  const auto mesh = wg::TriangleMesh::from_stl("cube", (dir / "cube.stl").string());
  EXPECT_EQ(mesh->triangle_count(), 12U);
  EXPECT_EQ(mesh->vertex_count(), 8U);
  EXPECT_EQ(mesh->edge_count(), 18U);  // 12 cube edges + 6 face diagonals
  EXPECT_TRUE(mesh->closed());
  const auto tet = wg::TriangleMesh::from_stl("tet", (dir / "tet.stl").string());
  EXPECT_EQ(tet->triangle_count(), 4U);
  EXPECT_EQ(tet->vertex_count(), 4U);
  EXPECT_EQ(tet->edge_count(), 6U);
  EXPECT_TRUE(tet->closed());
  // Scale: a mesh in mm read as m.
  const auto mm = wg::read_stl((dir / "cube.stl").string(), 1e-3);
  // Coordinates 0 and 1 are exact in float32, and 1.0 * 1e-3 is exact in double.
  expect_vec(mm[2][1], cube()[2][1] * 1e-3, 0.0);
}

TEST(Stl, AsciiByHandWithUpperCaseAndBlankLines) {
  const auto dir = temp_dir();
  write_text(dir / "t.stl",
             "solid hand\n\n  FACET NORMAL 0 0 1\n    OUTER LOOP\n      VERTEX 0 0 0\n"
             "      vertex 1 0 0\n      vertex +0 1e0 0\n    endloop\n  endfacet\nendsolid hand\n");
  const auto t = wg::read_stl((dir / "t.stl").string());
  ASSERT_EQ(t.size(), 1U);
  expect_vec(t[0][2], Vector3d(0, 1, 0), 0.0);
}

TEST(Stl, MalformedAsciiNamesFileAndLine) {
  const auto dir = temp_dir();
  const std::string good_facet =
      "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 "
      "0\nendloop\nendfacet\n";
  struct Case {
    std::string text;
    std::string want;
  };
  const Case cases[] = {
      {"solid x\n" + good_facet + "facet normal 0 0 1\nouter loop\nvertx 0 0 0\n",
       ":11: ASCII STL: expected 'vertex x y z' or 'endloop', found 'vertx 0 0 0'"},
      {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0.5q 0\n",
       ":5: ASCII STL: vertex coordinate '0.5q' is not a number"},
      {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n",
       ":6: ASCII STL: facet started at line 2 has 2 vertices, a triangle needs 3"},
      {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n",
       ":4: ASCII STL: 'vertex' needs 3 coordinates, 2 given"},
      {"solid x\n" + good_facet,
       ":8: ASCII STL: unexpected end of file inside the solid started at line 1 (missing "
       "'endsolid')"},
      {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\n",
       ":4: ASCII STL: vertex coordinate 'nan' is not finite"},
      {"solid x\nendsolid x\n", ": ASCII STL: no facets"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const auto path = (dir / ("bad" + std::to_string(i++) + ".stl")).string();
    write_text(path, c.text);
    const std::string msg = error_of([&] { (void)wg::read_stl(path); });
    EXPECT_NE(msg.find(path + c.want), std::string::npos)
        << "message: " << msg << "\nwanted: " << c.want;
  }
}

TEST(Stl, MalformedBinaryNamesTriangleAndOffset) {
  const auto dir = temp_dir();
  const auto good = (dir / "cube.stl").string();
  wg::write_stl_binary(good, cube());
  const std::string bytes = read_bytes(good);
  // Truncated: the last triangle (11) starts at 84 + 50 * 11 = 634.
  const auto cut = (dir / "cut.stl").string();
  write_text(cut, bytes.substr(0, bytes.size() - 20));
  std::string msg = error_of([&] { (void)wg::read_stl(cut); });
  EXPECT_NE(
      msg.find(cut + ": binary STL: header (byte offset 80) declares 12 triangles = 684 bytes, "
                     "but the file has 664 bytes; triangle 11 at byte offset 634 is truncated"),
      std::string::npos)
      << msg;
  // A NaN in triangle 3 (offset 234), vertex 1, y: 234 + 12 + 12 + 4 = 262.
  std::string nan = bytes;
  const unsigned char qnan[4] = {0x00, 0x00, 0xC0, 0x7F};
  for (int k = 0; k < 4; ++k) nan[262 + static_cast<std::size_t>(k)] = static_cast<char>(qnan[k]);
  const auto nan_path = (dir / "nan.stl").string();
  write_text(nan_path, nan);
  msg = error_of([&] { (void)wg::read_stl(nan_path); });
  EXPECT_NE(msg.find(nan_path + ": binary STL: triangle 3 (byte offset 234): vertex 1 coordinate y "
                                "at byte offset 262 is not a finite number"),
            std::string::npos)
      << msg;
  const auto tiny = (dir / "tiny.stl").string();
  write_text(tiny, std::string(40, '\0'));
  msg = error_of([&] { (void)wg::read_stl(tiny); });
  EXPECT_NE(msg.find("40 bytes, less than the 84-byte header"), std::string::npos) << msg;
  // A binary file whose 80-byte header starts with "solid" is still read as binary.
  std::string solid_header = bytes;
  solid_header.replace(0, 6, "solid ");
  const auto sh = (dir / "solid_header.stl").string();
  write_text(sh, solid_header);
  EXPECT_EQ(wg::read_stl(sh).size(), 12U);
  msg = error_of([&] { (void)wg::read_stl((dir / "missing.stl").string()); });
  EXPECT_NE(msg.find("missing.stl: cannot open STL file"), std::string::npos) << msg;
}

// ------------------------------------------------------------------ mesh contacts

class CubeMesh : public ::testing::Test {
 protected:
  wg::TriangleMesh mesh_{"cube", cube()};
  std::vector<wg::SurfaceContact> out_;
};

TEST_F(CubeMesh, FaceContact) {
  EXPECT_EQ(mesh_.contacts(Vector3d(0.3, 0.6, 1.2), 0.3, out_), 1U);
  ASSERT_EQ(out_.size(), 1U);
  expect_vec(out_[0].point, Vector3d(0.3, 0.6, 1));
  expect_vec(out_[0].normal, Vector3d(0, 0, 1));
  EXPECT_NEAR(out_[0].distance, 0.2, kTol);
  EXPECT_EQ(out_[0].feature, Feature::kFace);
}

TEST_F(CubeMesh, SharedDiagonalOfCoplanarFacesGivesOneContact) {
  // Above the centre of the top face, which lies on the diagonal both its triangles share.
  EXPECT_EQ(mesh_.contacts(Vector3d(0.5, 0.5, 1.1), 0.2, out_), 1U);
  ASSERT_EQ(out_.size(), 1U);
  expect_vec(out_[0].point, Vector3d(0.5, 0.5, 1));
  expect_vec(out_[0].normal, Vector3d(0, 0, 1));
  // Just off the diagonal: the triangle it is over wins; the neighbour's closest point is
  // on the shared edge, farther, and is dropped.
  out_.clear();
  EXPECT_EQ(mesh_.contacts(Vector3d(0.5, 0.51, 1.1), 0.2, out_), 1U);
  EXPECT_EQ(out_[0].feature, Feature::kFace);
}

TEST_F(CubeMesh, EdgeContactOnce) {
  // Off the edge y = 1, z = 1 at 45 deg: distance 0.2 sqrt(2), one edge contact (the two
  // faces meeting there both find it).
  EXPECT_EQ(mesh_.contacts(Vector3d(0.3, 1.2, 1.2), 0.3, out_), 1U);
  ASSERT_EQ(out_.size(), 1U);
  expect_vec(out_[0].point, Vector3d(0.3, 1, 1));
  EXPECT_NEAR(out_[0].distance, 0.2 * std::sqrt(2.0), kTol);
  expect_vec(out_[0].normal, Vector3d(0, 1, 1).normalized());
  EXPECT_EQ(out_[0].feature, Feature::kEdge);
}

TEST_F(CubeMesh, VertexContactOnce) {
  // Off the corner (1,1,1): up to 6 triangles share it, one vertex contact.
  EXPECT_EQ(mesh_.contacts(Vector3d(1.1, 1.1, 1.1), 0.2, out_), 1U);
  ASSERT_EQ(out_.size(), 1U);
  expect_vec(out_[0].point, Vector3d(1, 1, 1));
  EXPECT_NEAR(out_[0].distance, 0.1 * std::sqrt(3.0), kTol);
  EXPECT_EQ(out_[0].feature, Feature::kVertex);
  // The corner at the origin, whose fan has different diagonals.
  out_.clear();
  EXPECT_EQ(mesh_.contacts(Vector3d(-0.1, -0.1, -0.1), 0.2, out_), 1U);
  EXPECT_EQ(out_[0].feature, Feature::kVertex);
}

TEST_F(CubeMesh, ConcaveInsideCornerGivesOneContactPerFace) {
  // Inside the cube, 0.1 from the faces x = 0 and y = 0: two walls touch the sphere.
  EXPECT_EQ(mesh_.contacts(Vector3d(0.1, 0.1, 0.5), 0.15, out_), 2U);
  ASSERT_EQ(out_.size(), 2U);
  for (const auto& c : out_) {
    EXPECT_EQ(c.feature, Feature::kFace);
    EXPECT_NEAR(c.distance, 0.1, kTol);
  }
  // Three faces near the inside corner.
  out_.clear();
  EXPECT_EQ(mesh_.contacts(Vector3d(0.1, 0.1, 0.1), 0.15, out_), 3U);
}

TEST_F(CubeMesh, NearestRangeEnclosesAndCrosses) {
  auto c = mesh_.nearest(Vector3d(0.5, 0.5, 0.45), 1.0);  // inside, nearest face z = 0
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->distance, 0.45, kTol);
  expect_vec(c->normal, Vector3d(0, 0, 1));
  EXPECT_FALSE(mesh_.nearest(Vector3d(0.5, 0.5, 1.5), 0.4));
  EXPECT_TRUE(mesh_.encloses(Vector3d(0.5, 0.5, 0.5)));
  EXPECT_TRUE(mesh_.encloses(Vector3d(0.999, 0.001, 0.5)));
  EXPECT_FALSE(mesh_.encloses(Vector3d(1.5, 0.5, 0.5)));
  EXPECT_FALSE(mesh_.encloses(Vector3d(0.5, -0.01, 0.5)));
  EXPECT_TRUE(mesh_.crosses(Vector3d(0.5, 0.5, 0.5), Vector3d(0.5, 0.5, 1.5)));
  EXPECT_FALSE(mesh_.crosses(Vector3d(0.2, 0.3, 0.5), Vector3d(0.8, 0.7, 0.5)));
}

TEST_F(CubeMesh, MovingMesh) {
  mesh_.set_motion({Vector3d(0, 0, -1), Vector3d::Zero(), Vector3d::Zero()});
  mesh_.advance(0.25);
  auto c = mesh_.nearest(Vector3d(0.3, 0.6, 1.0), 1.0);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->point.z(), 0.75, kTol);
  expect_vec(c->velocity, Vector3d(0, 0, -1));
  EXPECT_TRUE(mesh_.encloses(Vector3d(0.5, 0.5, -0.2)));
}

TEST(TetMesh, VertexEdgeFaceOfATetrahedron) {
  const wg::TriangleMesh tet("tet", tetrahedron());
  std::vector<wg::SurfaceContact> out;
  // Beyond the apex (0, 0, 1), on the axis: the vertex, once (3 faces share it).
  EXPECT_EQ(tet.contacts(Vector3d(-0.1, -0.1, 1.2), 0.5, out), 1U);
  EXPECT_EQ(out[0].feature, Feature::kVertex);
  expect_vec(out[0].point, Vector3d(0, 0, 1));
  // Below the edge from (1,0,0) to (0,1,0) (bottom z = 0 meets the slanted face).
  out.clear();
  EXPECT_EQ(tet.contacts(Vector3d(0.6, 0.6, -0.05), 0.3, out), 1U);
  EXPECT_EQ(out[0].feature, Feature::kEdge);
  expect_vec(out[0].point, Vector3d(0.5, 0.5, 0));
  // Above the slanted face x + y + z = 1: foot of (0.5, 0.5, 0.5) is (1/3, 1/3, 1/3).
  out.clear();
  EXPECT_EQ(tet.contacts(Vector3d(0.5, 0.5, 0.5), 0.5, out), 1U);
  EXPECT_EQ(out[0].feature, Feature::kFace);
  expect_vec(out[0].point, Vector3d(1.0, 1.0, 1.0) / 3.0);
  EXPECT_NEAR(out[0].distance, std::sqrt(3.0) / 6.0, kTol);
}

TEST(MeshTree, NearestAgreesWithExhaustiveSearch) {
  // A 2,000-triangle wavy sheet: the tree's nearest() must equal the best of all
  // triangles (contacts() with a range covering the whole mesh visits every one, and the
  // global minimum is always a kept local minimum).
  std::vector<wg::Triangle> tris;
  const int n = 32;
  auto h = [](double x, double y) { return 0.1 * std::sin(6 * x) * std::cos(5 * y); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x0 = i / double(n), x1 = (i + 1) / double(n), y0 = j / double(n),
                   y1 = (j + 1) / double(n);
      const Vector3d a(x0, y0, h(x0, y0)), b(x1, y0, h(x1, y0)), c(x1, y1, h(x1, y1)),
          d(x0, y1, h(x0, y1));
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
  }
  const wg::TriangleMesh sheet("sheet", tris);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  std::vector<wg::SurfaceContact> all;
  for (int k = 0; k < 200; ++k) {
    const Vector3d x(u(rng), u(rng), 0.5 * u(rng) - 0.25);
    auto best = sheet.nearest(x, 1e300);
    ASSERT_TRUE(best);
    all.clear();
    sheet.contacts(x, 10.0, all);
    double dmin = 1e300;
    for (const auto& c : all) dmin = std::min(dmin, c.distance);
    // Same triangle arithmetic on both paths: only summation order may differ.
    EXPECT_NEAR(best->distance, dmin, 1e-15);
  }
}

TEST(MeshBuild, DegenerateTrianglesDroppedEmptyMeshRefused) {
  auto t = cube();
  t.push_back({Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(2, 0, 0)});  // collinear
  const wg::TriangleMesh m("cube", t);
  EXPECT_EQ(m.triangle_count(), 12U);
  EXPECT_EQ(m.dropped_degenerate(), 1U);
  const std::string msg = error_of([] {
    wg::TriangleMesh bad("flat", {{Vector3d(0, 0, 0), Vector3d(1, 1, 1), Vector3d(2, 2, 2)}});
  });
  EXPECT_NE(msg.find("mesh 'flat': no triangle with non-zero area"), std::string::npos) << msg;
}

// ------------------------------------------------------------------ vessels

TEST(Strea1, DimensionsFromTheTable) {
  const wg::Strea1Params p;
  EXPECT_EQ(p.distributor, wg::Distributor::kBowl);
  EXPECT_DOUBLE_EQ(p.h_t, 0.150);
  EXPECT_DOUBLE_EQ(p.h_p, 0.015);
  EXPECT_DOUBLE_EQ(p.tube_wall, 0.001);
  // Cone + chamber = the stated total height 380 mm; the bowl connection adds H_0.
  EXPECT_NEAR(p.h_c + p.h_e, 0.380, kTol);
  EXPECT_NEAR(wg::vessel_height(p), 0.400, kTol);
  const std::vector<Eigen::Vector2d> want{{0, 0},         {0.026, 0},     {0.057, 0.017},
                                          {0.057, 0.020}, {0.125, 0.240}, {0.125, 0.400},
                                          {0, 0.400}};
  const auto got = wg::wall_profile(p);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_LE((got[i] - want[i]).norm(), kTol) << i;
  // Bottom diameter 114 mm (the cone's), top 250 mm.
  EXPECT_NEAR(2 * wg::wall_radius(p, 0.020), 0.114, kTol);
  EXPECT_NEAR(2 * wg::wall_radius(p, 0.399), 0.250, kTol);
  EXPECT_NEAR(wg::wall_radius(p, 0.1), 0.057 + 0.068 * 0.08 / 0.22, kTol);

  const auto v = wg::build_strea1();
  ASSERT_NE(v.find("vessel_wall"), nullptr);
  ASSERT_NE(v.find("wurster_tube"), nullptr);
  EXPECT_EQ(v.surfaces().size(), 2U);
  expect_vec(v.lower, Vector3d(-0.125, -0.125, 0));
  expect_vec(v.upper, Vector3d(0.125, 0.125, 0.4));
  // The tube: outer face at 25 mm, inner at 24 mm, from 15 to 165 mm.
  const auto* tube = v.find("wurster_tube");
  auto c = tube->nearest(Vector3d(0.03, 0, 0.1), 1.0);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->point.x(), 0.025, kTol);
  c = tube->nearest(Vector3d(0.0, 0, 0.1), 1.0);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->distance, 0.024, kTol);
  c = tube->nearest(Vector3d(0.0245, 0, 0.0), 1.0);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->point.z(), 0.015, kTol);
  c = tube->nearest(Vector3d(0.0245, 0, 0.2), 1.0);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->point.z(), 0.165, kTol);
}

TEST(Strea1, ContainsAtKnownPoints) {
  const auto v = wg::build_strea1();
  EXPECT_TRUE(v.contains(Vector3d(0, 0, 0.1)));         // in the tube
  EXPECT_TRUE(v.contains(Vector3d(0, 0, 0.007)));       // in the gap under the tube
  EXPECT_TRUE(v.contains(Vector3d(0.0245, 0, 0.010)));  // under the tube wall, in the gap
  EXPECT_TRUE(v.contains(Vector3d(0.04, 0, 0.05)));     // in the annulus
  EXPECT_FALSE(v.contains(Vector3d(0.0245, 0, 0.1)));   // inside the tube wall
  EXPECT_FALSE(v.contains(Vector3d(0, 0, -0.001)));     // below the distributor
  // At z = 0.1 the cone wall is at r = 57 + 68 * 80/220 = 81.7 mm.
  EXPECT_TRUE(v.contains(Vector3d(0, 0.080, 0.1)));
  EXPECT_FALSE(v.contains(Vector3d(0, 0.085, 0.1)));  // outside the cone
  // In the bowl at z = 5 mm the wall is at r = 26 + 31 * 5/17 = 35.1 mm.
  EXPECT_TRUE(v.contains(Vector3d(0.034, 0, 0.005)));
  EXPECT_FALSE(v.contains(Vector3d(0.0355, 0, 0.005)));
  EXPECT_TRUE(v.contains(Vector3d(0.12, 0, 0.39)));  // expansion chamber
  EXPECT_FALSE(v.contains(Vector3d(0, 0, 0.401)));   // above the top
}

TEST(Strea1, RegionsOfTheStudy) {
  const auto v = wg::build_strea1();
  ASSERT_TRUE(v.regions());
  const auto& r = *v.regions();
  EXPECT_DOUBLE_EQ(r.tube_radius, 0.025);
  EXPECT_DOUBLE_EQ(r.tube_bottom, 0.015);
  EXPECT_DOUBLE_EQ(r.tube_top, 0.165);
  EXPECT_TRUE(r.in_tube(Vector3d(0.02, 0, 0.1)));
  EXPECT_FALSE(r.in_tube(Vector3d(0, 0, 0.01)));
  EXPECT_TRUE(r.in_gap(Vector3d(0, 0, 0.01)));
  // Spray cone: radius at 30 mm height is 30 tan 30 deg = 17.3 mm.
  EXPECT_TRUE(r.in_spray_zone(Vector3d(0.017, 0, 0.03)));
  EXPECT_FALSE(r.in_spray_zone(Vector3d(0.0175, 0, 0.03)));
  EXPECT_FALSE(r.in_spray_zone(Vector3d(0, 0, 0.046)));
  EXPECT_NEAR(r.spray.distance_from_apex(Vector3d(0.03, 0, 0.04)), 0.05, kTol);
  const double bed = 0.05;
  EXPECT_EQ(r.classify(Vector3d(0, 0, 0.01), bed), wg::Region::kSprayZone);
  EXPECT_EQ(r.classify(Vector3d(0.02, 0, 0.005), bed), wg::Region::kHorizontalTransport);
  EXPECT_EQ(r.classify(Vector3d(0, 0, 0.1), bed), wg::Region::kTube);
  EXPECT_EQ(r.classify(Vector3d(0.05, 0, 0.2), bed), wg::Region::kFountain);
  EXPECT_EQ(r.classify(Vector3d(0.04, 0, 0.1), bed), wg::Region::kDownbed);
  EXPECT_EQ(r.classify(Vector3d(0.04, 0, 0.03), bed), wg::Region::kHorizontalTransport);
}

TEST(Strea1, WallContactsAtJunctionsAreNotDuplicated) {
  const auto v = wg::build_strea1();
  std::vector<wg::SurfaceContact> out;
  // A pellet of radius 1 mm resting on the base: one contact, the base (segment 0).
  EXPECT_EQ(v.contacts(Vector3d(0.01, 0, 0.001), 0.0011, out), 1U);
  EXPECT_EQ(out[0].part, 0);
  expect_vec(out[0].normal, Vector3d(0, 0, 1));
  // Off the convex corner where the connection (vertical) meets the cone, at
  // (57, 20) mm: both segments' closest point is the corner; reported once.
  out.clear();
  EXPECT_EQ(v.contacts(Vector3d(0.055, 0, 0.0205), 0.0025, out), 1U);
  EXPECT_EQ(out[0].feature, Feature::kEdge);
  expect_vec(out[0].point, Vector3d(0.057, 0, 0.020));
  EXPECT_NEAR(out[0].distance, std::hypot(0.002, 0.0005), kTol);
  // A little higher the cone face is closer: the corner is no local minimum, dropped.
  out.clear();
  EXPECT_EQ(v.contacts(Vector3d(0.0555, 0, 0.0215), 0.0025, out), 1U);
  EXPECT_EQ(out[0].part, 3);
  EXPECT_EQ(out[0].feature, Feature::kFace);
  // Perpendicular distance to the slant through (57, 20) mm along (68, 220).
  EXPECT_NEAR(out[0].distance, (0.0015 * 0.220 + 0.0015 * 0.068) / std::hypot(0.068, 0.220), kTol);
  // Under the tube's lower rim: one contact, the tube's.
  out.clear();
  EXPECT_EQ(v.contacts(Vector3d(0.0245, 0, 0.014), 0.00101, out), 1U);
  EXPECT_NEAR(out[0].distance, 0.001, kTol);
  expect_vec(out[0].normal, Vector3d(0, 0, -1));
}

TEST(Strea1, ParametersAndValidation) {
  wg::Strea1Params p;
  p.h_t = 0.200;  // run 7
  p.h_p = 0.020;  // run 3
  auto v = wg::build_strea1(p);
  EXPECT_TRUE(v.contains(Vector3d(0, 0, 0.019)));
  EXPECT_FALSE(v.contains(Vector3d(0.0245, 0, 0.021)));
  EXPECT_DOUBLE_EQ(v.regions()->tube_top, 0.220);
  wg::Strea1Params wide;
  wide.d_t = 0.12;
  EXPECT_NE(error_of([&] {
              (void)wg::build_strea1(wide);
            }).find("tube (D_t = 120 mm) touches the outer wall"),
            std::string::npos);
  wg::Strea1Params tall_bowl;
  tall_bowl.h_d = 0.030;
  EXPECT_NE(error_of([&] {
              (void)wg::build_strea1(tall_bowl);
            }).find("bowl height H_d = 30 mm must not exceed H_0 = 20 mm"),
            std::string::npos);
  wg::Strea1Params nozzle;
  nozzle.d_n = 0.02;
  EXPECT_NE(error_of([&] { (void)wg::build_strea1(nozzle); }).find("nozzle D_n = 20 mm"),
            std::string::npos);
}

TEST(LabCc, FlatDistributorVessel) {
  const wg::LabCcParams p;
  EXPECT_EQ(p.distributor, wg::Distributor::kFlat);
  EXPECT_NEAR(wg::vessel_height(p), 1.060, kTol);  // the stated total height
  const auto v = wg::build_lab_cc();
  EXPECT_TRUE(v.contains(Vector3d(0.049, 0, 0.001)));  // flat plate of D_c = 100 mm
  EXPECT_FALSE(v.contains(Vector3d(0.051, 0, 0.001)));
  EXPECT_TRUE(v.contains(Vector3d(0.124, 0, 1.0)));     // chamber of D_e = 250 mm
  EXPECT_FALSE(v.contains(Vector3d(0.0245, 0, 0.05)));  // tube wall, 20 .. 80 mm
  EXPECT_TRUE(v.contains(Vector3d(0.0245, 0, 0.085)));
  std::vector<wg::SurfaceContact> out;
  EXPECT_EQ(v.contacts(Vector3d(0.045, 0, 0.0005), 0.001, out), 1U);
  expect_vec(out[0].point, Vector3d(0.045, 0, 0));
}

TEST(StlVessel, ClosedMeshGivesTheRegion) {
  const auto dir = temp_dir();
  wg::write_stl_ascii((dir / "box.stl").string(), cube());
  const auto v = wg::build_stl_vessel((dir / "box.stl").string(), 0.1);
  EXPECT_TRUE(v.contains(Vector3d(0.05, 0.05, 0.05)));
  EXPECT_FALSE(v.contains(Vector3d(0.15, 0.05, 0.05)));
  expect_vec(v.upper, Vector3d(0.1, 0.1, 0.1), 1e-17);  // 0.1 x 1.0 in double
}

TEST(RevolvedProfile, SegmentMasksGiveTheContactsOfEverySegment) {
  // A point's segments within R + skin, listed once, give exactly the contacts of the whole
  // profile at any point within skin/2 of it (the DEM's use between two list builds), on
  // the STREA-1 outer wall (bowl, cone, closed top) and the solid tube.
  const auto v = wg::build_strea1();
  const double r = 0.875e-3, skin = 5e-4;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::size_t touching = 0, compared = 0;
  for (const auto& s : v.surfaces()) {
    const auto* p = dynamic_cast<const wg::RevolvedProfile*>(s.get());
    ASSERT_NE(p, nullptr) << s->name();
    for (int k = 0; k < 200000; ++k) {
      // Points near the bottom of the vessel, where the walls and the tube's rim are.
      const Vector3d x0(0.06 * u(rng), 0.06 * u(rng), 0.02 + 0.02 * u(rng));
      double closest = 0.0;
      const std::uint64_t mask = p->segments_near(x0, r + skin, &closest);
      const auto near = s->nearest(x0, 1.0);
      ASSERT_TRUE(near.has_value());
      if (near->inside_solid) {
        EXPECT_EQ(closest, -std::numeric_limits<double>::infinity());
      } else if (mask == 0) {
        EXPECT_GT(closest, r + skin);
        EXPECT_GT(near->distance, r + skin);
      } else {
        EXPECT_EQ(closest, near->distance);
      }
      EXPECT_EQ(mask != 0, s->nearest(x0, r + skin).has_value());
      if (mask == 0) continue;
      Vector3d step(u(rng), u(rng), u(rng));
      const Vector3d x = x0 + 0.5 * skin * std::abs(u(rng)) * step / step.norm();
      std::vector<wg::SurfaceContact> all, some;
      s->contacts(x, r, all);
      p->contacts_of(x, r, mask, some);
      ++compared;
      touching += all.empty() ? 0 : 1;
      ASSERT_EQ(all.size(), some.size());
      for (std::size_t i = 0; i < all.size(); ++i) {
        EXPECT_EQ(all[i].point, some[i].point);
        EXPECT_EQ(all[i].normal, some[i].normal);
        EXPECT_EQ(all[i].distance, some[i].distance);
        EXPECT_EQ(all[i].velocity, some[i].velocity);
        EXPECT_EQ(all[i].inside_solid, some[i].inside_solid);
        EXPECT_EQ(all[i].feature, some[i].feature);
        EXPECT_EQ(all[i].part, some[i].part);
      }
    }
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_GT(touching, 500u);
}
