#include "wurster/cfd/distributor_split.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace wurster::cfd {

DistributorSplit::DistributorSplit(std::vector<Part> parts, double total_flow,
                                   double relaxation_time)
    : parts_(std::move(parts)), total_(total_flow), relaxation_time_(relaxation_time) {
  if (parts_.empty()) throw std::invalid_argument("distributor split: no part");
  if (!(relaxation_time_ >= 0.0))
    throw std::invalid_argument("distributor split: relaxation time must be >= 0");
  flows_.assign(parts_.size(), total_ / static_cast<double>(parts_.size()));
  target_ = flows_;
  p_above_.assign(parts_.size(), 0.0);
  fraction_sum_.assign(parts_.size(), 0.0);
}

double DistributorSplit::pressure_above(const FvSolver& solver, std::size_t k) const {
  const std::size_t in = parts_.at(k).inlet;
  if (solver.inlet_direction(in) != 2) {
    throw std::invalid_argument("distributor split: inlet " + std::to_string(in) +
                                " is not a z inlet");
  }
  const auto& p = solver.pressure();
  const auto& g = solver.setup().gravity;
  const double rho = solver.setup().density;
  const auto& faces = solver.inlet_faces(in);
  double sum = 0.0;
  for (const auto q : faces) {
    // A z-face (i, j, k) has index i + nx (j + ny k), the same as the cell (i, j, k) above it.
    const std::size_t c = q;
    const auto x = solver.cell_centre(c);
    sum += p[c] - rho * (g[0] * x[0] + g[1] * x[1] + g[2] * x[2]);
  }
  return faces.empty() ? 0.0 : sum / static_cast<double>(faces.size());
}

void DistributorSplit::set_flows(FvSolver& solver, const std::vector<double>& flows) {
  if (flows.size() != parts_.size()) {
    throw std::invalid_argument("distributor split: " + std::to_string(flows.size()) +
                                " flows for " + std::to_string(parts_.size()) + " parts");
  }
  flows_ = flows;
  for (std::size_t k = 0; k < parts_.size(); ++k)
    solver.set_inlet_flow_rate(parts_[k].inlet, flows_[k]);
}

void DistributorSplit::update(FvSolver& solver, double dt) {
  for (std::size_t k = 0; k < parts_.size(); ++k) p_above_[k] = pressure_above(solver, k);
  // The ramp scales every inlet at t + dt: the plenum sees the flow that will enter, and the
  // inlets take it before the scale.
  const double scale = solver.setup().inlet_ramp.scale(solver.time() + dt);
  const auto& st = solver.setup();
  if (scale > 0.0 && total_ > 0.0) {
    const auto sol = solve_plenum(
        [&] {
          std::vector<PlenumBranch> b;
          for (const auto& p : parts_) b.push_back(p.branch);
          return b;
        }(),
        p_above_, scale * total_, st.density, st.viscosity);
    plenum_pressure_ = sol.plenum_pressure;
    for (std::size_t k = 0; k < parts_.size(); ++k) target_[k] = sol.flow[k] / scale;
    const double w = relaxation_time_ > 0.0 ? std::min(1.0, dt / relaxation_time_) : 1.0;
    std::vector<double> next(parts_.size());
    for (std::size_t k = 0; k < parts_.size(); ++k)
      next[k] = flows_[k] + w * (target_[k] - flows_[k]);
    set_flows(solver, next);
  }
  ++updates_;
  if (total_ > 0.0) {
    for (std::size_t k = 0; k < parts_.size(); ++k) fraction_sum_[k] += dt * flows_[k] / total_;
  }
  time_sum_ += dt;
}

std::vector<double> DistributorSplit::mean_fraction() const {
  std::vector<double> f(parts_.size(), 0.0);
  if (time_sum_ > 0.0) {
    for (std::size_t k = 0; k < f.size(); ++k) f[k] = fraction_sum_[k] / time_sum_;
  }
  return f;
}

void DistributorSplit::reset_means() {
  std::fill(fraction_sum_.begin(), fraction_sum_.end(), 0.0);
  time_sum_ = 0.0;
}

}  // namespace wurster::cfd
