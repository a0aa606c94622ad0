// DEM kernel against analytic and published results: free flight, the Chung & Ooi (2011)
// verification suite (tests 1-7, values of docs/models/contact.md, Chung & Ooi), restitution of
// every damping model, energy conservation, rolling resistance, neighbour search against brute
// force, and bitwise-identical results for 1 and N threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "wurster/dem/contact_models.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/dem_solver.hpp"
#include "wurster/geometry/vessel.hpp"
#include "wurster/runconfig/run_schema.hpp"

using Eigen::Vector3d;
using wurster::dem::DampingModel;
using wurster::dem::DemSettings;
using wurster::dem::DemSolver;
using wurster::dem::RollingModel;
using wurster::dem::TangentialModel;

namespace {

constexpr double kPi = std::numbers::pi;

/// A one-sided plane wall for the tests: particles on the side `normal` points to.
class TestPlane final : public wurster::geometry::Surface {
 public:
  TestPlane(const Vector3d& point, const Vector3d& normal) : p_(point), n_(normal.normalized()) {}
  [[nodiscard]] const std::string& name() const override { return name_; }
  [[nodiscard]] std::optional<wurster::geometry::SurfaceContact> nearest(
      const Vector3d& x, double max_distance) const override {
    const double d = (x - p_).dot(n_);
    if (d > max_distance) {
      return std::nullopt;
    }
    wurster::geometry::SurfaceContact c;
    c.point = x - d * n_;
    c.normal = n_;
    c.distance = std::max(d, 0.0);
    return c;
  }
  [[nodiscard]] bool crosses(const Vector3d& a, const Vector3d& b) const override {
    return (a - p_).dot(n_) * (b - p_).dot(n_) <= 0.0;
  }

