#pragma once
// The "fv" backend: adapts wurster.v1 messages to the finite-volume kernel (fv_solver.hpp),
// which knows nothing of protobuf. Config block cfd.fv.* (libs/runconfig/src/cfd_schema.cpp).

#include <chrono>
#include <memory>
#include <string>

#include "wurster/cfd/backend.hpp"
#include "wurster/cfd/distributor_split.hpp"
#include "wurster/cfd/fv_solver.hpp"
#include "wurster/geometry/vessel.hpp"

namespace wurster::cfd {

/// The distributor of a Wurster vessel as fv inlets (cfd.fv.distributor.*).
struct DistributorInlets {
  std::vector<InletPatch> inlets;  ///< nozzle, central base, orifice ring (those with flow)
  double nozzle_radius = 0.0;      ///< m, radius that selects the nozzle's bottom faces
  double ring_area = 0.0;          ///< m2, true area of the orifice ring (sloped for a bowl)
  double ring_flow = 0.0;          ///< m3/s through the ring
  double base_flow = 0.0;          ///< m3/s through the central base
  double screen_radius = 0.0;      ///< m, the screen covers the distributor inside this radius
  double base_area = 0.0;          ///< m2, true area of the open central base (D_i .. D_b)
  int base_inlet = -1;             ///< index in `inlets` of the central base (-1: none)
  int ring_inlet = -1;             ///< index in `inlets` of the orifice ring (-1: none)
};
/// Inlets of the vessel's distributor for the grid of `cfg` (grid.*, cfd.fv.distributor.*).
[[nodiscard]] DistributorInlets distributor_inlets(const config::Config& cfg,
                                                   const geometry::VesselParams& vp);

/// The computed split of cfd.fv.distributor (split: computed): the central base and the
/// orifice ring as plenum branches on the inlets of `d` (fv_distributor.cpp,
/// docs/models/distributor.md); null for split: imposed.
[[nodiscard]] std::unique_ptr<DistributorSplit> distributor_split_from_config(
    const config::Config& cfg, const DistributorInlets& d);

/// Builds the solver setup from a run config (grid.*, gas.*, gravity, cfd.fv.*); with
/// `slabs`, of this rank's slab (FvSetup::slabs, hypre's pressure solve for its window).
[[nodiscard]] FvSetup fv_setup_from_config(const config::Config& cfg,
                                           std::shared_ptr<SlabComm> slabs = nullptr);

/// Finite-volume gas on the coupling grid; temperature and vapour fraction transported
/// from cfd.fv.temperature / cfd.fv.vapour_fraction with the CfdAdvance heat and vapour
/// sources (cfd.fv.transport_scalars).
class FvBackend final : public Backend {
 public:
  v1::GasFields init(const config::Config& cfg) override;
  v1::GasFields advance(const v1::CfdAdvance& request) override;
  [[nodiscard]] std::vector<Diagnostic> diagnostics() const override;
  [[nodiscard]] std::vector<std::pair<std::string, double>> phase_seconds() const override;
  void save_state(const std::string& file) const override;
  v1::GasFields load_state(const std::string& file) override;
  /// The kernel (after init()): its phase timings and statistics for benches.
  [[nodiscard]] const FvSolver& solver() const { return *solver_; }
  /// Before init(): this rank holds one slab of the grid (docs/parallel-cfd.md, stage 2):
  /// every per-cell array of GasFields and CfdAdvance is of the planes slabs->window(), and
  /// every rank must call init, advance, diagnostics and summary alike (collective). The
  /// computed distributor split, the grid screen and the sub-grid jet are refused there.
  void divide_into_slabs(std::shared_ptr<SlabComm> slabs) { slabs_ = std::move(slabs); }

 private:
  v1::GasFields fields() const;
  /// fields() and the solid cells (GasFields.solid_cell): what Ready carries.
  v1::GasFields ready_fields() const;
  std::string split_summary() const;
  std::string screen_summary() const;
  std::string tube_flow_summary() const;

  std::unique_ptr<FvSolver> solver_;
  std::shared_ptr<SlabComm> slabs_;  // null: the whole grid
  v1::GridDescriptor grid_;
  double tube_radius_ = 0.0;
  double tube_z0_ = 0.0;
  double tube_z1_ = 0.0;
  bool first_advance_ = true;
  bool exchange_on_ = false;
  double initial_heat_ = 0.0,
         initial_vapour_ = 0.0;  // contents the balance starts from  // the last request carried
                                 // implicit exchange coefficients
  long substeps_ = 0;
  long cg_iterations_ = 0;
  int max_cg_iterations_ = 0;
  double max_mass_residual_ = 0.0;
  double solve_seconds_ = 0.0;
  // Distributor and screen (cfd.fv.distributor.*, cfd.fv.screen.*).
  bool distributor_ = false;
  DistributorInlets dist_;
  double plate_open_area_ = 0.0;
  std::unique_ptr<DistributorSplit> split_;  // split: computed (else null)
  ScreenModel screen_model_ = ScreenModel::kBlevins;
  std::vector<std::size_t> screen_cells_;  // first open cell layer above the distributor
  double screen_alpha_ = 0.0;
  double screen_aperture_ = 0.0;
};

}  // namespace wurster::cfd
