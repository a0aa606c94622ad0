#include "wurster/cfd/distributor_plenum.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wurster::cfd {

namespace {

void check_branch(const PlenumBranch& b, std::size_t k) {
  if (!(b.area > 0.0))
    throw std::invalid_argument("plenum branch " + std::to_string(k) + ": area must be > 0");
  if (!(b.loss_coefficient >= 0.0)) {
    throw std::invalid_argument("plenum branch " + std::to_string(k) +
                                ": loss coefficient must be >= 0");
  }
  if (b.loss_coefficient == 0.0 && !b.screen) {
    throw std::invalid_argument("plenum branch " + std::to_string(k) +
                                ": no loss at all (K = 0 and no screen) would take any flow");
  }
}

// Bisection to the last representable digit (the flows go to the fv inlets: no tolerance to
// tune, and 2 x ~100 steps per coupling step cost microseconds).
template <class F>
double bisect(F&& f, double lo, double hi, int* steps) {
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (f(mid) < 0.0 ? lo : hi) = mid;
    if (steps) ++*steps;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double branch_pressure_loss(const PlenumBranch& b, double q, double rho, double mu) {
  const double u = q / b.area;
  double dp = b.loss_coefficient * 0.5 * rho * u * std::abs(u);
  if (b.screen)
    dp += screen_pressure_loss(b.screen_model, u, b.screen_open_area, b.screen_aperture, rho, mu);
  return dp;
}

double branch_flow(const PlenumBranch& b, double dp, double rho, double mu) {
  if (dp == 0.0) return 0.0;
  const double target = std::abs(dp);
  // Bracket: grow q until the loss passes |dp| (the loss is at least linear in q).
  double hi = b.area;  // 1 m/s
  while (branch_pressure_loss(b, hi, rho, mu) < target) hi *= 2.0;
  const double q = bisect([&](double x) { return branch_pressure_loss(b, x, rho, mu) - target; },
                          0.0, hi, nullptr);
  return dp > 0.0 ? q : -q;
}

PlenumSolution solve_plenum(const std::vector<PlenumBranch>& branches,
                            const std::vector<double>& p_above, double q_total, double rho,
                            double mu) {
  if (branches.empty()) throw std::invalid_argument("plenum: no branch");
  if (branches.size() != p_above.size()) {
    throw std::invalid_argument("plenum: " + std::to_string(branches.size()) + " branches but " +
                                std::to_string(p_above.size()) + " pressures");
  }
  for (std::size_t k = 0; k < branches.size(); ++k) check_branch(branches[k], k);
  auto excess = [&](double p_pl) {
    double q = 0.0;
    for (std::size_t k = 0; k < branches.size(); ++k)
      q += branch_flow(branches[k], p_pl - p_above[k], rho, mu);
    return q - q_total;
  };
  // Bracket the root: the sum is increasing in p_pl; step out from the range of p_above
  // by doubling until the sign changes.
  const double p_min = *std::min_element(p_above.begin(), p_above.end());
  const double p_max = *std::max_element(p_above.begin(), p_above.end());
  double step = std::max(1.0, p_max - p_min);
  double lo = p_min, hi = p_max;
  while (excess(lo) > 0.0) {
    lo -= step;
    step *= 2.0;
  }
  step = std::max(1.0, p_max - p_min);
  while (excess(hi) < 0.0) {
    hi += step;
    step *= 2.0;
  }
  PlenumSolution s;
  s.plenum_pressure = bisect(excess, lo, hi, &s.iterations);
  s.flow.resize(branches.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < branches.size(); ++k) {
    s.flow[k] = branch_flow(branches[k], s.plenum_pressure - p_above[k], rho, mu);
    sum += s.flow[k];
  }
  // The bisection leaves a residual of the order of the last digit of p_pl times the slope;
  // the branch with the largest flow takes it, so the total is exact.
  std::size_t big = 0;
  for (std::size_t k = 1; k < s.flow.size(); ++k) {
    if (std::abs(s.flow[k]) > std::abs(s.flow[big])) big = k;
  }
  s.flow[big] += q_total - sum;
  return s;
}

}  // namespace wurster::cfd
