// DEM kernel against analytic results: free flight, Hertz impact on a rigid wall
// (Chung & Ooi 2011 tests 2 and 3, values of physics.md section 3), Tsuji alpha table.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "wurster/dem/dem_solver.hpp"

using wurster::dem::DemSettings;
using wurster::dem::DemSolver;

TEST(Dem, TsujiAlphaMatchesTable) {
  // physics.md 2.3 table, printed to 4 decimals: tolerance is half the last digit.
  EXPECT_NEAR(wurster::dem::tsuji_alpha(0.1), 1.3219, 5e-5);
  EXPECT_NEAR(wurster::dem::tsuji_alpha(0.5), 0.4818, 5e-5);
  EXPECT_NEAR(wurster::dem::tsuji_alpha(0.9), 0.0749, 5e-5);
  EXPECT_NEAR(wurster::dem::tsuji_alpha(0.98), 0.0144, 5e-5);
  EXPECT_EQ(wurster::dem::tsuji_alpha(1.0), 0.0);
  EXPECT_THROW((void)wurster::dem::tsuji_alpha(0.0), std::invalid_argument);
}

TEST(Dem, RayleighTimeMatchesTable) {
  // physics.md 2.7: E = 1e7 Pa, 1.75 mm, 1500 kg/m3, nu 0.3 -> 5.87e-5 s (3 digits).
  EXPECT_NEAR(wurster::dem::rayleigh_time(0.875e-3, 1500, 1e7, 0.3), 5.87e-5, 0.005e-5);
}

TEST(Dem, FreeFlightIsExactForConstantForce) {
  DemSettings s;
  DemSolver dem(s);
  dem.add_particle(7, {0, 0, 1}, {1, 0, 2}, 2e-3, 1500);
  const double m = 1500 * std::numbers::pi * 8e-9 / 6;
  const std::uint64_t id = 7;
  const double f[3] = {0.0, 3e-5, 0.0};
  dem.set_external_forces({&id, 1}, f);
  dem.advance(1e-4, 5000);
  const double t = 0.5;
  // Velocity Verlet integrates constant acceleration exactly: only round-off remains.
  EXPECT_NEAR(dem.positions()[0].x(), 1.0 * t, 1e-12);
  EXPECT_NEAR(dem.positions()[0].y(), 0.5 * (3e-5 / m) * t * t, 1e-10);
  EXPECT_NEAR(dem.positions()[0].z(), 1 + 2 * t - 0.5 * 9.81 * t * t, 1e-11);
  EXPECT_NEAR(dem.velocities()[0].z(), 2 - 9.81 * t, 1e-11);
}

TEST(Dem, LinearForceRampIsIntegratedExactly) {
  DemSettings s;
  s.gravity.setZero();
  DemSolver dem(s);
  dem.add_particle(0, {0, 0, 0}, {0, 0, 0}, 1e-3, 1000);
  const double m = 1000 * std::numbers::pi * 1e-9 / 6;
  const std::uint64_t id = 0;
  const double f0[3] = {1e-6, 0, 0};
  const double f1[3] = {3e-6, 0, 0};
  dem.set_external_forces({&id, 1}, f0, f1);
  dem.advance(1e-3, 10);
  // Trapezoidal velocity update is exact for a force linear in time: dv = mean(F) T / m.
  EXPECT_NEAR(dem.velocities()[0].x(), 2e-6 * 1e-2 / m, 1e-12);
}

TEST(Dem, UnknownIdIsRefused) {
  DemSolver dem(DemSettings{});
  dem.add_particle(1, {0, 0, 0}, {0, 0, 0}, 1e-3, 1000);
  const std::uint64_t id = 2;
  const double f[3] = {0, 0, 0};
  EXPECT_THROW(dem.set_external_forces({&id, 1}, f), std::invalid_argument);
}

namespace {

struct ImpactResult {
  double max_force = 0, max_overlap = 0, contact_time = 0, rebound_speed = 0;
};

// Drops a sphere (no gravity) onto the floor at speed v and records the contact.
ImpactResult impact(double e_mod, double nu, double rho, double radius, double v, double e,
                    double dt) {
  DemSettings s;
  s.gravity.setZero();
  s.youngs_modulus = e_mod;
  s.poisson_ratio = nu;
  s.floor = {true, 0.0, e};
  DemSolver dem(s);
  dem.add_particle(0, {0, 0, radius + v * 2 * dt}, {0, 0, -v}, 2 * radius, rho);
  dem.set_external_forces({}, {});
  ImpactResult r;
  double t = 0, t_in = -1;
  bool touched = false;
  for (int k = 0; k < 10'000'000; ++k) {
    dem.advance(dt, 1);
    t += dt;
    const double overlap = radius - dem.positions()[0].z();
    if (overlap > 0) {
      if (!touched) {
        // Linear interpolation of the instant of first touch within the step.
        t_in = t - overlap / v;
        touched = true;
      }
      r.max_overlap = std::max(r.max_overlap, overlap);
      r.max_force = std::max(r.max_force, dem.floor_force(0).z());
    } else if (touched) {
      const double vz = dem.velocities()[0].z();
      r.contact_time = t - (-overlap) / vz - t_in;
      r.rebound_speed = vz;
      break;
    }
  }
  return r;
}

}  // namespace

TEST(Dem, ElasticHertzImpactChungOoiTest2) {
  // Al alloy sphere R = 0.1 m at 0.2 m/s on a rigid wall; physics.md 3 test 2 [computed]:
  // F_max 11.37 kN, delta_max 49.72 um, t_c 731.7 us. dt = t_c/2000: errors O(dt^2) ~ 1e-6,
  // far inside the 4-digit reference values, so tolerances are the references' last digit.
  const auto r = impact(7.0e10, 0.30, 2699, 0.1, 0.2, 1.0, 731.7e-6 / 2000);
  EXPECT_NEAR(r.max_force, 11.37e3, 0.005e3);
  EXPECT_NEAR(r.max_overlap, 49.72e-6, 0.005e-6);
  EXPECT_NEAR(r.contact_time, 731.7e-6, 0.5e-6);
  EXPECT_NEAR(r.rebound_speed, 0.2, 1e-6);
}

TEST(Dem, RestitutionChungOoiTest3) {
  // Al oxide R = 2.5 mm at 3.9 m/s; v_out/v_in = e within 1e-3 (Kratos tolerance).
  for (double e : {0.2, 0.4, 0.6, 0.8, 0.9}) {
    const auto r = impact(3.8e11, 0.23, 4000, 2.5e-3, 3.9, e, 6.10e-6 / 400);
    EXPECT_NEAR(r.rebound_speed / 3.9, e, 1e-3) << "e = " << e;
  }
}
