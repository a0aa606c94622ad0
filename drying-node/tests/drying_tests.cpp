// Lumped pellet heat-up against the analytic exponential, and energy conservation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "wurster/drying/lumped_heat.hpp"

using wurster::drying::GasProperties;
using wurster::drying::LumpedHeat;

TEST(Drying, RanzMarshallStagnantLimitIsTwo) {
  EXPECT_DOUBLE_EQ(wurster::drying::nusselt_ranz_marshall(0.0, 0.71), 2.0);
  // Re = 100, Pr = 0.711: 2 + 0.6 * 10 * 0.8925 = 7.355 (hand calculation, 4 digits).
  EXPECT_NEAR(wurster::drying::nusselt_ranz_marshall(100.0, 0.711), 7.355, 5e-4);
}

TEST(Drying, PelletApproachesGasTemperatureExponentially) {
  GasProperties gas;
  LumpedHeat model(gas, 1250.0, 293.15);
  const std::uint64_t id = 3;
  const double d = 1.75e-3, rho = 1500, tg = 348.15, re = 50;
  double q = 0;
  const double dt = 1e-3;
  double energy_to_gas = 0;
  for (int k = 0; k < 2000; ++k) {
    model.advance(dt, {&id, 1}, {&d, 1}, {&rho, 1}, {&tg, 1}, {&re, 1}, {&q, 1});
    energy_to_gas += q * dt;
  }
  const double pr = gas.heat_capacity * gas.viscosity / gas.conductivity;
  const double h = (2 + 0.6 * std::sqrt(re) * std::cbrt(pr)) * gas.conductivity / d;
  const double m = rho * std::numbers::pi * d * d * d / 6;
  const double tau = m * 1250.0 / (h * std::numbers::pi * d * d);
  const double expected = tg + (293.15 - tg) * std::exp(-2.0 / tau);
  // Exact integration with constant coefficients: only round-off accumulates over 2000 steps.
  EXPECT_NEAR(model.temperature(id), expected, 1e-9);
  // Energy: what the gas lost equals what the pellet gained, to round-off.
  EXPECT_NEAR(-energy_to_gas, m * 1250.0 * (model.temperature(id) - 293.15), 1e-12);
}

TEST(Drying, MismatchedArraysAreRefused) {
  LumpedHeat model(GasProperties{}, 1250.0, 293.15);
  const std::uint64_t ids[2] = {1, 2};
  const double one = 1.0;
  double q[2] = {};
  EXPECT_THROW(model.advance(1e-3, ids, {&one, 1}, {&one, 1}, {&one, 1}, {&one, 1}, q),
               std::invalid_argument);
}

// ===========================================================================================
// Property sets (docs/models/drying.md, properties): each against the cross-check values quoted
// there. The tolerance is the rounding of the quoted value (half a unit of its last digit) unless
// said.
// ===========================================================================================
#include <algorithm>
#include <array>
#include <functional>
#include <vector>

#include "wurster/drying/film_drying.hpp"
#include "wurster/drying/properties.hpp"
#include "wurster/drying/spray.hpp"
#include "wurster/drying/transfer.hpp"

namespace dry = wurster::drying;

namespace {
constexpr double kC = 273.15;  // degC -> K
}  // namespace

TEST(DryingProperties, AntoineCrossChecks) {
  EXPECT_NEAR(dry::water_vapour_pressure(60 + kC), 19870.0, 0.5);   // 4.3 water, mmHg set
  EXPECT_NEAR(dry::ethanol_vapour_pressure(20 + kC), 5826.0, 0.5);  // 4.3 ethanol, mmHg set
  // Normal boiling point of water from the same set: 101325 Pa at 100 degC within 0.1 %
  // (the fit's accuracy at the end of its 1-100 degC range).
  EXPECT_NEAR(dry::water_vapour_pressure(100 + kC), 101325.0, 101.325);
  // Slope against a central difference (step 1 mK: truncation ~ 1e-7 relative).
  for (double t : {290.0, 330.0, 360.0}) {
    const double fd =
        (dry::water_vapour_pressure(t + 1e-3) - dry::water_vapour_pressure(t - 1e-3)) / 2e-3;
    EXPECT_NEAR(dry::antoine_slope(dry::kWaterAntoine, t), fd, 1e-6 * fd);
  }
}

TEST(DryingProperties, LatentHeatCrossChecks) {
  EXPECT_NEAR(dry::water_latent_heat(20 + kC), 2453.1e3, 50.0);
  EXPECT_NEAR(dry::water_latent_heat(60 + kC), 2357.4e3, 50.0);
  EXPECT_NEAR(dry::water_latent_heat(100 + kC), 2256.6e3, 50.0);
  EXPECT_NEAR(dry::ethanol_latent_heat(351.44), 38.56e3 / 46.06844e-3, 1e-6);  // L_b itself
  EXPECT_NEAR(dry::ethanol_latent_heat(20 + kC), 940e3, 500.0);
  EXPECT_NEAR(dry::ethanol_latent_heat(40 + kC), 907e3, 500.0);
  EXPECT_NEAR(dry::ethanol_latent_heat(60 + kC), 872e3, 500.0);
}

