// Verification of the finite-volume gas kernel (docs/models/gas.md). Coarse, fast grids;
// the larger-resolution studies are in cfd-node/bench/. Each test prints what it measured.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <vector>

#include "wurster/cfd/blocking.hpp"
#include "wurster/cfd/fv_solver.hpp"
#include "wurster/cfd/porous_screen.hpp"

namespace wc = wurster::cfd;

namespace {

constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------
// (1) Plane Poiseuille flow between no-slip walls z = 0 and z = H, driven by a body force
// G along x (periodic in x and y): u(z) = G z (H - z) / (2 nu).
double poiseuille_error(int n) {
  wc::FvSetup s;
  s.cells = {1, 1, n};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {0.1, 0.1, 1.0};
  s.sides = {wc::SideType::kPeriodic, wc::SideType::kPeriodic, wc::SideType::kPeriodic,
             wc::SideType::kPeriodic, wc::SideType::kWall,     wc::SideType::kWall};
  s.density = 1.0;
  s.viscosity = 1.0;
  const double g = 8.0;  // u_max = g H^2 / (8 nu) = 1
  s.gravity = {g, 0.0, 0.0};
  s.convection = wc::ConvectionScheme::kCentral;
  wc::FvSolver solver(s);
  // 1.5 H^2/nu: the slowest transient, exp(-pi^2 nu t / H^2), has decayed to 4e-7 of u_max,
  // far below the discretisation error on these grids (> 1e-4).
  const double t_end = 1.5;
  while (solver.time() < t_end) solver.advance(0.05);
  double err = 0.0;
  const auto& u = solver.face_velocity(0);
  for (int k = 0; k < n; ++k) {
    const double z = (k + 0.5) / n;
    const double exact = g * z * (1.0 - z) / 2.0;
    err = std::max(err, std::abs(u[solver.face(0, 0, 0, k)] - exact));
  }
  return err;
}

TEST(FvPoiseuille, PlaneChannelSecondOrder) {
  const int grids[3] = {6, 12, 24};
  double e[3];
  for (int g = 0; g < 3; ++g) e[g] = poiseuille_error(grids[g]);
  const double p1 = std::log2(e[0] / e[1]);
  const double p2 = std::log2(e[1] / e[2]);
  std::printf(
      "plane Poiseuille, max error / u_max: N=6 %.3e  N=12 %.3e  N=24 %.3e; order %.3f %.3f\n",
      e[0], e[1], e[2], p1, p2);
  // Second-order scheme: observed order within 0.15 of 2 (the ghost-cell wall closure has
  // an O(h^2) error with a grid-independent constant, so the ratio is close to 4).
  EXPECT_NEAR(p2, 2.0, 0.15);
  EXPECT_NEAR(p1, 2.0, 0.25);
  // Profile within 1 % of u_max at 12 cells across (issue 4: 1 % at modest resolution).
  EXPECT_LT(e[1], 0.01);
}

// ---------------------------------------------------------------------------------------
// (2) Taylor-Green vortex, periodic box [0, 2 pi]^2: u = sin x cos y F, v = -cos x sin y F,
// F = exp(-2 nu t) (Taylor & Green 1937). The decay rate is tested through the velocity.
struct TgvRun {
  std::vector<double> u;  // x-faces
  double error = 0.0;     // L2 error of u against the exact solution, relative
  double decay = 0.0;     // measured decay rate of the amplitude, 1/s
};

TgvRun run_tgv(int n, double dt, double t_end, double nu) {
  wc::FvSetup s;
  s.cells = {n, n, 1};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {2.0 * kPi, 2.0 * kPi, 2.0 * kPi / n};
  s.sides.fill(wc::SideType::kPeriodic);
  s.density = 1.0;
  s.viscosity = nu;
  s.gravity = {0.0, 0.0, 0.0};
  s.convection = wc::ConvectionScheme::kCentral;
  s.pressure_tolerance = 1e-13;
  wc::FvSolver solver(s);
  solver.set_velocity([](const wc::Point3& x, int d) {
    if (d == 0) return std::sin(x[0]) * std::cos(x[1]);
    if (d == 1) return -std::cos(x[0]) * std::sin(x[1]);
    return 0.0;
  });
  const long steps = std::lround(t_end / dt);
  for (long i = 0; i < steps; ++i) solver.step(dt);
  TgvRun r;
  r.u = solver.face_velocity(0);
  const double f = std::exp(-2.0 * nu * t_end);
  double e2 = 0.0, n2 = 0.0, dot = 0.0, ref = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const auto x = solver.face_centre(0, solver.face(0, i, j, 0));
      const double shape = std::sin(x[0]) * std::cos(x[1]);
      const double uh = r.u[solver.face(0, i, j, 0)];
      e2 += (uh - f * shape) * (uh - f * shape);
      n2 += f * shape * f * shape;
      dot += uh * shape;
      ref += shape * shape;
    }
  }
  r.error = std::sqrt(e2 / n2);
  r.decay = -std::log(dot / ref) / t_end;
  return r;
}

