#pragma once
// dem-node's protocol side: builds the DEM backend of dem.backend (dem_backend.hpp: our
// DemSolver or LIGGGHTS) from the run config and serves DemAdvance requests with
// ParticleState replies.

#include <cstdint>
#include <memory>
#include <string>

#include "wurster/dem/dem_backend.hpp"
#include "wurster/dem/dem_solver.hpp"
#include "wurster/dem/insertion.hpp"
#include "wurster/dem/parallel/slab_halo.hpp"
#include "wurster/geometry/surface.hpp"
#include "wurster/node/node_runtime.hpp"

namespace wurster::dem {

/// Solver settings from a validated run config (ConfigError for a bad model combination).
[[nodiscard]] DemSettings make_settings(const config::Config& cfg);

/// The DEM step of a run config that passed check_time_step.
struct TimeStep {
  double dt = 0.0;      ///< run.coupling_dt / dem.substeps, s
  std::string warning;  ///< the numbers when the step is marginal (DemSolver::check_time_step); ""
                        ///< when fine
};

/// Checks run.coupling_dt / dem.substeps against the Rayleigh and Hertz times of the
/// solver's particles and walls (DemSolver::check_time_step): throws ConfigError naming
/// dem.substeps, its value, the limits and the smallest substep count that meets them when
/// refused. The one implementation of this check: dem-node (coupled and standalone) and
/// `wurster check` / `wurster run` (before anything starts) all call it.
[[nodiscard]] TimeStep check_time_step(const DemSolver& solver, const config::Config& cfg);

/// The same for a run config alone: builds its solver (make_solver: walls and particles,
/// as the run does) and checks it.
[[nodiscard]] TimeStep check_time_step(const config::Config& cfg);

/// The vessel of geometry.* (build_vessel), or nullptr for geometry.vessel = none;
/// ConfigError for impossible dimensions or a bad STL.
[[nodiscard]] std::shared_ptr<const geometry::Vessel> make_vessel(const config::Config& cfg);

/// Gives every surface of the vessel to the solver as a wall (particle-wall pair).
void add_vessel_walls(DemSolver& solver, const std::shared_ptr<const geometry::Vessel>& vessel);

/// True when a sphere of `radius` at x is inside the vessel and touches none of its walls.
[[nodiscard]] bool clear_of_walls(const geometry::Vessel& vessel, const Eigen::Vector3d& x,
                                  double radius);

/// dem.insertion.size.* as a distribution (ConfigError for a bad one).
[[nodiscard]] SizeDistribution size_distribution(const config::Config& cfg);

/// dem.insertion.fill.region: the box, or the vessel between z_min and z_max.
[[nodiscard]] FillRegion fill_region(const config::Config& cfg,
                                     const std::shared_ptr<const geometry::Vessel>& vessel);

/// Builds the solver, its walls (dem.floor, dem.box, or the geometry.vessel) and its
/// initial particles (dem.insertion.model lattice, fill or bed_file) from a validated run
/// config. ConfigError when the insertion cannot be done (the message says why).
[[nodiscard]] std::unique_ptr<DemSolver> make_solver(const config::Config& cfg);

/// Fills a ParticleState message from the backend (an undivided DEM: every particle); without
/// properties, id, diameter and density are left empty and properties_unchanged is set.
/// With `channel`, position and velocity go into its place() room for the next message
/// (left out of `out`).
void fill_state(const DemBackend& dem, v1::ParticleState& out, bool with_properties = true,
                transport::NodeChannel* channel = nullptr);

/// The ids of the solver's own particles (all but a rank's ghosts), in storage order.
[[nodiscard]] std::vector<std::uint64_t> owned_ids(const DemSolver& solver);

/// NodeLogic of the dem-node. With a communicator of several ranks (dem-node under mpirun,
/// docs/parallel-dem.md) this process is one rank of a decomposed DEM: it says so in its
/// Hello, and its Ready and replies hold the particles it owns.
class DemNode final : public node::NodeLogic {
 public:
  explicit DemNode(parallel::Communicator* comm = nullptr) : comm_(comm) {}
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_DEM; }
  [[nodiscard]] std::uint32_t rank() const override {
    return comm_ != nullptr ? static_cast<std::uint32_t>(comm_->rank()) : 0;
  }
  [[nodiscard]] std::uint32_t rank_count() const override {
    return comm_ != nullptr ? static_cast<std::uint32_t>(comm_->size()) : 1;
  }
  [[nodiscard]] std::vector<std::string> capabilities() const override;
  v1::Ready init(const config::Config& cfg) override;
  v1::Envelope handle(const v1::Envelope& request) override;
  /// The backend's state in the checkpoint folder (native: dem.state, dem_checkpoint.cpp).
  std::vector<std::string> checkpoint(const std::string& dir) override;
  v1::Ready restore(const std::string& dir) override;
  /// One line for the log at exit: neighbour-list builds and advance calls (coupling
  /// steps) served, e.g. to compare skin models (dem.neighbor.skin_model) in a coupled run.
  [[nodiscard]] std::string summary() const;

 private:
  /// The state to send: without id, diameter and density when they equal those of the
  /// last state sent (protocol version 2), unless always_full (Ready).
  /// placing: a step's reply, whose arrays go into reply_channel's room when there is one.
  void fill_sent_state(v1::ParticleState& out, bool always_full, bool placing = false);

  [[nodiscard]] bool ranked() const { return comm_ != nullptr && comm_->size() > 1; }

  parallel::Communicator* comm_ = nullptr;    // not owned; null or one rank: undivided
  std::unique_ptr<parallel::SlabHalo> halo_;  // several ranks: the decomposition
  std::unique_ptr<DemBackend> dem_;
  DemSolver* native_ = nullptr;  // dem_'s solver when dem.backend is native (ranks need it)
  std::uint64_t advances_ = 0;   // dem_advance requests served
  double dt_ = 0.0;
  // id, diameter and density of the last state sent to the coupler.
  std::vector<std::uint64_t> sent_ids_;
  std::vector<double> sent_diameter_, sent_density_;
};

}  // namespace wurster::dem