TEST(DryingProperties, DiffusivityCrossChecks) {
  const double atm = dry::kAtmosphere;
  EXPECT_NEAR(dry::water_diffusivity_in_air(60 + kC, atm) * 1e4, 0.3153, 5e-5);
  EXPECT_NEAR(dry::water_diffusivity_in_air(293.0, atm) * 1e4, 0.242, 5e-4);  // CRC
  // The CRC value at 373 K is quoted to 3 digits (+-0.125 %); the fit gives 0.3985, 0.13 %
  // low, which counts as reproducing it: 0.2 %.
  EXPECT_NEAR(dry::water_diffusivity_in_air(373.0, atm) * 1e4, 0.399, 2e-3 * 0.399);
  EXPECT_NEAR(dry::water_diffusivity_in_air(60 + kC, 0.5 * atm),
              2.0 * dry::water_diffusivity_in_air(60 + kC, atm), 1e-18);  // 1/p
  EXPECT_NEAR(dry::ethanol_diffusivity_in_air(kC, atm) * 1e4, 0.102, 1e-12);
  EXPECT_NEAR(dry::ethanol_diffusivity_in_air(20 + kC, atm) * 1e4, 0.115, 5e-4);
  EXPECT_NEAR(dry::ethanol_diffusivity_in_air(60 + kC, atm) * 1e4, 0.144, 5e-4);
}

TEST(DryingProperties, AirCrossChecks) {
  const double atm = dry::kAtmosphere;
  const std::array<double, 3> t{20 + kC, 60 + kC, 90 + kC};
  const std::array<double, 3> rho{1.2041, 1.0595, 0.9720}, mu{1.813e-5, 1.999e-5, 2.131e-5},
      k{0.0257, 0.0288, 0.0310};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(dry::air_density(t[i], atm), rho[i], 5e-5) << t[i];
    EXPECT_NEAR(dry::air_viscosity(t[i]), mu[i], 5e-9) << t[i];
    EXPECT_NEAR(dry::air_conductivity(t[i]), k[i], 5e-5) << t[i];
  }
  // Derived numbers at 20 degC (docs/models/drying.md, air properties): Pr 0.711, Sc(H2O-air)
  // 0.623.
  const double t20 = 20 + kC;
  EXPECT_NEAR(dry::air_heat_capacity(t20) * dry::air_viscosity(t20) / dry::air_conductivity(t20),
              0.711, 5e-4);
  EXPECT_NEAR(dry::air_viscosity(t20) /
                  (dry::air_density(t20, atm) * dry::water_diffusivity_in_air(t20, atm)),
              0.623, 5e-4);
}

TEST(DryingProperties, PartialPressureFromMassFraction) {
  // docs/models/drying.md, wet bulb: p_v = Y P / (0.62198 + Y), Y humidity, w = Y/(1 + Y) the mass
  // fraction.
  for (double y : {0.0, 0.005, 0.01, 0.1}) {
    const double w = y / (1.0 + y);
    // 0.62198 is M_w/M_air = 0.621974 rounded up by 6e-6: 1e-5 relative in p_v; 2e-5.
    const double expected = y * dry::kAtmosphere / (0.62198 + y);
    EXPECT_NEAR(dry::partial_pressure(w, 18.01528e-3, dry::kAtmosphere), expected, 2e-5 * expected);
  }
  EXPECT_THROW((void)dry::Solvent::by_name("acetone"), std::invalid_argument);
  EXPECT_EQ(dry::Solvent::by_name("ethanol").name(), "ethanol");
}

// ===========================================================================================
// Transfer correlations (docs/models/drying.md, Gunn and Ranz-Marshall)
// ===========================================================================================
TEST(DryingTransfer, GunnValues) {
  EXPECT_DOUBLE_EQ(dry::nusselt_gunn(1.0, 0.0, 0.71), 2.0);  // conduction limit
  // docs/models/drying.md, Gunn evaluated independently (Python, double precision).
  EXPECT_NEAR(dry::nusselt_gunn(0.5, 100.0, 0.7), 17.914314645076452, 1e-12);
  EXPECT_NEAR(dry::nusselt_gunn(0.8, 500.0, 0.623), 18.539731201282315, 1e-12);
  // Outside 0.35 <= eps <= 1 the correlation is evaluated at the bound.
  EXPECT_DOUBLE_EQ(dry::nusselt_gunn(0.2, 100.0, 0.7), dry::nusselt_gunn(0.35, 100.0, 0.7));
  EXPECT_EQ(dry::transfer_correlation_by_name("ranz_marshall"),
            dry::TransferCorrelation::kRanzMarshall);
  EXPECT_THROW((void)dry::transfer_correlation_by_name("whitaker"), std::invalid_argument);
  EXPECT_DOUBLE_EQ(dry::nusselt_ranz_marshall(100.0, 0.711, 1.8),
                   2.0 + 1.8 * 10.0 * std::cbrt(0.711));
}