TEST(FvTaylorGreen, SpaceOrder) {
  const double nu = 0.05, t_end = 1.0, dt = 0.01;
  const int grids[3] = {12, 24, 48};
  double e[3];
  for (int g = 0; g < 3; ++g) {
    const auto r = run_tgv(grids[g], dt, t_end, nu);
    e[g] = r.error;
    std::printf("Taylor-Green N=%d: relative L2 error %.3e, decay rate %.6f (exact %.6f)\n",
                grids[g], r.error, r.decay, 2.0 * nu);
  }
  const double p1 = std::log2(e[0] / e[1]);
  const double p2 = std::log2(e[1] / e[2]);
  std::printf("Taylor-Green observed order in space: %.3f %.3f\n", p1, p2);
  // Issue 4 asks for >= 1.9; dt = 0.01 keeps the time error (~1e-7) well below the
  // spatial error on the finest grid (~1e-4), so the ratio measures space only.
  EXPECT_GE(p2, 1.9);
  EXPECT_GE(p1, 1.9);
}

TEST(FvTaylorGreen, TimeOrder) {
  // Self-convergence in time on a fixed grid: differences between runs at dt, dt/2, dt/4
  // fall by 4 per halving for a second-order scheme (the spatial error cancels).
  const double nu = 0.05, t_end = 1.0;
  const int n = 24;
  const double dts[4] = {0.1, 0.05, 0.025, 0.0125};
  std::vector<std::vector<double>> u;
  for (const double dt : dts) u.push_back(run_tgv(n, dt, t_end, nu).u);
  auto diff = [](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
    return std::sqrt(s / static_cast<double>(a.size()));
  };
  const double d1 = diff(u[0], u[1]), d2 = diff(u[1], u[2]), d3 = diff(u[2], u[3]);
  const double p1 = std::log2(d1 / d2), p2 = std::log2(d2 / d3);
  std::printf("Taylor-Green time self-convergence: |du| %.3e %.3e %.3e; order %.3f %.3f\n", d1, d2,
              d3, p1, p2);
  EXPECT_GE(p2, 1.9);
  EXPECT_GE(p1, 1.8);  // coarsest pair still carries the first (BDF1) step's share
}

