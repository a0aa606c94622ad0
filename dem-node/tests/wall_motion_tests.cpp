// The vibrating floor (dem.floor.oscillation) and the vertical cylinder wall (dem.cylinder)
// against analytic results: a sphere resting on a floor that oscillates as
// z = A sin(w t) rides it while the floor's downward acceleration is below g and leaves it
// where A w^2 sin(w t) = g, i.e. at w t = asin(1/Gamma) with Gamma = A w^2 / g (the lift-off
// condition of the bouncing-ball problem, Luck & Mehta, Phys. Rev. E 48 (1993) 3988, eq. 2.2),
// at the floor's velocity A w cos(w t); with Gamma < 1 it never leaves. A sphere thrown at
// the cylinder wall comes back along the wall normal with the particle-wall restitution. A
// saved and restored run on the vibrating floor continues bitwise (the floor phase follows
// the solver clock). Config keys reach the solver; bad ones are refused naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/dem_solver.hpp"
#include "wurster/runconfig/run_schema.hpp"

using Eigen::Vector3d;
using wurster::dem::DemSettings;
using wurster::dem::DemSolver;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;
constexpr double kD = 1.75e-3, kRho = 1500.0;

DemSettings vibrating(double gamma, double frequency) {
  DemSettings s;
  s.gravity = Vector3d(0, 0, -kG);
  s.particle = {1e7, 0.3, false};
  const double w = 2 * kPi * frequency;
  s.floor = {true, 0.0, gamma * kG / (w * w), frequency};
  s.threads = 1;
  return s;
}

struct LiftOff {
  double phase = -1.0;  // w t at the first step without a floor force (-1: never)
  double speed = 0.0;   // the sphere's vertical velocity then, m/s
};

/// One sphere resting on the floor (at its static overlap) and moving with it at t = 0
/// (floor velocity A w, acceleration 0), followed for `periods` floor periods.
LiftOff ride(double gamma, double frequency, double periods, double dt) {
  const DemSettings s = vibrating(gamma, frequency);
  DemSolver dem(s);
  const double w = 2 * kPi * frequency;
  const double a = s.floor.amplitude;
  // Static Hertz overlap under m g: m g = 4/3 E* sqrt(R) delta^1.5 (rigid floor).
  const double m = kRho * kPi * kD * kD * kD / 6.0;
  const double e_eff = 1e7 / (1 - 0.3 * 0.3);
  const double delta = std::pow(m * kG / (4.0 / 3.0 * e_eff * std::sqrt(0.5 * kD)), 2.0 / 3.0);
  dem.add_particle(0, Vector3d(0, 0, 0.5 * kD - delta), Vector3d(0, 0, a * w), kD, kRho);
  const auto steps = static_cast<long>(periods / (frequency * dt));
  LiftOff r;
  for (long k = 0; k < steps; ++k) {
    dem.advance(dt, 1);
    if (dem.wall_force(0).z() == 0.0) {
      r.phase = w * dem.time();
      r.speed = dem.velocities()[0].z();
      break;
    }
  }
  return r;
}

}  // namespace

TEST(WallMotion, SphereLeavesVibratingFloorAtTheLiftOffPhase) {
  // 25 Hz: the contact's own period (2 pi sqrt(m / k) at the static overlap, ~0.75 ms) is
  // 1/50 of the floor's, so the sphere follows the floor quasi-statically; the lag of a
  // damped oscillator driven that slowly is ~2 zeta w / w_c ~ 0.01 rad, and the Hertz
  // contact softens to zero stiffness as the load goes, so the tolerance is 0.03 rad on the
  // phase (0.5 deg of a 30-deg lift-off at Gamma = 2) and 1 % on the lift-off speed.
  for (double gamma : {2.0, 4.0}) {
    const double f = 25.0, w = 2 * kPi * f;
    const double a = gamma * kG / (w * w);
    const LiftOff r = ride(gamma, f, 1.0, 1e-6);
    const double phase = std::asin(1.0 / gamma);
    std::printf(
        "[WallMotion] Gamma %.1f: lift-off at w t = %.4f rad (analytic %.4f), v %.5f m/s "
        "(floor %.5f)\n",
        gamma, r.phase, phase, r.speed, a * w * std::cos(phase));
    EXPECT_NEAR(r.phase, phase, 0.03) << "Gamma " << gamma;
    EXPECT_NEAR(r.speed, a * w * std::cos(phase), 0.01 * a * w * std::cos(phase))
        << "Gamma " << gamma;
  }
  // Gamma = 0.5: the floor never pulls away faster than g, so the sphere rides it through
  // two periods (the contact stays loaded).
  EXPECT_LT(ride(0.5, 25.0, 2.0, 1e-6).phase, 0.0);
}

