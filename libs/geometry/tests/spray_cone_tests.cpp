// The spray cone (libs/geometry/include/wurster/geometry/spray_cone.hpp) against hand-computed
// cases: points on the axis, on and beside the lateral surface, beyond the ends, a tilted
// cone, the margin, the cross-section and solid angles, and entrance distances.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "wurster/geometry/spray_cone.hpp"
#include "wurster/geometry/surface.hpp"

namespace wg = wurster::geometry;
using Eigen::Vector3d;

namespace {

constexpr double kPi = std::numbers::pi;
// Exact up to a few roundings of O(0.1 m) numbers: 1e-12 m is ~10^4 ulps, far below any
// wrong formula (errors >= 1e-6 m).
constexpr double kTol = 1e-12;
// Off the lateral surface by 1 um: a millionth of the cone's size, far above round-off.
constexpr double kEps = 1e-6;

// A 45 mm, 30 deg cone from (1, 2, 3) mm pointing up: the radius at height z is z / sqrt(3).
wg::SprayCone upright() {
  return wg::SprayCone(Vector3d(1e-3, 2e-3, 3e-3), Vector3d(0, 0, 2), 0.045, kPi / 6.0);
}

}  // namespace

TEST(SprayCone, PointsOnTheAxis) {
  const auto c = upright();
  const Vector3d& a = c.apex();
  EXPECT_TRUE(c.contains(a));  // the apex belongs to the (closed) cone
  EXPECT_TRUE(c.contains(a + Vector3d(0, 0, 0.001)));
  EXPECT_TRUE(c.contains(a + Vector3d(0, 0, 0.045)));  // the base disc
  EXPECT_FALSE(c.contains(a + Vector3d(0, 0, 0.045 + kEps)));
  EXPECT_FALSE(c.contains(a - Vector3d(0, 0, kEps)));  // behind the nozzle
  const Vector3d q = c.local(a + Vector3d(0, 0, 0.02));
  EXPECT_NEAR(q.x(), 0.0, kTol);
  EXPECT_NEAR(q.y(), 0.0, kTol);
  EXPECT_NEAR(q.z(), 0.02, kTol);
}

TEST(SprayCone, PointsOnAndBesideTheSurface) {
  const auto c = upright();
  const Vector3d& a = c.apex();
  for (const double z : {0.005, 0.02, 0.044}) {
    const double r = z / std::sqrt(3.0);  // z tan 30 deg
    EXPECT_NEAR(c.radius_at(z), r, kTol);
    for (const double phi : {0.0, 1.0, 2.5, 4.0}) {
      const Vector3d dir(std::cos(phi), std::sin(phi), 0.0);
      EXPECT_TRUE(c.contains(a + Vector3d(0, 0, z) + (r - kEps) * dir)) << z << " " << phi;
      EXPECT_FALSE(c.contains(a + Vector3d(0, 0, z) + (r + kEps) * dir)) << z << " " << phi;
    }
  }
  EXPECT_EQ(c.radius_at(-0.001), 0.0);
  EXPECT_EQ(c.radius_at(0.046), 0.0);
  // Far outside: beside the base, below the apex, beyond the top.
  EXPECT_FALSE(c.contains(a + Vector3d(0.03, 0, 0.045)));
  EXPECT_FALSE(c.contains(a + Vector3d(0, 0, -0.01)));
  EXPECT_FALSE(c.contains(a + Vector3d(0, 0, 0.1)));
}

TEST(SprayCone, MarginMovesTheSurfaceAlongItsNormal) {
  const auto c = upright();
  const Vector3d& a = c.apex();
  const double m = 0.002;
  // At height z the grown surface lies m / cos(theta) further out.
  const double z = 0.03;
  const double r = z / std::sqrt(3.0) + m / std::cos(kPi / 6.0);
  EXPECT_TRUE(c.contains(a + Vector3d(r - kEps, 0, z), m));
  EXPECT_FALSE(c.contains(a + Vector3d(r + kEps, 0, z), m));
  // The ends move by m: below the apex and above the base.
  EXPECT_TRUE(c.contains(a + Vector3d(0, 0, -m + kEps), m));
  EXPECT_FALSE(c.contains(a + Vector3d(0, 0, -m - kEps), m));
  EXPECT_TRUE(c.contains(a + Vector3d(0, 0, 0.045 + m - kEps), m));
  // Shrunk (m < 0): empty near the apex, where z tan(theta) < |m| / cos(theta), i.e.
  // z < |m| / sin(theta) = 2 |m|.
  EXPECT_FALSE(c.contains(a + Vector3d(0, 0, 2.0 * m - kEps), -m));
  EXPECT_TRUE(c.contains(a + Vector3d(0, 0, 2.0 * m + kEps), -m));
}

