#pragma once
// The plenum under a distributor with several parts in parallel (docs/models/distributor.md),
// std only.
//
// All parts draw from one plenum at pressure p_pl. Through part k the gas loses
//   dp_k(Q_k) = [K_k + K_screen(U_k)] 1/2 rho U_k |U_k|,   U_k = Q_k / A_k,
// with A_k the part's true (approach) area, K_k its fixed loss coefficient per approach
// velocity (orifice plate, perforated plate, or 0 for an open base) and K_screen the wire
// mesh over it, if it is counted here (porous_screen.hpp). Given the pressure above each
// part, p_k (the gas pressure referred to the plenum's level), and the total flow, the
// split solves
//   p_pl - dp_k(Q_k) = p_k  for every k,   sum_k Q_k = Q_total.
// dp_k is odd and strictly increasing in Q_k, so Q_k(p_pl) = dp_k^-1(p_pl - p_k) is too and
// the sum has exactly one root in p_pl: found by bracketing and bisection (no derivative,
// robust for the screen's piecewise-linear beta(Re)); a part with p_k > p_pl takes a
// negative flow (back into the plenum).

#include <vector>

#include "wurster/cfd/porous_screen.hpp"

namespace wurster::cfd {

/// One part of the distributor seen from the plenum.
struct PlenumBranch {
  double area = 0.0;              ///< m2, approach area (U = Q / area)
  double loss_coefficient = 0.0;  ///< K of the plate/orifices per approach velocity (>= 0)
  bool screen = false;            ///< a wire-mesh screen over this part counts in its loss
  ScreenModel screen_model = ScreenModel::kBlevins;
  double screen_open_area = 0.36;    ///< open-area fraction of the screen
  double screen_aperture = 0.25e-3;  ///< m, aperture (the screen's Re length)
};

/// Pressure lost through branch b at flow q (m3/s), Pa, with the sign of q.
[[nodiscard]] double branch_pressure_loss(const PlenumBranch& b, double q, double rho, double mu);
/// Flow through branch b (m3/s) that loses dp (Pa): the inverse of branch_pressure_loss.
[[nodiscard]] double branch_flow(const PlenumBranch& b, double dp, double rho, double mu);

struct PlenumSolution {
  std::vector<double> flow;      ///< m3/s per branch, summing to the total
  double plenum_pressure = 0.0;  ///< Pa, on the scale of the p_above given
  int iterations = 0;            ///< bisection steps of the outer solve
};

/// The split of q_total (m3/s) among the branches for the pressures p_above (Pa) above
/// them. Throws std::invalid_argument for sizes that differ, no branch, an area <= 0 or a
/// branch with no loss at all (infinite flow).
[[nodiscard]] PlenumSolution solve_plenum(const std::vector<PlenumBranch>& branches,
                                          const std::vector<double>& p_above, double q_total,
                                          double rho, double mu);

}  // namespace wurster::cfd