// ---------------------------------------------------------------------------------------
// (3) Uniform gas fraction eps(t) changing in time in a column closed at the bottom and
// open at the top: continuity d(eps)/dt + d(U)/dz = 0 gives the superficial velocity
// U(z) = -z d(eps)/dt, whatever the momentum equation does.
TEST(FvGasFraction, TimeVaryingUniformEps) {
  for (const int n_side : {1, 4}) {
    wc::FvSetup s;
    s.cells = {n_side, n_side, 16};
    s.lower = {0.0, 0.0, 0.0};
    s.upper = {0.04, 0.04, 0.16};
    const auto side = n_side == 1 ? wc::SideType::kPeriodic : wc::SideType::kWall;
    s.sides = {side, side, side, side, wc::SideType::kWall, wc::SideType::kOutlet};
    s.convection = wc::ConvectionScheme::kLimited;
    s.pressure_tolerance = 1e-12;
    wc::FvSolver solver(s);
    const double rate = -0.5;  // d(eps)/dt, 1/s: the gas fraction falls from 1 to 0.8
    std::vector<double> eps(solver.cell_count(), 1.0);
    double worst = 0.0;
    for (int step = 1; step <= 40; ++step) {
      const double dt = 0.01;
      for (auto& e : eps) e = 1.0 + rate * step * dt;
      solver.step(dt, {.gas_fraction = eps});
      const auto U = solver.superficial_velocity(2);
      for (int k = 0; k <= 16; ++k) {
        const double z = 0.01 * k;
        double flux = 0.0;
        for (int j = 0; j < n_side; ++j) {
          for (int i = 0; i < n_side; ++i) flux += U[solver.face(2, i, j, k)];
        }
        flux /= n_side * n_side;
        worst = std::max(worst, std::abs(flux - (-z * rate)));
      }
    }
    std::printf("eps(t) column (%dx%d): max |U - (-z deps/dt)| = %.3e m/s (U_top = %.3f)\n", n_side,
                n_side, worst, 0.16 * 0.5);
    // BDF2 is exact for eps linear in t, so only the pressure-solver tolerance (1e-12
    // relative) remains: 1e-9 m/s against U_top = 0.08 m/s.
    EXPECT_LT(worst, 1e-9);
  }
}

// ---------------------------------------------------------------------------------------
// (4) Fixed packed bed: eps = 0.4 with the Ergun drag coefficient (docs/models/drag.md, Ergun)
// gives the Ergun pressure drop (docs/models/gas.md, Ergun pressure drop) through
// -grad p = beta U / eps^2 (docs/models/drag.md, conventions).
TEST(FvPackedBed, ErgunPressureDrop) {
  const double rho = 1.2041, mu = 1.813e-5, d = 1.75e-3, eps = 0.4, U = 0.5;
  const double phi = 1.0 - eps;
  const double w = U / eps;  // interstitial slip, particles at rest
  const double beta = 150.0 * phi * phi * mu / (eps * d * d) + 1.75 * phi * rho * w / d;  // 1.2
  const double ergun = 150.0 * mu * U * phi * phi / (eps * eps * eps * d * d) +
                       1.75 * rho * U * U * phi / (eps * eps * eps * d);  // 5.3, Pa/m
  wc::FvSetup s;
  s.cells = {1, 1, 20};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {0.01, 0.01, 0.1};
  s.sides = {wc::SideType::kPeriodic, wc::SideType::kPeriodic, wc::SideType::kPeriodic,
             wc::SideType::kPeriodic, wc::SideType::kWall,     wc::SideType::kOutlet};
  s.density = rho;
  s.viscosity = mu;
  s.inlets.push_back({4, U * 0.01 * 0.01, 0.0, 1e300, {0.0, 0.0}});
  s.pressure_tolerance = 1e-12;
  wc::FvSolver solver(s);
  solver.set_gas_fraction(std::vector<double>(solver.cell_count(), eps));
  const std::vector<double> b(solver.cell_count(), beta);
  for (int i = 0; i < 50; ++i) solver.advance(1e-3, {.drag_implicit = b});
  const auto& p = solver.pressure();
  const double dz = 0.1 / 20;
  const double dpdz = (p[17] - p[2]) / (15 * dz);
  const double measured = -(dpdz - rho * s.gravity[2]);  // frictional part
  const double rel = std::abs(measured / ergun - 1.0);
  std::printf("Ergun bed: -dp/dz - rho g = %.6f Pa/m, Ergun %.6f Pa/m, rel. diff %.2e\n", measured,
              ergun, rel);
  // Uniform flow: convection and stress vanish exactly, so the steady balance is exact up
  // to the time convergence (relaxation time rho eps / beta ~ 1e-5 s << 0.05 s run).
  EXPECT_LT(rel, 1e-6);
}

