// Verification of the gas-side scalar transport of the finite-volume kernel (temperature T
// and vapour mass fraction Y; docs/models/gas.md, scalar transport (with the exchange
// terms). Each test prints what it measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include "wurster/cfd/blocking.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wc = wurster::cfd;

namespace {

// 1D periodic advection-diffusion of a Gaussian, u uniform, diffusivity k:
//   phi = phi0 + A sigma / s exp(-(x - x0 - u t)^2 / (2 s^2)),  s^2 = sigma^2 + 2 k t,
// summed over the periodic images (exact solution of phi_t + u phi_x = k phi_xx).
double gaussian(double x, double t, double u, double k) {
  const double sigma = 0.05, x0 = 0.3, amp = 10.0, phi0 = 300.0;
  const double s2 = sigma * sigma + 2.0 * k * t;
  double v = 0.0;
  for (int img = -2; img <= 2; ++img) {
    const double dx = x - x0 - u * t + img;
    v += std::exp(-dx * dx / (2.0 * s2));
  }
  return phi0 + amp * sigma / std::sqrt(s2) * v;
}

wc::FvSetup periodic_line(int n, double k) {
  wc::FvSetup s;
  s.cells = {n, 1, 1};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {1.0, 1.0 / n, 1.0 / n};
  s.sides.fill(wc::SideType::kPeriodic);
  s.gravity = {0.0, 0.0, 0.0};
  s.density = 1.0;
  s.viscosity = 1e-6;
  s.courant = 0.5;
  s.transport_scalars = true;
  s.heat_capacity = 1.0;
  s.conductivity = k;  // thermal diffusivity lambda / (rho c_p) = k
  s.vapour_diffusivity = k;
  return s;
}

// L1 error of T (cell-centre values against the exact solution at the centres: the
// difference to cell averages is O(h^2), consistent with a second-order scheme).
double gaussian_error(int n, double k) {
  const double u = 1.0, t_end = 0.4;
  wc::FvSolver solver(periodic_line(n, k));
  solver.set_velocity([&](const wc::Point3&, int d) { return d == 0 ? u : 0.0; });
  std::vector<double> T0(solver.cell_count());
  for (std::size_t c = 0; c < T0.size(); ++c) T0[c] = gaussian(solver.cell_centre(c)[0], 0.0, u, k);
  solver.set_scalars(T0, {});
  solver.advance(t_end);
  double err = 0.0;
  for (std::size_t c = 0; c < T0.size(); ++c) {
    err += std::abs(solver.temperature()[c] - gaussian(solver.cell_centre(c)[0], t_end, u, k));
  }
  return err / static_cast<double>(n);
}

TEST(FvScalar, GaussianAdvectionDiffusionOrder) {
  // Cell Peclet u h / k = 20 .. 2.5 at k = 1e-3: convection-dominated, the limiter active.
  const double k = 1e-3;
  const int ns[4] = {50, 100, 200, 400};
  double e[4];
  for (int i = 0; i < 4; ++i) e[i] = gaussian_error(ns[i], k);
  std::printf("scalar Gaussian advection-diffusion (van Leer, SSP-RK2), L1 error of 10 K peak:\n");
  for (int i = 0; i < 4; ++i) {
    std::printf("  n = %3d: %.3e K", ns[i], e[i]);
    if (i > 0) std::printf("  order %.2f", std::log2(e[i - 1] / e[i]));
    std::printf("\n");
  }
  // TVD limiters clip smooth extrema to first order locally (Sweby 1984), which costs
  // little in L1 once the peak is resolved; measured 1.89, 2.04, 2.12: require 1.9 on the
  // two finer pairs.
  EXPECT_GT(std::log2(e[1] / e[2]), 1.9);
  EXPECT_GT(std::log2(e[2] / e[3]), 1.9);
  EXPECT_LT(e[3], 5e-3);
}

TEST(FvScalar, StepStaysBounded1D) {
  // Pure advection of a step 0..1 in Y (no diffusion): TVD keeps it within [0, 1].
  wc::FvSetup s = periodic_line(100, 0.0);
  wc::FvSolver solver(s);
  solver.set_velocity([&](const wc::Point3&, int d) { return d == 0 ? 1.0 : 0.0; });
  std::vector<double> Y(solver.cell_count());
  for (std::size_t c = 0; c < Y.size(); ++c) {
    const double x = solver.cell_centre(c)[0];
    Y[c] = (x > 0.2 && x < 0.5) ? 1.0 : 0.0;
  }
  solver.set_scalars({}, Y);
  double lo = 1.0, hi = 0.0;
  for (int n = 0; n < 50; ++n) {
    solver.advance(0.02);
    for (const double y : solver.vapour_fraction()) {
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
  }
  std::printf("step advection, 1 s: min %.3e max 1 + %.3e\n", lo, hi - 1.0);
  // Bounds to round-off (the update is a convex combination; 1e-14 allows a few ulps).
  EXPECT_GE(lo, -1e-14);
  EXPECT_LE(hi, 1.0 + 1e-14);
}

// The coater-like case of the mass-conservation test: vessel, tube, two inlets, a gas
// fraction varying in space and time, drag.
wc::FvSetup vessel_case() {
  wc::FvSetup s;
  s.cells = {10, 10, 14};
  s.lower = {-0.05, -0.05, 0.0};
  s.upper = {0.05, 0.05, 0.14};
  s.blocking = std::make_shared<wc::CylinderBlocking>(
      0.048, std::vector<wc::TubeShell>{{0.021, 0.02, 0.10}});
  s.inlets.push_back({4, 40.0 / 3600.0, 0.0, 0.021, {0.0, 0.0}});
  s.inlets.push_back({4, 30.0 / 3600.0, 0.021, 1.0, {0.0, 0.0}});
  s.pressure_tolerance = 1e-12;
  s.transport_scalars = true;
  s.inlet_temperature = 330.0;
  s.inlet_vapour_fraction = 0.002;
  return s;
}

void vessel_eps(const wc::FvSolver& solver, double t, std::vector<double>& eps,
                std::vector<double>& beta, std::vector<double>& fx) {
  for (std::size_t c = 0; c < solver.cell_count(); ++c) {
    const auto x = solver.cell_centre(c);
    eps[c] = 0.7 + 0.2 * std::sin(60.0 * x[0] + 40.0 * x[2] + 200.0 * t) * std::cos(50.0 * x[1]);
    beta[c] = 2000.0 * (1.0 - eps[c]);
    fx[3 * c + 2] = 0.1 * beta[c];
  }
}

TEST(FvScalar, BoundedInVesselWithVaryingGasFraction) {
  wc::FvSolver solver(vessel_case());
  const std::size_t nc = solver.cell_count();
  std::vector<double> eps(nc), beta(nc), fx(3 * nc, 0.0), T(nc), Y(nc);
  vessel_eps(solver, 0.0, eps, beta, fx);
  solver.set_gas_fraction(eps);
  for (std::size_t c = 0; c < nc; ++c) {
    const auto x = solver.cell_centre(c);
    T[c] = 300.0 + 50.0 * (0.5 + 0.5 * std::sin(300.0 * x[0] * x[1] + 90.0 * x[2]));
    Y[c] = (x[2] > 0.07) ? 0.01 : 0.0;
  }
  solver.set_scalars(T, Y);
  double tlo = 1e9, thi = 0.0, ylo = 1.0, yhi = 0.0;
  for (int n = 1; n <= 15; ++n) {
    vessel_eps(solver, n * 2e-3, eps, beta, fx);
    solver.advance(2e-3, {.gas_fraction = eps, .drag_implicit = beta, .drag_explicit = fx});
    for (std::size_t c = 0; c < nc; ++c) {
      if (!solver.cell_open(c)) continue;
      tlo = std::min(tlo, solver.temperature()[c]);
      thi = std::max(thi, solver.temperature()[c]);
      ylo = std::min(ylo, solver.vapour_fraction()[c]);
      yhi = std::max(yhi, solver.vapour_fraction()[c]);
    }
  }
  std::printf(
      "bounded transport in vessel, eps(x, t): T in [%.12f, %.12f] (bounds 300, 350), "
      "Y in [%.3e, %.3e] (bounds 0, 0.01); %ld sub-cycles\n",
      tlo, thi, ylo, yhi, solver.scalar_balance().scalar_substeps);
  // Convex-combination update: bounds hold to round-off (1e-12 relative, a few ulps of 350 K
  // accumulated over ~100 sub-cycles).
  EXPECT_GE(tlo, 300.0 - 1e-12 * 350.0);
  EXPECT_LE(thi, 350.0 + 1e-12 * 350.0);
  EXPECT_GE(ylo, -1e-14);
  EXPECT_LE(yhi, 0.01 + 1e-14);
}

// The scalar transport is threaded (face fluxes, then a per-cell sum in the order of one
// face loop): T, Y and every balance term bitwise the same on 1 and 2 threads.
TEST(FvScalar, ThreadsGiveBitwiseTheSameScalars) {
  auto run = [](int threads) {
    auto s = vessel_case();
    s.threads = threads;
    s.parallel_min_cells = 0;  // every loop threaded, however small
    wc::FvSolver solver(s);
    const std::size_t nc = solver.cell_count();
    std::vector<double> eps(nc), beta(nc), fx(3 * nc, 0.0), Q(nc, 0.0);
    vessel_eps(solver, 0.0, eps, beta, fx);
    solver.set_gas_fraction(eps);
    for (std::size_t c = 0; c < nc; ++c) {
      if (solver.cell_open(c)) Q[c] = 1e5 * std::sin(90.0 * solver.cell_centre(c)[0]);
    }
    for (int n = 1; n <= 4; ++n) {
      vessel_eps(solver, n * 2e-3, eps, beta, fx);
      solver.advance(
          2e-3,
          {.gas_fraction = eps, .drag_implicit = beta, .drag_explicit = fx, .heat_source = Q});
    }
    const auto& b = solver.scalar_balance();
    return std::make_tuple(solver.temperature(), solver.vapour_fraction(),
                           std::vector<double>{b.heat_outflow, b.vapour_outflow, b.inlet_heat,
                                               b.outlet_heat, b.inlet_vapour, b.outlet_vapour},
                           b.scalar_substeps);
  };
  const auto one = run(1);
  const auto two = run(2);
  std::printf("scalars on 1 and 2 threads: %ld sub-cycles, T[0..] compared bitwise\n",
              std::get<3>(one));
  EXPECT_GT(std::get<3>(one), 4);
  EXPECT_EQ(std::get<0>(one), std::get<0>(two));
  EXPECT_EQ(std::get<1>(one), std::get<1>(two));
  EXPECT_EQ(std::get<2>(one), std::get<2>(two));
  EXPECT_EQ(std::get<3>(one), std::get<3>(two));
}

TEST(FvScalar, ContentChangesBySourcesMinusOutflow) {
  wc::FvSolver solver(vessel_case());
  const std::size_t nc = solver.cell_count();
  std::vector<double> eps(nc), beta(nc), fx(3 * nc, 0.0), Q(nc), S(nc);
  vessel_eps(solver, 0.0, eps, beta, fx);
  solver.set_gas_fraction(eps);
  for (std::size_t c = 0; c < nc; ++c) {
    const auto x = solver.cell_centre(c);
    // Non-uniform sources, both signs (a cooling/condensing patch and a heating one).
    Q[c] = 2e5 * std::sin(80.0 * x[0]) * std::cos(30.0 * x[2]) + 5e4;
    S[c] = 0.5 * std::cos(70.0 * x[1]) * std::sin(40.0 * x[2]) + 0.1;
  }
  const double h0 = solver.heat_content(), m0 = solver.vapour_content();
  double worst_h = 0.0, worst_m = 0.0;
  for (int n = 1; n <= 15; ++n) {
    vessel_eps(solver, n * 2e-3, eps, beta, fx);
    solver.advance(2e-3, {.gas_fraction = eps,
                          .drag_implicit = beta,
                          .drag_explicit = fx,
                          .heat_source = Q,
                          .vapour_source = S});
    const auto& b = solver.scalar_balance();
    worst_h =
        std::max(worst_h, std::abs(solver.heat_content() - h0 - (b.heat_source - b.heat_outflow)));
    worst_m = std::max(
        worst_m, std::abs(solver.vapour_content() - m0 - (b.vapour_source - b.vapour_outflow)));
  }
  const auto& b = solver.scalar_balance();
  std::printf(
      "scalar balance over 0.03 s: heat content %.6e J, source %.6e J, outflow %.6e J, "
      "max imbalance %.3e J\n",
      solver.heat_content(), b.heat_source, b.heat_outflow, worst_h);
  std::printf(
      "                             vapour content %.6e kg, source %.6e kg, outflow %.6e kg, "
      "max imbalance %.3e kg\n",
      solver.vapour_content(), b.vapour_source, b.vapour_outflow, worst_m);
  EXPECT_GT(std::abs(b.heat_source), 1.0);
  EXPECT_GT(std::abs(b.heat_outflow), 1.0);
  // Conservative update: the only error is round-off in summing ~1,400 cells x ~100
  // sub-cycles of a content ~ 1e2 J: 1e-12 of the content.
  EXPECT_LT(worst_h, 1e-12 * solver.heat_content());
  EXPECT_LT(worst_m, 1e-12 * std::max(solver.vapour_content(), b.vapour_source));
}

TEST(FvScalar, UniformSourceHeatsClosedBox) {
  wc::FvSetup s;
  s.cells = {6, 6, 6};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {0.06, 0.06, 0.06};
  s.sides.fill(wc::SideType::kWall);
  s.gravity = {0.0, 0.0, 0.0};
  s.transport_scalars = true;
  for (const double e : {1.0, 0.6}) {
    wc::FvSolver solver(s);
    const std::size_t nc = solver.cell_count();
    solver.set_gas_fraction(std::vector<double>(nc, e));
    const double Q = 1000.0, S = 0.01;
    solver.advance(1.0, {.heat_source = std::vector<double>(nc, Q),
                         .vapour_source = std::vector<double>(nc, S)});
    const double dT = Q * 1.0 / (e * s.density * s.heat_capacity);
    const double dY = S * 1.0 / (e * s.density);
    double eT = 0.0, eY = 0.0;
    const double got = solver.temperature()[0] - s.initial_temperature;
    for (std::size_t c = 0; c < nc; ++c) {
      eT = std::max(eT, std::abs(solver.temperature()[c] - s.initial_temperature - dT));
      eY = std::max(eY, std::abs(solver.vapour_fraction()[c] - dY));
    }
    std::printf(
        "closed box, eps = %.1f: dT = %.6f K (exact Q t/(eps rho c_p) = %.6f), max error %.2e K; "
        "dY max error %.2e\n",
        e, got, dT, eT, eY);
    // At rest the update is a sum of equal increments: round-off of 293 K over the
    // sub-cycles, 1e-11 K.
    EXPECT_LT(eT, 1e-11);
    EXPECT_LT(eY, 1e-14);
  }
}

}  // namespace

// --- implicit gas-particle exchange (FvSolver::exchange) ----------------------------------

TEST(FvScalarExchange, StiffRelaxationIsExactInAClosedBox) {
  // Gas at rest in a closed box, every cell exchanging with "pellets" at T_s = 300 K (heat)
  // and Y_s = 0.02 (vapour). The exact solution is the exponential; relaxation times from
  // 1 ms (dense wet bed: eps rho c_p / sum hA = 0.6 * 1.2 * 1007 / 7e5) down to 1 us, with a
  // 2 ms step: an explicit source overshoots for dt > 2 tau (the 188 K of the first
  // attempt), the exact update must not.
  wc::FvSetup s;
  s.cells = {4, 4, 4};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {0.028, 0.028, 0.028};
  s.sides.fill(wc::SideType::kWall);
  s.gravity = {0.0, 0.0, 0.0};
  s.transport_scalars = true;
  s.initial_temperature = 348.15;
  s.initial_vapour_fraction = 0.001;
  const double eps = 0.6, dt = 2e-3, ts = 300.0, ys = 0.02;
  for (const double tau : {1e-3, 1e-4, 1e-6}) {
    wc::FvSolver solver(s);
    const std::size_t nc = solver.cell_count();
    solver.set_gas_fraction(std::vector<double>(nc, eps));
    const double cap = eps * s.density * s.heat_capacity;
    const double a = cap / tau, aY = eps * s.density / tau;
    const double e_sens = 1.0e4;  // J/kg, sensible enthalpy the vapour brings
    wc::ScalarExchange x;
    x.heat_implicit.assign(nc, a);
    x.heat_explicit.assign(nc, a * ts);
    x.vapour_implicit.assign(nc, aY);
    x.vapour_explicit.assign(nc, aY * ys);
    x.enthalpy_implicit.assign(nc, aY * e_sens);
    x.enthalpy_explicit.assign(nc, aY * ys * e_sens);
    const double h0 = solver.sensible_heat_content(), m0 = solver.vapour_content();
    solver.advance(dt, {.exchange = x});
    const double r = dt / tau;
    const double y_exact = ys + (s.initial_vapour_fraction - ys) * std::exp(-r);
    const double y_mean = ys + (s.initial_vapour_fraction - ys) * (-std::expm1(-r) / r);
    // Heat: exponential to T_s, plus the vapour's enthalpy aY e (ys - Y-bar) dt / cap.
    const double t_exact =
        ts + (s.initial_temperature - ts) * std::exp(-r) + aY * e_sens * (ys - y_mean) * dt / cap;
    const double t_mean = ts + (s.initial_temperature - ts) * (-std::expm1(-r) / r);
    double et = 0.0, ey = 0.0, emt = 0.0;
    const auto tm = solver.exchange_temperature();
    for (std::size_t c = 0; c < nc; ++c) {
      et = std::max(et, std::abs(solver.temperature()[c] - t_exact));
      ey = std::max(ey, std::abs(solver.vapour_fraction()[c] - y_exact));
      emt = std::max(emt, std::abs(tm[c] - t_mean));
    }
    const auto& b = solver.scalar_balance();
    const double dh = solver.sensible_heat_content() - h0, dm = solver.vapour_content() - m0;
    std::printf(
        "exchange, tau = %.0e s, dt = 2 ms: T %.9f K (exact %.9f), Y %.9f (exact %.9f); "
        "heat %.6e J vs exchanged %.6e J, vapour %.6e vs %.6e kg\n",
        tau, solver.temperature()[0], t_exact, solver.vapour_fraction()[0], y_exact, dh,
        b.exchange_heat, dm, b.exchange_vapour);
    // Exact formula evaluated twice in different order: round-off of ~350 K (1e-12 K).
    EXPECT_LT(et, 1e-9);
    EXPECT_LT(ey, 1e-14);
    EXPECT_LT(emt, 1e-9);
    // The exchanged amounts are the content changes (closed box, at rest): round-off.
    EXPECT_NEAR(dh, b.exchange_heat, 1e-12 * std::abs(h0));
    EXPECT_NEAR(dm, b.exchange_vapour, 1e-12 * m0 + 1e-18);
    // Never past the target (no overshoot): the vapour-enthalpy term is a small positive
    // addition, so T stays within [T_s, T0 + that].
    EXPECT_GE(solver.temperature()[0], ts - 1e-9);
  }
}

TEST(FvScalarExchange, BalanceClosesWithFlowInletsAndOutlet) {
  // The vessel case with flow, a varying gas fraction and a stiff, non-uniform exchange:
  //   sensible content change = inlet - outlet + exchanged   (J, relative to T_ref)
  //   vapour content change   = inlet - outlet + exchanged   (kg)
  wc::FvSolver solver(vessel_case());
  const std::size_t nc = solver.cell_count();
  std::vector<double> eps(nc), beta(nc), fx(3 * nc, 0.0);
  vessel_eps(solver, 0.0, eps, beta, fx);
  solver.set_gas_fraction(eps);
  wc::ScalarExchange x;
  for (auto* v : {&x.heat_implicit, &x.heat_explicit, &x.vapour_implicit, &x.vapour_explicit,
                  &x.enthalpy_implicit, &x.enthalpy_explicit}) {
    v->assign(nc, 0.0);
  }
  for (std::size_t c = 0; c < nc; ++c) {
    const auto p = solver.cell_centre(c);
    if (p[2] > 0.08) continue;           // a "bed" in the lower part only
    if (!solver.cell_open(c)) continue;  // no particle share in a solid cell (refused)
    const double a = 1e6 * (1.0 + 0.5 * std::sin(90.0 * p[0]));  // tau ~ 1 ms
    const double ts = 300.0 + 10.0 * std::cos(70.0 * p[1]);
    x.heat_implicit[c] = a;
    x.heat_explicit[c] = a * ts;
    x.vapour_implicit[c] = a / 1000.0;
    x.vapour_explicit[c] = a / 1000.0 * 0.03;
    x.enthalpy_implicit[c] = a / 1000.0 * 5e4;
    x.enthalpy_explicit[c] = a / 1000.0 * 0.03 * 5e4;
  }
  const double h0 = solver.sensible_heat_content(), m0 = solver.vapour_content();
  double worst_h = 0.0, worst_m = 0.0, tlo = 1e9, thi = 0.0;
  for (int n = 1; n <= 15; ++n) {
    vessel_eps(solver, n * 2e-3, eps, beta, fx);
    solver.advance(
        2e-3, {.gas_fraction = eps, .drag_implicit = beta, .drag_explicit = fx, .exchange = x});
    const auto& b = solver.scalar_balance();
    worst_h = std::max(worst_h, std::abs(solver.sensible_heat_content() - h0 -
                                         (b.inlet_heat - b.outlet_heat + b.exchange_heat)));
    worst_m = std::max(worst_m, std::abs(solver.vapour_content() - m0 -
                                         (b.inlet_vapour - b.outlet_vapour + b.exchange_vapour)));
    for (std::size_t c = 0; c < nc; ++c) {
      if (!solver.cell_open(c)) continue;
      tlo = std::min(tlo, solver.temperature()[c]);
      thi = std::max(thi, solver.temperature()[c]);
    }
  }
  const auto& b = solver.scalar_balance();
  std::printf(
      "exchange in the vessel over 0.03 s: sensible content %.6e J, inlet %.6e J, outlet "
      "%.6e J, exchanged %.6e J, max imbalance %.3e J; vapour exchanged %.6e kg, max "
      "imbalance %.3e kg; T in [%.4f, %.4f] K\n",
      solver.sensible_heat_content(), b.inlet_heat, b.outlet_heat, b.exchange_heat, worst_h,
      b.exchange_vapour, worst_m, tlo, thi);
  EXPECT_GT(std::abs(b.exchange_heat), 1.0);  // a real exchange (~1e2 J), either sign
  EXPECT_GT(b.exchange_vapour, 1e-7);
  // Round-off of sums over ~1,400 cells x ~100 sub-cycles, as in ContentChangesBy...
  EXPECT_LT(worst_h, 1e-12 * (std::abs(h0) + std::abs(b.inlet_heat)));
  EXPECT_LT(worst_m, 1e-12 * std::max(m0, b.inlet_vapour));
  // Bounded: initial 293.15 K, inlet 330 K, surfaces 290-310 K, plus the vapour's sensible
  // enthalpy 5e4 J/kg x dY (<= 0.03) / c_p < 1.5 K.
  EXPECT_GE(tlo, 290.0 - 1e-9);
  EXPECT_LE(thi, 330.0 + 1.5);
}

TEST(FvScalarExchange, CoefficientsInASolidCellAreRefusedNamingIt) {
  // A solid cell holds no gas: heat or vapour exchanged there would be lost from the
  // balance (the quickstart's pellets at the distributor's edge cooled as if in 0 K air).
  wc::FvSolver solver(vessel_case());
  const std::size_t nc = solver.cell_count();
  std::size_t solid = nc;
  for (std::size_t c = 0; c < nc && solid == nc; ++c) {
    if (!solver.cell_open(c)) solid = c;
  }
  ASSERT_LT(solid, nc) << "the vessel case has solid cells";
  wc::ScalarExchange x;
  x.heat_implicit.assign(nc, 0.0);
  x.heat_explicit.assign(nc, 0.0);
  x.heat_implicit[solid] = 1.0;
  x.heat_explicit[solid] = 300.0;
  try {
    solver.advance(1e-3, {.exchange = x});
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("solid cell " + std::to_string(solid)), std::string::npos)
        << e.what();
  }
}

