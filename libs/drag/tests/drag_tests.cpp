// Drag closures against analytic limits and the values of docs/models/drag.md and
// docs/models/gas.md (terminal velocity, Ergun pressure drop).
// Each tolerance says why it is what it is. "Round-off" tolerances (1e-12 .. 1e-13 relative)
// are used where the library evaluates an algebraically identical rearrangement.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "wurster/drag/drag_law.hpp"
#include "wurster/drag/kernels.hpp"

namespace wd = wurster::drag;
namespace kn = wurster::drag::kernel;

namespace {

constexpr double kPi = std::numbers::pi;
// Pellet case of docs/models/gas.md, terminal velocity: d = 1.75 mm, air at 20 C.
constexpr double kD = 1.75e-3;
constexpr double kRho = 1.2041;
constexpr double kMu = 1.813e-5;
constexpr double kRhoP = 1500.0;
constexpr double kG = 9.81;

wd::DragInput air(double eps, double w, double d = kD) {
  wd::DragInput in;
  in.gas_fraction = eps;
  in.slip_speed = w;
  in.diameter = d;
  in.gas_density = kRho;
  in.gas_viscosity = kMu;
  return in;
}

const wd::DragRegistry& registry() {
  static const wd::DragRegistry reg = [] {
    wd::DragRegistry r;
    wd::register_builtin_drag_laws(r);
    return r;
  }();
  return reg;
}

wd::DragResult eval(const std::string& model, double eps, double w, const wd::Params& p = {}) {
  return registry().create(model, p)->evaluate(air(eps, w));
}

double stokes_kp() { return 3.0 * kPi * kMu * kD; }
double vp() { return kPi * kD * kD * kD / 6.0; }

/// Bisection for a root of an increasing f on [lo, hi].
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument thrown>";
}

// ---- independent reference formulas, written straight from docs/models/drag.md --------
// They use the published (un-rearranged) forms, valid for w > 0 and 0 < phi < 1, and return
// beta. The library rearranges them (k = beta / phi, Re powers multiplied out), so agreement
// checks the algebra as well as the coefficients.

double cd_sn(double re) {
  return re <= 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
}
double cd_dv(double re) { return std::pow(0.63 + 4.8 / std::sqrt(re), 2); }

double ref_schiller_naumann(double eps, double w) {  // 1.1: K_p = F / w, F = C_D A rho w^2 / 2
  const double re = kRho * kD * w / kMu;
  const double kp = 0.5 * kRho * w * (kPi * kD * kD / 4.0) * cd_sn(re);
  return kp * (1.0 - eps) / vp();
}
double ref_ergun(double eps, double w) {  // 1.2
  const double phi = 1.0 - eps;
  return 150.0 * phi * phi * kMu / (eps * kD * kD) + 1.75 * phi * kRho * w / kD;
}
double ref_wen_yu(double eps, double w) {  // 1.3
  const double phi = 1.0 - eps;
  const double re_s = eps * kRho * kD * w / kMu;
  return 0.75 * cd_sn(re_s) * phi * eps * kRho * w / kD * std::pow(eps, -2.65);
}
double ref_gidaspow(double eps, double w) {  // 1.4
  return eps <= 0.8 ? ref_ergun(eps, w) : ref_wen_yu(eps, w);
}
double ref_min(double eps, double w) { return std::min(ref_ergun(eps, w), ref_wen_yu(eps, w)); }
double ref_syamlal_obrien(double eps, double w) {  // 1.6
  const double phi = 1.0 - eps;
  const double re = kRho * kD * w / kMu;
  const double a = std::pow(eps, 4.14);
  const double b = eps <= 0.85 ? 0.8 * std::pow(eps, 1.28) : std::pow(eps, 2.65);
  const double vr =
      0.5 * (a - 0.06 * re + std::sqrt(std::pow(0.06 * re, 2) + 0.12 * re * (2 * b - a) + a * a));
  return 0.75 * phi * eps * kRho * w / (vr * vr * kD) *
         std::pow(0.63 + 4.8 * std::sqrt(vr / re), 2);
}
double ref_di_felice(double eps, double w) {  // 1.7
  const double phi = 1.0 - eps;
  const double re_s = eps * kRho * kD * w / kMu;
  const double chi = 3.7 - 0.65 * std::exp(-0.5 * std::pow(1.5 - std::log10(re_s), 2));
  return 0.75 * cd_dv(re_s) * phi * kRho * w * std::pow(eps, 2.0 - chi) / kD;
}
double ref_koch_hill(double eps, double w) {  // 1.8
  const double phi = 1.0 - eps;
  const double re_s = eps * kRho * kD * w / kMu;
  const double f0 =
      phi < 0.4 ? (1 + 3 * std::sqrt(phi / 2) + 135.0 / 64 * phi * std::log(phi) + 16.14 * phi) /
                      (1 + 0.681 * phi - 8.48 * phi * phi + 8.16 * phi * phi * phi)
                : 10 * phi / std::pow(eps, 3);
  const double f3 = 0.0673 + 0.212 * phi + 0.0232 / std::pow(eps, 5);
  return 18 * kMu * eps * eps * phi / (kD * kD) * (f0 + 0.5 * f3 * re_s);
}
double ref_hkl_f(double phi, double re) {  // 1.9, F(phi, radius-based Re)
  const double eps = 1.0 - phi;
  const double w = std::exp(-10 * (0.4 - phi) / phi);
  const double s = 1 + 3 * std::sqrt(phi / 2) + 135.0 / 64 * phi * std::log(phi);
  const double f0 = phi < 0.4
                        ? (1 - w) * (s + 17.14 * phi) /
                                  (1 + 0.681 * phi - 8.48 * phi * phi + 8.16 * std::pow(phi, 3)) +
                              w * 10 * phi / std::pow(eps, 3)
                        : 10 * phi / std::pow(eps, 3);
  const double f1 = phi <= 0.1 ? std::sqrt(2 / phi) / 40 : 0.11 + 5.1e-4 * std::exp(11.6 * phi);
  const double f2 = phi < 0.4
                        ? (1 - w) * (s + 17.89 * phi) /
                                  (1 + 0.681 * phi - 11.03 * phi * phi + 15.41 * std::pow(phi, 3)) +
                              w * 10 * phi / std::pow(eps, 3)
                        : 10 * phi / std::pow(eps, 3);
  const double f3 =
      phi < 0.0953 ? 0.9351 * phi + 0.03667 : 0.0673 + 0.212 * phi + 0.0232 / std::pow(eps, 5);
  if (phi <= 0.01) {
    const double re_t1 = (f2 - 1) / (3.0 / 8 - f3);
    return re <= re_t1 ? 1 + 3.0 / 8 * re : f2 + f3 * re;
  }
  const double re_t2 = (f3 + std::sqrt(f3 * f3 - 4 * f1 * (f0 - f2))) / (2 * f1);
  return re <= re_t2 ? f0 + f1 * re * re : f2 + f3 * re;
}
double ref_hill_koch_ladd(double eps, double w) {
  const double phi = 1.0 - eps;
  const double re = eps * kRho * kD * w / (2 * kMu);
  return 18 * kMu * eps * eps * phi / (kD * kD) * ref_hkl_f(phi, re);
}
double ref_beetstra_f(double phi, double re) {  // 1.10
  const double eps = 1.0 - phi;
  return 10 * phi / (eps * eps) + eps * eps * (1 + 1.5 * std::sqrt(phi)) +
         0.413 * re / (24 * eps * eps) * (1 / eps + 3 * eps * phi + 8.4 * std::pow(re, -0.343)) /
             (1 + std::pow(10.0, 3 * phi) * std::pow(re, -(1 + 4 * phi) / 2));
}
double ref_beetstra(double eps, double w) {
  const double phi = 1.0 - eps;
  const double re_s = eps * kRho * kD * w / kMu;
  return 18 * kMu * eps * phi / (kD * kD) * ref_beetstra_f(phi, re_s);
}
double ref_tang(double eps, double w) {  // 1.12
  const double phi = 1.0 - eps;
  const double re = eps * kRho * kD * w / kMu;
  const double f = 10 * phi / (eps * eps) + eps * eps * (1 + 1.5 * std::sqrt(phi)) +
                   re * (0.11 * phi * (1 + phi) - 0.00456 / std::pow(eps, 4) +
                         (0.169 * eps + 0.0644 / std::pow(eps, 4)) * std::pow(re, -0.343));
  return 18 * kMu * eps * phi / (kD * kD) * f;
}