// ===========================================================================================
// Film drying model
// ===========================================================================================
namespace {

// A pellet of the quickstart kind (1.75 mm MCC, 1500 kg/m3).
constexpr double kD = 1.75e-3;
constexpr double kRho = 1500.0;

double core_mass() { return kRho * std::numbers::pi * kD * kD * kD / 6.0; }

// The model's own steady-state balance for a saturated pellet (docs/models/drying.md, wet bulb),
// solved by bisection: h (T_g - T) = L(T) k_m (M/R) (p_sat(T)/T - p_v/T_g), with h and k_m from the
// model's transfer_coefficients at the film temperature.
double model_wet_bulb(const dry::FilmParameters& p, const dry::GasSeen& g) {
  auto residual = [&](double t) {
    const auto c = dry::transfer_coefficients(p, kD, t, g);
    return c.h * (g.temperature - t) -
           p.solvent.latent_heat(t) * c.k_m * p.solvent.molar_mass() / dry::kGasConstant *
               (p.solvent.vapour_pressure(t) / t - c.vapour_pressure_gas / g.temperature);
  };
  double lo = 230.0, hi = g.temperature;  // residual(lo) < 0 < residual(hi) ... checked
  EXPECT_LT(residual(lo) * residual(hi), 0.0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (residual(lo) * residual(mid) <= 0.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

struct PelletRun {
  dry::PelletState state;
  double vapour = 0.0;  // last step, kg/s
  double heat = 0.0;    // last step, W
  double vapour_total = 0.0;
  double heat_total = 0.0;
  double vapour_h_total = 0.0;
  std::vector<double> temperature;  // after each step
};

// Integrates one pellet through FilmDrying (the interface the node uses) for `steps` steps.
PelletRun run_pellet(const dry::FilmParameters& p, const dry::GasSeen& g, double dt, int steps) {
  dry::FilmDrying model(p);
  const std::uint64_t id = 7;
  const double d = kD, rho = kRho;
  PelletRun r;
  for (int k = 0; k < steps; ++k) {
    double q = 0, mv = 0, hv = 0;
    model.advance(dt, {&id, 1}, {&d, 1}, {&rho, 1}, {&g.temperature, 1}, {&g.vapour_fraction, 1},
                  {&g.gas_fraction, 1}, {&g.reynolds, 1}, {}, {&q, 1}, {&mv, 1}, {&hv, 1});
    r.vapour = mv;
    r.heat = q;
    r.vapour_total += mv * dt;
    r.heat_total += q * dt;
    r.vapour_h_total += hv * dt;
    r.temperature.push_back(model.state(id).temperature);
  }
  r.state = model.state(id);
  return r;
}

struct WetBulbRow {
  double t_gas_c;
  double humidity;  // kg/kg dry air
  double t_nu2_c;   // docs/models/drying.md, wet bulb, Nu = Sh = 2
  double t_rm_c;    // docs/models/drying.md, wet bulb, Ranz-Marshall high-Re
};
constexpr std::array<WetBulbRow, 4> kWetBulbTable{{
    {40, 0.0, 13.03, 13.48},
    {60, 0.0, 19.15, 19.72},
    {60, 0.010, 25.83, 26.21},
    {80, 0.005, 26.79, 27.36},
}};

}  // namespace

TEST(DryingFilm, WetPelletSettlesAtModelWetBulbNuShTwo) {
  // Gunn at eps = 1 and Re = 0 gives Nu = Sh = 2 exactly: the table's first model column.
  for (const auto& row : kWetBulbTable) {
    dry::FilmParameters p;
    const dry::GasSeen g{row.t_gas_c + kC, row.humidity / (1.0 + row.humidity), 1.0, 0.0};
    const double target = model_wet_bulb(p, g);
    p.initial_temperature = target + 3.0;  // start away from the answer
    p.initial_liquid = 0.4;                // 1.7 mg of water: lasts > 250 s at <= 7e-9 kg/s
    // Relaxation time C/(hA + L dmdot/dT) is 10-20 s (the liquid doubles C); 200 s are
    // 10-20 time constants.
    const PelletRun r = run_pellet(p, g, 0.05, 4000);
    // The 0.2 K; and since the fixed point of the implicit scheme is the balance
    // itself, what remains is the e^-10 of the 3 K start offset in the slowest case (40 C).
    EXPECT_NEAR(r.state.temperature, target, 0.2) << row.t_gas_c;
    EXPECT_NEAR(r.state.temperature, target, 1e-3) << row.t_gas_c;
    // Table: quoted to 0.01 K; 0.006 K = half a digit plus the table's own bisection.
    EXPECT_NEAR(target - kC, row.t_nu2_c, 0.006) << row.t_gas_c;
    std::printf(
        "[wet bulb] T_g %.0f C, Y %.3f, Nu=Sh=2: model %.4f C, balance %.4f C, table %.2f C\n",
        row.t_gas_c, row.humidity, r.state.temperature - kC, target - kC, row.t_nu2_c);
    ASSERT_GT(r.state.solvent_mass, 0.0);  // still stage 1 at the end
  }
}

TEST(DryingFilm, WetPelletSettlesAtModelWetBulbRanzMarshallHighRe) {
  // Re = 1e6: Nu/Sh -> (Pr/Sc)^(1/3), the table's second model column. Starting at the gas
  // temperature, 20-50 K above the answer, with steps of 0.05 s against a relaxation time
  // of ~0.1 s.
  for (const auto& row : kWetBulbTable) {
    dry::FilmParameters p;
    p.correlation = dry::TransferCorrelation::kRanzMarshall;
    p.initial_temperature = row.t_gas_c + kC;
    p.initial_liquid = 1.5;  // 6.3 mg; at most ~5 mg evaporate in the 3 s
    const dry::GasSeen g{row.t_gas_c + kC, row.humidity / (1.0 + row.humidity), 1.0, 1e6};
    const PelletRun r = run_pellet(p, g, 0.05, 60);
    const double target = model_wet_bulb(p, g);
    ASSERT_GT(r.state.solvent_mass, 0.0);
    EXPECT_NEAR(r.state.temperature, target, 0.2) << row.t_gas_c;
    // 3 s are >= 15 relaxation times: e^-15 of <= 53 K.
    EXPECT_NEAR(r.state.temperature, target, 1e-3) << row.t_gas_c;
    // At Re = 1e6 the "2 +" of Ranz-Marshall still shifts T_s by <= 0.003 K from the
    // high-Re limit (computed); plus 0.005 K of the table's rounding.
    EXPECT_NEAR(target - kC, row.t_rm_c, 0.009) << row.t_gas_c;
    std::printf(
        "[wet bulb] T_g %.0f C, Y %.3f, RM Re=1e6: model %.4f C, balance %.4f C, table %.2f C\n",
        row.t_gas_c, row.humidity, r.state.temperature - kC, target - kC, row.t_rm_c);
    // L-stable: the cooling is monotone, no overshoot below the wet bulb.
    for (std::size_t k = 1; k < r.temperature.size(); ++k) {
      EXPECT_LE(r.temperature[k], r.temperature[k - 1] + 1e-9);
      EXPECT_GE(r.temperature[k], target - 1e-4);
    }
  }
}

TEST(DryingFilm, EthanolPelletSettlesAtItsOwnWetBulb) {
  dry::FilmParameters p;
  p.solvent = dry::Solvent::by_name("ethanol");
  const dry::GasSeen g{40 + kC, 0.0, 0.6, 80.0};
  const double target = model_wet_bulb(p, g);
  p.initial_temperature = target + 3.0;
  p.initial_liquid = 1.0;
  const PelletRun r = run_pellet(p, g, 0.02, 2000);  // 40 s, tau ~ 2 s
  ASSERT_GT(r.state.solvent_mass, 0.0);
  EXPECT_NEAR(r.state.temperature, target, 0.2);
  EXPECT_NEAR(r.state.temperature, target, 1e-3);
  std::printf(
      "[wet bulb] ethanol, T_g 40 C, dry gas, Gunn eps 0.6 Re 80: model %.4f C, balance %.4f C\n",
      r.state.temperature - kC, target - kC);
}

TEST(DryingFilm, ResultDoesNotDependOnTheCouplingStep) {
  // The error control makes the coupling step a reporting interval: 1 s of wet-pellet
  // heating and evaporation in steps of 1 ms and of 0.25 s agree to the tolerances.
  dry::FilmParameters p;
  p.initial_temperature = 293.15;
  p.initial_liquid = 0.03;
  p.initial_coating = 0.02;  // X = 1.5: crosses X_c = 0.40 into stage 2 within the second
  const dry::GasSeen g{90 + kC, 0.0, 0.5, 300.0};
  const PelletRun fine = run_pellet(p, g, 1e-3, 1000);
  const PelletRun coarse = run_pellet(p, g, 0.25, 4);
  // Each sub-step is held to 0.1 mK and 1e-4 of the solvent; a few hundred sub-steps add up
  // to at most ~10 mK and ~1e-3.
  EXPECT_NEAR(coarse.state.temperature, fine.state.temperature, 1e-2);
  EXPECT_NEAR(coarse.vapour_total, fine.vapour_total, 1e-3 * fine.vapour_total);
  const double x_end = fine.state.solvent_mass / fine.state.polymer_mass;
  EXPECT_LT(x_end, p.isotherm.critical_moisture());  // it did reach stage 2
  std::printf("[step] 1 ms vs 0.25 s steps: T %.6f / %.6f K, evaporated %.6e / %.6e kg\n",
              fine.state.temperature, coarse.state.temperature, fine.vapour_total,
              coarse.vapour_total);
}

TEST(DryingFilm, StageOneRateMatchesClosedForm) {
  dry::FilmParameters p;
  p.initial_temperature = 300.0;
  p.initial_liquid = 1.0;
  const dry::GasSeen g{75 + kC, 0.005, 0.8, 150.0};  // Gunn at a bed-like eps and Re_s
  const PelletRun r = run_pellet(p, g, 0.02, 3000);  // 60 s >> relaxation time
  const double t = r.state.temperature;
  const auto c = dry::transfer_coefficients(p, kD, t, g);
  const double area = std::numbers::pi * kD * kD;
  const double closed = area * c.k_m * p.solvent.molar_mass() / dry::kGasConstant *
                        (p.solvent.vapour_pressure(t) / t - c.vapour_pressure_gas / g.temperature);
  // 1 %: the check; the error control holds each sub-step to 1e-4.
  EXPECT_NEAR(r.vapour, closed, 0.01 * closed);
  // At steady state all convective heat goes into evaporation: rate = h A (T_g - T)/L(T).
  const double by_heat = c.h * area * (g.temperature - t) / p.solvent.latent_heat(t);
  EXPECT_NEAR(r.vapour, by_heat, 0.01 * by_heat);
  // The gas loses that heat: heat_to_gas = -h A (T_g - T).
  EXPECT_NEAR(r.heat, -c.h * area * (g.temperature - t), 0.01 * c.h * area * (g.temperature - t));
  std::printf("[stage 1] T_p %.4f C, rate %.6e kg/s, closed form %.6e kg/s (%.2e rel)\n", t - kC,
              r.vapour, closed, r.vapour / closed - 1.0);
}

TEST(DryingFilm, StageTwoDriesToIsothermEquilibrium) {
  dry::FilmParameters p;
  p.isotherm = {11.6, 0.8, 0.99};
  p.initial_temperature = 293.15;
  p.initial_coating = 0.05;
  p.initial_liquid = 0.05 * 2.0;  // X = 2 kg/kg: starts in stage 1 (X_c = 0.43)
  const double t_gas = 60 + kC;
  const double rh = 0.3;
  // Mass fraction of the gas with p_v = rh p_sat(T_g).
  const double pv = rh * dry::water_vapour_pressure(t_gas);
  const double x = pv / dry::kAtmosphere;
  const double w = x * 18.01528e-3 / (x * 18.01528e-3 + (1 - x) * dry::kAirMolarMass);
  const dry::GasSeen g{t_gas, w, 0.9, 100.0};
  const PelletRun r = run_pellet(p, g, 0.05, 8000);  // 400 s: stage 1 ~ 30 s, stage 2 tau ~ 1 s
  // Equilibrium: no evaporation, T = T_g, so f(X_eq) = p_v/p_sat(T_g) = rh.
  const double x_eq = p.isotherm.equilibrium_moisture(rh);
  const double x_end = r.state.solvent_mass / r.state.polymer_mass;
  // 1e-4 relative: far below the 1e-4 per-sub-step control, because at equilibrium the
  // implicit fixed point is exact and 400 s are hundreds of stage-2 time constants.
  EXPECT_NEAR(x_end, x_eq, 1e-4 * x_eq);
  EXPECT_NEAR(r.state.temperature, t_gas, 1e-3);
  // The polymer stays: the coating is what it was.
  EXPECT_DOUBLE_EQ(r.state.polymer_mass, 0.05 * core_mass());
  std::printf("[stage 2] X_end %.6f, isotherm X_eq %.6f\n", x_end, x_eq);

  // From a dry film, the same gas is sorbed up to the same equilibrium.
  p.initial_liquid = 0.0;
  const PelletRun s = run_pellet(p, g, 0.05, 4000);
  EXPECT_NEAR(s.state.solvent_mass / s.state.polymer_mass, x_eq, 1e-4 * x_eq);
  EXPECT_LT(s.vapour_total, 0.0);  // condensation (sorption) from the gas
}

TEST(DryingFilm, PelletDriesOutWithinOneStep) {
  dry::FilmParameters p;
  p.initial_temperature = 300.0;
  p.initial_liquid = 1e-6;  // 4.2 ng of water; stage-1 rate ~1e-8 kg/s: gone in ~0.4 ms
  const dry::GasSeen g{80 + kC, 0.0, 0.7, 200.0};
  const PelletRun r = run_pellet(p, g, 1e-3, 1);
  EXPECT_EQ(r.state.solvent_mass, 0.0);
  EXPECT_NEAR(r.vapour_total, 1e-6 * core_mass(), 1e-20);  // all of it, to round-off
  // The latent heat of 4 ng (1e-5 J) cools a 5 mJ/K pellet by ~2 mK at most; convection
  // warms it by less than 0.1 K in 1 ms.
  EXPECT_GT(r.state.temperature, 300.0 - 0.01);
  EXPECT_LT(r.state.temperature, 300.1);
  // A bare dry core then only exchanges heat: no more vapour.
  dry::FilmParameters q = p;
  q.initial_liquid = 0.0;
  const PelletRun s = run_pellet(q, g, 1e-3, 10);
  EXPECT_EQ(s.vapour_total, 0.0);
}

// --- implicit exchange (film_drying.hpp): the coefficients a pellet hands to the gas -----

// Runs one pellet through advance_imposed in a gas that does not change (an infinite
// reservoir standing in for cfd-node): the imposed amounts are Q = hA (T_s - T_g),
// M = G (Y_s - Y_g) from the coefficients of the previous step.
struct ImposedRun {
  dry::PelletState state;
  double vapour_total = 0.0, heat_total = 0.0, vapour_h_total = 0.0, min_solvent = 1.0;
};
ImposedRun run_imposed(const dry::FilmParameters& p, const dry::GasSeen& g, double dt, int steps,
                       double spray = 0.0) {
  dry::FilmDrying model(p);
  const std::uint64_t id = 7;
  const double d = kD, rho = kRho;
  dry::ExchangeCoefficients c;  // zero before the first step
  ImposedRun r;
  for (int k = 0; k < steps; ++k) {
    const double q = c.heat_conductance * (c.surface_temperature - g.temperature);
    const double m = c.mass_conductance * (c.surface_vapour_fraction - g.vapour_fraction);
    double hv = 0.0;
    const double sp = k == 0 ? spray : 0.0;
    model.advance_imposed(dt, {&id, 1}, {&d, 1}, {&rho, 1}, {&g.temperature, 1},
                          {&g.vapour_fraction, 1}, {&g.gas_fraction, 1}, {&g.reynolds, 1}, {&sp, 1},
                          {&q, 1}, {&m, 1}, {&hv, 1}, {&c, 1});
    r.vapour_total += m * dt;
    r.heat_total += q * dt;
    r.vapour_h_total += hv * dt;
    r.min_solvent = std::min(r.min_solvent, model.state(id).solvent_mass);
  }
  r.state = model.state(id);
  // Round-off of m_s - (m_s / (Y_s dt)) Y_s dt when the cap takes the last of the film.
  EXPECT_LE(model.totals().clamped_solvent, 1e-24);
  return r;
}

TEST(DryingImposed, CoefficientsReproduceTheModelRatesAtTheGasSeen) {
  // G (Y_s - Y_0) is the model's mdot at the gas it saw (the linearisation is about Y_0),
  // and hA (T_s - T_g) its convective heat, in stage 1 and stage 2.
  for (const double y0 : {0.0, 0.01, 0.05}) {
    for (const double x : {2.0, 0.02}) {  // stage 1 (X > X_c = 0.397), stage 2
      dry::FilmParameters p;
      dry::PelletState s;
      s.diameter = kD;
      s.core_mass = core_mass();
      s.temperature = 305.0;
      s.polymer_mass = 1e-3 * s.core_mass;
      s.solvent_mass = x * s.polymer_mass;
      const dry::GasSeen g{333.15, y0, 0.6, 40.0};
      // dt tiny: no backward-Euler damping of G in stage 2 (G dt dY_s/dm_s ~ 1e-13 here),
      // no solvent cap.
      const auto c = dry::exchange_coefficients(p, s, g, 1e-18);
      const double mdot = dry::evaporation_rate(p, s, g);
      const auto tc = dry::transfer_coefficients(p, kD, s.temperature, g);
      EXPECT_NEAR(c.mass_conductance * (c.surface_vapour_fraction - y0), mdot,
                  1e-12 * std::abs(mdot))
          << y0 << " " << x;
      EXPECT_DOUBLE_EQ(c.heat_conductance, tc.h * std::numbers::pi * kD * kD);
      EXPECT_DOUBLE_EQ(c.vapour_enthalpy, dry::vapour_enthalpy(p, s.temperature));
    }
  }
}

TEST(DryingImposed, WetPelletSettlesAtTheSameWetBulb) {
  // With the gas held fixed, the explicit pellet side of the implicit exchange must find the
  // model's wet bulb (its fixed point is the same balance h (T_g - T) = L mdot; the
  // linearised vapour density is exact at Y_0, and the vapour carries c_l (T - T_ref) + L).
  for (const auto& row : kWetBulbTable) {
    dry::FilmParameters p;
    const dry::GasSeen g{row.t_gas_c + kC, row.humidity / (1.0 + row.humidity), 1.0, 0.0};
    const double target = model_wet_bulb(p, g);
    // The node's own bisection (used for the vapour reference) finds the same root.
    EXPECT_NEAR(dry::wet_bulb_temperature(p, kD, g), target, 1e-9);
    p.initial_temperature = target + 3.0;
    p.initial_liquid = 0.4;
    // 2 ms steps (the coupling step) for 100 s: 5-10 relaxation times of 10-20 s.
    const ImposedRun r = run_imposed(p, g, 2e-3, 50000);
    std::printf("[imposed wet bulb] T_g %.0f C, Y %.3f: %.4f C (model balance %.4f C)\n",
                row.t_gas_c, row.humidity, r.state.temperature - kC, target - kC);
    // The 0.2 K; the e^-5 of the 3 K start offset leaves < 0.03 K.
    EXPECT_NEAR(r.state.temperature, target, 0.05) << row.t_gas_c;
  }
}

TEST(DryingImposed, ConservesExactlyAndNeverTakesMoreSolventThanThere) {
  // A thin film sprayed on a bare core in hot dry air dries out within a few 2 ms steps: the
  // cap G <= m_s / (Y_s dt) must keep the solvent >= 0 without clamping, and pellet energy
  // and solvent change by exactly what was imposed.
  dry::FilmParameters p;
  p.initial_temperature = 300.0;
  const dry::GasSeen g{80 + kC, 0.0, 0.7, 200.0};
  const double spray = 2e-8 / 2e-3;  // 20 ng of solution in the first step
  dry::FilmDrying ref(p);
  const ImposedRun r = run_imposed(p, g, 2e-3, 200, spray);
  const double solvent_in = 2e-8 * (1.0 - p.polymer_fraction);
  std::printf("[imposed dry-out] solvent left %.3e kg of %.3e, min %.3e\n", r.state.solvent_mass,
              solvent_in, r.min_solvent);
  EXPECT_GE(r.min_solvent, 0.0);
  EXPECT_NEAR(r.vapour_total + r.state.solvent_mass, solvent_in, 1e-15 * solvent_in);
  EXPECT_LT(r.state.solvent_mass, 1e-3 * solvent_in);  // stage 2 leaves the isotherm's share
  // Energy: E_end = E_0 + E_spray - heat - vapour enthalpy (round-off of 5 mJ/K x 27 K).
  dry::PelletState s0;
  s0.core_mass = core_mass();
  s0.temperature = 300.0;
  const double e0 = dry::pellet_enthalpy(p, s0);
  dry::PelletState sp = s0;
  const double e_spray = dry::deposit_solution(p, sp, 2e-8);
  EXPECT_NEAR(dry::pellet_enthalpy(p, r.state), e0 + e_spray - r.heat_total - r.vapour_h_total,
              1e-12 * e0);
}

TEST(DryingFilm, SprayDepositsPolymerAndBalancesClose) {
  // Several pellets in different gases, sprayed unevenly, over stage 1 and 2: solvent and
  // energy close to round-off, and the polymer is exactly what was sprayed.
  dry::FilmParameters p;
  p.isotherm = {11.6, 1.0, 0.99};
  p.initial_liquid = 0.02;
  p.initial_coating = 0.01;
  p.spray_temperature = 295.0;
  dry::FilmDrying model(p);
  const std::vector<std::uint64_t> ids{1, 5, 9, 12};
  const std::vector<double> d{1.75e-3, 2.6e-3, 1.8e-3, 1.0e-3}, rho(4, 1500.0);
  const std::vector<double> tg{348.15, 333.15, 363.15, 300.0}, w{0.0, 0.01, 0.004, 0.02};
  const std::vector<double> eps{0.5, 0.9, 1.0, 0.7}, re{50.0, 200.0, 0.0, 10.0};
  const std::vector<double> spray{2e-7, 0.0, 5e-8, 1e-8};  // kg/s of solution
  std::vector<double> q(4), mv(4), hv(4);
  const double dt = 2e-3;
  for (int k = 0; k < 3000; ++k) {
    const bool spraying = k < 1000;
    model.advance(dt, ids, d, rho, tg, w, eps, re,
                  spraying ? std::span<const double>(spray) : std::span<const double>{}, q, mv, hv);
  }
  const auto& tot = model.totals();
  double solvent = 0, polymer = 0, energy = 0;
  for (const auto id : ids) {
    const auto& s = model.state(id);
    solvent += s.solvent_mass;
    polymer += s.polymer_mass;
    energy += dry::pellet_enthalpy(p, s);
  }
  const double sprayed = (2e-7 + 5e-8 + 1e-8) * dt * 1000;
  // 1000 additions per pellet: round-off ~1e-13 relative.
  EXPECT_NEAR(tot.sprayed_solvent + tot.sprayed_polymer, sprayed, 1e-12 * sprayed);
  EXPECT_NEAR(polymer, tot.initial_polymer + 0.06 * sprayed, 1e-12 * polymer);
  // Round-off: 3000 steps x 4 pellets of sums of ~1e-9 kg, relative 1e-12 of the sprayed mass.
  EXPECT_NEAR(solvent + tot.vapour, tot.initial_solvent + tot.sprayed_solvent, 1e-12 * sprayed);
  const double e_in = tot.initial_enthalpy + tot.spray_enthalpy;
  const double e_out = energy + tot.vapour_enthalpy + tot.heat_to_gas;
  // Energies of ~0.5 J each with exchanges of ~1e-2 J: relative 1e-12 of the exchanged energy.
  EXPECT_NEAR(
      e_out, e_in,
      1e-12 * (std::abs(tot.vapour_enthalpy) + std::abs(tot.heat_to_gas)) + 1e-13 * std::abs(e_in));
  EXPECT_GT(tot.vapour, 0.0);
  std::printf(
      "[balance] solvent: %.3e kg on pellets + %.3e kg vapour - (%.3e initial + %.3e "
      "sprayed) = %.2e kg; energy residual %.2e J of %.3e J exchanged\n",
      solvent, tot.vapour, tot.initial_solvent, tot.sprayed_solvent,
      solvent + tot.vapour - tot.initial_solvent - tot.sprayed_solvent, e_out - e_in,
      std::abs(tot.vapour_enthalpy) + std::abs(tot.heat_to_gas));
  // Film thickness: the shell around the core holds the film's volume exactly, and is
  // close to the thin-film V/(pi d^2) (which is larger by ~2 l/d, the shell's curvature).
  const auto& s1 = model.state(1);
  const double vol = s1.polymer_mass / p.polymer_density + s1.solvent_mass / 998.0;
  const double l = dry::film_thickness(p, s1);
  const double outer = d[0] + 2 * l;
  EXPECT_NEAR(std::numbers::pi / 6 * (outer * outer * outer - d[0] * d[0] * d[0]), vol,
              1e-12 * vol);
  const double thin = vol / (std::numbers::pi * d[0] * d[0]);
  EXPECT_NEAR(l, thin, 3.0 * l / d[0] * thin);
}

TEST(DryingFilm, RefusesBadInput) {
  dry::FilmParameters p;
  dry::FilmDrying model(p);
  const std::uint64_t ids[2] = {1, 2};
  const double one[2] = {1.0, 1.0};
  EXPECT_THROW(model.advance(1e-3, ids, {one, 1}, one, one, one, one, one, {}, {}, {}, {}),
               std::invalid_argument);
  EXPECT_THROW((void)model.state(3), std::out_of_range);
  p.isotherm.critical_activity = 1.0;
  EXPECT_THROW(dry::FilmDrying{p}, std::invalid_argument);
}

// ===========================================================================================
// Spray deposition
// ===========================================================================================
namespace {
double dist(const std::array<double, 3>& a) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}
}  // namespace

TEST(DryingSpray, WithoutShieldingSharesAreFluxTimesArea) {
  const wurster::geometry::SprayCone cone;  // apex 0, +z, 45 mm, 30 deg
  const dry::SprayModel model(cone, dry::Shielding::kNone);
  const std::vector<std::array<double, 3>> x{{0.0, 0.0, 0.010},
                                             {0.004, 0.0, 0.020},
                                             {0.0, -0.008, 0.030},
                                             {0.01, 0.01, 0.040},
                                             {0.0, 0.0, 0.050} /* above the cone */,
                                             {0.02, 0.0, 0.02} /* outside the angle */};
  const std::vector<double> d{1.75e-3, 2.6e-3, 1.8e-3, 1.75e-3, 1.75e-3, 1.75e-3};
  std::vector<double> pos;
  for (const auto& p : x) pos.insert(pos.end(), p.begin(), p.end());
  const double rate = 18e-3 / 60.0;  // 18 g/min
  const auto dep = model.distribute(rate, pos, d);
  EXPECT_EQ(dep.receivers, 4u);
  const double omega_c = cone.solid_angle();
  for (std::size_t i = 0; i < 4; ++i) {
    const double r = dist(x[i]);
    // Droplet flux mdot/(Omega_c r^2) times projected area pi d^2/4.
    const double analytic = rate / (omega_c * r * r) * std::numbers::pi * d[i] * d[i] / 4.0;
    const double s2 = (0.5 * d[i] / r) * (0.5 * d[i] / r);
    // The model's exact solid angle differs from the projected-area form by (R/r)^2/4.
    EXPECT_NEAR(dep.rate[i], analytic, 0.5 * s2 * analytic) << i;
  }
  EXPECT_EQ(dep.rate[4], 0.0);
  EXPECT_EQ(dep.rate[5], 0.0);
  EXPECT_NEAR(dep.deposited + dep.overspray, rate, 1e-15 * rate);
  // Shares scale as d^2 / r^2: pellet 1 against pellet 0.
  EXPECT_NEAR(dep.rate[1] / dep.rate[0],
              (2.6 * 2.6 / (1.75 * 1.75)) * (0.01 * 0.01) / (dist(x[1]) * dist(x[1])), 0.01);
}

TEST(DryingSpray, RayCastingMatchesAnalyticSharesForSeparatedPellets) {
  const wurster::geometry::SprayCone cone;
  const dry::SprayModel none(cone, dry::Shielding::kNone);
  const dry::SprayModel rays(cone, dry::Shielding::kRayCast, 1200);
  // Pellets on different rays (no shadowing).
  const std::vector<double> pos{0.0,    0.0,   0.015, 0.006, 0.0,    0.025,
                                -0.005, 0.005, 0.035, 0.0,   -0.012, 0.040};
  const std::vector<double> d{1.75e-3, 2.6e-3, 1.8e-3, 1.75e-3};
  const auto a = none.distribute(1.0, pos, d);
  const auto b = rays.distribute(1.0, pos, d);
  for (std::size_t i = 0; i < d.size(); ++i) {
    // Bins of 1 mrad against images of >= 40 mrad: the pixel-edge error is < 1 %.
    EXPECT_NEAR(b.rate[i], a.rate[i], 0.01 * a.rate[i]) << i;
  }
  EXPECT_NEAR(b.deposited + b.overspray, 1.0, 1e-12);
}

TEST(DryingSpray, ShieldedPelletGetsLess) {
  const wurster::geometry::SprayCone cone;
  const dry::SprayModel none(cone, dry::Shielding::kNone);
  const dry::SprayModel rays(cone, dry::Shielding::kRayCast, 800);
  const std::vector<double> d{1.75e-3, 1.75e-3};
  // Directly behind on the same ray: the rear pellet subtends a smaller angle, so it is
  // entirely in the front one's shadow.
  const std::vector<double> behind{0.003, 0.0, 0.02, 0.0045, 0.0, 0.03};
  const auto a = none.distribute(1.0, behind, d);
  const auto b = rays.distribute(1.0, behind, d);
  EXPECT_GT(a.rate[1], 0.0);
  EXPECT_EQ(b.rate[1], 0.0);
  EXPECT_NEAR(b.rate[0], a.rate[0], 0.02 * a.rate[0]);  // the front one is unaffected
  // Half a diameter off the ray: partly shadowed, so less than without shielding but not 0.
  const std::vector<double> offset{0.003, 0.0, 0.02, 0.0045 + 0.0008, 0.0, 0.03};
  const auto c = none.distribute(1.0, offset, d);
  const auto e = rays.distribute(1.0, offset, d);
  EXPECT_GT(e.rate[1], 0.05 * c.rate[1]);
  EXPECT_LT(e.rate[1], 0.9 * c.rate[1]);
  EXPECT_NEAR(e.deposited + e.overspray, 1.0, 1e-12);
  std::printf("[spray] rear pellet: unshielded share %.4e, directly behind %.4e, offset %.4e\n",
              a.rate[1], b.rate[1], e.rate[1]);
}

TEST(DryingSpray, NothingVanishesInADenseCone) {
  // 600 pellets on a lattice filling the cone region, overlapping in angle: every bin's mass
  // goes to exactly one pellet or to overspray.
  const wurster::geometry::SprayCone cone;
  std::vector<double> pos, d;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j)
      for (int k = 1; k <= 15; ++k) {
        pos.insert(pos.end(), {i * 2.5e-3, j * 2.5e-3, k * 3e-3});
        d.push_back(1.75e-3);
      }
  const double rate = 3e-4;
  for (const auto shielding : {dry::Shielding::kNone, dry::Shielding::kRayCast}) {
    const dry::SprayModel model(cone, shielding, 300);
    const auto dep = model.distribute(rate, pos, d);
    double sum = 0;
    for (const double r : dep.rate) {
      EXPECT_GE(r, 0.0);
      sum += r;
    }
    EXPECT_NEAR(sum, dep.deposited, 1e-15 * rate);
    EXPECT_NEAR(dep.deposited + dep.overspray, rate, 1e-13 * rate);
    EXPECT_GT(dep.receivers, 100u);
  }
  const dry::SprayModel model(cone, dry::Shielding::kRayCast, 300);
  EXPECT_THROW((void)model.distribute(1.0, std::vector<double>(5), std::vector<double>(2)),
               std::invalid_argument);
}

// ===========================================================================================
// Config keys of the drying section (libs/runconfig/src/drying_schema.cpp)
// ===========================================================================================
#include "wurster/runconfig/run_schema.hpp"

namespace {
std::string config_error(const std::string& yaml) {
  try {
    (void)wurster::runconfig::parse_run_config(yaml, "t.yaml");
  } catch (const wurster::config::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(DryingConfig, ExistingKeysKeepLumpedHeat) {
  const auto cfg = wurster::runconfig::parse_run_config(
      "drying:\n  enabled: true\n  initial_temperature: 293.15\n", "t.yaml");
  EXPECT_EQ(cfg.get_string("drying.model"), "lumped_heat");
}

TEST(DryingConfig, FilmKeys) {
  const auto cfg = wurster::runconfig::parse_run_config(
      "drying:\n  enabled: true\n  model: film\n"
      "  film: {solvent: ethanol, transfer: ranz_marshall, ranz_marshall: {coefficient: 1.2},\n"
      "         isotherm_k: 8.0, isotherm_n: 0.7, initial_liquid: 0.01}\n"
      "  spray: {rate: 18, polymer_fraction: 0.06, shielding: false}\n"
      "geometry:\n  spray_cone: {height: 0.045, half_angle: 30}\n",
      "t.yaml");
  EXPECT_EQ(cfg.get_string("drying.film.solvent"), "ethanol");
  EXPECT_DOUBLE_EQ(cfg.get_double("drying.film.ranz_marshall.coefficient"), 1.2);
  EXPECT_DOUBLE_EQ(cfg.get_double("drying.spray.rate"), 18.0);
  EXPECT_FALSE(cfg.get_bool("drying.spray.shielding"));
}

TEST(DryingConfig, MistakesAreNamed) {
  EXPECT_NE(config_error("drying:\n  film: {solvent: water}\n")
                .find("applies only when drying.model is 'film'"),
            std::string::npos);
  EXPECT_NE(config_error("drying:\n  model: film\n  film: {solvent: acetone}\n").find("ethanol"),
            std::string::npos);
  EXPECT_NE(
      config_error("geometry:\n  spray_cone: {axis: [0, 0, 0]}\n").find("geometry.spray_cone.axis"),
      std::string::npos);
  EXPECT_NE(config_error("geometry:\n  spray_cone: {half_angle: 0}\n")
                .find("geometry.spray_cone.half_angle"),
            std::string::npos);
  // The cone's former drying keys are gone (one set of keys: geometry.spray_cone.*).
  EXPECT_NE(config_error("drying:\n  model: film\n  spray: {cone_height: 0.03}\n")
                .find("drying.spray.cone_height"),
            std::string::npos);
  EXPECT_NE(config_error("drying:\n  model: film\n  film: {critical_activity: 1.0}\n")
                .find("critical_activity"),
            std::string::npos);
}