 private:
  Vector3d p_, n_;
  std::string name_ = "test_plane";
};

/// Settings with no gravity, elastic material (E, nu), rigid walls.
DemSettings material(double e_mod, double nu) {
  DemSettings s;
  s.gravity.setZero();
  s.particle = {e_mod, nu, false};
  s.threads = 1;
  return s;
}

/// What a collision left: peaks during contact and the state after it.
struct Collision {
  double max_force = 0, max_overlap = 0, contact_time = 0;
  std::vector<Vector3d> v, w;
};

/// Advances until the contact described by overlap(dem) and its rate has begun and ended.
/// The instants of first touch and separation are interpolated linearly within a step.
Collision run_collision(DemSolver& dem, double dt,
                        const std::function<double(const DemSolver&)>& overlap,
                        const std::function<double(const DemSolver&)>& rate,
                        const std::function<double(const DemSolver&)>& force) {
  Collision r;
  double t = 0, t_in = -1;
  bool touched = false;
  for (long k = 0; k < 100'000'000; ++k) {
    dem.advance(dt, 1);
    t += dt;
    const double ov = overlap(dem);
    if (ov > 0) {
      if (!touched) {
        t_in = t - ov / rate(dem);
        touched = true;
      }
      r.max_overlap = std::max(r.max_overlap, ov);
      r.max_force = std::max(r.max_force, force(dem));
    } else if (touched) {
      r.contact_time = t - ov / rate(dem) - t_in;
      break;
    }
  }
  r.v = dem.velocities();
  r.w = dem.angular_velocities();
  return r;
}

/// A sphere of radius r at velocity v (and spin w) hitting the floor z = 0 (a wall).
Collision wall_impact(DemSettings s, double rho, double radius, const Vector3d& v,
                      const Vector3d& w, double dt) {
  s.floor = {true, 0.0};
  DemSolver dem(s);
  dem.add_particle(0, {0, 0, radius - v.z() * 2 * dt}, v, 2 * radius, rho, w);
  return run_collision(
      dem, dt, [radius](const DemSolver& d) { return radius - d.positions()[0].z(); },
      [](const DemSolver& d) { return -d.velocities()[0].z(); },
      [](const DemSolver& d) { return d.wall_force(0).z(); });
}

/// Two identical spheres along x approaching at +-v (spins w1, w2).
Collision pair_impact(const DemSettings& s, double rho, double radius, double v, const Vector3d& w1,
                      const Vector3d& w2, double dt) {
  DemSolver dem(s);
  const double gap = 2 * v * dt;
  dem.add_particle(0, {-radius - gap, 0, 0}, {v, 0, 0}, 2 * radius, rho, w1);
  dem.add_particle(1, {radius + gap, 0, 0}, {-v, 0, 0}, 2 * radius, rho, w2);
  return run_collision(
      dem, dt,
      [radius](const DemSolver& d) {
        return 2 * radius - (d.positions()[1] - d.positions()[0]).norm();
      },
      [](const DemSolver& d) { return d.velocities()[0].x() - d.velocities()[1].x(); },
      [](const DemSolver& d) { return d.contact_force(1).norm(); });
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Formulas and registry

TEST(Dem, TsujiAlphaMatchesTable) {
  // docs/models/contact.md, damping table, printed to 4 decimals: tolerance is half the last digit.
  EXPECT_NEAR(wurster::dem::tsuji_alpha(0.1), 1.3219, 5e-5);
  EXPECT_NEAR(wurster::dem::tsuji_alpha(0.5), 0.4818, 5e-5);
  EXPECT_NEAR(wurster::dem::tsuji_alpha(0.9), 0.0749, 5e-5);
  EXPECT_NEAR(wurster::dem::tsuji_alpha(0.98), 0.0144, 5e-5);
  EXPECT_EQ(wurster::dem::tsuji_alpha(1.0), 0.0);
  EXPECT_THROW((void)wurster::dem::tsuji_alpha(0.0), std::invalid_argument);
}

TEST(Dem, ClippedRestitutionMatchesTableAndCalibrationInvertsIt) {
  // docs/models/contact.md, damping: without clipping alpha(e) gives e to 4 decimals; clipping the
  // tensile force raises e to the last row (3 decimals, tolerance half a digit).
  using wurster::dem::NormalModel;
  for (double e : {0.3, 0.5, 0.7, 0.9}) {
    EXPECT_NEAR(wurster::dem::restitution_of_damping(wurster::dem::HertzNormal::kId,
                                                     wurster::dem::tsuji_alpha(e), false),
                e, 5e-5);
  }
  struct Row {
    double e, clipped;
  };
  for (const Row& r :
       {Row{0.3, 0.397}, Row{0.5, 0.550}, Row{0.6, 0.632}, Row{0.8, 0.808}, Row{0.95, 0.951}}) {
    EXPECT_NEAR(wurster::dem::restitution_of_damping(wurster::dem::HertzNormal::kId,
                                                     wurster::dem::tsuji_alpha(r.e), true),
                r.clipped, 5e-4)
        << "e = " << r.e;
  }
  // Linear dashpot, unclipped: e = exp(-pi zeta / sqrt(1 - zeta^2)) exactly (1e-6: RK4).
  EXPECT_NEAR(
      wurster::dem::restitution_of_damping(wurster::dem::LinearNormal::kId,
                                           2 * wurster::dem::linear_damping_ratio(0.4), false),
      0.4, 1e-6);
  // The calibration inverts the clipped law (bisection to 1e-9 relative in c).
  for (auto model : {wurster::dem::HertzNormal::kId, wurster::dem::LinearNormal::kId}) {
    for (double e : {0.1, 0.5, 0.9}) {
      const double c = wurster::dem::damping_for_restitution(model, e);
      EXPECT_NEAR(wurster::dem::restitution_of_damping(model, c, true), e, 1e-6);
    }
  }
}

TEST(Dem, RayleighTimeMatchesTable) {
  // docs/models/contact.md, time step: E = 1e7 Pa, 1.75 mm, 1500 kg/m3, nu 0.3 -> 5.87e-5 s (3
  // digits).
  EXPECT_NEAR(wurster::dem::rayleigh_time(0.875e-3, 1500, 1e7, 0.3), 5.87e-5, 0.005e-5);
}

TEST(Dem, ContactModelNamesAndBadCombinations) {
  const auto& reg = wurster::dem::builtin_contact_models();
  using K = wurster::dem::SubModelKind;
  EXPECT_EQ(reg.names(K::kNormal), (std::vector<std::string>{"hertz", "linear"}));
  EXPECT_EQ(reg.names(K::kRolling), (std::vector<std::string>{"none", "cdt", "epsd"}));
  const auto m =
      wurster::dem::resolve_contact_models("linear", "linear_viscous", "history", "epsd");
  EXPECT_EQ(m.normal, wurster::dem::LinearNormal::kId);
  EXPECT_EQ(m.rolling, wurster::dem::EpsdRolling::kId);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message([] {
              (void)wurster::dem::resolve_contact_models("linear", "tsuji", "history", "none");
            }),
            "dem.contact.damping: 'tsuji' does not apply to dem.contact.normal 'linear'; valid "
            "with 'linear': linear_viscous, none");
  EXPECT_NE(message([] {
              (void)wurster::dem::resolve_contact_models("hertz", "linear_viscous", "none", "none");
            }).find("dem.contact.damping: 'linear_viscous'"),
            std::string::npos);
  EXPECT_NE(message([] {
              (void)wurster::dem::resolve_contact_models("hertz", "tsuji", "none", "cdt");
            }).find("dem.contact.rolling: 'cdt' needs a tangential force"),
            std::string::npos);
  EXPECT_EQ(message([] {
              (void)wurster::dem::resolve_contact_models("hertzz", "tsuji", "history", "none");
            }),
            "dem.contact.normal: unknown model 'hertzz'; valid: hertz, linear");
}

// dem-node's capabilities (its Ready message) name every registered contact sub-model but
// the "none" of a slot, as SLOT:NAME; the built-in ones as they were listed by hand before.
TEST(Dem, CapabilitiesNameEveryRegisteredContactSubModel) {
  const auto caps = wurster::dem::DemNode{}.capabilities();
  auto has = [&](const std::string& c) {
    return std::find(caps.begin(), caps.end(), c) != caps.end();
  };
  for (const char* c : {"contact:hertz", "contact:linear", "damping:tsuji",
                        "damping:linear_viscous", "tangential:history", "rolling:cdt",
                        "rolling:epsd", "wall:plane", "threads:deterministic"}) {
    EXPECT_TRUE(has(c)) << c;
  }
  using K = wurster::dem::SubModelKind;
  const std::pair<K, std::string> slots[] = {{K::kNormal, "contact"},
                                             {K::kDamping, "damping"},
                                             {K::kTangential, "tangential"},
                                             {K::kRolling, "rolling"}};
  for (const auto& [kind, prefix] : slots) {
    for (const auto& m : wurster::dem::builtin_contact_models().models(kind)) {
      EXPECT_EQ(has(prefix + ":" + m.name), m.name != "none") << prefix << ":" << m.name;
    }
  }
}

// ---------------------------------------------------------------------------------------
// Integration of free motion

TEST(Dem, FreeFlightIsExactForConstantForce) {
  DemSettings s;
  DemSolver dem(s);
  dem.add_particle(7, {0, 0, 1}, {1, 0, 2}, 2e-3, 1500);
  const double m = 1500 * kPi * 8e-9 / 6;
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
  const double m = 1000 * kPi * 1e-9 / 6;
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

// ---------------------------------------------------------------------------------------
// Chung & Ooi (2011) tests 1-7 (docs/models/contact.md, Chung & Ooi)

TEST(ChungOoi, Test1TwoSpheresNormalElastic) {
  // R = 0.01 m at +-10 m/s. [computed] glass: F_max 10.70 kN, delta_max 274.1 um,
  // t_c 40.34 us; limestone: 7.108 kN, 368.3 um, 54.20 us. dt = t_c/2000: the O(dt^2)
  // errors are ~1e-6 relative, so the tolerances are half the last printed digit.
  struct Case {
    double e_mod, nu, rho, f, delta, tc;
  };
  for (const Case& c : {Case{4.8e10, 0.20, 2800, 10.70e3, 274.1e-6, 40.34e-6},
                        Case{2.0e10, 0.25, 2500, 7.108e3, 368.3e-6, 54.20e-6}}) {
    auto s = material(c.e_mod, c.nu);
    s.law.models.damping = wurster::dem::NoDamping::kId;
    const auto r =
        pair_impact(s, c.rho, 0.01, 10.0, Vector3d::Zero(), Vector3d::Zero(), c.tc / 2000);
    const double f_tol = c.f > 1e4 ? 0.005e3 : 0.0005e3;
    EXPECT_NEAR(r.max_force, c.f, f_tol) << "E = " << c.e_mod;
    EXPECT_NEAR(r.max_overlap, c.delta, 0.05e-6) << "E = " << c.e_mod;
    EXPECT_NEAR(r.contact_time, c.tc, 0.005e-6) << "E = " << c.e_mod;
    // Elastic: both spheres rebound at 10 m/s (energy error O(dt^2)).
    EXPECT_NEAR(r.v[0].x(), -10.0, 1e-4);
    EXPECT_NEAR(r.v[1].x(), 10.0, 1e-4);
    std::printf("[ChungOoi1] E=%.3g: F_max %.4f kN, delta_max %.4f um, t_c %.4f us\n", c.e_mod,
                r.max_force / 1e3, r.max_overlap * 1e6, r.contact_time * 1e6);
  }
}

TEST(ChungOoi, Test2SphereOnWallElastic) {
  // R = 0.1 m at 0.2 m/s on a rigid wall. [computed] Al: 11.37 kN, 49.72 um, 731.7 us;
  // Mg: 7.233 kN, 52.12 um, 767.1 us. dt = t_c/2000 (see test 1): tolerances are half the
  // last printed digit.
  struct Case {
    double e_mod, nu, rho, f, f_tol, delta, tc;
  };
  for (const Case& c : {Case{7.0e10, 0.30, 2699, 11.37e3, 0.005e3, 49.72e-6, 731.7e-6},
                        Case{4.0e10, 0.35, 1800, 7.233e3, 0.0005e3, 52.12e-6, 767.1e-6}}) {
    auto s = material(c.e_mod, c.nu);
    s.law.models.damping = wurster::dem::NoDamping::kId;
    const auto r = wall_impact(s, c.rho, 0.1, {0, 0, -0.2}, Vector3d::Zero(), c.tc / 2000);
    EXPECT_NEAR(r.max_force, c.f, c.f_tol) << "E = " << c.e_mod;
    EXPECT_NEAR(r.max_overlap, c.delta, 0.005e-6) << "E = " << c.e_mod;
    EXPECT_NEAR(r.contact_time, c.tc, 0.05e-6) << "E = " << c.e_mod;
    EXPECT_NEAR(r.v[0].z(), 0.2, 1e-6);
    std::printf("[ChungOoi2] E=%.3g: F_max %.4f kN, delta_max %.4f um, t_c %.2f us\n", c.e_mod,
                r.max_force / 1e3, r.max_overlap * 1e6, r.contact_time * 1e6);
  }
}

TEST(ChungOoi, Test3RestitutionOnWall) {
  // R = 2.5 mm at 3.9 m/s; v_out/v_in = e within 1e-3 (Kratos tolerance). Al oxide and cast
  // iron, e from 0.1 to 1 (e = 0 has no finite Tsuji alpha).
  struct Mat {
    double e_mod, nu, rho, tc;
  };
  for (const Mat& m : {Mat{3.8e11, 0.23, 4000, 6.10e-6}, Mat{1.0e11, 0.25, 7000, 12.97e-6}}) {
    for (double e : {0.1, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0}) {
      auto s = material(m.e_mod, m.nu);
      s.particle_wall.restitution = e;
      const auto r = wall_impact(s, m.rho, 2.5e-3, {0, 0, -3.9}, Vector3d::Zero(), m.tc / 400);
      EXPECT_NEAR(r.v[0].z() / 3.9, e, 1e-3) << "E = " << m.e_mod << ", e = " << e;
      if (e == 1.0) {
        // Elastic contact time within 0.1 %: the reference has 4 digits and dt = t_c/400.
        EXPECT_NEAR(r.contact_time, m.tc, 1e-3 * m.tc);
      }
      std::printf("[ChungOoi3] E=%.3g e=%.2f: e measured %.5f\n", m.e_mod, e, r.v[0].z() / 3.9);
    }
  }
}

TEST(ChungOoi, RestitutionParticleParticle) {
  // Issue 3: restitution recovered within 1 % for e in [0.1, 0.95], particle-particle
  // (Tsuji alpha, docs/models/contact.md, damping: e is independent of impact speed).
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 0.95}) {
    auto s = material(1e7, 0.3);
    s.particle_particle.restitution = e;
    const double tc =
        1.2e-4;  // ~t_c of 1.75 mm pellets at 2 m/s, docs/models/contact.md, time step
    const auto r =
        pair_impact(s, 1500, 0.875e-3, 1.0, Vector3d::Zero(), Vector3d::Zero(), tc / 500);
    const double measured = (r.v[1].x() - r.v[0].x()) / 2.0;
    EXPECT_NEAR(measured, e, 0.01 * e) << "e = " << e;
  }
}