const std::map<std::string, std::function<double(double, double)>>& reference_table() {
  static const std::map<std::string, std::function<double(double, double)>> table = {
      {"schiller_naumann", ref_schiller_naumann},
      {"ergun", ref_ergun},
      {"wen_yu", ref_wen_yu},
      {"gidaspow", ref_gidaspow},
      {"min", ref_min},
      {"syamlal_obrien", ref_syamlal_obrien},
      {"di_felice", ref_di_felice},
      {"koch_hill", ref_koch_hill},
      {"hill_koch_ladd", ref_hill_koch_ladd},
      {"beetstra", ref_beetstra},
      {"tang", ref_tang},
  };
  return table;
}

}  // namespace

// ============================ registry-wide checks =========================================

// Every registered model must have an independent reference formula above; the points cover
// both Ergun/Wen-Yu branches (switch 0.8), both Syamlal B branches (0.85), the Koch-Hill and
// HKL phi >= 0.4 branch (eps 0.42) and the HKL phi <= 0.01 branch (eps 0.995), and the
// Schiller-Naumann Re > 1000 branch (w = 12 m/s gives Re_i = 1394).
TEST(Registry, EveryModelMatchesItsReferenceFormula) {
  const std::vector<double> eps_points = {0.42, 0.6, 0.75, 0.83, 0.9, 0.97, 0.995};
  const std::vector<double> w_points = {0.05, 1.0, 7.95, 12.0};
  ASSERT_FALSE(registry().entries().empty());
  for (const auto& entry : registry().entries()) {
    const auto it = reference_table().find(entry.name);
    ASSERT_NE(it, reference_table().end())
        << "drag law '" << entry.name << "' has no regression entry in reference_table()";
    const auto law = registry().create(entry.name);
    for (double eps : eps_points) {
      for (double w : w_points) {
        const double expected = it->second(eps, w);
        const double got = law->evaluate(air(eps, w)).beta;
        // 1e-10 relative: the library uses rearranged but identical algebra (round-off ~1e-15
        // amplified by pow/exp); any coefficient change shows up at >= 1e-4.
        EXPECT_NEAR(got, expected, 1e-10 * expected) << entry.name << " eps=" << eps << " w=" << w;
      }
    }
  }
}

// The per-particle coefficient follows model A, K_p = beta V_p / phi (docs/models/drag.md,
// conventions).
TEST(Registry, BetaAndKpAreModelAConsistent) {
  for (const auto& entry : registry().entries()) {
    const auto law = registry().create(entry.name);
    for (double eps : {0.4, 0.55, 0.7, 0.8, 0.85, 0.93, 0.999}) {
      for (double w : {0.0, 0.3, 2.0, 9.0}) {
        const auto r = law->evaluate(air(eps, w));
        // Round-off: the two are phi k and V_p k from the same k.
        EXPECT_NEAR(r.beta * vp(), r.k_p * (1.0 - eps), 1e-13 * r.k_p)
            << entry.name << " eps=" << eps << " w=" << w;
      }
    }
  }
}

