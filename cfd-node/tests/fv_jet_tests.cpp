// The sub-grid atomization jet of the fv kernel (docs/models/atomization-jet.md): its eddy
// viscosity against the uniform-viscosity round-jet solution, the momentum flux it
// delivers at the nozzle exit, and a free jet's centreline decay on the coater's 7.8 mm
// grid (the finer grid and the full table: cfd-node/bench/run-jet-bench.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "free_jet_case.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wc = wurster::cfd;
namespace fj = wurster::cfd::free_jet;

namespace {

constexpr double kPi = std::numbers::pi;

// The uniform-viscosity jet (Schlichting 1933): u(x, r) = 3K/(8 pi nu x) (1 + xi^2/4)^-2,
// xi = (3K/(16 pi))^(1/2) r / (nu x). With nu from subgrid_jet_eddy_viscosity the
// solution's half-width must grow at S and it must carry the momentum K = pi U_J^2 d^2/4
// and the volume flux 8 pi nu x; checked by quadrature of the profile, not by the formula.
TEST(FvJet, EddyViscosityGivesTheSpreadingRateOfTheUniformViscositySolution) {
  const double u_j = 49.5, d = 0.005, S = 0.094;
  const double nu = wc::subgrid_jet_eddy_viscosity(u_j, d, S);
  const double K = kPi * u_j * u_j * d * d / 4.0;
  const double x = 0.1;
  auto u = [&](double r) {
    const double xi = std::sqrt(3.0 * K / (16.0 * kPi)) * r / (nu * x);
    const double g = 1.0 + xi * xi / 4.0;
    return 3.0 * K / (8.0 * kPi * nu * x) / (g * g);
  };
  // Half-width by bisection on u(r) = u(0) / 2.
  double lo = 0.0, hi = 0.1;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (u(mid) > 0.5 * u(0.0) ? lo : hi) = mid;
  }
  // Momentum and volume flux by the midpoint rule to R = 40 half-widths, plus the tails
  // beyond R of the far-field power laws u ~ r^-4 (volume: pi R^2 u(R)) and u^2 ~ r^-8
  // (momentum: pi R^2 u(R)^2 / 3), whose own error is of relative order (r_1/2 / R)^2.
  double mom = 0.0, vol = 0.0;
  const int n = 400000;
  const double rmax = 40.0 * lo;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * rmax / n;
    mom += u(r) * u(r) * 2.0 * kPi * r * rmax / n;
    vol += u(r) * 2.0 * kPi * r * rmax / n;
  }
  vol += kPi * rmax * rmax * u(rmax);
  mom += kPi * rmax * rmax * u(rmax) * u(rmax) / 3.0;
  std::printf(
      "nu_T = %.5e m2/s (%.5f U_J d): r_1/2/x = %.6f (S = %.3f), momentum / K = %.6f, "
      "Q / (8 pi nu x) = %.6f, implied B = 3 U_J d/(32 nu) = %.3f\n",
      nu, nu / (u_j * d), lo / x, S, mom / K, vol / (8.0 * kPi * nu * x),
      3.0 * u_j * d / (32.0 * nu));
  EXPECT_NEAR(lo / x, S, 1e-9);  // bisection to 1e-60 m; the formula is exact
  // Midpoint rule on 4e5 points (error ~1e-11) and the tails' power-law error (the tail
  // itself is 1.5e-3 of Q and 3e-9 of K; its error a further (1/40)^2 of that): 1e-5.
  EXPECT_NEAR(mom / K, 1.0, 1e-5);
  EXPECT_NEAR(vol / (8.0 * kPi * nu * x), 1.0, 1e-5);
}

// (a) Momentum flux at the nozzle exit. The STREA-1 nozzle (5 mm, 3.5 m3/h) on the coater's
// 7.8 mm grid in a box 20 x 20 x 10 cells with open sides and top. The z-momentum flux
// rho u^2 + p - 2 mu_eff du/dz through the whole plane 3 cells above the exit (23 mm,
// 4.7 d), which the solver's fields give independently of the source's bookkeeping, as a
// time mean over 0.04-0.08 s (the near field is established by 0.03 s; the flux then
// fluctuates by about +-0.3 %), against rho Q U_J. (One plane lower, right above the
// forced faces, the pressure interpolated between the cells of the source's pressure
// dipole is not a flux: that plane reads 1.02-1.04.)
TEST(FvJet, MomentumFluxAtTheNozzleExit) {
  fj::Case c;
  c.height = 10 * c.h;
  wc::FvSolver f(fj::setup(c));
  const double u_j = f.jet_exit_velocity(0);
  const double m_j = c.density * c.flow_rate * u_j;
  double sum = 0.0, lo = 1e300, hi = -1e300;
  int n = 0;
  while (f.time() < 0.08 - 1e-12) {
    f.advance(1e-3);
    if (f.time() < 0.04 + 1e-12) continue;
    const double m = fj::momentum_flux(f, 3);
    sum += m;
    lo = std::min(lo, m);
    hi = std::max(hi, m);
    ++n;
  }
  const double m = sum / n;
  std::printf(
      "nozzle exit, 7.8 mm cells: U_J = %.3f m/s, inflow %.6e m3/s (Q %.6e), momentum flux at "
      "z = 3 h: %.5f of rho Q U_J (range %.5f .. %.5f over 0.04-0.08 s); the inlet faces alone "
      "would carry rho Q^2/A = %.4f of it\n",
      u_j, f.inflow(), c.flow_rate, m / m_j, lo / m_j, hi / m_j,
      c.flow_rate / f.inlet_area(0) / u_j);
  EXPECT_NEAR(u_j, 49.51, 0.01);                // 3.5 m3/h through 5 mm
  EXPECT_NEAR(f.inflow(), c.flow_rate, 1e-15);  // the true mass flow, exact
  EXPECT_NEAR(m / m_j, 1.0, 0.02);  // acceptance of issue 15: within 2 % of m-dot u_exit
}