TEST(ChungOoi, Test4ObliqueImpactSliding) {
  // Al oxide, R = 2.5 mm, |v| = 3.9 m/s at theta from the normal, e = 0.98, mu = 0.092.
  // Sliding for tan(theta) >= 3.5 mu (1 + e) (theta >= 32.5 deg): e_t = 1 - mu(1+e)/tan(theta)
  // and |w'| = 2.5 mu (1+e) v_n / R (rigid-body impulse). Tolerance 1 % (issue 3): sliding
  // from first touch, so only the integration error remains.
  const double mu = 0.092, e = 0.98, radius = 2.5e-3, speed = 3.9;
  for (double deg : {35.0, 45.0, 50.0, 60.0, 85.0}) {
    auto s = material(3.8e11, 0.23);
    s.particle_wall = {e, mu, 0.0};
    const double th = deg * kPi / 180;
    const double vn = speed * std::cos(th), vt = speed * std::sin(th);
    const auto r = wall_impact(s, 4000, radius, {vt, 0, -vn}, Vector3d::Zero(), 6.10e-6 / 1000);
    const double et = r.v[0].x() / vt;
    const double et_ref = 1 - mu * (1 + e) / std::tan(th);
    const double w_ref = 2.5 * mu * (1 + e) * vn / radius;
    EXPECT_NEAR(et, et_ref, 0.01 * et_ref) << "theta = " << deg;
    EXPECT_NEAR(r.w[0].y(), w_ref, 0.01 * w_ref) << "theta = " << deg;
    EXPECT_NEAR(r.v[0].z() / vn, e, 1e-3) << "theta = " << deg;
    std::printf("[ChungOoi4] theta=%2.0f: e_t %.4f (formula %.4f), w' %.2f rad/s (formula %.2f)\n",
                deg, et, et_ref, r.w[0].y(), w_ref);
  }
}

TEST(ChungOoi, Test5ObliqueImpactTangentialVelocity) {
  // Steel, R = 1e-5 m, v_n = 5 m/s, e = 1, mu = 0.3. Sliding (v_t >= 3.5 mu (1+e) v_n =
  // 10.5 m/s): contact-point speed v_ct' = v_ct - 3.5 mu (1+e) v_n, R w' / (mu v_n) = 5 in
  // magnitude (the paper's sign convention gives -5). Tolerance 1 % (issue 3).
  const double mu = 0.3, vn = 5.0, radius = 1e-5;
  for (double vt : {12.0, 20.0, 40.0}) {
    auto s = material(2.08e11, 0.30);
    s.particle_wall = {1.0, mu, 0.0};
    const auto r = wall_impact(s, 7850, radius, {vt, 0, -vn}, Vector3d::Zero(), 3.8e-8 / 1000);
    const double vct = r.v[0].x() - radius * r.w[0].y();  // contact point at -R z
    const double vct_ref = vt - 3.5 * mu * 2 * vn;
    EXPECT_NEAR(vct, vct_ref, 0.01 * vct_ref) << "v_t = " << vt;
    EXPECT_NEAR(radius * r.w[0].y() / (mu * vn), 5.0, 0.05) << "v_t = " << vt;
    std::printf("[ChungOoi5] v_t=%4.1f: v_ct' %.4f (formula %.4f), R w'/(mu v_n) %.4f\n", vt, vct,
                vct_ref, radius * r.w[0].y() / (mu * vn));
  }
}

