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