// ---------------------------------------------------------------------------------------
// (4b) A packed bed with a surface inside the column: eps 1 in cells 0-1, 0.4 in cells
// 2-6 (the bed), 0.7 in cell 7 (the bed surface cuts the cell) and 1 above; Ergun beta
// in each bed cell for the steady through-flow U. In steady 1D flow continuity makes the
// superficial velocity U in every cell, so the interstitial velocity of cell c is U /
// eps_c. With FvSetup::flux_consistent_drag (the default) the cell velocity the coupler
// hands to the particles is exactly that, in the packed cell under the surface too; the
// old arithmetic mean of the face velocities gives (U/0.4 + U/0.55)/2 = 0.86 U/0.4 there
// (14 % too little slip, so a settled bed's top cell layer carries too little of its
// weight and the bed fluidizes late: tests/integration/test_umf_ramp.py). The drag the
// gas feels on the faces must equal what the particles get, sum_c beta_c u_c V
// (Newton's third law, to the steady-state convergence).
double bed_surface_run(bool flux, std::vector<double>& uc, double& gas_drag, double& particle_drag,
                       double& dp_bed) {
  const double rho = 1.2041, mu = 1.813e-5, d = 1.75e-3, U = 0.5, h = 0.005, area = 0.01 * 0.01;
  wc::FvSetup s;
  s.cells = {1, 1, 16};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {0.01, 0.01, 16 * h};
  s.sides = {wc::SideType::kPeriodic, wc::SideType::kPeriodic, wc::SideType::kPeriodic,
             wc::SideType::kPeriodic, wc::SideType::kWall,     wc::SideType::kOutlet};
  s.density = rho;
  s.viscosity = mu;
  s.inlets.push_back({4, U * area, 0.0, 1e300, {0.0, 0.0}});
  s.pressure_tolerance = 1e-12;
  s.flux_consistent_drag = flux;
  wc::FvSolver solver(s);
  std::vector<double> eps(16, 1.0), beta(16, 0.0);
  for (int k = 2; k <= 6; ++k) eps[k] = 0.4;
  eps[7] = 0.7;
  for (int k = 2; k <= 7; ++k) {
    const double phi = 1.0 - eps[k];
    beta[k] =
        150.0 * phi * phi * mu / (eps[k] * d * d) + 1.75 * phi * rho * (U / eps[k]) / d;  // 1.2
  }
  solver.set_gas_fraction(eps);
  for (int i = 0; i < 100; ++i) solver.advance(1e-3, {.drag_implicit = beta});
  const auto u = solver.cell_velocity();
  uc.assign(16, 0.0);
  const double vol = area * h;
  particle_drag = 0.0;
  for (int k = 0; k < 16; ++k) {
    uc[k] = u[3 * static_cast<std::size_t>(k) + 2];
    particle_drag += beta[k] * uc[k] * vol;
  }
  // The gas side: on every interior z-face in the steady state, eps_f (-dp/dz + rho g) V is
  // the drag the gas gives up there (no convection or stress in uniform 1D flow).
  const auto& p = solver.pressure();
  const auto& uf = solver.face_velocity(2);
  const auto Uf = solver.superficial_velocity(2);
  gas_drag = 0.0;
  for (int k = 1; k < 16; ++k) {
    const std::size_t q = solver.face(2, 0, 0, k);
    const double ef = Uf[q] / uf[q];
    gas_drag += ef * (-(p[k] - p[k - 1]) / h + rho * s.gravity[2]) * vol;
  }
  // Frictional pressure drop from the centre of cell 1 to the centre of cell 9 (the whole
  // bed), and its exact 1D value: half-cells in series, each -dp/dz = beta U / eps^2.
  dp_bed = -(p[9] - p[1]) + rho * s.gravity[2] * 8 * h;
  double exact = 0.0;
  for (int k = 2; k <= 7; ++k) exact += beta[k] * U / (eps[k] * eps[k]) * h;
  return exact;
}