TEST(SprayCone, TiltedConeUsesItsOwnFrame) {
  // Pointing along +x from the origin, 20 mm, 45 deg: the radius at distance s is s.
  const wg::SprayCone c(Vector3d::Zero(), Vector3d(3, 0, 0), 0.02, kPi / 4.0);
  EXPECT_NEAR(c.axis().x(), 1.0, kTol);
  EXPECT_NEAR(c.e1().dot(c.axis()), 0.0, kTol);
  EXPECT_NEAR(c.e2().dot(c.axis()), 0.0, kTol);
  EXPECT_NEAR(c.e1().cross(c.e2()).dot(c.axis()), 1.0, kTol);  // right-handed
  EXPECT_TRUE(c.contains(Vector3d(0.01, 0.01 - kEps, 0.0)));
  EXPECT_FALSE(c.contains(Vector3d(0.01, 0.01 + kEps, 0.0)));
  EXPECT_TRUE(c.contains(Vector3d(0.01, 0.0, -(0.01 - kEps))));
  EXPECT_FALSE(c.contains(Vector3d(0.0, 0.0, 0.005)));    // across the axis from the apex
  EXPECT_FALSE(c.contains(Vector3d(-0.01, 0.0, 0.0)));    // behind the nozzle
  EXPECT_FALSE(c.contains(Vector3d(0.02 + kEps, 0, 0)));  // beyond the base
}

TEST(SprayCone, SolidAngles) {
  const auto c = upright();
  // 2 pi (1 - cos 30 deg) = pi (2 - sqrt 3).
  EXPECT_NEAR(c.solid_angle(), kPi * (2.0 - std::sqrt(3.0)), kTol);
  // A sphere at distance 2R subtends 2 pi (1 - cos 30 deg), the same cap.
  EXPECT_NEAR(wg::sphere_solid_angle(0.001, 0.002), kPi * (2.0 - std::sqrt(3.0)), kTol);
  EXPECT_EQ(wg::sphere_solid_angle(0.002, 0.001), 2.0 * kPi);  // the point is inside
  // Far away it tends to pi R^2 / r^2; the next term is a relative (R/r)^2 / 4 = 2.5e-7.
  EXPECT_NEAR(wg::sphere_solid_angle(1e-3, 1.0), kPi * 1e-6, 3e-7 * kPi * 1e-6);
}

TEST(SprayCone, EntranceDistance) {
  const auto c = upright();
  const Vector3d& a = c.apex();
  // Moving sideways at height 30 mm from 30 mm off the axis to the axis: the centre enters
  // at r = 30 / sqrt(3) mm, at a distance 30 mm / cos(30 deg) = 60 / sqrt(3) mm from the apex.
  const Vector3d from = a + Vector3d(0.03, 0, 0.03);
  const Vector3d to = a + Vector3d(0, 0, 0.03);
  const int steps = 40;  // 2^-40 of 30 mm: 3e-14 m
  // The bisection brackets the crossing within 2^-40 = 9.1e-13 of the segment.
  EXPECT_NEAR(c.crossing(from, to, steps), 1.0 - 1.0 / std::sqrt(3.0), 2e-12);
  EXPECT_NEAR(c.entrance_distance(from, to, steps), 0.06 / std::sqrt(3.0), kTol);
  // Up the axis from below the nozzle: it enters at the apex (distance 0).
  EXPECT_NEAR(c.entrance_distance(a - Vector3d(0, 0, 0.01), a + Vector3d(0, 0, 0.01), steps), 0.0,
              kTol);
  // Both ends outside: no crossing is found, the fraction is 1.
  EXPECT_EQ(c.crossing(a + Vector3d(0.03, 0, 0.01), a + Vector3d(0.04, 0, 0.01), steps), 1.0);
  // Leaving works the same way: from the axis outward the first outside point is found.
  EXPECT_NEAR(c.crossing(to, from, steps), 1.0 / std::sqrt(3.0), 2e-12);
}

TEST(SprayCone, BadDimensionsAreNamed) {
  const auto msg = [](const Vector3d& axis, double h, double theta) {
    try {
      (void)wg::SprayCone(Vector3d::Zero(), axis, h, theta);
    } catch (const wg::GeometryError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg(Vector3d::Zero(), 0.045, 0.5).find("axis"), std::string::npos);
  EXPECT_NE(msg(Vector3d::UnitZ(), 0.0, 0.5).find("height"), std::string::npos);
  EXPECT_NE(msg(Vector3d::UnitZ(), 0.045, kPi / 2.0).find("half-angle"), std::string::npos);
}
