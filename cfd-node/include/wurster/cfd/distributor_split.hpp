#pragma once
// The fluidization air's split among the parts of a distributor, from the plenum
// (distributor_plenum.hpp) solved every coupling step against the fv pressure above each
// part (docs/models/distributor.md). Kernel side: FvSolver + std only.

#include <cstddef>
#include <vector>

#include "wurster/cfd/distributor_plenum.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

class DistributorSplit {
 public:
  /// One part: the fv inlet it feeds (FvSetup::inlets index, an upward z inlet) and its
  /// loss seen from the plenum.
  struct Part {
    std::size_t inlet = 0;
    PlenumBranch branch;
  };
  /// total_flow: m3/s through all parts (before the inlet ramp's scale). relaxation_time
  /// (s, >= 0): the flows follow the plenum's solution as
  ///   Q_k <- Q_k + min(1, dt / relaxation_time) (Q_k* - Q_k)
  /// (0: take the solution whole every step). The start is the flows the inlets have.
  DistributorSplit(std::vector<Part> parts, double total_flow, double relaxation_time);

  /// Before FvSolver::advance(dt): the mean pressure above each part, the plenum's split for
  /// it, relaxed, set on the inlets.
  void update(FvSolver& solver, double dt);
  /// Puts flows (m3/s per part, e.g. from a checkpoint) on the inlets.
  void set_flows(FvSolver& solver, const std::vector<double>& flows);

  /// Mean gas pressure above part k, referred to z = 0 (p - rho g.x over the cells on its
  /// inlet faces), Pa, in the solver's current field.
  [[nodiscard]] double pressure_above(const FvSolver& solver, std::size_t k) const;

  [[nodiscard]] const std::vector<Part>& parts() const { return parts_; }
  [[nodiscard]] const std::vector<double>& flows() const {
    return flows_;
  }  ///< m3/s, on the inlets
  [[nodiscard]] const std::vector<double>& target() const {
    return target_;
  }  ///< last plenum solution
  [[nodiscard]] const std::vector<double>& p_above() const {
    return p_above_;
  }  ///< Pa, last sample
  [[nodiscard]] double plenum_pressure() const { return plenum_pressure_; }
  [[nodiscard]] double total_flow() const { return total_; }
  [[nodiscard]] long updates() const { return updates_; }
  /// Time mean of each part's share of the flow over the updates since reset_means().
  [[nodiscard]] std::vector<double> mean_fraction() const;
  void reset_means();

 private:
  std::vector<Part> parts_;
  double total_ = 0.0;
  double relaxation_time_ = 0.0;
  std::vector<double> flows_, target_, p_above_;
  double plenum_pressure_ = 0.0;
  long updates_ = 0;
  std::vector<double> fraction_sum_;
  double time_sum_ = 0.0;
};

}  // namespace wurster::cfd
