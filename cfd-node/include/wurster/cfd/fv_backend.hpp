#pragma once
// The "fv" backend: adapts wurster.v1 messages to the finite-volume kernel (fv_solver.hpp),
// which knows nothing of protobuf. Config block cfd.fv.* (libs/runconfig/src/cfd_schema.cpp).

#include <chrono>
#include <memory>
#include <string>

#include "wurster/cfd/backend.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

/// Builds the solver setup from a run config (grid.*, gas.*, gravity, cfd.fv.*).
[[nodiscard]] FvSetup fv_setup_from_config(const config::Config& cfg);

/// Finite-volume gas on the coupling grid; temperature and vapour fraction transported
/// from cfd.fv.temperature / cfd.fv.vapour_fraction with the CfdAdvance heat and vapour
/// sources (cfd.fv.transport_scalars).
class FvBackend final : public Backend {
 public:
  v1::GasFields init(const config::Config& cfg) override;
  v1::GasFields advance(const v1::CfdAdvance& request) override;
  [[nodiscard]] std::string summary() const override;
  void save_state(const std::string& file) const override;
  v1::GasFields load_state(const std::string& file) override;

 private:
  v1::GasFields fields() const;

  std::unique_ptr<FvSolver> solver_;
  v1::GridDescriptor grid_;
  double tube_radius_ = 0.0;
  double tube_z0_ = 0.0;
  double tube_z1_ = 0.0;
  bool first_advance_ = true;
  bool exchange_on_ = false;
  double initial_heat_ = 0.0, initial_vapour_ = 0.0;  // contents the balance starts from  // the last request carried implicit exchange coefficients
  long substeps_ = 0;
  long cg_iterations_ = 0;
  int max_cg_iterations_ = 0;
  double max_mass_residual_ = 0.0;
  double solve_seconds_ = 0.0;
};

}  // namespace wurster::cfd