// phi -> 0: beta -> 0 and K_p -> the law's single-particle value, with no 0/0. At w = 0 that
// value, in units of Stokes drag 3 pi mu d, is: 1 for laws built on Schiller-Naumann (C_D Re/24
// -> 1) or on Stokes-limit resolved simulations (BVK, Tang, Koch-Hill, HKL: F -> 1); 0.96 =
// 4.8^2/24 for the Dallavalle-based laws (Di Felice, Syamlal-O'Brien at V_r = 1); 0 for Ergun
// and Min, whose only term left at phi = 0 is 1.75 rho w / d (the caveat of docs/models/drag.md,
// Min).
TEST(Registry, SingleParticleLimitAtGasFractionOne) {
  const std::map<std::string, double> expected = {
      {"schiller_naumann", 1.0}, {"ergun", 0.0},     {"wen_yu", 1.0},
      {"gidaspow", 1.0},         {"min", 0.0},       {"syamlal_obrien", 0.96},
      {"di_felice", 0.96},       {"koch_hill", 1.0}, {"hill_koch_ladd", 1.0},
      {"beetstra", 1.0},         {"tang", 1.0}};
  for (const auto& entry : registry().entries()) {
    const auto it = expected.find(entry.name);
    ASSERT_NE(it, expected.end()) << "no single-particle limit listed for " << entry.name;
    const auto r = eval(entry.name, 1.0, 0.0);
    EXPECT_EQ(r.beta, 0.0) << entry.name;
    // Exact limits, evaluated through a few multiplications: round-off.
    EXPECT_NEAR(r.k_p / stokes_kp(), it->second, 1e-12) << entry.name;
    // And approaching eps = 1 from below is continuous (phi = 1e-12: O(sqrt(phi)) = 1e-6).
    const auto near = eval(entry.name, 1.0 - 1e-12, 0.0);
    EXPECT_NEAR(near.k_p / stokes_kp(), it->second, 1e-5) << entry.name;
  }
}

// w = 0 must be finite (no Re^-0.343 or 1/Re blow-up) and equal to the w -> 0 limit.
TEST(Registry, ZeroSlipIsFiniteAndIsTheLimit) {
  for (const auto& entry : registry().entries()) {
    const auto law = registry().create(entry.name);
    for (double eps : {0.4, 0.6, 0.8, 0.81, 0.95, 1.0}) {
      const auto at0 = law->evaluate(air(eps, 0.0));
      const auto tiny = law->evaluate(air(eps, 1e-12));
      EXPECT_TRUE(std::isfinite(at0.beta) && std::isfinite(at0.k_p)) << entry.name;
      EXPECT_GE(at0.k_p, 0.0) << entry.name;
      // w = 1e-12 m/s is Re_i = 1.2e-10. The slowest leading correction is the sqrt(Re) of
      // Dallavalle's C_D: 2 * 0.63 sqrt(Re) / (4.8 sqrt(V_r)) <= 1.9e-5 (Syamlal, eps = 0.4,
      // V_r = eps^4.14); Re^0.657 and Re^0.687 terms are ~1e-7. Hence 1e-4.
      EXPECT_NEAR(at0.k_p, tiny.k_p, 1e-4 * std::max(stokes_kp(), at0.k_p))
          << entry.name << " eps=" << eps;
    }
  }
}

// The drag force K_p w grows with the slip for every law (a physical sanity check, and one
// that catches a wrong branch in the piecewise laws).
TEST(Registry, DragForceIncreasesWithSlip) {
  for (const auto& entry : registry().entries()) {
    const auto law = registry().create(entry.name);
    for (double eps : {0.41, 0.6, 0.79, 0.9, 0.995, 1.0}) {
      double previous = -1.0;
      for (double w = 0.0; w <= 20.0; w += 0.01) {
        const double force = law->evaluate(air(eps, w)).k_p * w;
        ASSERT_GE(force, previous) << entry.name << " eps=" << eps << " w=" << w;
        previous = force;
      }
    }
  }
}

TEST(Registry, RejectsInputsOutOfDomainNamingThem) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Bad {
    wd::DragInput in;
    std::string field;
    std::string value;
  };
  auto with = [](auto mutate) {
    wd::DragInput in = air(0.6, 1.0);
    mutate(in);
    return in;
  };
  const std::vector<Bad> cases = {
      {with([](wd::DragInput& i) { i.gas_fraction = 0.0; }), "gas_fraction", "= 0 "},
      {with([](wd::DragInput& i) { i.gas_fraction = 1.5; }), "gas_fraction", "1.5"},
      {with([&](wd::DragInput& i) { i.gas_fraction = nan; }), "gas_fraction", "nan"},
      {with([](wd::DragInput& i) { i.diameter = 0.0; }), "diameter", "= 0 "},
      {with([](wd::DragInput& i) { i.diameter = -1e-3; }), "diameter", "-0.001"},
      {with([](wd::DragInput& i) { i.gas_density = 0.0; }), "gas_density", "= 0 "},
      {with([](wd::DragInput& i) { i.gas_viscosity = -2.0; }), "gas_viscosity", "-2"},
      {with([](wd::DragInput& i) { i.slip_speed = -0.5; }), "slip_speed", "-0.5"},
      {with([](wd::DragInput& i) { i.slip_speed = std::numeric_limits<double>::infinity(); }),
       "slip_speed", "inf"},
  };
  for (const auto& entry : registry().entries()) {
    const auto law = registry().create(entry.name);
    for (const auto& c : cases) {
      const std::string msg = message_of([&] { (void)law->evaluate(c.in); });
      EXPECT_NE(msg.find(c.field), std::string::npos) << entry.name << ": " << msg;
      EXPECT_NE(msg.find(c.value), std::string::npos) << entry.name << ": " << msg;
    }
  }
}

// evaluate_batch (the coupler's per-particle loop) is bitwise evaluate per state, for every
// registered law and the non-default switches (Gidaspow blend, Di Felice with Schiller-
// Naumann C_D, sphericity): states over both sides of every branch switch of the reference
// test above, w = 0, eps = 1 and three diameters, changing from state to state and in runs.
TEST(Registry, BatchIsBitwiseThePerStateEvaluation) {
  std::vector<wd::DragInput> in;
  for (double eps : {0.36, 0.42, 0.6, 0.75, 0.79999, 0.8, 0.80001, 0.83, 0.85, 0.9, 0.995, 1.0}) {
    for (double w : {0.0, 0.05, 1.0, 7.95, 12.0}) {
      for (double d : {0.5e-3, kD, 2.65e-3}) in.push_back(air(eps, w, d));
    }
  }
  // The same states again with runs of one diameter (the batch keeps V_p of the last one).
  const std::size_t first_pass = in.size();
  for (double d : {0.5e-3, kD, 2.65e-3}) {
    for (std::size_t i = 0; i < first_pass; ++i) {
      if (in[i].diameter == d) in.push_back(in[i]);
    }
  }
  std::vector<std::pair<std::string, wd::Params>> laws;
  for (const auto& entry : registry().entries()) laws.emplace_back(entry.name, wd::Params{});
  laws.emplace_back("gidaspow", wd::Params{{"blend", 1.0}});
  laws.emplace_back("gidaspow", wd::Params{{"sphericity", 0.8}, {"switch_gas_fraction", 0.7}});
  laws.emplace_back("di_felice", wd::Params{{"cd_schiller_naumann", 1.0}});
  laws.emplace_back("ergun", wd::Params{{"sphericity", 0.9}});
  for (const auto& [name, params] : laws) {
    const auto law = registry().create(name, params);
    std::vector<wd::DragResult> out(in.size(), wd::DragResult{-1.0, -1.0});
    law->evaluate_batch(in, out);
    for (std::size_t i = 0; i < in.size(); ++i) {
      const auto one = law->evaluate(in[i]);
      // Bitwise: the same operations on the same values (== would also take -0 for +0).
      EXPECT_EQ(std::bit_cast<std::uint64_t>(one.beta), std::bit_cast<std::uint64_t>(out[i].beta))
          << name << " state " << i << ": " << one.beta << " vs " << out[i].beta;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(one.k_p), std::bit_cast<std::uint64_t>(out[i].k_p))
          << name << " state " << i << ": " << one.k_p << " vs " << out[i].k_p;
    }
  }
}