TEST(ChungOoi, Test6SpinningSphereOnWall) {
  // Al alloy, R = 0.1 m, v_n = 0.2 m/s, no tangential velocity, spin w_y: contact-point
  // speed v_ct = -R w_y. e = 0.5, mu = 0.4. With x = 3.5 mu (1+e) v_n / v_ct, sliding for
  // x <= 1 and beta_t = -v_ct'/v_ct = x - 1. Tolerance: 1 % of the incoming contact-point
  // speed (|beta_t| <= 1, and beta_t -> 0 at x -> 1 where a relative error means nothing).
  const double mu = 0.4, e = 0.5, vn = 0.2, radius = 0.1;
  for (double x : {0.187, 0.5, 0.8}) {
    auto s = material(7.0e10, 0.30);
    s.particle_wall = {e, mu, 0.0};
    const double vct = 3.5 * mu * (1 + e) * vn / x;
    const auto r =
        wall_impact(s, 2699, radius, {0, 0, -vn}, {0, -vct / radius, 0}, 731.7e-6 / 1000);
    const double beta = -(r.v[0].x() - radius * r.w[0].y()) / vct;
    EXPECT_NEAR(beta, x - 1, 0.01) << "x = " << x;
    std::printf("[ChungOoi6] x=%.3f: beta_t %.4f (formula %.4f)\n", x, beta, x - 1);
  }
}

TEST(ChungOoi, Test7TwoSpheresEqualContactPointVelocity) {
  // Al alloy spheres R = 0.1 m at +-0.2 m/s, e = 0.5, mu = 0.4, spins such that the contact
  // points move together (w_1 = -w_2 about z): no slip, so w' = w and no tangential velocity
  // arises (Kratos benchmark7). The tangential relative velocity is exactly 0 in exact
  // arithmetic: the tolerances are round-off.
  for (double w : {0.5, 2.0, 10.0}) {
    auto s = material(7.0e10, 0.30);
    s.particle_particle = {0.5, 0.4, 0.0};
    const auto r = pair_impact(s, 2699, 0.1, 0.2, {0, 0, w}, {0, 0, -w}, 731.7e-6 / 1000);
    EXPECT_NEAR(r.w[0].z(), w, 1e-12 * w);
    EXPECT_NEAR(r.w[1].z(), -w, 1e-12 * w);
    EXPECT_NEAR(r.v[0].y(), 0.0, 1e-14);
    EXPECT_NEAR(r.v[1].y(), 0.0, 1e-14);
    // Restitution of the normal part as set (1e-3: Kratos tolerance).
    EXPECT_NEAR(r.v[1].x() / 0.2, 0.5, 1e-3);
  }
}