// --- the inputs of a step (FvStepInput) ---------------------------------------------------

TEST(FvStepInput, SourcesAndExchangeActForOneAdvanceOnly) {
  // Nothing of an advance's inputs stays behind for the next one: a closed box at rest
  // heated by a source and an exchange in one advance, then an advance with no inputs.
  wc::FvSetup s;
  s.cells = {4, 4, 4};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {0.04, 0.04, 0.04};
  s.sides.fill(wc::SideType::kWall);
  s.gravity = {0.0, 0.0, 0.0};
  s.transport_scalars = true;
  wc::FvSolver solver(s);
  const std::size_t nc = solver.cell_count();
  wc::ScalarExchange x;
  x.heat_implicit.assign(nc, 1e3);
  x.heat_explicit.assign(nc, 1e3 * 320.0);
  solver.advance(1e-2, {.heat_source = std::vector<double>(nc, 1e3), .exchange = x});
  const auto& b = solver.scalar_balance();
  const double src = b.heat_source, exch = b.exchange_heat, h1 = solver.heat_content();
  const auto t1 = solver.temperature();
  EXPECT_GT(src, 0.0);
  EXPECT_GT(exch, 0.0);
  EXPECT_NE(solver.exchange_temperature(), t1);  // the mean over the advance, not the end
  solver.advance(1e-2);
  EXPECT_EQ(b.heat_source, src);  // no source any more: not one more joule booked
  EXPECT_EQ(b.exchange_heat, exch);
  // At rest with uniform T nothing moves; T1 = (eps T + 0) / eps may round by an ulp.
  EXPECT_NEAR(solver.heat_content(), h1, 1e-12 * h1);
  for (std::size_t c = 0; c < nc; ++c) EXPECT_NEAR(solver.temperature()[c], t1[c], 1e-12 * t1[c]);
  // No exchange in this advance: its "mean" is the cell value itself.
  EXPECT_EQ(solver.exchange_temperature(), solver.temperature());
}

TEST(FvStepInput, AnInputOfTheWrongSizeIsRefusedNamingIt) {
  wc::FvSetup s;
  s.cells = {3, 3, 3};
  wc::FvSolver solver(s);
  const std::size_t nc = solver.cell_count();
  auto refused = [&](const wc::FvStepInput& in, const std::string& want) {
    try {
      solver.advance(1e-3, in);
      ADD_FAILURE() << "expected a refusal naming " << want;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  refused({.drag_explicit = std::vector<double>(nc, 0.0)},
          "explicit drag: " + std::to_string(nc) + " values, expected " + std::to_string(3 * nc));
  refused({.gas_fraction = std::vector<double>(nc + 1, 1.0)}, "gas fraction");
  refused({.heat_source = std::vector<double>(2, 0.0)}, "heat source");
  wc::ScalarExchange x;
  x.heat_implicit.assign(nc, 1.0);  // without its explicit half
  refused({.exchange = x}, "implicit/explicit pairs");
  EXPECT_EQ(solver.time(), 0.0);  // refused before anything moved
}