// A batch refuses its first input outside the domain with evaluate's message for that input,
// and a result span of the wrong size; a law without its own batch (the default, a loop over
// evaluate) does the same.
TEST(Registry, BatchRejectsItsFirstBadInputAsEvaluateDoes) {
  struct Halving final : wd::DragLaw {  // any law that relies on the default evaluate_batch
    [[nodiscard]] std::string_view name() const override { return "halving"; }
    [[nodiscard]] wd::DragResult evaluate(const wd::DragInput& in) const override {
      wd::validate(in);
      return {0.5 * in.slip_speed, in.gas_fraction};
    }
  };
  std::vector<wd::DragInput> in(12, air(0.6, 1.0));
  in[5].slip_speed = -0.25;
  in[9].gas_fraction = 1.5;
  std::vector<wd::DragResult> out(in.size());
  std::vector<std::unique_ptr<wd::DragLaw>> laws;
  for (const auto& entry : registry().entries()) laws.push_back(registry().create(entry.name));
  laws.push_back(std::make_unique<Halving>());
  for (const auto& law : laws) {
    const std::string first = message_of([&] { (void)law->evaluate(in[5]); });
    ASSERT_NE(first.find("slip_speed"), std::string::npos) << first;
    EXPECT_EQ(message_of([&] { law->evaluate_batch(in, out); }), first) << law->name();
    const std::string second = message_of([&] { (void)law->evaluate(in[9]); });
    EXPECT_EQ(message_of([&] {
                law->evaluate_batch(std::span(in).subspan(6), std::span(out).subspan(6));
              }),
              second)
        << law->name();
    std::vector<wd::DragResult> short_out(3);
    const std::string size =
        message_of([&] { law->evaluate_batch(std::span(in).first(4), short_out); });
    EXPECT_NE(size.find("4 inputs but room for 3"), std::string::npos)
        << law->name() << ": " << size;
  }
  const std::vector<wd::DragInput> good(3, air(0.7, 2.0));
  std::vector<wd::DragResult> r(3);
  Halving{}.evaluate_batch(good, r);
  EXPECT_EQ(r[2].beta, 1.0);
  EXPECT_EQ(r[2].k_p, 0.7);
}

TEST(Registry, ListsModelsInOrderWithDocsAndSaneParameterBlocks) {
  const std::vector<std::string> expected = {
      "schiller_naumann", "ergun",     "wen_yu",         "gidaspow", "min", "syamlal_obrien",
      "di_felice",        "koch_hill", "hill_koch_ladd", "beetstra", "tang"};
  ASSERT_EQ(registry().entries().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& e = registry().entries()[i];
    EXPECT_EQ(e.name, expected[i]);
    EXPECT_NE(e.doc.find("docs/models/drag.md"), std::string::npos) << e.name;
    EXPECT_FALSE(e.reynolds.empty()) << e.name;
    EXPECT_EQ(registry().create(e.name)->name(), e.name);
    for (const auto& p : e.params) {
      EXPECT_LE(p.min, p.default_value) << e.name << "." << p.name;
      EXPECT_LE(p.default_value, p.max) << e.name << "." << p.name;
      EXPECT_FALSE(p.doc.empty()) << e.name << "." << p.name;
    }
  }
  EXPECT_EQ(registry().find("nope"), nullptr);
  EXPECT_NE(registry().names().find("schiller_naumann, ergun"), std::string::npos);
}

TEST(Registry, UnknownNameListsAllNames) {
  const std::string msg = message_of([] { (void)registry().create("gidaspw"); });
  EXPECT_NE(msg.find("gidaspw"), std::string::npos) << msg;
  for (const auto& e : registry().entries()) {
    EXPECT_NE(msg.find(e.name), std::string::npos) << msg;
  }
}

TEST(Registry, UnknownParameterListsValidParameters) {
  std::string msg = message_of([] { (void)registry().create("gidaspow", {{"swich", 0.8}}); });
  for (const char* p : {"swich", "switch_gas_fraction", "blend", "sphericity"}) {
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
  }
  msg = message_of([] { (void)registry().create("beetstra", {{"c1", 0.8}}); });
  EXPECT_NE(msg.find("(none)"), std::string::npos) << msg;
}