TEST(FvPackedBed, BedSurfaceInterstitialVelocityAndThirdLaw) {
  const double U = 0.5;
  const double eps[16] = {1, 1, 0.4, 0.4, 0.4, 0.4, 0.4, 0.7, 1, 1, 1, 1, 1, 1, 1, 1};
  std::vector<double> uc;
  double gas = 0.0, part = 0.0, dp = 0.0;
  const double exact = bed_surface_run(true, uc, gas, part, dp);
  double worst = 0.0;
  for (int k = 0; k < 16; ++k) worst = std::max(worst, std::abs(uc[k] * eps[k] / U - 1.0));
  std::printf(
      "flux-consistent: worst |u_c eps_c / U - 1| = %.2e (cell 6 under the surface: %.6f "
      "m/s, U/eps %.6f); gas drag %.9e N, particles %.9e N; bed dp %.3f Pa, exact 1D %.3f Pa "
      "(%+.1f %%)\n",
      worst, uc[6], U / 0.4, gas, part, dp, exact, 100 * (dp / exact - 1));
  // Steady state reached to ~1e-12 (relaxation time rho eps / beta ~ 1e-5 s << 0.1 s run).
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(std::abs(gas / part - 1.0), 1e-9);
  std::vector<double> uc_a;
  double gas_a = 0.0, part_a = 0.0, dp_a = 0.0;
  bed_surface_run(false, uc_a, gas_a, part_a, dp_a);
  std::printf(
      "arithmetic: cell 6 %.6f m/s (%.1f %% of U/eps); gas drag %.9e N, particles %.9e N; "
      "bed dp %.3f Pa (%+.1f %% of exact)\n",
      uc_a[6], 100 * uc_a[6] * 0.4 / U, gas_a, part_a, dp_a, 100 * (dp_a / exact - 1));
  // The old weighting: also conservative, but the packed cell under the surface sees less
  // slip than U / eps (what this test exists to catch), and the bed's pressure drop is
  // further from the exact 1D value than with the flux-consistent weighting.
  EXPECT_LT(std::abs(gas_a / part_a - 1.0), 1e-9);
  EXPECT_LT(uc_a[6] * 0.4 / U, 0.9);
  EXPECT_LT(std::abs(dp / exact - 1.0), std::abs(dp_a / exact - 1.0));
}