TEST(WallMotion, SphereReboundsFromCylinderWallWithRestitution) {
  // No gravity; a sphere at 1 m/s along (1, 1)/sqrt(2) from the axis of a cylinder of radius
  // 20 mm hits the wall head-on (the wall normal is radial) and comes back along the same
  // line at e times the speed: the wall contact uses the same calibrated Tsuji damping as the
  // plane (ChungOoi.Test3RestitutionOnWall, 1e-3 there), so the same 1e-3 here.
  for (double e : {0.3, 0.6, 0.9}) {
    DemSettings s;
    s.gravity.setZero();
    s.particle = {5e6, 0.3, false};
    s.particle_wall.restitution = e;
    s.cylinder = {true, 0.02, Vector3d(0.001, -0.002, 0.0)};
    s.threads = 1;
    DemSolver dem(s);
    const Vector3d dir = Vector3d(1, 1, 0).normalized();
    dem.add_particle(0, s.cylinder.center + Vector3d(0, 0, 0.01), dir, kD, kRho);
    dem.advance(1e-6, 40000);  // 0.04 s: out to the wall (18 mm) and back past the axis
    const Vector3d v = dem.velocities()[0];
    std::printf("[WallMotion] cylinder e %.2f: v_out = (%.6f, %.6f, %.6f)\n", e, v.x(), v.y(),
                v.z());
    EXPECT_NEAR(v.dot(dir), -e, 1e-3) << "e " << e;
    EXPECT_NEAR((v - v.dot(dir) * dir).norm(), 0.0, 1e-9) << "e " << e;
    EXPECT_EQ(dem.wall_force(0), Vector3d::Zero());  // left the wall
  }
}

TEST(WallMotion, RestoredRunOnVibratingFloorContinuesBitwise) {
  // A 4 x 4 x 4 lattice in a cylinder on a floor at Gamma = 3, 50 Hz: the bed jumps. A run
  // stopped at 2 ms, restored into a new solver and resumed ends where the whole run ends
  // (the floor's phase is taken from the solver time, not from a counter of its own).
  auto settings = [] {
    DemSettings s = vibrating(3.0, 50.0);
    s.cylinder = {true, 0.006, Vector3d::Zero()};
    s.particle_particle = {0.6, 0.3, 0.0};
    s.particle_wall = {0.6, 0.3, 0.0};
    return s;
  };
  auto fill = [](DemSolver& dem) {
    std::uint64_t id = 0;
    for (int k = 0; k < 4; ++k) {
      for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
          dem.add_particle(id++,
                           Vector3d(1.8e-3 * (i - 1.5), 1.8e-3 * (j - 1.5), 1e-3 + 1.8e-3 * k),
                           Vector3d::Zero(), kD, kRho);
        }
      }
    }
  };
  DemSolver whole(settings());
  fill(whole);
  whole.advance(1e-5, 400);
  DemSolver first(settings());
  fill(first);
  first.advance(1e-5, 200);
  DemSolver resumed(settings());
  resumed.restore(first.state());
  resumed.advance(1e-5, 200);
  double zmax = 0.0;
  for (std::size_t i = 0; i < whole.size(); ++i) {
    EXPECT_EQ(whole.positions()[i], resumed.positions()[i]) << i;
    EXPECT_EQ(whole.velocities()[i], resumed.velocities()[i]) << i;
    zmax = std::max(zmax, whole.velocities()[i].z());
  }
  // The floor acted (some pellet moves upward faster than the fall from rest allows).
  EXPECT_GT(zmax, 0.05);
}

namespace {

std::string config_error(const std::string& yaml) {
  try {
    const auto cfg = wurster::runconfig::parse_run_config(yaml, "test.yaml");
    wurster::runconfig::check_cross_keys(cfg);
    (void)wurster::dem::make_solver(cfg);
  } catch (const wurster::config::ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST(WallMotion, ConfigKeysReachTheSolverAndBadOnesAreRefused) {
  const auto cfg = wurster::runconfig::parse_run_config(
      "dem: {floor: {oscillation: {amplitude: 5.0e-4, frequency: 40.0}},\n"
      "      cylinder: {enabled: true, radius: 0.03, center: [0.01, 0.02, 0.0]}}\n",
      "test.yaml");
  const auto s = wurster::dem::make_settings(cfg);
  EXPECT_EQ(s.floor.amplitude, 5.0e-4);
  EXPECT_EQ(s.floor.frequency, 40.0);
  EXPECT_TRUE(s.cylinder.enabled);
  EXPECT_EQ(s.cylinder.radius, 0.03);
  EXPECT_EQ(s.cylinder.center, Vector3d(0.01, 0.02, 0.0));
  EXPECT_NE(config_error("dem: {floor: {enabled: false, oscillation: {amplitude: 1.0e-3}}}\n")
                .find("dem.floor.oscillation.amplitude: 0.001 m with dem.floor.enabled false"),
            std::string::npos);
  EXPECT_NE(config_error("dem: {floor: {oscillation: {amplitude: -1.0e-3}}}\n")
                .find("dem.floor.oscillation.amplitude"),
            std::string::npos);
  EXPECT_NE(config_error("dem: {floor: {oscillation: {frequency: 0.0}}}\n")
                .find("dem.floor.oscillation.frequency"),
            std::string::npos);
  EXPECT_NE(
      config_error("dem: {cylinder: {enabled: true, radius: 0.0035},\n"
                   "      insertion: {lattice: {count: [3, 3, 1], spacing: [0.002, 0.002, 0.002],\n"
                   "                            origin: [-0.002, -0.002, 0.01]}}}\n")
          .find("is not inside the cylinder wall of radius 0.0035 m (dem.cylinder)"),
      std::string::npos);
}