TEST(Registry, OutOfRangeParameterNamesRange) {
  std::string msg = message_of([] {
    (void)registry().create("gidaspow", {{"switch_gas_fraction", 1.5}});
  });
  EXPECT_NE(msg.find("switch_gas_fraction"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1.5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[0.4, 1]"), std::string::npos) << msg;
  msg = message_of([] {
    (void)registry().create("syamlal_obrien", {{"c1", std::numeric_limits<double>::quiet_NaN()}});
  });
  EXPECT_NE(msg.find("[0.01, 5]"), std::string::npos) << msg;
  // 0/1 switches refuse values in between.
  msg = message_of([] { (void)registry().create("gidaspow", {{"blend", 0.5}}); });
  EXPECT_NE(msg.find("must be 0 or 1"), std::string::npos) << msg;
}

TEST(Registry, DuplicateNameIsALogicError) {
  wd::DragRegistry r;
  wd::register_builtin_drag_laws(r);
  auto entry = r.entries().front();
  EXPECT_THROW(r.add(entry), std::logic_error);
}

TEST(Registry, ParametersReachTheKernel) {
  // Defaults are the MFiX values; a changed value changes the result exactly as the kernel.
  const auto in = air(0.6, 1.0);
  EXPECT_EQ(registry().create("syamlal_obrien")->evaluate(in).beta,
            0.4 * kn::syamlal_obrien(in, 0.8, 2.65));
  EXPECT_EQ(registry().create("syamlal_obrien", {{"c1", 0.9}})->evaluate(in).beta,
            0.4 * kn::syamlal_obrien(in, 0.9, 2.65));
  EXPECT_EQ(registry().create("ergun", {{"sphericity", 0.8}})->evaluate(in).beta,
            0.4 * kn::ergun(in, 0.8));
}

// ============================ Schiller-Naumann =============================================

// docs/models/drag.md, single-sphere drag coefficients: C_D(1) = 24 (1 + 0.15) = 27.6. Round-off.
TEST(SchillerNaumann, CdAtReOne) { EXPECT_NEAR(wd::cd_schiller_naumann(1.0), 27.6, 1e-12 * 27.6); }

// Stokes limit C_D Re -> 24 and the high-Re plateau 0.44.
TEST(SchillerNaumann, LimitsAndTheJumpAtReThousand) {
  EXPECT_NEAR(wd::cd_schiller_naumann(1e-10) * 1e-10, 24.0, 1e-5);  // 0.15 Re^0.687 ~ 2e-8
  EXPECT_DOUBLE_EQ(wd::cd_schiller_naumann(1000.0 * (1 + 1e-12)), 0.44);
  EXPECT_DOUBLE_EQ(wd::cd_schiller_naumann(5e4), 0.44);
  // The correlation is not continuous at Re = 1000: 24/1000 (1 + 0.15 1000^0.687) = 0.43829
  // against 0.44 above, a 0.39 % jump shared by MFiX and OpenFOAM. We note it, and check it
  // stays that small (it is inherent to the law, not an implementation error).
  const double below = wd::cd_schiller_naumann(1000.0);
  EXPECT_NEAR(below, 0.024 * (1.0 + 0.15 * std::pow(1000.0, 0.687)), 1e-15);
  EXPECT_NEAR(below, 0.43829, 5e-6);  // 5 significant figures
  EXPECT_LT(std::abs(0.44 - below) / 0.44, 0.005);
  EXPECT_THROW((void)wd::cd_schiller_naumann(0.0), std::invalid_argument);
  EXPECT_THROW((void)wd::cd_schiller_naumann(-1.0), std::invalid_argument);
  EXPECT_THROW((void)wd::cd_schiller_naumann(std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
}

// docs/models/gas.md, terminal velocity: v_t = 7.95 m/s for d = 1.75 mm, rho_p = 1500, air 20 C.
// Solved here as the force balance K_p(v) v = V_p (rho_p - rho) g with the library's K_p (eps = 1,
// single sphere). Tolerance 0.005 m/s: the table gives three significant figures (the result with
// g = 9.81 is 7.9518, with g = 9.80665 it is 7.9501; both round to 7.95).
TEST(SchillerNaumann, TerminalVelocityOfThePellet) {
  const auto law = registry().create("schiller_naumann");
  const double weight = vp() * (kRhoP - kRho) * kG;
  const double vt =
      bisect([&](double v) { return law->evaluate(air(1.0, v)).k_p * v - weight; }, 0.0, 100.0);
  EXPECT_NEAR(vt, 7.95, 0.005);
  // Re_t = 924 < 1000: the answer lies on the correlation branch, not the 0.44 plateau.
  EXPECT_LT(kRho * kD * vt / kMu, 1000.0);
}

TEST(SchillerNaumann, NoVoidageCorrection) {
  // K_p depends on w only, and beta = K_p phi / V_p (round-off).
  const auto a = eval("schiller_naumann", 0.5, 2.0);
  const auto b = eval("schiller_naumann", 0.95, 2.0);
  EXPECT_DOUBLE_EQ(a.k_p, b.k_p);
  EXPECT_NEAR(a.beta, a.k_p * 0.5 / vp(), 1e-13 * a.beta);
  EXPECT_DOUBLE_EQ(eval("schiller_naumann", 0.7, 0.0).k_p, stokes_kp());
}

// ============================ Ergun ========================================================

// docs/models/drag.md, conventions; docs/models/gas.md, Ergun pressure drop: in a fixed bed -grad p
// = beta U / eps^2 (w = U / eps), which must give the Ergun equation exactly. Round-off tolerance.
TEST(Ergun, ReproducesErgunPressureDrop) {
  const auto law = registry().create("ergun");
  for (double eps : {0.36, 0.4, 0.45, 0.55, 0.7}) {
    for (double u : {0.01, 0.3, 0.69, 2.0}) {
      const double phi = 1.0 - eps;
      const double dp_dx = 150 * kMu * u * phi * phi / (std::pow(eps, 3) * kD * kD) +
                           1.75 * kRho * u * u * phi / (std::pow(eps, 3) * kD);
      const double beta = law->evaluate(air(eps, u / eps)).beta;
      EXPECT_NEAR(beta * u / (eps * eps), dp_dx, 1e-13 * dp_dx) << eps << " " << u;
    }
  }
}

// docs/models/gas.md, terminal velocity table: U_mf from Ergun at eps_mf = 0.40 is 0.690 m/s for
// the 1.75 mm pellet at 20 C (and Ar = 2.89e5). U_mf is where the bed weight per volume balances
// the Ergun pressure gradient: beta U / eps^2 = phi (rho_p - rho) g. Tolerance: 3 significant
// figures.
TEST(Ergun, MinimumFluidizationVelocityOfThePellet) {
  const auto law = registry().create("ergun");
  const double eps = 0.4;
  const double phi = 1.0 - eps;
  const double umf = bisect(
      [&](double u) {
        return law->evaluate(air(eps, u / eps)).beta * u / (eps * eps) - phi * (kRhoP - kRho) * kG;
      },
      0.0, 10.0);
  EXPECT_NEAR(umf, 0.690, 0.0005);
  const double ar = std::pow(kD, 3) * kRho * (kRhoP - kRho) * kG / (kMu * kMu);
  EXPECT_NEAR(ar, 2.89e5, 0.005e5);
}

// Sphericity: docs/models/gas.md, Wen-Yu U_mf gives the general Ergun balance
//   1.75 Re^2 / (psi eps^3) + 150 (1 - eps) Re / (psi^2 eps^3) = Ar, Re = rho d U / mu;
// the U_mf found with the library's Ergun at psi = 0.8 must satisfy it (root accuracy).
TEST(Ergun, SphericityFollowsTheGeneralErgunForm) {
  const double psi = 0.8;
  const double eps = 0.45;
  const double phi = 1.0 - eps;
  const auto law = registry().create("ergun", {{"sphericity", psi}});
  const double umf = bisect(
      [&](double u) {
        return law->evaluate(air(eps, u / eps)).beta * u / (eps * eps) - phi * (kRhoP - kRho) * kG;
      },
      0.0, 10.0);
  const double re = kRho * kD * umf / kMu;
  const double ar = std::pow(kD, 3) * kRho * (kRhoP - kRho) * kG / (kMu * kMu);
  const double lhs =
      1.75 * re * re / (psi * std::pow(eps, 3)) + 150 * phi * re / (psi * psi * std::pow(eps, 3));
  EXPECT_NEAR(lhs, ar, 1e-9 * ar);
}

// ============================ Wen-Yu, Di Felice, Gidaspow, Min =============================

// docs/models/drag.md, Di Felice: Wen-Yu is Di Felice with chi = 3.65 (and the Schiller-Naumann C_D
// that Wen-Yu uses). Constructed two ways:
//  (a) the Di Felice kernel with chi fixed at 3.65: identical algebra, round-off;
//  (b) the registered di_felice (cd_schiller_naumann = 1) at the two Re_s where its own chi
//      equals 3.65: (1.5 - log10 Re_s)^2 = 2 ln 13, i.e. Re_s = 10^(1.5 -+ sqrt(2 ln 13)).
TEST(WenYu, IsDiFeliceWithChiFixedAt365) {
  for (double eps : {0.4, 0.7, 0.85, 0.99, 1.0}) {
    for (double w : {0.0, 0.1, 1.0, 10.0, 30.0}) {
      const auto in = air(eps, w);
      const double wy = kn::wen_yu(in);
      EXPECT_NEAR(kn::di_felice_with_chi(in, 3.65, wd::SingleSphereCd::schiller_naumann), wy,
                  1e-13 * wy);
    }
  }
  const auto di_felice_sn = registry().create("di_felice", {{"cd_schiller_naumann", 1.0}});
  const auto wen_yu = registry().create("wen_yu");
  for (double sign : {-1.0, 1.0}) {
    const double re_s = std::pow(10.0, 1.5 + sign * std::sqrt(2.0 * std::log(13.0)));
    EXPECT_NEAR(kn::di_felice_chi(re_s), 3.65, 1e-13);
    for (double eps : {0.5, 0.8, 0.95}) {
      const double w = re_s * kMu / (eps * kRho * kD);
      const double expected = wen_yu->evaluate(air(eps, w)).beta;
      // chi is 3.65 to ~1e-15, entering as eps^-chi: 1e-12 relative.
      EXPECT_NEAR(di_felice_sn->evaluate(air(eps, w)).beta, expected, 1e-12 * expected);
    }
  }
}

// At eps = 1 Wen-Yu has Re_s = Re_i and eps^-2.65 = 1: it is the single-sphere law.
TEST(WenYu, SingleParticleIsSchillerNaumann) {
  for (double w : {0.0, 0.5, 5.0, 15.0}) {
    EXPECT_NEAR(eval("wen_yu", 1.0, w).k_p, eval("schiller_naumann", 1.0, w).k_p,
                1e-13 * eval("schiller_naumann", 1.0, w).k_p);
  }
}

// docs/models/drag.md, Di Felice: chi has its minimum 3.05 at log10 Re_s = 1.5 and tends to 3.7 at
// both ends.
TEST(DiFelice, ExponentAndSingleSphereLimit) {
  EXPECT_NEAR(kn::di_felice_chi(std::pow(10.0, 1.5)), 3.05, 1e-14);
  EXPECT_EQ(kn::di_felice_chi(0.0), 3.7);
  EXPECT_NEAR(kn::di_felice_chi(1e-8), 3.7, 1e-12);
  EXPECT_NEAR(kn::di_felice_chi(1e9), 3.7, 1e-12);
  // At eps = 1 the voidage function is 1 and the law is the Dallavalle single sphere:
  // K_p = C_D (pi d^2 / 4) rho w / 2, C_D = (0.63 + 4.8 / sqrt(Re))^2. Round-off.
  for (double w : {0.2, 2.0, 8.0}) {
    const double re = kRho * kD * w / kMu;
    const double kp = cd_dv(re) * kPi * kD * kD / 4.0 * kRho * w / 2.0;
    EXPECT_NEAR(eval("di_felice", 1.0, w).k_p, kp, 1e-13 * kp);
    EXPECT_NEAR(eval("syamlal_obrien", 1.0, w).k_p, kp, 1e-12 * kp);  // V_r = 1 at eps = 1
    // MFiX variant (Schiller-Naumann C_D) is then the Schiller-Naumann sphere.
    EXPECT_NEAR(eval("di_felice", 1.0, w, {{"cd_schiller_naumann", 1.0}}).k_p,
                eval("schiller_naumann", 1.0, w).k_p, 1e-13 * kp);
  }
}

// docs/models/drag.md, Gidaspow: Ergun for eps <= 0.8 (MFiX "EPg <= 0.8"), Wen-Yu above. Exact
// equality: the same kernel is called.
TEST(Gidaspow, IsErgunBelowTheSwitchAndWenYuAbove) {
  for (double w : {0.0, 0.5, 3.0}) {
    for (double eps : {0.4, 0.6, 0.8}) {
      EXPECT_EQ(eval("gidaspow", eps, w).beta, eval("ergun", eps, w).beta) << eps;
    }
    for (double eps : {0.800001, 0.9, 0.99, 1.0}) {
      EXPECT_EQ(eval("gidaspow", eps, w).beta, eval("wen_yu", eps, w).beta) << eps;
    }
    // The switch is a parameter.
    EXPECT_EQ(eval("gidaspow", 0.75, w, {{"switch_gas_fraction", 0.7}}).beta,
              eval("wen_yu", 0.75, w).beta);
    EXPECT_EQ(eval("gidaspow", 0.85, w, {{"switch_gas_fraction", 0.9}}).beta,
              eval("ergun", 0.85, w).beta);
  }
}

// MFiX DRAG_GIDASPOW_BLEND: psi = arctan(262.5 (eps - 0.8)) / pi + 0.5. At the switch psi = 1/2;
// the blend is continuous where the sharp switch jumps by ~40 % (at w = 1 m/s: Ergun 285,
// Wen-Yu 168 kg m^-3 s^-1); far from the switch it returns the branches.
TEST(Gidaspow, BlendIsContinuousAndReturnsTheBranches) {
  const wd::Params blend = {{"blend", 1.0}};
  const double w = 1.0;
  const double er = eval("ergun", 0.8, w).beta;
  const double wy = eval("wen_yu", 0.8, w).beta;
  EXPECT_NEAR(eval("gidaspow", 0.8, w, blend).beta, 0.5 * (er + wy), 1e-13 * er);
  EXPECT_GT(std::abs(er - wy) / er, 0.3);  // the jump the blend removes
  // Max slope of psi is 262.5/pi = 83.6 per unit eps, so a 1e-5 step moves psi by <= 8.4e-4
  // and beta by < 1e-3 relative; the sharp switch moves it by 40 % in one step.
  double previous = eval("gidaspow", 0.7, w, blend).beta;
  for (double eps = 0.7 + 1e-5; eps <= 0.9; eps += 1e-5) {
    const double beta = eval("gidaspow", eps, w, blend).beta;
    ASSERT_LT(std::abs(beta - previous) / previous, 1e-3) << eps;
    previous = beta;
  }
  // psi(0.5) = 1/(78.75 pi) = 0.004 and 1 - psi(0.95) = 1/(39.4 pi) = 0.008: within 1 %.
  EXPECT_NEAR(eval("gidaspow", 0.5, w, blend).beta, eval("ergun", 0.5, w).beta,
              0.01 * eval("ergun", 0.5, w).beta);
  EXPECT_NEAR(eval("gidaspow", 0.95, w, blend).beta, eval("wen_yu", 0.95, w).beta,
              0.01 * eval("wen_yu", 0.95, w).beta);
  EXPECT_NEAR(kn::gidaspow_blend_weight(0.8, 0.8), 0.5, 1e-15);
}

// docs/models/drag.md, Min: Min is never above either branch and equals one of them.
TEST(Min, IsTheSmallerOfErgunAndWenYu) {
  for (double eps = 0.36; eps <= 1.0; eps += 0.02) {
    for (double w : {0.0, 0.05, 0.5, 2.0, 10.0}) {
      const double m = eval("min", eps, w).beta;
      const double er = eval("ergun", eps, w).beta;
      const double wy = eval("wen_yu", eps, w).beta;
      EXPECT_LE(m, er);
      EXPECT_LE(m, wy);
      EXPECT_TRUE(m == er || m == wy);
    }
  }
}

// docs/models/drag.md, Min caveat [computed]: at eps = 0.95, w = 0.05 m/s Min gives 5.3 against 9.1
// for Wen-Yu (the pellet in air). Tolerance: the two significant figures given.
TEST(Min, ReproducesTheDiluteCaveat) {
  EXPECT_NEAR(eval("min", 0.95, 0.05).beta, 5.3, 0.05);
  EXPECT_NEAR(eval("wen_yu", 0.95, 0.05).beta, 9.1, 0.05);
}

// ============================ Syamlal-O'Brien ==============================================

// docs/models/drag.md, Syamlal-O'Brien, limits that follow from the V_r formula:
//   eps = 1: A = B = 1 and V_r = [1 - x + (1 + x)] / 2 = 1 for every Re (single sphere);
//   Re = 0: V_r = A = eps^4.14 (the Richardson-Zaki exponent of the law);
//   Re -> inf: V_r -> B (next term O(1/Re)).
TEST(SyamlalOBrien, TerminalVelocityRatioLimits) {
  for (double re : {0.0, 1.0, 100.0, 1e4, 1e7}) {
    EXPECT_NEAR(kn::syamlal_obrien_vr(1.0, re), 1.0, 1e-12) << re;
  }
  for (double eps : {0.4, 0.7, 0.9}) {
    EXPECT_NEAR(kn::syamlal_obrien_vr(eps, 0.0), std::pow(eps, 4.14), 1e-15);
    const double b = eps <= 0.85 ? 0.8 * std::pow(eps, 1.28) : std::pow(eps, 2.65);
    EXPECT_NEAR(kn::syamlal_obrien_vr(eps, 1e9), b, 1e-6 * b);
    // The library's cancellation-free form agrees with the direct formula at moderate Re.
    for (double re : {0.5, 20.0, 500.0}) {
      const double a = std::pow(eps, 4.14);
      const double direct =
          0.5 *
          (a - 0.06 * re + std::sqrt(std::pow(0.06 * re, 2) + 0.12 * re * (2 * b - a) + a * a));
      EXPECT_NEAR(kn::syamlal_obrien_vr(eps, re), direct, 1e-12 * direct);
    }
  }
  // B is continuous at 0.85 to 0.05 % with the default c1, d1 (0.8 * 0.85^1.28 = 0.6498 vs
  // 0.85^2.65 = 0.6501): the MFiX defaults are calibrated for that.
  EXPECT_NEAR(0.8 * std::pow(0.85, 1.28), std::pow(0.85, 2.65), 5e-4);
}

// ============================ resolved-simulation laws =====================================

// docs/models/drag.md, Tang "Check": BVK F = 1.016 at phi = 1e-4 and Re -> 0 (three decimals given,
// so +-5e-4), and F -> 1 as phi -> 0.
TEST(Beetstra, PublishedLowConcentrationValues) {
  EXPECT_NEAR(kn::beetstra_f(1e-4, 0.0), 1.016, 5e-4);
  EXPECT_NEAR(kn::beetstra_f(1e-4, 1e-12), 1.016, 5e-4);
  EXPECT_NEAR(kn::beetstra_f(1e-10, 0.0), 1.0, 1e-4);  // leading correction 1.5 sqrt(phi)
  EXPECT_DOUBLE_EQ(kn::beetstra_f(0.0, 0.0), 1.0);
  // Through the registry: K_p = 3 pi mu d eps F.
  const auto r = eval("beetstra", 1.0 - 1e-4, 0.0);
  EXPECT_NEAR(r.k_p / (stokes_kp() * (1.0 - 1e-4)), 1.016, 5e-4);
}

// BVK, Tang, Koch-Hill and HKL are fits to resolved simulations that reduce to Stokes drag
// on an isolated sphere: K_p / (3 pi mu d) -> 1 at low phi and low Re. At phi = 1e-4 the
// leading corrections are 3 sqrt(phi/2) = 0.021 (Koch-Hill, HKL) and 1.5 sqrt(phi) = 0.015
// (BVK, Tang), hence the 0.03 band; at phi = 1e-10 they are ~2e-5, hence 1e-4.
TEST(ResolvedLaws, ApproachStokesAtLowConcentration) {
  for (const char* model : {"beetstra", "tang", "koch_hill", "hill_koch_ladd"}) {
    for (double w : {0.0, 1e-9}) {  // Re_s = 1.2e-7: Tang's 0.234 Re^0.657 term is 7e-6
      EXPECT_NEAR(eval(model, 1.0 - 1e-4, w).k_p / stokes_kp(), 1.0, 0.03) << model;
      EXPECT_NEAR(eval(model, 1.0 - 1e-10, w).k_p / stokes_kp(), 1.0, 1e-4) << model;
    }
  }
}

// Tang et al. keep BVK's Stokes part: at Re = 0 the two F are the same expression.
TEST(Tang, SharesTheBeetstraStokesTerm) {
  for (double phi : {0.0, 0.01, 0.2, 0.5, 0.64}) {
    EXPECT_NEAR(kn::tang_f(phi, 0.0), kn::beetstra_f(phi, 0.0), 1e-14 * kn::beetstra_f(phi, 0.0));
  }
}

// docs/models/drag.md, Hill-Koch-Ladd: the Reynolds thresholds Re_T1, Re_T2 are where the low- and
// high-Re pieces meet, so F is continuous across them (to the relative step 1e-9 times the slope);
// the quadratic for Re_T2 must have a real root on the whole phi range; omega = 1 at phi = 0.4
// makes F0, F2 continuous there; F3's two pieces meet at phi = 0.0953 to 4 digits.
// Noted, not asserted: F jumps from 1 to ~1.28 at phi = 0.01 (the phi <= 0.01 branch has no
// F0 term), as in Benyahia et al.'s piecewise form.
TEST(HillKochLadd, ContinuousAcrossItsReynoldsThresholds) {
  for (double phi : {0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.15, 0.25, 0.35, 0.399, 0.45, 0.6}) {
    const double eps = 1.0 - phi;
    const double f3 =
        phi < 0.0953 ? 0.9351 * phi + 0.03667 : 0.0673 + 0.212 * phi + 0.0232 / std::pow(eps, 5);
    // Threshold from the reference pieces (F0 = F(Re = 0), F2 = F(Re) - F3 Re at large Re);
    // the library is then evaluated just below and just above it.
    double re_t = 0.0;
    if (phi <= 0.01) {
      const double f2 = ref_hkl_f(phi, 1e9) - f3 * 1e9;  // F2 from the high-Re piece
      re_t = (f2 - 1.0) / (3.0 / 8.0 - f3);
    } else {
      const double f1 = phi <= 0.1 ? std::sqrt(2 / phi) / 40 : 0.11 + 5.1e-4 * std::exp(11.6 * phi);
      const double f0 = ref_hkl_f(phi, 0.0);
      const double f2 = ref_hkl_f(phi, 1e9) - f3 * 1e9;
      const double disc = f3 * f3 - 4 * f1 * (f0 - f2);
      EXPECT_GE(disc, 0.0) << phi;
      re_t = (f3 + std::sqrt(disc)) / (2 * f1);
    }
    ASSERT_GT(re_t, 0.0) << phi;
    const double lo = kn::hill_koch_ladd_f(phi, re_t * (1 - 1e-9));
    const double hi = kn::hill_koch_ladd_f(phi, re_t * (1 + 1e-9));
    // The high-Re pieces are evaluated at 1e9, so f2 carries ~1e-7 absolute error.
    EXPECT_NEAR(lo, hi, 1e-6 * lo) << phi << " Re_T=" << re_t;
  }
  EXPECT_NEAR(kn::hill_koch_ladd_f(0.4 - 1e-12, 3.0), kn::hill_koch_ladd_f(0.4, 3.0), 1e-8);
  EXPECT_NEAR(0.9351 * 0.0953 + 0.03667, 0.0673 + 0.212 * 0.0953 + 0.0232 / std::pow(0.9047, 5),
              5e-5);
}

// docs/models/drag.md, Koch-Hill: Koch-Hill's F0 pieces meet at phi = 0.4 only to ~1 % (18.33
// vs 18.52): a property of the published fit, noted here so a change in either piece shows.
TEST(KochHill, DenseBranchAndTheJumpAtPointFour) {
  const double below = kn::koch_hill_f(0.4 - 1e-12, 0.0);
  const double above = kn::koch_hill_f(0.4, 0.0);
  EXPECT_NEAR(above, 10 * 0.4 / std::pow(0.6, 3), 1e-12);
  EXPECT_NEAR(below, 18.33, 0.01);
  EXPECT_LT(std::abs(above - below) / above, 0.015);
  // The 1/2 of docs/models/drag.md, Koch-Hill: d F / d Re_s = F3 / 2.
  const double f3 = 0.0673 + 0.212 * 0.2 + 0.0232 / std::pow(0.8, 5);
  EXPECT_NEAR(kn::koch_hill_f(0.2, 10.0) - kn::koch_hill_f(0.2, 0.0), 5.0 * f3, 1e-12);
}
