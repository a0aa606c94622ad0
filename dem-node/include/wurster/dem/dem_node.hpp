#pragma once
// dem-node's protocol side: builds a DemSolver from the run config and serves
// DemAdvance requests with ParticleState replies.

#include <memory>

#include "wurster/dem/dem_solver.hpp"
#include "wurster/node/node_runtime.hpp"

namespace wurster::dem {

/// Solver settings from a validated run config (ConfigError for a bad model combination).
[[nodiscard]] DemSettings make_settings(const config::Config& cfg);

/// Checks run.coupling_dt / dem.substeps against the Rayleigh and Hertz times: throws
/// ConfigError with the numbers when refused, prints a warning when marginal; returns dt.
double check_time_step(const DemSolver& solver, const config::Config& cfg);

/// Builds the solver and its initial particles from a validated run config.
[[nodiscard]] std::unique_ptr<DemSolver> make_solver(const config::Config& cfg);

/// Fills a ParticleState message from the solver.
void fill_state(const DemSolver& solver, v1::ParticleState& out);

/// NodeLogic of the dem-node.
class DemNode final : public node::NodeLogic {
 public:
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_DEM; }
  [[nodiscard]] std::vector<std::string> capabilities() const override;
  v1::Ready init(const config::Config& cfg) override;
  v1::Envelope handle(const v1::Envelope& request) override;

 private:
  std::unique_ptr<DemSolver> solver_;
  double dt_ = 0.0;
};

}  // namespace wurster::dem