// ---------------------------------------------------------------------------------------
// (5) Mass conservation: a coater-like box (solid cells outside a cylinder, a thin tube
// wall, two inlets, an outlet), a non-uniform gas fraction changing in time and drag.
TEST(FvMassConservation, EveryStepToSolverTolerance) {
  wc::FvSetup s;
  s.cells = {10, 10, 14};
  s.lower = {-0.05, -0.05, 0.0};
  s.upper = {0.05, 0.05, 0.14};
  s.blocking = std::make_shared<wc::CylinderBlocking>(
      0.048, std::vector<wc::TubeShell>{{0.021, 0.02, 0.10}});
  const double q_tube = 40.0 / 3600.0, q_annulus = 30.0 / 3600.0;
  s.inlets.push_back({4, q_tube, 0.0, 0.021, {0.0, 0.0}});
  s.inlets.push_back({4, q_annulus, 0.021, 1.0, {0.0, 0.0}});
  s.pressure_tolerance = 1e-12;
  wc::FvSolver solver(s);
  const std::size_t nc = solver.cell_count();
  std::vector<double> eps(nc), beta(nc), fx(3 * nc, 0.0);
  double worst = 0.0;
  long iters = 0;
  int steps = 0;
  for (int n = 1; n <= 15; ++n) {
    const double t = n * 2e-3;
    for (std::size_t c = 0; c < nc; ++c) {
      const auto x = solver.cell_centre(c);
      eps[c] = 0.7 + 0.2 * std::sin(60.0 * x[0] + 40.0 * x[2] + 200.0 * t) * std::cos(50.0 * x[1]);
      beta[c] = 2000.0 * (1.0 - eps[c]);
      fx[3 * c + 2] = 0.1 * beta[c];
    }
    const auto st =
        solver.advance(2e-3, {.gas_fraction = eps, .drag_implicit = beta, .drag_explicit = fx});
    worst = std::max(worst, st.mass_residual);
    iters += st.pressure_iterations;
    steps += st.substeps;
  }
  const double q = solver.inflow();
  std::printf(
      "mass conservation: %d substeps, max cell residual %.3e m3/s (inflow %.3e m3/s), %.1f CG "
      "its/step\n",
      steps, worst, q, static_cast<double>(iters) / steps);
  EXPECT_NEAR(q, q_tube + q_annulus, 1e-12 * q);
  // The pressure solve stops at 1e-12 of the flux norm; the continuity residual of each
  // cell must then be below ~1e-10 of the inflow (factor 100 for the norm's size).
  EXPECT_LT(worst, 1e-10 * q);
  // Nothing flows through the tube wall or into solid cells.
  for (int d = 0; d < 2; ++d) {
    const auto& u = solver.face_velocity(d);
    for (std::size_t f = 0; f < u.size(); ++f) {
      if (solver.face_fixed(d, f)) {
        EXPECT_EQ(u[f], 0.0);
      }
    }
  }
}

TEST(FvBlocking, TubeShellBlocksCrossingFacesOnly) {
  const wc::CylinderBlocking b(0.0, {{0.025, 0.01, 0.16}});
  EXPECT_TRUE(b.blocks_segment({0.02, 0.0, 0.05}, {0.03, 0.0, 0.05}));
  EXPECT_FALSE(b.blocks_segment({0.02, 0.0, 0.005}, {0.03, 0.0, 0.005}));  // partition gap
  EXPECT_FALSE(b.blocks_segment({0.01, 0.0, 0.05}, {0.02, 0.0, 0.05}));
  EXPECT_FALSE(b.blocks_segment({0.02, 0.0, 0.05}, {0.02, 0.0, 0.06}));
  EXPECT_FALSE(b.blocks_cell({0.2, 0.2, 0.0}));
  const wc::CylinderBlocking v(0.05, {});
  EXPECT_TRUE(v.blocks_cell({0.04, 0.04, 0.0}));
  EXPECT_FALSE(v.blocks_cell({0.03, 0.03, 0.0}));
}

}  // namespace

namespace {

// ---------------------------------------------------------------------------------------
// Solver internals: the multigrid-preconditioned pressure solve against Jacobi-CG, thread
// independence, the interior momentum kernel against the general routine, a moving wall.
struct VesselRun {
  std::array<std::vector<double>, 3> u;
  std::vector<double> p;
  long cg = 0;
};

VesselRun run_vessel(wc::PressurePreconditioner pc, int threads, bool fast) {
  wc::FvSetup s;
  s.cells = {12, 12, 16};
  s.lower = {-0.05, -0.05, 0.0};
  s.upper = {0.05, 0.05, 0.14};
  s.blocking = std::make_shared<wc::CylinderBlocking>(
      0.048, std::vector<wc::TubeShell>{{0.021, 0.02, 0.10}});
  s.inlets.push_back({4, 10.0 / 3600.0, 0.0, 0.021, {0.0, 0.0}});  // slow: few substeps
  s.inlets.push_back({4, 7.5 / 3600.0, 0.021, 1.0, {0.0, 0.0}});
  s.pressure_tolerance = 1e-12;
  s.preconditioner = pc;
  s.threads = threads;
  s.parallel_min_cells = 0;  // threads on every loop and level, however small
  s.momentum_fast_path = fast;
  wc::FvSolver solver(s);
  const std::size_t nc = solver.cell_count();
  std::vector<double> eps(nc), beta(nc), fx(3 * nc, 0.0);
  VesselRun r;
  for (int n = 1; n <= 3; ++n) {
    const double t = n * 1e-3;
    for (std::size_t c = 0; c < nc; ++c) {
      const auto x = solver.cell_centre(c);
      eps[c] = 0.7 + 0.2 * std::sin(60.0 * x[0] + 40.0 * x[2] + 200.0 * t) * std::cos(50.0 * x[1]);
      beta[c] = 2000.0 * (1.0 - eps[c]);
      fx[3 * c + 2] = 0.1 * beta[c];
    }
    r.cg += solver.advance(1e-3, {.gas_fraction = eps, .drag_implicit = beta, .drag_explicit = fx})
                .pressure_iterations;
  }
  for (int d = 0; d < 3; ++d) r.u[d] = solver.face_velocity(d);
  r.p = solver.pressure();
  return r;
}

}  // namespace