TEST(ChungOoi, Test8UnequalSpheresSlidingBranch) {
  // Sphere 1 (R1 = 0.1 m) at 0.2 m/s with spin w_z hits sphere 2 at rest (R2 = 0.5 m, rho2 =
  // 1000 rho1, PySPH's set-up), e = 0.5, mu = 0.4; Al alloy and nylon (docs/models/contact.md,
  // Chung & Ooi, test 8). With the contact-point speed v_ct = R1 w and x = 3.5 mu (1+e) v_n / v_ct,
  // the impulse slides throughout for x <= 1 and beta_t = -v_ct'/v_ct = x - 1, whatever the masses
  // (3.5 = 1 + 5/2 (m*/m1 + m*/m2) for any two solid spheres). Cases A and B of the paper differ
  // only beyond the sliding branch (x > 1, digitised curves), not tested here. Tolerance: 1 % of
  // the incoming contact-point speed, as test 6.
  struct Material {
    double e_mod, nu, rho, t_c;  // t_c: Hertz contact time at 0.2 m/s, for the step
  };
  const double mu = 0.4, e = 0.5, vn = 0.2, r1 = 0.1, r2 = 0.5;
  for (const Material mat :
       {Material{7.0e10, 0.30, 2699, 1.0e-3}, Material{2.5e9, 0.40, 1000, 3.0e-3}}) {
    for (double x : {0.187, 0.5, 0.8}) {
      auto s = material(mat.e_mod, mat.nu);
      s.particle_particle = {e, mu, 0.0};
      const double vct = 3.5 * mu * (1 + e) * vn / x;
      const double dt = mat.t_c / 2000;
      DemSolver dem(s);
      const double gap = vn * 2 * dt;
      dem.add_particle(0, {0, 0, 0}, {vn, 0, 0}, 2 * r1, mat.rho, {0, 0, vct / r1});
      dem.add_particle(1, {r1 + r2 + gap, 0, 0}, {0, 0, 0}, 2 * r2, 1000 * mat.rho, {0, 0, 0});
      const auto r = run_collision(
          dem, dt,
          [&](const DemSolver& d) {
            return r1 + r2 - (d.positions()[1] - d.positions()[0]).norm();
          },
          [](const DemSolver& d) { return d.velocities()[0].x() - d.velocities()[1].x(); },
          [](const DemSolver& d) { return d.contact_force(1).norm(); });
      // Contact-point velocity along y: sphere 1's point at +R1 x, sphere 2's at -R2 x.
      const double vct_out = (r.v[0].y() + r1 * r.w[0].z()) - (r.v[1].y() - r2 * r.w[1].z());
      const double beta = -vct_out / vct;
      EXPECT_NEAR(beta, x - 1, 0.01) << "E = " << mat.e_mod << ", x = " << x;
      std::printf("[ChungOoi8] E=%.2g x=%.3f: beta_t %.4f (formula %.4f), contact %.3g s\n",
                  mat.e_mod, x, beta, x - 1, r.contact_time);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Other contact models

TEST(Dem, LinearSpringDashpotRestitutionAndDuration) {
  // Linear spring-dashpot, damping calibrated for the clipped force: e as set within 1e-3
  // (Kratos tolerance); elastic t_c = pi sqrt(m*/k) within 0.1 % (dt = t_c/1000, linear
  // interpolation of the touch instants).
  for (double e : {0.3, 0.7, 1.0}) {
    auto s = material(1e7, 0.3);
    s.law.models =
        wurster::dem::resolve_contact_models("linear", "linear_viscous", "history", "none");
    s.law.linear_stiffness = 500.0;
    s.particle_particle.restitution = e;
    const double radius = 1e-3, rho = 1500;
    const double m = rho * 4.0 / 3.0 * kPi * radius * radius * radius;
    const double m_eff = 0.5 * m;
    const double tc = kPi / std::sqrt(500.0 / m_eff);
    const auto r = pair_impact(s, rho, radius, 0.5, Vector3d::Zero(), Vector3d::Zero(), tc / 1000);
    EXPECT_NEAR((r.v[1].x() - r.v[0].x()) / 1.0, e, 1e-3) << "e = " << e;
    if (e == 1.0) {
      EXPECT_NEAR(r.contact_time, tc, 1e-3 * tc);
    }
  }
}

TEST(Dem, RollingSphereDeceleratesAtFiveSeventhsMuRG) {
  // A sphere rolling without slip on a plane with a rolling torque mu_r R F_n decelerates at
  // a = (5/7) mu_r g (m a = F_t, I dw/dt = -R F_t - mu_r R m g, v = R w, I = 2/5 m R^2).
  // CDT: from the start; EPSD: once its spring saturated (within a rotation of
  // delta/(2.25 mu_r R), microradians here). Tolerance 1 %: the resting overlap oscillates
  // a little around equilibrium, which modulates F_n.
  for (auto model : {wurster::dem::CdtRolling::kId, wurster::dem::EpsdRolling::kId}) {
    DemSettings s;
    s.threads = 1;
    s.particle = {1e7, 0.3, false};
    s.law.models.rolling = model;
    s.particle_wall = {0.5, 0.6, 0.1};
    s.floor = {true, 0.0};
    DemSolver dem(s);
    const double radius = 1e-3, rho = 1500;
    const double m = rho * 4.0 / 3.0 * kPi * radius * radius * radius;
    // Resting overlap: m g = 4/3 E* sqrt(R) delta^3/2 with a rigid floor.
    const double e_eff = 1e7 / (1 - 0.09);
    const double delta = std::pow(m * 9.81 / (4.0 / 3.0 * e_eff * std::sqrt(radius)), 2.0 / 3.0);
    const double v0 = 0.5;
    dem.add_particle(0, {0, 0, radius - delta}, {v0, 0, 0}, 2 * radius, rho, {0, v0 / radius, 0});
    const double dt = 2e-6;
    dem.advance(dt, 10000);  // 0.02 s
    const double v1 = dem.velocities()[0].x();
    dem.advance(dt, 100000);  // 0.2 s
    const double a = (dem.velocities()[0].x() - v1) / 0.2;
    const double a_ref = -5.0 / 7.0 * 0.1 * 9.81;
    EXPECT_NEAR(a, a_ref, 0.01 * std::abs(a_ref)) << "model " << static_cast<int>(model);
    // Still rolling without slip: contact-point speed small next to v.
    EXPECT_NEAR(dem.velocities()[0].x(), radius * dem.angular_velocities()[0].y(), 1e-3);
  }
}

TEST(Dem, SphereRollsDownInclineAtFiveSeventhsGSinTheta) {
  // Incline of 20 deg (gravity tilted instead of the floor): without rolling resistance a
  // sphere rolls without slip (mu = 0.6 > 2/7 tan 20 deg) at a = 5/7 g sin(theta). Tolerance
  // 1 %, as above.
  const double th = 20 * kPi / 180;
  DemSettings s;
  s.threads = 1;
  s.gravity = 9.81 * Vector3d(std::sin(th), 0, -std::cos(th));
  s.particle = {1e7, 0.3, false};
  s.particle_wall = {0.5, 0.6, 0.0};
  s.floor = {true, 0.0};
  DemSolver dem(s);
  const double radius = 1e-3;
  dem.add_particle(0, {0, 0, radius - 2e-6}, Vector3d::Zero(), 2 * radius, 1500);
  dem.advance(2e-6, 10000);
  const double v1 = dem.velocities()[0].x();
  dem.advance(2e-6, 50000);
  const double a = (dem.velocities()[0].x() - v1) / 0.1;
  EXPECT_NEAR(a, 5.0 / 7.0 * 9.81 * std::sin(th), 0.01 * 5.0 / 7.0 * 9.81 * std::sin(th));
}

TEST(Dem, EpsdHoldsSphereOnInclineWithoutCreep) {
  // With EPSD rolling resistance mu_r = 0.45 > tan 20 deg, the rolling spring can carry the
  // torque R m g sin(theta), so the sphere stops and stays: after settling it moves less than
  // 1e-8 m (1e-5 R) in 0.2 s; without resistance it would roll 0.1 m.
  const double th = 20 * kPi / 180;
  DemSettings s;
  s.threads = 1;
  s.gravity = 9.81 * Vector3d(std::sin(th), 0, -std::cos(th));
  s.particle = {1e7, 0.3, false};
  s.law.models.rolling = wurster::dem::EpsdRolling::kId;
  s.particle_wall = {0.5, 0.6, 0.45};
  s.floor = {true, 0.0};
  DemSolver dem(s);
  const double radius = 1e-3;
  dem.add_particle(0, {0, 0, radius - 2e-6}, Vector3d::Zero(), 2 * radius, 1500);
  dem.advance(2e-6, 50000);
  const double x1 = dem.positions()[0].x();
  dem.advance(2e-6, 100000);
  EXPECT_LT(std::abs(dem.positions()[0].x() - x1), 1e-8);
}

// ---------------------------------------------------------------------------------------
// Many particles: energy, neighbour search, threads

namespace {

/// Particles of diameters in [d_lo, d_hi] on a jittered lattice of `spacing` in a box
/// [0, n*spacing]^3 with 6 walls; spacing < d_hi gives initial overlaps (a dense bed).
void fill_box(DemSolver& dem, int n, double spacing, double d_lo, double d_hi, double speed,
              unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double l = n * spacing;
  for (int a = 0; a < 3; ++a) {
    Vector3d nrm = Vector3d::Zero();
    nrm[a] = 1;
    dem.add_wall(std::make_shared<TestPlane>(Vector3d::Zero(), nrm));
    dem.add_wall(std::make_shared<TestPlane>(Vector3d::Constant(l), -nrm));
  }
  std::uint64_t id = 0;
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Vector3d x = spacing * Vector3d(i + 0.5, j + 0.5, k + 0.5) +
                           0.05 * spacing * Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        const Vector3d v = speed * Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        dem.add_particle(id++, x, v, d_lo + (d_hi - d_lo) * u(rng), 1500);
      }
    }
  }
}

DemSettings bed_settings(int threads, RollingModel rolling) {
  DemSettings s;
  s.particle = {1e7, 0.3, false};
  s.law.models.rolling = rolling;
  s.particle_particle = {0.85, 0.38, 0.2};
  s.particle_wall = {0.6, 0.6, 0.2};
  s.threads = threads;
  s.skin = 2.5e-4;
  return s;
}

}  // namespace

TEST(Dem, NeighbourSearchFindsEveryContactOfAPolydisperseBed) {
  // Binary-range sizes 1.75-2.67 mm (the mixture) on a lattice closer than the
  // largest diameter: the solver's overlapping pairs must equal a brute-force count.
  DemSolver dem(bed_settings(1, wurster::dem::NoRolling::kId));
  fill_box(dem, 12, 2.3e-3, 1.75e-3, 2.67e-3, 0.2, 1);
  dem.advance(1e-6, 1);
  std::size_t brute = 0;
  const auto& x = dem.positions();
  const auto& d = dem.diameters();
  for (std::size_t i = 0; i < dem.size(); ++i) {
    for (std::size_t j = i + 1; j < dem.size(); ++j) {
      if ((x[i] - x[j]).norm() < 0.5 * (d[i] + d[j])) {
        ++brute;
      }
    }
  }
  EXPECT_GT(brute, 1000u);  // the bed is dense: the test checks something
  EXPECT_EQ(dem.particle_contacts(), brute);
}

