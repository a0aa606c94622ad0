// The distributor's parts from one plenum and the wire-mesh screen correlations
// (docs/models/distributor.md): the screen's K(a, Re) against the correlations' values,
// the plenum solve against the analytic two-branch case, and the computed split in the fv
// kernel answering a pressure difference above the parts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "wurster/cfd/blocking.hpp"
#include "wurster/cfd/distributor_plenum.hpp"
#include "wurster/cfd/distributor_split.hpp"
#include "wurster/cfd/fv_solver.hpp"
#include "wurster/cfd/porous_screen.hpp"

namespace wc = wurster::cfd;

namespace {

constexpr double kRho = 1.2041;   // air, 20 degC
constexpr double kMu = 1.813e-5;  // Pa s
constexpr double kA = 0.36;       // STREA-1 screen: open-area fraction
constexpr double kDs = 0.25e-3;   // and aperture, m

// The velocity at which the screen's Re = D_s U rho / (a mu) takes the value re.
double u_at(double re) { return re * kA * kMu / (kDs * kRho); }

TEST(DistributorScreen, BlevinsTablePointsAndInterpolation) {
  // Blevins (1984), round-wire screens: beta at the table's points, K = beta (1 - a^2) / a^2.
  const double re[] = {20.0, 30.0, 40.0, 60.0, 80.0, 100.0, 200.0, 400.0};
  const double beta[] = {1.30, 1.10, 0.95, 0.83, 0.75, 0.70, 0.60, 0.52};
  const double geom = (1.0 - kA * kA) / (kA * kA);
  for (int i = 0; i < 8; ++i) {
    // 1e-12: the Re recomputed from u_at(re) differs from re in the last digits only.
    EXPECT_NEAR(wc::screen_beta(re[i]), beta[i], 1e-12) << "Re " << re[i];
    EXPECT_NEAR(
        wc::screen_loss_coefficient(wc::ScreenModel::kBlevins, u_at(re[i]), kA, kDs, kRho, kMu),
        beta[i] * geom, 1e-11)
        << "Re " << re[i];
  }
  // Linear in between (midpoints, by hand: (1.30 + 1.10)/2 = 1.20, (0.95 + 0.83)/2 = 0.89,
  // (0.60 + 0.52)/2 = 0.56; a quarter from 60 to 80: 0.83 - 0.02 = 0.81), constant outside.
  EXPECT_NEAR(wc::screen_beta(25.0), 1.20, 1e-12);
  EXPECT_NEAR(wc::screen_beta(50.0), 0.89, 1e-12);
  EXPECT_NEAR(wc::screen_beta(65.0), 0.81, 1e-12);
  EXPECT_NEAR(wc::screen_beta(300.0), 0.56, 1e-12);
  EXPECT_DOUBLE_EQ(wc::screen_beta(5.0), 1.30);
  EXPECT_DOUBLE_EQ(wc::screen_beta(1e4), 0.52);
  // The open area enters as (1 - a^2) / a^2: a = 0.2 at Re 100 gives 0.70 x 24.
  const double u = 100.0 * 0.2 * kMu / (kDs * kRho);
  EXPECT_NEAR(wc::screen_loss_coefficient(wc::ScreenModel::kBlevins, u, 0.2, kDs, kRho, kMu),
              0.70 * 24.0, 1e-10);
  // dp = K 1/2 rho U |U| and the resistance dp / U.
  const double U = u_at(150.0);
  const double K = 0.65 * geom;
  EXPECT_NEAR(wc::screen_pressure_loss(wc::ScreenModel::kBlevins, U, kA, kDs, kRho, kMu),
              K * 0.5 * kRho * U * U, 1e-12 * K * kRho * U * U);
  EXPECT_NEAR(wc::screen_pressure_loss(wc::ScreenModel::kBlevins, -U, kA, kDs, kRho, kMu),
              -K * 0.5 * kRho * U * U, 1e-12 * K * kRho * U * U);
  EXPECT_NEAR(wc::screen_resistance(wc::ScreenModel::kBlevins, U, kA, kDs, kRho, kMu),
              K * 0.5 * kRho * U, 1e-12 * K * kRho * U);
  EXPECT_EQ(wc::screen_resistance(wc::ScreenModel::kBlevins, 0.0, kA, kDs, kRho, kMu), 0.0);
  EXPECT_THROW(
      (void)wc::screen_loss_coefficient(wc::ScreenModel::kBlevins, 1.0, 0.0, kDs, kRho, kMu),
      std::invalid_argument);
}

TEST(DistributorScreen, PerryFormWithTheReferenceDischargeCoefficient) {
  // K = (1 - a^2) / (C^2 a^2), C = 0.1 sqrt(Re): C = 1 at Re = 100, 0.5 at 25, 2 at 400.
  const double geom = (1.0 - kA * kA) / (kA * kA);
  EXPECT_NEAR(wc::screen_perry_discharge(100.0), 1.0, 1e-15);
  EXPECT_NEAR(wc::screen_perry_discharge(25.0), 0.5, 1e-15);
  EXPECT_NEAR(wc::screen_loss_coefficient(wc::ScreenModel::kPerry, u_at(100.0), kA, kDs, kRho, kMu),
              geom, 1e-11);
  EXPECT_NEAR(wc::screen_loss_coefficient(wc::ScreenModel::kPerry, u_at(25.0), kA, kDs, kRho, kMu),
              4.0 * geom, 1e-11);
  EXPECT_NEAR(wc::screen_loss_coefficient(wc::ScreenModel::kPerry, u_at(400.0), kA, kDs, kRho, kMu),
              geom / 4.0, 1e-11);
  // K ~ 1/Re makes dp linear in U: dp = 50 a mu (1 - a^2) U / (a^2 D_s), finite at U = 0.
  for (const double U : {0.0, 0.3, 2.0, 7.0}) {
    const double want = 50.0 * kA * kMu * geom * U / kDs;
    EXPECT_NEAR(wc::screen_pressure_loss(wc::ScreenModel::kPerry, U, kA, kDs, kRho, kMu), want,
                1e-12 * (1.0 + want));
  }
  EXPECT_NEAR(wc::screen_resistance(wc::ScreenModel::kPerry, 0.0, kA, kDs, kRho, kMu),
              50.0 * kA * kMu * geom / kDs, 1e-12);
  // By name, and a clear refusal of an unknown one.
  EXPECT_EQ(wc::screen_model("blevins"), wc::ScreenModel::kBlevins);
  EXPECT_EQ(wc::screen_model("perry"), wc::ScreenModel::kPerry);
  EXPECT_THROW((void)wc::screen_model("idelchik"), std::invalid_argument);
}

TEST(DistributorPlates, PerforatedAndOrificeLossCoefficients) {
  // Blevins' thick plate at a = 0.04: [0.5 x 0.96 + 0.9984] / 0.0016 = 924.0; the orifice
  // form 1 / (C_d^2 a^2) at C_d = 0.6: 1 / (0.36 x 0.0016) = 1736.1.
  EXPECT_NEAR(wc::perforated_plate_loss_coefficient(0.04), 924.0, 1e-9);
  EXPECT_NEAR(wc::orifice_plate_loss_coefficient(0.04, 0.6), 1.0 / (0.36 * 0.0016), 1e-9);
  EXPECT_THROW((void)wc::orifice_plate_loss_coefficient(0.04, 0.0), std::invalid_argument);
  EXPECT_THROW((void)wc::orifice_plate_loss_coefficient(1.5, 0.6), std::invalid_argument);
}

// Two branches with constant K: Q_k = c_k sqrt(p_pl - p_k), c_k = A_k sqrt(2 / (rho K_k)).
// With x = p_pl - p_1, D = p_2 - p_1 >= 0 and s = sqrt(x): c1 s + c2 sqrt(s^2 - D) = Q, i.e.
// (c2^2 - c1^2) s^2 + 2 Q c1 s - (Q^2 + D c2^2) = 0.
TEST(DistributorPlenum, AnalyticTwoBranchSplit) {
  wc::PlenumBranch b1, b2;
  b1.area = 2.0e-3;
  b1.loss_coefficient = 5.0;
  b2.area = 9.2e-3;
  b2.loss_coefficient = 924.0;
  const double c1 = b1.area * std::sqrt(2.0 / (kRho * b1.loss_coefficient));
  const double c2 = b2.area * std::sqrt(2.0 / (kRho * b2.loss_coefficient));
  const double Q = 0.02;
  for (const double D : {0.0, 10.0, 60.0}) {
    const double p1 = 100.0, p2 = p1 + D;
    const double a = c2 * c2 - c1 * c1, b = 2.0 * Q * c1, c = -(Q * Q + D * c2 * c2);
    const double s = (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
    const double q1 = c1 * s;
    const auto sol = wc::solve_plenum({b1, b2}, {p1, p2}, Q, kRho, kMu);
    std::printf(
        "plenum, dp above ring - base %.0f Pa: base %.6f (analytic %.6f) of the flow, p_pl %.4f "
        "Pa\n",
        D, sol.flow[0] / Q, q1 / Q, sol.plenum_pressure);
    // 1e-10 relative: the bisection runs to the last digit of p_pl; the rest is rounding.
    EXPECT_NEAR(sol.flow[0], q1, 1e-10 * Q);
    EXPECT_NEAR(sol.flow[0] + sol.flow[1], Q, 1e-15 * Q);
    EXPECT_NEAR(sol.plenum_pressure, p1 + s * s, 1e-9 * (p1 + s * s));
    // Equal pressures: Q1 / Q2 = (A1 / A2) sqrt(K2 / K1).
    if (D == 0.0) {
      EXPECT_NEAR(sol.flow[0] / sol.flow[1], b1.area / b2.area * std::sqrt(924.0 / 5.0), 1e-9);
    }
  }
  // A higher pressure above a part than the plenum can beat: flow back through it; the
  // relation p_pl - dp_k(Q_k) = p_k still holds for each part.
  const auto back = wc::solve_plenum({b1, b2}, {0.0, 500.0}, 0.002, kRho, kMu);
  EXPECT_LT(back.flow[1], 0.0);
  EXPECT_NEAR(back.flow[0] + back.flow[1], 0.002, 1e-15);
  EXPECT_NEAR(back.plenum_pressure - wc::branch_pressure_loss(b1, back.flow[0], kRho, kMu), 0.0,
              1e-9);
  EXPECT_NEAR(back.plenum_pressure - wc::branch_pressure_loss(b2, back.flow[1], kRho, kMu), 500.0,
              1e-9);
}

TEST(DistributorPlenum, ScreenedBranchesAndTheStrea1EmptyVessel) {
  // The STREA-1 parts with the screen over both (Blevins K(Re), a = 0.36, 0.25 mm): base
  // 2,011 mm2 open, ring 9,219 mm2 (the bowl's sloped area) with K = 924; 73.3 m3/h.
  wc::PlenumBranch base, ring;
  base.area = std::numbers::pi * (0.026 * 0.026 - 0.006 * 0.006);
  base.screen = true;
  ring.area = 9.21898e-3;
  ring.loss_coefficient = wc::perforated_plate_loss_coefficient(0.04);
  ring.screen = true;
  const double Q = 73.3 / 3600.0;
  for (const auto model : {wc::ScreenModel::kBlevins, wc::ScreenModel::kPerry}) {
    base.screen_model = ring.screen_model = model;
    // The inverse loss: branch_flow(branch_pressure_loss(q)) = q.
    for (const double q : {1e-4, 3e-3, 0.02}) {
      EXPECT_NEAR(wc::branch_flow(base, wc::branch_pressure_loss(base, q, kRho, kMu), kRho, kMu), q,
                  1e-13);
    }
    for (const double dp : {0.0, 20.0}) {
      const auto sol = wc::solve_plenum({base, ring}, {0.0, dp}, Q, kRho, kMu);
      // Each part: p_pl - dp_k(Q_k) = p_k (1e-9 Pa of ~100 Pa: bisection to the last digit).
      EXPECT_NEAR(sol.plenum_pressure - wc::branch_pressure_loss(base, sol.flow[0], kRho, kMu), 0.0,
                  1e-9);
      EXPECT_NEAR(sol.plenum_pressure - wc::branch_pressure_loss(ring, sol.flow[1], kRho, kMu), dp,
                  1e-9);
      std::printf(
          "STREA-1 plenum, screen %s, p(ring) - p(base) = %.0f Pa: central fraction %.4f, plenum "
          "%.2f Pa\n",
          model == wc::ScreenModel::kBlevins ? "blevins" : "perry", dp, sol.flow[0] / Q,
          sol.plenum_pressure);
    }
  }
  // No loss at all on a branch: refused (it would take any flow).
  wc::PlenumBranch open;
  open.area = 1e-3;
  EXPECT_THROW((void)wc::solve_plenum({open, ring}, {0.0, 0.0}, Q, kRho, kMu),
               std::invalid_argument);
  EXPECT_THROW((void)wc::solve_plenum({base, ring}, {0.0}, Q, kRho, kMu), std::invalid_argument);
}

// The split in the fv kernel: a vertical box split by a full-height tube wall into a core
// (r < 30 mm) and an annulus (30..60 mm, cells outside solid), each fed from the bottom by
// its own inlet, both from one plenum (constant K). A Darcy resistance beta over part of the
// annulus's height raises the pressure above the annulus by beta U_2 L (plug flow): the
// computed split must move air to the core as the plenum relation with that pressure
// difference says.
struct Column {
  std::unique_ptr<wc::FvSolver> solver;
  std::unique_ptr<wc::DistributorSplit> split;
  std::vector<double> beta;
  double L = 0.0;  // m, height of the resistance
};

Column column(double beta_value) {
  wc::FvSetup s;
  s.cells = {12, 12, 16};
  s.lower = {-0.06, -0.06, 0.0};
  s.upper = {0.06, 0.06, 0.16};
  s.sides = {wc::SideType::kWall, wc::SideType::kWall, wc::SideType::kWall,
             wc::SideType::kWall, wc::SideType::kWall, wc::SideType::kOutlet};
  s.gravity = {0.0, 0.0, -9.81};
  s.transport_scalars = false;
  s.blocking =
      std::make_shared<wc::CylinderBlocking>(0.06, std::vector<wc::TubeShell>{{0.03, -1.0, 1.0}});
  wc::InletPatch core, annulus;
  core.outer_radius = 0.03;
  annulus.inner_radius = 0.03;
  core.flow_rate = annulus.flow_rate = 5e-3;
  s.inlets = {core, annulus};
  Column c;
  c.solver = std::make_unique<wc::FvSolver>(s);
  wc::PlenumBranch b1, b2;
  b1.area = c.solver->inlet_area(0);
  b1.loss_coefficient = 20.0;
  b2.area = c.solver->inlet_area(1);
  b2.loss_coefficient = 60.0;
  // relaxation 0.02 s at dt 2 ms: weight 0.1 per step.
  c.split = std::make_unique<wc::DistributorSplit>(
      std::vector<wc::DistributorSplit::Part>{{0, b1}, {1, b2}}, 0.01, 0.02);
  c.split->set_flows(*c.solver, {5e-3, 5e-3});
  c.beta.assign(c.solver->cell_count(), 0.0);
  const double h = c.solver->spacing(2);
  int layers = 0;
  for (int k = 4; k < 12; ++k, ++layers) {
    for (int j = 0; j < 12; ++j) {
      for (int i = 0; i < 12; ++i) {
        const std::size_t cell = c.solver->cell(i, j, k);
        const auto x = c.solver->cell_centre(cell);
        if (std::hypot(x[0], x[1]) > 0.03) c.beta[cell] = beta_value;
      }
    }
  }
  c.L = layers * h;
  return c;
}

TEST(DistributorSplitFv, ComputedSplitAnswersThePressureAbove) {
  std::vector<double> fraction;
  for (const double beta : {0.0, 300.0}) {
    Column c = column(beta);
    for (int n = 0; n < 400; ++n) {
      c.split->update(*c.solver, 2e-3);
      c.solver->advance(2e-3, {.drag_implicit = c.beta});
    }
    const auto& q = c.split->flows();
    const auto& b = c.split->parts();
    const double Q = q[0] + q[1];
    EXPECT_NEAR(Q, 0.01, 1e-15);                   // the total is kept exactly
    EXPECT_NEAR(c.solver->inflow(), 0.01, 1e-15);  // and it is what enters the grid
    const double dp_above = c.split->p_above()[1] - c.split->p_above()[0];
    // Converged: the inlets carry the plenum's solution for the pressures they see now
    // (relaxed 0.1 per step for 400 steps; the relative change per step is below 1e-6).
    EXPECT_NEAR(q[0], c.split->target()[0], 1e-6 * Q);
    // The pressure difference above the parts is the resistance's, beta U_2 L (plug flow
    // through the annulus); 2 % + 0.05 Pa: the grid's own pressure differences (wall
    // friction, the inlet jets' development), -0.016 Pa measured at beta = 0 and 0.6 % of
    // beta U_2 L at beta = 60 (issue-15 session).
    const double U2 = q[1] / b[1].branch.area;
    std::printf(
        "fv column, beta %.0f: core fraction %.4f, p(annulus) - p(core) = %.3f Pa (beta U2 L = "
        "%.3f Pa)\n",
        beta, q[0] / Q, dp_above, beta * U2 * c.L);
    EXPECT_NEAR(dp_above, beta * U2 * c.L, 0.02 * beta * U2 * c.L + 0.05);
    // Against the analytic plenum with that difference (the analytic test's closed form).
    const double c1 = b[0].branch.area * std::sqrt(2.0 / (kRho * b[0].branch.loss_coefficient));
    const double c2 = b[1].branch.area * std::sqrt(2.0 / (kRho * b[1].branch.loss_coefficient));
    const double D = dp_above;
    const double aa = c2 * c2 - c1 * c1, bb = 2.0 * Q * c1, cc = -(Q * Q + D * c2 * c2);
    const double s = (-bb + std::sqrt(bb * bb - 4.0 * aa * cc)) / (2.0 * aa);
    EXPECT_NEAR(q[0], c1 * s, 1e-5 * Q);  // same difference: the relaxation's residual only
    fraction.push_back(q[0] / Q);
  }
  // More resistance above the annulus: more air through the core, by the plenum's amount.
  EXPECT_GT(fraction[1], fraction[0] + 0.05);
}

}  // namespace