TEST(FvSolverInternals, MultigridAgreesWithJacobiAndThreadsAreBitwiseEqual) {
  const auto mg1 = run_vessel(wc::PressurePreconditioner::kMultigrid, 1, true);
  const auto mg2 = run_vessel(wc::PressurePreconditioner::kMultigrid, 2, true);
  const auto jac = run_vessel(wc::PressurePreconditioner::kJacobi, 1, true);
  const auto gen = run_vessel(wc::PressurePreconditioner::kMultigrid, 1, false);
  double du = 0.0, umax = 0.0;
  for (int d = 0; d < 3; ++d) {
    for (std::size_t q = 0; q < mg1.u[d].size(); ++q) {
      du = std::max(du, std::abs(mg1.u[d][q] - jac.u[d][q]));
      umax = std::max(umax, std::abs(jac.u[d][q]));
    }
    // Deterministic: fixed-block dot products, disjoint writes (fv_multigrid.hpp).
    EXPECT_EQ(mg1.u[d], mg2.u[d]) << "direction " << d;
    // Same arithmetic in the interior kernel as in the general routine.
    EXPECT_EQ(mg1.u[d], gen.u[d]) << "direction " << d;
  }
  EXPECT_EQ(mg1.p, mg2.p);
  std::printf(
      "vessel, 3 steps: CG iterations multigrid %ld, Jacobi %ld; max |u_mg - u_jacobi| = %.2e m/s "
      "of max |u| %.2f m/s\n",
      mg1.cg, jac.cg, du, umax);
  // Both solve to 1e-12 of the flux norm: they may differ by a few solver tolerances.
  EXPECT_LT(du, 1e-8 * umax);
  EXPECT_LT(mg1.cg * 4, jac.cg);  // the point of the multigrid: far fewer iterations
}

TEST(FvSolverInternals, PlaneCouetteFlowFromAMovingWall) {
  // Periodic in x and y, no-slip z = 0 at rest, z = H moving at U along x: u = U z / H
  // exactly (the discrete profile of a linear solution is exact for the central stress).
  wc::FvSetup s;
  s.cells = {1, 1, 6};
  s.upper = {0.1, 0.1, 1.0};
  s.sides = {wc::SideType::kPeriodic, wc::SideType::kPeriodic, wc::SideType::kPeriodic,
             wc::SideType::kPeriodic, wc::SideType::kWall,     wc::SideType::kWall};
  s.wall_velocity[5] = {2.0, 0.0, 0.0};
  s.density = 1.0;
  s.viscosity = 1.0;
  s.gravity = {0.0, 0.0, 0.0};
  wc::FvSolver solver(s);
  while (solver.time() < 1.5) solver.advance(0.05);
  double err = 0.0;
  for (int k = 0; k < 6; ++k) {
    err = std::max(
        err, std::abs(solver.face_velocity(0)[solver.face(0, 0, 0, k)] - 2.0 * (k + 0.5) / 6.0));
  }
  std::printf("plane Couette: max |u - U z/H| = %.2e m/s (U = 2)\n", err);
  // The linear profile is exact on the grid; what remains is the start-up transient, whose
  // slowest mode decays as exp(-pi^2 nu t / H^2) = 3.7e-7 at t = 1.5 s (amplitude < U).
  EXPECT_LT(err, 2.0 * 1e-6);
  wc::FvSetup bad = s;
  bad.wall_velocity[5] = {0.0, 0.0, 1.0};
  EXPECT_THROW(wc::FvSolver{bad}, std::invalid_argument);
}