TEST(Dem, ContactHistorySurvivesNeighbourRebuilds) {
  // The same bed with skin 0 (list rebuilt every step) and a wide skin (rarely rebuilt):
  // extra listed pairs add exact zeros and histories are carried across rebuilds, so the
  // trajectories are bitwise identical. A lost history would change them at once.
  auto run = [](double skin) {
    auto s = bed_settings(1, wurster::dem::EpsdRolling::kId);
    s.skin = skin;
    auto dem = std::make_unique<DemSolver>(s);
    fill_box(*dem, 8, 2.3e-3, 1.75e-3, 2.67e-3, 0.3, 2);
    dem->advance(2e-6, 1500);
    return dem;
  };
  const auto a = run(0.0);
  const auto b = run(6e-4);
  EXPECT_GT(a->neighbour_builds(), 1000u);
  EXPECT_LT(b->neighbour_builds(), 100u);
  EXPECT_GT(b->neighbour_builds(), 1u);  // at least one rebuild happened mid-contact
  for (std::size_t i = 0; i < a->size(); ++i) {
    ASSERT_EQ(a->positions()[i], b->positions()[i]) << "particle " << i;
    ASSERT_EQ(a->angular_velocities()[i], b->angular_velocities()[i]) << "particle " << i;
  }
}

TEST(Dem, ResultsAreBitwiseIdenticalForOneAndManyThreads) {
  // Dense random polydisperse bed with walls, friction and EPSD rolling, 1000 steps, in
  // the insertion order and with the particles reordered by cell every 2nd list build.
  // Exact equality: each particle sums its contacts in a fixed order whatever the threads.
  for (int sort : {0, 2}) {
    auto run = [sort](int threads) {
      auto s = bed_settings(threads, wurster::dem::EpsdRolling::kId);
      s.sort_interval = sort;
      auto dem = std::make_unique<DemSolver>(s);
      fill_box(*dem, 10, 2.3e-3, 1.75e-3, 2.67e-3, 0.5, 3);
      dem->advance(2e-6, 1000);
      return dem;
    };
    const auto one = run(1);
    EXPECT_GT(one->neighbour_builds(), 2u);  // rebuilds (and reorderings) happened
    for (int threads : {2, 3}) {
      const auto many = run(threads);
      ASSERT_EQ(many->threads(), threads);
      ASSERT_EQ(many->ids(), one->ids());
      std::size_t differ = 0;
      for (std::size_t i = 0; i < one->size(); ++i) {
        differ += one->positions()[i] != many->positions()[i] ||
                  one->velocities()[i] != many->velocities()[i] ||
                  one->angular_velocities()[i] != many->angular_velocities()[i];
      }
      EXPECT_EQ(differ, 0u) << threads << " threads, sort interval " << sort;
    }
    // Dense: on the 2.3 mm lattice of up to 2.67 mm spheres most neighbours still touch.
    EXPECT_GT(one->particle_contacts(), 500u);
  }
}

TEST(Dem, BlocksWeightedByTouchingPairsGiveTheResultsOfOneThread) {
  // A block of 12 x 12 x 16 pellets: the lower 8 layers at 0.99 d (face neighbours touch),
  // the upper 8 at 1.1 d (listed within the skin, apart). In storage order (z slowest) the
  // rows have about the same listed pairs, but the lower ones all touch: the threads' row
  // blocks (equal listed pairs plus kTouchWeight per touching pair) give the first thread
  // fewer rows. Any blocks must give bitwise the result of one thread.
  constexpr double d = 1.75e-3;
  auto run = [](int threads) {
    DemSettings s;
    s.gravity = Vector3d::Zero();
    s.particle_particle = {0.85, 0.38, 0.2};
    s.law.models.rolling = wurster::dem::CdtRolling::kId;
    s.threads = threads;
    s.skin = 0.3 * d;
    auto dem = std::make_unique<DemSolver>(s);
    std::uint64_t id = 0;
    double z = 0.0;
    for (int k = 0; k < 16; ++k) {
      const double h = k < 8 ? 0.99 * d : 1.1 * d;
      for (int j = 0; j < 12; ++j) {
        for (int i = 0; i < 12; ++i) {
          dem->add_particle(id++, Vector3d(h * i, h * j, z), Vector3d(0.0, 0.0, -0.01 * (k % 3)), d,
                            1500);
        }
      }
      z += h;
    }
    dem->advance(1e-6, 200);
    return dem;
  };
  const auto one = run(1);
  const auto two = run(2);
  const auto& blocks = two->pair_blocks();
  ASSERT_EQ(blocks.size(), 3u);
  // Equal listed pairs would cut near the middle (row 1152 of 2304); the touching half weighs
  // 1 + kTouchWeight per pair, so the first block ends well inside it.
  EXPECT_LT(blocks[1], 1152u * 2 / 3);
  EXPECT_GT(one->particle_contacts(), 2000u);  // the lower half touches: the test checks something
  std::size_t differ = 0;
  for (std::size_t i = 0; i < one->size(); ++i) {
    differ += one->positions()[i] != two->positions()[i] ||
              one->velocities()[i] != two->velocities()[i] ||
              one->angular_velocities()[i] != two->angular_velocities()[i] ||
              one->contact_force(i) != two->contact_force(i);
  }
  EXPECT_EQ(differ, 0u);
}

namespace {

/// A wall that forwards to another surface through the plain Surface interface: the
/// solver cannot see that it is a surface of revolution, so it takes the generic path.
class Forward final : public wurster::geometry::Surface {
 public:
  explicit Forward(std::shared_ptr<wurster::geometry::Surface> s) : s_(std::move(s)) {}
  [[nodiscard]] const std::string& name() const override { return s_->name(); }
  [[nodiscard]] std::optional<wurster::geometry::SurfaceContact> nearest(
      const Vector3d& x, double max_distance) const override {
    return s_->nearest(x, max_distance);
  }
  [[nodiscard]] bool crosses(const Vector3d& a, const Vector3d& b) const override {
    return s_->crosses(a, b);
  }
  std::size_t contacts(const Vector3d& x, double max_distance,
                       std::vector<wurster::geometry::SurfaceContact>& out) const override {
    return s_->contacts(x, max_distance, out);
  }

