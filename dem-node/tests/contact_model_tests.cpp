// The regression table of the contact sub-models: one entry per registered sub-model
// (libs/contact_models/include/wurster/dem/contact_model_list.hpp), each a check of its
// physics against an analytic result. ContactModels.EveryRegisteredModelHasARegressionEntry
// fails for a registered sub-model without one.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "wurster/dem/contact_law.hpp"
#include "wurster/dem/contact_models.hpp"
#include "wurster/dem/dem_solver.hpp"

namespace wd = wurster::dem;
using Eigen::Vector3d;
using wd::SubModelKind;

namespace {

constexpr double kPi = std::numbers::pi;

// Two equal particles of 2 mm diameter, 1500 kg/m3, E = 1e7 Pa, nu = 0.3.
constexpr double kRadius = 1e-3;
const double kMass = 1500.0 * 4.0 / 3.0 * kPi * kRadius * kRadius * kRadius;
const double kReff = 0.5 * kRadius;
const double kMeff = 0.5 * kMass;

/// The material pair of two such particles under the given sub-models (make_material_pair:
/// each model's setup), e = 0.5, mu_s = 0.3, mu_r = 0.1, linear k_n = 1e3 N/m.
wd::MaterialPair pair_of(wd::ContactModels models) {
  wd::ContactLawSettings law;
  law.models = models;
  law.linear_stiffness = 1e3;
  return wd::make_material_pair(wd::Material{1e7, 0.3, false}, wd::Material{1e7, 0.3, false},
                                wd::PairCoefficients{0.5, 0.3, 0.1}, law);
}

/// A head-on impact at speed v0 along z under normal model N: velocity Verlet on the
/// overlap with the kernel's law (evaluate_contact, no friction), 20,000+ steps a contact.
struct Impact {
  double max_overlap = 0.0;    ///< m
  double contact_time = 0.0;   ///< s
  double rebound_speed = 0.0;  ///< m/s
};
template <class N>
Impact collide(const wd::MaterialPair& p, bool damped, double v0, double dt) {
  Impact out;
  double delta = 0.0, v = v0;  // v = d(delta)/dt
  wd::ContactHistory h;
  auto accel = [&](double d, double rate) {
    if (d <= 0.0) {
      return 0.0;
    }
    wd::ContactKinematics c{Vector3d::UnitZ(), d,      Vector3d(0, 0, -rate),
                            Vector3d::Zero(),  kReff,  kMeff,
                            kRadius,           kRadius};
    const auto r = wd::evaluate_contact<N, wd::NoRolling>(c, p, damped, false, dt, h);
    return -r.force.z() / kMeff;
  };
  double a = accel(delta, v);
  for (int k = 0; k < 10'000'000; ++k) {
    v += 0.5 * dt * a;
    delta += dt * v;
    a = accel(delta, v);
    v += 0.5 * dt * a;
    out.max_overlap = std::max(out.max_overlap, delta);
    if (delta <= 0.0 && k > 0) {
      // The crossing of delta = 0, linear in the last step.
      out.contact_time = (k + 1) * dt - delta / v;
      out.rebound_speed = -v;
      return out;
    }
  }
  return out;
}

wd::ContactModels models(wd::NormalModel n, wd::DampingModel d) {
  wd::ContactModels m;
  m.normal = n;
  m.damping = d;
  return m;
}

/// A contact of overlap 1e-5 m with tangential velocity v_t and relative spin w_rel.
wd::ContactKinematics sliding_contact(const Vector3d& v_t, const Vector3d& w_rel) {
  return {Vector3d::UnitZ(), 1e-5, v_t, w_rel, kReff, kMeff, kRadius, kRadius};
}

struct Regression {
  SubModelKind kind;
  std::string name;
  std::function<void()> check;  ///< EXPECTs against an analytic result
};

// Time step of the impacts: 1e-8 s, ~1/19,000 of the hertz contact (1.9e-4 s at 0.5 m/s)
// and ~1/17,500 of the linear one (1.8e-4 s); Verlet's error in t_c and delta_max is then
// O((dt/t_c)^2) ~ 1e-8 and the velocity-dependent damping costs O(dt/t_c) ~ 6e-5, so 1e-4
// leaves room for the linear interpolation of the crossing.
constexpr double kDt = 1e-8;

std::vector<Regression> normal_entries() {
  return {
      {SubModelKind::kNormal, "hertz",
       [] {
         // Elastic Hertz impact (docs/models/contact.md, elastic head-on impact):
         // delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^2/5, t_c = 2.86827 (m*^2/(R* E*^2 v))^1/5.
         const auto p = pair_of(models(wd::HertzNormal::kId, wd::NoDamping::kId));
         const double v = 0.5;
         const Impact im = collide<wd::HertzNormal>(p, false, v, kDt);
         const double dmax =
             std::pow(15.0 * kMeff * v * v / (16.0 * p.e_eff * std::sqrt(kReff)), 0.4);
         const double tc = 2.86827 * std::pow(kMeff * kMeff / (kReff * p.e_eff * p.e_eff * v), 0.2);
         EXPECT_NEAR(im.max_overlap / dmax, 1.0, 1e-4);
         // 2.86827 is given to 6 digits: 1e-5 relative plus the integration error.
         EXPECT_NEAR(im.contact_time / tc, 1.0, 1e-4);
         EXPECT_NEAR(im.rebound_speed / v, 1.0, 1e-6);  // Verlet conserves energy to O(dt^2)
       }},
      {SubModelKind::kNormal, "linear",
       [] {
         // Undamped linear oscillator: delta_max = v sqrt(m*/k), t_c = pi sqrt(m*/k).
         const auto p = pair_of(models(wd::LinearNormal::kId, wd::NoDamping::kId));
         const double v = 0.5, w = std::sqrt(p.linear_kn / kMeff);
         const Impact im = collide<wd::LinearNormal>(p, false, v, kDt);
         EXPECT_NEAR(im.max_overlap * w / v, 1.0, 1e-4);
         EXPECT_NEAR(im.contact_time * w / kPi, 1.0, 1e-4);
         EXPECT_NEAR(im.rebound_speed / v, 1.0, 1e-6);
       }},
  };
}

std::vector<Regression> damping_entries() {
  return {
      {SubModelKind::kDamping, "tsuji",
       [] {
         // Unclipped, alpha(e) of Tsuji et al. 1992 gives e (their table, 4 decimals); the
         // kernel's clipped law with the calibrated coefficient gives the configured e = 0.5.
         EXPECT_NEAR(wd::restitution_of_damping(wd::HertzNormal::kId, wd::tsuji_alpha(0.5), false),
                     0.5, 5e-5);
         const auto p = pair_of(models(wd::HertzNormal::kId, wd::TsujiDamping::kId));
         const Impact im = collide<wd::HertzNormal>(p, true, 0.5, kDt);
         // Calibration to 1e-5 in e (damping_for_restitution) plus the integration error.
         EXPECT_NEAR(im.rebound_speed / 0.5, 0.5, 1e-4);
       }},
      {SubModelKind::kDamping, "linear_viscous",
       [] {
         // Unclipped: e = exp(-pi zeta / sqrt(1 - zeta^2)) exactly (1e-6: RK4); clipped with
         // the calibrated coefficient, the kernel's law gives the configured e = 0.5.
         EXPECT_NEAR(wd::restitution_of_damping(wd::LinearNormal::kId,
                                                2 * wd::linear_damping_ratio(0.4), false),
                     0.4, 1e-6);
         const auto p = pair_of(models(wd::LinearNormal::kId, wd::LinearViscousDamping::kId));
         const Impact im = collide<wd::LinearNormal>(p, true, 0.5, kDt);
         EXPECT_NEAR(im.rebound_speed / 0.5, 0.5, 1e-4);  // as tsuji
       }},
      {SubModelKind::kDamping, "none",
       [] {
         // No dissipation: coefficient 0 and e = 1 even with damping on in the law.
         const auto p = pair_of(models(wd::HertzNormal::kId, wd::NoDamping::kId));
         EXPECT_EQ(p.damping_coeff, 0.0);
         EXPECT_FALSE(wd::is_damped(wd::NoDamping::kId));
         EXPECT_NEAR(collide<wd::HertzNormal>(p, true, 0.5, kDt).rebound_speed / 0.5, 1.0, 1e-6);
       }},
  };
}

std::vector<Regression> tangential_entries() {
  return {
      {SubModelKind::kTangential, "history",
       [] {
         const auto p = pair_of(models(wd::HertzNormal::kId, wd::NoDamping::kId));
         const double k_t = p.hertz_kt * std::sqrt(kReff * 1e-5);  // Mindlin 8 G* sqrt(R* delta)
         const double f_n = p.hertz_kn * std::sqrt(kReff * 1e-5) * 1e-5;
         // Sticking (one step of 1e-6 s at 1e-3 m/s): F_t = -k_t v_t dt (no damping).
         wd::ContactHistory h;
         auto r = wd::evaluate_contact<wd::HertzNormal, wd::NoRolling>(
             sliding_contact(Vector3d(1e-3, 0, 0), Vector3d::Zero()), p, false, true, 1e-6, h);
         EXPECT_NEAR(r.force.x() / (-k_t * 1e-9), 1.0, 1e-12);  // round-off
         // Sliding (100 m/s, trial force ~20 mu_s F_n): |F_t| = mu_s F_n (Coulomb), against the
         // motion.
         wd::ContactHistory g;
         r = wd::evaluate_contact<wd::HertzNormal, wd::NoRolling>(
             sliding_contact(Vector3d(100.0, 0, 0), Vector3d::Zero()), p, false, true, 1e-6, g);
         EXPECT_NEAR(r.force.x() / (-p.friction * f_n), 1.0, 1e-12);  // round-off
         EXPECT_NEAR(r.force.z() / f_n, 1.0, 1e-12);
       }},
      {SubModelKind::kTangential, "none",
       [] {
         // Frictionless: the force stays along n whatever the tangential velocity.
         EXPECT_FALSE(wd::is_tangential(wd::NoTangential::kId));
         const auto p = pair_of(models(wd::HertzNormal::kId, wd::NoDamping::kId));
         wd::ContactHistory h;
         const auto r = wd::evaluate_contact<wd::HertzNormal, wd::NoRolling>(
             sliding_contact(Vector3d(1.0, 0, 0), Vector3d::Zero()), p, false,
             wd::is_tangential(wd::NoTangential::kId), 1e-6, h);
         EXPECT_EQ(r.force.x(), 0.0);
         EXPECT_EQ(r.torque_i.norm(), 0.0);
       }},
  };
}

std::vector<Regression> rolling_entries() {
  return {
      {SubModelKind::kRolling, "none",
       [] {
         // No torque from a relative spin.
         const auto p = pair_of(models(wd::HertzNormal::kId, wd::NoDamping::kId));
         wd::ContactHistory h;
         const auto r = wd::evaluate_contact<wd::HertzNormal, wd::NoRolling>(
             sliding_contact(Vector3d::Zero(), Vector3d(0, 10.0, 0)), p, false, true, 1e-6, h);
         EXPECT_EQ(r.torque_i.norm(), 0.0);
       }},
      {SubModelKind::kRolling, "cdt",
       [] {
         // M = -mu_r R* F_el w/|w| (docs/models/contact.md, rolling resistance, model A).
         const auto p = pair_of(models(wd::HertzNormal::kId, wd::NoDamping::kId));
         const double f_el = p.hertz_kn * std::sqrt(kReff * 1e-5) * 1e-5;
         wd::ContactHistory h;
         const auto r = wd::evaluate_contact<wd::HertzNormal, wd::CdtRolling>(
             sliding_contact(Vector3d::Zero(), Vector3d(0, 10.0, 0)), p, false, true, 1e-6, h);
         EXPECT_NEAR(r.torque_i.y() / (-p.rolling_friction * kReff * f_el), 1.0, 1e-12);
         EXPECT_NEAR(r.torque_j.y() / (p.rolling_friction * kReff * f_el), 1.0, 1e-12);
       }},
      {SubModelKind::kRolling, "epsd",
       [] {
         // Ai et al. 2011 eq. 13-15: one step from rest, M = -k_r w dt, k_r = 2.25 k_n (mu_r
         // R*)^2; held long enough, |M| stops at mu_r R* F_el.
         const auto p = pair_of(models(wd::HertzNormal::kId, wd::NoDamping::kId));
         const double s = std::sqrt(kReff * 1e-5);
         const double k_n = p.hertz_kn * s, f_el = k_n * 1e-5;
         const double k_r = 2.25 * k_n * std::pow(p.rolling_friction * kReff, 2);
         const auto c = sliding_contact(Vector3d::Zero(), Vector3d(0, 1e-3, 0));
         wd::ContactHistory h;
         auto r =
             wd::evaluate_contact<wd::HertzNormal, wd::EpsdRolling>(c, p, false, true, 1e-6, h);
         EXPECT_NEAR(r.torque_i.y() / (-k_r * 1e-3 * 1e-6), 1.0, 1e-12);  // round-off
         // At 1 rad/s the spring reaches M_max in ~90 steps of 1e-3 s.
         const auto fast = sliding_contact(Vector3d::Zero(), Vector3d(0, 1.0, 0));
         for (int k = 0; k < 1000; ++k) {
           r = wd::evaluate_contact<wd::HertzNormal, wd::EpsdRolling>(fast, p, false, true, 1e-3,
                                                                      h);
         }
         EXPECT_NEAR(r.torque_i.norm() / (p.rolling_friction * kReff * f_el), 1.0, 1e-12);
       }},
  };
}

/// One entry per registered sub-model, by slot.
const std::vector<Regression>& regressions() {
  static const std::vector<Regression> table = [] {
    std::vector<Regression> t;
    for (auto part :
         {normal_entries(), damping_entries(), tangential_entries(), rolling_entries()}) {
      t.insert(t.end(), part.begin(), part.end());
    }
    return t;
  }();
  return table;
}

}  // namespace