TEST(FvScreen, BlevinsCoefficientsAndTheLayerPressureDrop) {
  // docs/models/distributor.md, wire-mesh screen: beta(Re) table, linear in between, constant
  // outside; K = beta (1-a^2)/a^2.
  EXPECT_DOUBLE_EQ(wc::screen_beta(10.0), 1.30);
  EXPECT_DOUBLE_EQ(wc::screen_beta(20.0), 1.30);
  EXPECT_NEAR(wc::screen_beta(25.0), 1.20, 1e-12);
  EXPECT_NEAR(wc::screen_beta(150.0), 0.65, 1e-12);
  EXPECT_DOUBLE_EQ(wc::screen_beta(1000.0), 0.52);
  // STREA-1 screen, a = 0.36, D_s = 0.25 mm, air, U = 1 m/s: Re = 0.25e-3 1.2041 / (0.36
  // 1.813e-5) = 46.12, beta = 0.95 - 0.12 (6.12/20) = 0.9133, K = 0.9133 x 6.7160 = 6.134.
  const double re = 0.25e-3 * 1.0 * 1.2041 / (0.36 * 1.813e-5);
  const double beta = 0.95 + (re - 40.0) / 20.0 * (0.83 - 0.95);
  EXPECT_NEAR(wc::screen_loss_coefficient(1.0, 0.36, 0.25e-3, 1.2041, 1.813e-5),
              beta * (1.0 - 0.36 * 0.36) / (0.36 * 0.36), 1e-12);
  EXPECT_NEAR(wc::perforated_plate_loss_coefficient(0.04), (0.5 * 0.96 + (1.0 - 0.0016)) / 0.0016,
              1e-9);
  EXPECT_THROW((void)wc::screen_loss_coefficient(1.0, 1.0, 1e-3, 1.0, 1e-5), std::invalid_argument);
  // The zone as the backend applies it (beta = K/dz 1/2 rho |U| in one cell layer) in a
  // column with uniform inflow U: the steady pressure drop across it is K 1/2 rho U^2.
  wc::FvSetup s;
  s.cells = {1, 1, 20};
  s.upper = {0.01, 0.01, 0.2};
  s.sides = {wc::SideType::kPeriodic, wc::SideType::kPeriodic, wc::SideType::kPeriodic,
             wc::SideType::kPeriodic, wc::SideType::kWall,     wc::SideType::kOutlet};
  const double U = 1.0;
  s.inlets.push_back({4, U * 1e-4, 0.0, 1e300, {0.0, 0.0}});
  s.gravity = {0.0, 0.0, 0.0};
  wc::FvSolver solver(s);
  const double K = wc::screen_loss_coefficient(U, 0.36, 0.25e-3, s.density, s.viscosity);
  std::vector<double> beta_cells(solver.cell_count(), 0.0);
  beta_cells[5] = K / solver.spacing(2) * 0.5 * s.density * U;
  for (int n = 0; n < 20; ++n) solver.advance(1e-3, {.drag_implicit = beta_cells});
  const double dp = solver.pressure()[4] - solver.pressure()[6];
  std::printf("screen layer: dp = %.6f Pa, K 1/2 rho U^2 = %.6f Pa (K = %.4f)\n", dp,
              K * 0.5 * s.density * U * U, K);
  EXPECT_NEAR(dp, K * 0.5 * s.density * U * U, 1e-9 * K);
}