 private:
  std::shared_ptr<wurster::geometry::Surface> s_;
};

/// About 1,800 pellets of 1.75 mm thrown at the base, the bowl and the tube's lower rim of
/// the STREA-1 vessel (configs/strea1/base.yaml's material and law), 800 steps of 1e-5 s.
/// `reference`: the vessel walls behind Forward and added as moving walls, so every
/// particle queries every wall every step through the virtual interface (the path before
/// segment masks and gaps).
/// `touching`: wall contacts summed over the 8 force evaluations at every 100th step.
std::unique_ptr<DemSolver> vessel_pour(
    int threads, bool reference, std::size_t& touching,
    wurster::dem::SkinModel skin_model = wurster::dem::SkinModel::kUniform, int sort_interval = 5) {
  DemSettings s;
  s.skin_model = skin_model;
  s.particle = {1e7, 0.3, false};
  s.law.models.rolling = wurster::dem::CdtRolling::kId;
  s.particle_particle = {0.85, 0.38, 0.45};
  s.particle_wall = {0.6, 0.6, 0.45};
  s.threads = threads;
  s.skin = 5e-4;
  s.sort_interval = sort_interval;
  auto dem = std::make_unique<DemSolver>(s);
  auto vessel = std::make_shared<wurster::geometry::Vessel>(wurster::geometry::build_strea1());
  for (const auto& w : vessel->surfaces()) {
    std::shared_ptr<wurster::geometry::Surface> wall(vessel, w.get());
    if (reference) {
      dem->add_wall(std::make_shared<Forward>(wall), false);
    } else {
      dem->add_wall(wall, true);
    }
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double d = 1.75e-3;
  std::uint64_t id = 0;
  std::vector<wurster::geometry::SurfaceContact> hits;
  for (double z = 1.5e-3; z < 0.012; z += 2.2e-3) {
    for (double y = -0.045; y < 0.045; y += 2.2e-3) {
      for (double x = -0.045; x < 0.045; x += 2.2e-3) {
        const Vector3d p(x + 1e-4 * u(rng), y + 1e-4 * u(rng), z);
        hits.clear();
        // Half the sites, clear of every wall (a dilute, falling cloud).
        if (u(rng) < 0.0 || !vessel->contains(p) || vessel->contacts(p, 0.5 * d, hits) > 0) {
          continue;
        }
        dem->add_particle(id++, p, Vector3d(0.5 * u(rng), 0.5 * u(rng), -1.0 + 0.3 * u(rng)), d,
                          1500.0, Vector3d(50 * u(rng), 50 * u(rng), 50 * u(rng)));
      }
    }
  }
  touching = 0;
  for (int k = 0; k < 8; ++k) {
    dem->advance(1e-5, 100);
    for (std::size_t i = 0; i < dem->size(); ++i) {
      touching += dem->wall_force(i) != Vector3d::Zero() ? 1 : 0;
    }
  }
  return dem;
}

}  // namespace

TEST(Dem, VesselWallsGiveTheResultsOfTheVirtualPathForAnyThreadCount) {
  // The contacts with the analytic vessel walls (segment masks and gaps listed at each
  // build, no virtual call) change nothing: bitwise the results of querying every wall
  // for every particle and step through Surface::contacts, on 1 and 2 threads.
  std::size_t touching = 0, fast_touching = 0;
  const auto ref = vessel_pour(1, true, touching);
  ASSERT_GT(ref->size(), 1000u);
  EXPECT_GT(touching, 100u);  // the walls were hit (240 contacts in 8 samples)
  for (int threads : {1, 2}) {
    const auto fast = vessel_pour(threads, false, fast_touching);
    EXPECT_EQ(fast_touching, touching);
    EXPECT_GT(fast->neighbour_builds(), 3u);
    ASSERT_EQ(fast->ids(), ref->ids());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < ref->size(); ++i) {
      differ += fast->positions()[i] != ref->positions()[i] ||
                fast->velocities()[i] != ref->velocities()[i] ||
                fast->angular_velocities()[i] != ref->angular_velocities()[i] ||
                fast->wall_force(i) != ref->wall_force(i);
    }
    EXPECT_EQ(differ, 0u) << threads << " threads";
  }
}

TEST(Dem, PerParticleSkinsGiveTheUniformResultsInTheVessel) {
  // The pour into the STREA-1 vessel (cone, bowl, tube: segment masks and gaps of the
  // analytic walls) with per-pellet skins: the pellets fall at ~1 m/s, so most get
  // h_i = |v| 50 dt > skin/2 and wider wall candidate reaches. Without reordering, every
  // position, velocity, spin and wall force equals the uniform list's (values compared
  // with ==, see PerParticleSkins in skin_tests.cpp), on 2 threads.
  using wurster::dem::SkinModel;
  std::size_t touching = 0, touching_pp = 0;
  const auto uniform = vessel_pour(2, false, touching, SkinModel::kUniform, 0);
  const auto per = vessel_pour(2, false, touching_pp, SkinModel::kPerParticle, 0);
  EXPECT_GT(touching, 100u);
  EXPECT_EQ(touching_pp, touching);
  EXPECT_LT(per->neighbour_builds(), uniform->neighbour_builds());
  ASSERT_EQ(per->ids(), uniform->ids());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < uniform->size(); ++i) {
    differ += per->positions()[i] != uniform->positions()[i] ||
              per->velocities()[i] != uniform->velocities()[i] ||
              per->angular_velocities()[i] != uniform->angular_velocities()[i] ||
              per->wall_force(i) != uniform->wall_force(i);
  }
  std::printf("[Skins vessel] builds %llu uniform, %llu per-particle; pairs %zu vs %zu\n",
              static_cast<unsigned long long>(uniform->neighbour_builds()),
              static_cast<unsigned long long>(per->neighbour_builds()), uniform->neighbour_pairs(),
              per->neighbour_pairs());
  EXPECT_EQ(differ, 0u);
}

TEST(Dem, PhaseSecondsAddUpToTheTimeInAdvance) {
  auto dem = std::make_unique<DemSolver>(bed_settings(1, wurster::dem::CdtRolling::kId));
  fill_box(*dem, 8, 2.3e-3, 1.75e-3, 2.0e-3, 0.5, 5);
  const auto zero = dem->phase_seconds();
  const std::vector<std::string> names{"neighbor", "pairs", "walls", "integrate", "other"};
  ASSERT_EQ(zero.size(), names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    EXPECT_EQ(zero[k].first, names[k]);
    EXPECT_EQ(zero[k].second, 0.0);
  }
  const auto t0 = std::chrono::steady_clock::now();
  dem->advance(2e-6, 500);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double sum = 0.0;
  for (const auto& [name, sec] : dem->phase_seconds()) {
    EXPECT_GE(sec, 0.0) << name;
    sum += sec;
  }
  // The phases split the time inside advance(): their sum is that time, at most the time
  // measured around the call (1e-12 s: the rounding of a sum of ~2,000 readings).
  EXPECT_LE(sum, wall + 1e-12);
  EXPECT_GT(sum, 0.5 * wall);  // and most of it: the call does little besides advance()
  const auto p = dem->phase_seconds();
  EXPECT_GT(p[0].second, 0.0);  // a build happened
  EXPECT_GT(p[1].second, 0.0);  // 512 particles with contacts
  EXPECT_GT(p[3].second, 0.0);
}