TEST(ContactModels, EveryRegisteredModelHasARegressionEntry) {
  const auto& reg = wd::builtin_contact_models();
  for (auto kind : {SubModelKind::kNormal, SubModelKind::kDamping, SubModelKind::kTangential,
                    SubModelKind::kRolling}) {
    for (const auto& m : reg.models(kind)) {
      int found = 0;
      for (const auto& e : regressions()) {
        if (e.kind == kind && e.name == m.name) {
          ++found;
          SCOPED_TRACE(std::string(wd::contact_model_key(kind)) + ": " + m.name);
          e.check();
        }
      }
      EXPECT_EQ(found, 1) << wd::contact_model_key(kind) << " '" << m.name
                          << "' needs one entry in regressions() (contact_model_tests.cpp)";
    }
  }
}

TEST(ContactModels, RegressionEntriesNameRegisteredModels) {
  const auto& reg = wd::builtin_contact_models();
  for (const auto& e : regressions()) {
    EXPECT_TRUE(reg.find(e.kind, e.name).has_value())
        << wd::contact_model_key(e.kind) << " '" << e.name << "' is not registered";
  }
}

TEST(ContactModels, StoredIdsKeepTheirMeaning) {
  // Bed files written before the sub-models became types store these integers: they must
  // keep their meaning (compile-time uniqueness: contact_model_list.hpp).
  auto id = [](SubModelKind kind, const char* name) {
    return wd::builtin_contact_models().find(kind, name)->value;
  };
  EXPECT_EQ(id(SubModelKind::kNormal, "hertz"), 0);
  EXPECT_EQ(id(SubModelKind::kNormal, "linear"), 1);
  EXPECT_EQ(id(SubModelKind::kDamping, "none"), 0);
  EXPECT_EQ(id(SubModelKind::kDamping, "tsuji"), 1);
  EXPECT_EQ(id(SubModelKind::kDamping, "linear_viscous"), 2);
  EXPECT_EQ(id(SubModelKind::kTangential, "none"), 0);
  EXPECT_EQ(id(SubModelKind::kTangential, "history"), 1);
  EXPECT_EQ(id(SubModelKind::kRolling, "none"), 0);
  EXPECT_EQ(id(SubModelKind::kRolling, "cdt"), 1);
  EXPECT_EQ(id(SubModelKind::kRolling, "epsd"), 2);
  wd::ContactModels unknown;
  unknown.rolling = wd::RollingModel{99};
  EXPECT_FALSE(wd::are_registered(unknown));
  EXPECT_TRUE(wd::are_registered(wd::ContactModels{}));
}