// (b) Free-jet centreline decay on the coater's grid (7.8 mm, d = 5 mm; the axis at a cell
// corner, four faces around it as in the coater). 0.1 s from rest, mean over the last
// 0.02 s (steady: the bench's mean over 0.09-0.12 s agrees to 3 digits). The jet is narrower
// than a cell below about 20 d, so the solver's mean velocity over the four faces nearest the
// axis is compared with the correlation's root-mean-square velocity over the same faces (the
// model carries the true momentum flux: rho u_face^2 A stands for the integral of rho u^2 over
// the face; the face mean of the correlation is printed beside it). Within 10 % at 10, 20, 30,
// 40 d: the acceptance of issue 15 (measured 0.93-1.02; 3.9 mm: cfd-node/bench/run-jet-bench.sh).
TEST(FvJet, FreeJetCentrelineDecayOnTheCoaterGrid) {
  fj::Case c;
  fj::Correlation k;
  wc::FvSolver f(fj::setup(c));
  const std::vector<double> xd{10.0, 20.0, 30.0, 40.0};
  std::vector<double> mean(xd.size(), 0.0);
  double t_in = 0.0;
  while (f.time() < 0.1 - 1e-12) {
    f.advance(1e-3);
    if (f.time() <= 0.08 + 1e-12) continue;
    for (std::size_t i = 0; i < xd.size(); ++i) {
      mean[i] +=
          1e-3 * fj::axis_velocity(f, static_cast<int>(std::lround(xd[i] * c.diameter / c.h)));
    }
    t_in += 1e-3;
  }
  for (std::size_t i = 0; i < xd.size(); ++i) {
    const int kz = static_cast<int>(std::lround(xd[i] * c.diameter / c.h));
    const double u = mean[i] / t_in;
    const double rms = fj::face_mean_reference(f, c, k, kz, true);
    const double avg = fj::face_mean_reference(f, c, k, kz, false);
    std::printf(
        "x = %.1f d: U_fv %.3f m/s, correlation rms over the faces %.3f (ratio %.3f), face mean "
        "%.3f (ratio %.3f), centreline %.3f\n",
        kz * c.h / c.diameter, u, rms, u / rms, avg, u / avg, fj::centreline(c, k, kz * c.h));
    EXPECT_NEAR(u / rms, 1.0, 0.10) << "at " << xd[i] << " d";  // issue 15's acceptance
  }
}

TEST(FvJet, RefusesAJetWithoutABottomInlet) {
  fj::Case c;
  c.height = 4 * c.h;
  auto s = fj::setup(c);
  s.jets[0].inlet = 3;
  EXPECT_THROW(wc::FvSolver{s}, std::invalid_argument);
  s = fj::setup(c);
  s.jets[0].diameter = 0.0;
  EXPECT_THROW(wc::FvSolver{s}, std::invalid_argument);
  s = fj::setup(c);
  s.inlets[0].flow_rate = 0.0;
  EXPECT_THROW(wc::FvSolver{s}, std::invalid_argument);
}

// The interior momentum kernel carries the jets' eddy viscosity with the same arithmetic as
// the general routine (momentum_flux_regular), and the threads change nothing: bitwise.
TEST(FvJet, EddyViscosityInTheFastKernelIsBitwiseTheGeneralRoutine) {
  auto run = [](bool fast, int threads) {
    fj::Case c;
    c.height = 12 * c.h;
    c.threads = threads;
    auto s = fj::setup(c);
    s.momentum_fast_path = fast;
    s.parallel_min_cells = 1;  // thread every loop, the multigrid's included
    wc::FvSolver f(s);
    for (int i = 0; i < 3; ++i) f.advance(1e-3);
    std::array<std::vector<double>, 3> u;
    for (int d = 0; d < 3; ++d) u[d] = f.face_velocity(d);
    return std::make_pair(u, f.pressure());
  };
  const auto fast = run(true, 1);
  const auto general = run(false, 1);
  const auto fast2 = run(true, 2);
  double umax = 0.0;
  for (const double v : fast.first[2]) umax = std::max(umax, std::abs(v));
  std::printf("free jet, 3 steps of 1 ms: max |w| %.2f m/s; fast/general/2 threads compared\n",
              umax);
  EXPECT_GT(umax, 5.0);  // the jet is there
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(fast.first[d], general.first[d]) << "direction " << d;
    EXPECT_EQ(fast.first[d], fast2.first[d]) << "direction " << d;
  }
  EXPECT_EQ(fast.second, general.second);
  EXPECT_EQ(fast.second, fast2.second);
}

}  // namespace