TEST(Dem, EnergyIsConservedOverThousandElasticCollisions) {
  // Frictionless elastic spheres (damping none) in a box of 6 walls, no gravity: kinetic
  // plus Hertz elastic energy (2/5 K delta^5/2 per contact) stays within 0.1 % (issue 3)
  // over more than 1000 collisions. Velocity Verlet conserves a shadow energy: the error
  // is bounded, O(dt^2) per contact (dt = t_c/60).
  DemSettings s = material(1e7, 0.3);
  s.law.models.damping = wurster::dem::NoDamping::kId;
  s.law.models.tangential = wurster::dem::NoTangential::kId;
  DemSolver dem(s);
  const int n = 4;
  const double spacing = 5e-3, d = 2e-3;
  fill_box(dem, n, spacing, d, d, 2.0, 4);
  const double e_pp = 1e7 / (2 * (1 - 0.09)), e_pw = 1e7 / (1 - 0.09);
  const double l = n * spacing;
  auto energy = [&](std::size_t* contacts) {
    double e = 0;
    const auto& x = dem.positions();
    std::size_t c = 0;
    for (std::size_t i = 0; i < dem.size(); ++i) {
      e += 0.5 * dem.masses()[i] * dem.velocities()[i].squaredNorm();
      for (std::size_t j = i + 1; j < dem.size(); ++j) {
        const double ov = d - (x[i] - x[j]).norm();
        if (ov > 0) {
          e += 0.4 * (4.0 / 3.0 * e_pp * std::sqrt(0.25 * d)) * std::pow(ov, 2.5);
          ++c;
        }
      }
      for (int a = 0; a < 3; ++a) {
        for (double ov : {0.5 * d - x[i][a], 0.5 * d - (l - x[i][a])}) {
          if (ov > 0) {
            e += 0.4 * (4.0 / 3.0 * e_pw * std::sqrt(0.5 * d)) * std::pow(ov, 2.5);
            ++c;
          }
        }
      }
    }
    *contacts = c;
    return e;
  };
  std::size_t c0 = 0;
  const double e0 = energy(&c0);
  std::size_t collisions = 0, prev = c0;
  const double dt = 2e-6;  // t_c ~ 1.2e-4 s at 2 m/s
  double worst = 0;
  for (int k = 0; k < 60000 && collisions < 1500; ++k) {
    dem.advance(dt, 1);
    std::size_t c = 0;
    const double e = energy(&c);
    // Each new contact started a collision (contacts rarely overlap in time in this gas).
    if (c > prev) {
      collisions += c - prev;
    }
    prev = c;
    worst = std::max(worst, std::abs(e - e0) / e0);
  }
  EXPECT_GE(collisions, 1000u);
  EXPECT_LT(worst, 1e-3);
  std::printf("[Energy] %zu collisions, worst relative energy error %.2e\n", collisions, worst);
}

// ---------------------------------------------------------------------------------------
// Time step

TEST(Dem, TimeStepCheckWarnsAndRefusesWithNumbers) {
  // 1.75 mm pellets, E = 1e7 Pa: Rayleigh time 5.87e-5 s (docs/models/contact.md, time step); wall
  // contact at 5 m/s lasts 2.86827 (m^2/(R E*^2 v))^0.2.
  DemSettings s;
  s.floor = {true, 0.0};
  DemSolver dem(s);
  dem.add_particle(0, {0, 0, 0.01}, Vector3d::Zero(), 1.75e-3, 1500);
  const double m = 1500 * kPi * std::pow(1.75e-3, 3) / 6;
  const double tc = wurster::dem::hertz_contact_time(m, 0.875e-3, 1e7 / 0.91, 5.0);
  const auto ok = dem.check_time_step(tc / 30, 5.0);
  EXPECT_FALSE(ok.warn);
  EXPECT_FALSE(ok.refuse);
  const auto warn = dem.check_time_step(tc / 10, 5.0);
  EXPECT_TRUE(warn.warn);
  EXPECT_FALSE(warn.refuse);
  EXPECT_NEAR(warn.hertz, tc, 1e-12 * tc);
  EXPECT_NEAR(warn.rayleigh, 5.87e-5, 0.005e-5);
  const auto bad = dem.check_time_step(3.0e-5, 5.0);  // 0.51 Rayleigh, 3 steps per contact
  EXPECT_TRUE(bad.refuse);
  EXPECT_NE(bad.message.find("Rayleigh time 5.8"), std::string::npos) << bad.message;
  EXPECT_NE(bad.message.find("steps"), std::string::npos) << bad.message;
}

// ---------------------------------------------------------------------------------------
// Config: the dem.* keys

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

TEST(DemConfig, BadCombinationsAreRefusedNamingKeyValueAndOptions) {
  EXPECT_NE(config_error("dem: {contact: {normal: linear}}\n")
                .find("dem.contact.damping: 'tsuji' does not apply to dem.contact.normal 'linear'; "
                      "valid with 'linear': linear_viscous, none"),
            std::string::npos);
  EXPECT_NE(config_error("dem: {contact: {tangential: none, rolling: epsd}}\n")
                .find("dem.contact.rolling: 'epsd' needs a tangential force"),
            std::string::npos);
  EXPECT_NE(config_error("dem: {contact: {rolling: cdtt}}\n").find("dem.contact.rolling"),
            std::string::npos);
  EXPECT_NE(
      config_error(
          "dem: {floor: {restitution: 0.5}, contact: {particle_wall: {restitution: 0.7}}}\n")
          .find("dem.floor.restitution: 0.5 contradicts dem.contact.particle_wall.restitution 0.7"),
      std::string::npos);
  EXPECT_EQ(
      config_error("dem: {contact: {normal: linear, damping: linear_viscous, rolling: cdt}}\n"),
      "(accepted)");
}

TEST(DemConfig, KeysReachTheSolver) {
  const auto cfg = wurster::runconfig::parse_run_config(
      "dem: {threads: 2, neighbor: {skin: 1.0e-4}, floor: {restitution: 0.5},\n"
      "      contact: {rolling: epsd, particle_particle: {friction: 0.25, rolling_friction: "
      "0.1}},\n"
      "      wall: {model: elastic, elastic: {youngs_modulus: 2.0e7}}}\n",
      "test.yaml");
  const auto s = wurster::dem::make_settings(cfg);
  EXPECT_EQ(s.threads, 2);
  EXPECT_EQ(s.skin, 1.0e-4);
  EXPECT_EQ(s.particle_wall.restitution, 0.5);  // the older key still works
  EXPECT_EQ(s.particle_particle.friction, 0.25);
  EXPECT_EQ(s.particle_particle.rolling_friction, 0.1);
  EXPECT_EQ(s.law.models.rolling, wurster::dem::EpsdRolling::kId);
  EXPECT_FALSE(s.wall.rigid);
  EXPECT_EQ(s.wall.youngs_modulus, 2.0e7);
}
