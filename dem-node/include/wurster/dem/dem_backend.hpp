#pragma once
// The DEM engine behind dem-node's protocol side (docs/dem-backends.md): what DemNode needs
// of it (advance with external forces, report the particles, checkpoint), chosen by
// dem.backend. "native" is our DemSolver; "liggghts" runs LIGGGHTS 3.8 as a library
// (liggghts_backend.cpp, the only code that includes LIGGGHTS headers). Registered by name
// like the drag laws: name, doc and the config keys each honours.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/dem/dem_solver.hpp"

namespace wurster::dem {

/// One DEM engine serving dem-node.
class DemBackend {
 public:
  virtual ~DemBackend() = default;

  /// The external force of each listed particle (N), held over the next advance();
  /// force_end, if not empty, the force at its end (linear in time across the substeps).
  /// Throws std::invalid_argument naming an unknown id.
  virtual void set_external_forces(std::span<const std::uint64_t> ids,
                                   std::span<const double> force,
                                   std::span<const double> force_end) = 0;
  /// Advances `substeps` steps of `dt` each.
  virtual void advance(double dt, std::uint32_t substeps) = 0;

  /// Particle ids, diameters (m), densities (kg/m3), positions (m) and velocities (m/s),
  /// all in one order (the order of ids()).
  [[nodiscard]] virtual const std::vector<std::uint64_t>& ids() const = 0;
  [[nodiscard]] virtual const std::vector<double>& diameters() const = 0;
  [[nodiscard]] virtual const std::vector<double>& densities() const = 0;
  [[nodiscard]] virtual const std::vector<Eigen::Vector3d>& positions() const = 0;
  [[nodiscard]] virtual const std::vector<Eigen::Vector3d>& velocities() const = 0;
  [[nodiscard]] std::size_t size() const { return ids().size(); }

  /// Cumulative wall seconds of advance() by phase (DemSolver::phase_seconds).
  [[nodiscard]] virtual std::vector<std::pair<std::string, double>> phase_seconds() const = 0;
  /// Writes the state into the checkpoint folder `dir`; returns the files written.
  virtual std::vector<std::string> checkpoint(const std::filesystem::path& dir) = 0;
  /// Restores the state checkpoint() wrote into `dir` (node::CheckpointError when bad).
  virtual void restore(const std::filesystem::path& dir) = 0;
  /// Called once before the first advance() of a run: marks where summary() counts from.
  virtual void start_counting() {}
  /// One line for dem-node's log at exit (after `advances` advance() calls).
  [[nodiscard]] virtual std::string summary(std::uint64_t advances) const = 0;
};

/// The native engine: our DemSolver (dem_solver.hpp).
class NativeBackend final : public DemBackend {
 public:
  explicit NativeBackend(std::unique_ptr<DemSolver> solver) : solver_(std::move(solver)) {}
  void set_external_forces(std::span<const std::uint64_t> ids, std::span<const double> force,
                           std::span<const double> force_end) override {
    solver_->set_external_forces(ids, force, force_end);
  }
  void advance(double dt, std::uint32_t substeps) override { solver_->advance(dt, substeps); }
  [[nodiscard]] const std::vector<std::uint64_t>& ids() const override { return solver_->ids(); }
  [[nodiscard]] const std::vector<double>& diameters() const override {
    return solver_->diameters();
  }
  [[nodiscard]] const std::vector<double>& densities() const override {
    return solver_->densities();
  }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& positions() const override {
    return solver_->positions();
  }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& velocities() const override {
    return solver_->velocities();
  }
  [[nodiscard]] std::vector<std::pair<std::string, double>> phase_seconds() const override {
    return solver_->phase_seconds();
  }
  /// dem.state (dem_checkpoint.hpp).
  std::vector<std::string> checkpoint(const std::filesystem::path& dir) override;
  void restore(const std::filesystem::path& dir) override;
  void start_counting() override { builds_at_0_ = solver_->neighbour_builds(); }
  /// Neighbour-list builds per advance and listed pairs (to compare skin models).
  [[nodiscard]] std::string summary(std::uint64_t advances) const override;
  [[nodiscard]] const DemSolver& solver() const { return *solver_; }
  [[nodiscard]] DemSolver& solver() { return *solver_; }

 private:
  std::unique_ptr<DemSolver> solver_;
  std::uint64_t builds_at_0_ = 0;
};

/// A registered backend: its dem.backend name, a one-line doc, the config keys (or key
/// prefixes ending in '.') it honours, and how it is made from a validated run config
/// (ConfigError when the config asks for what it cannot do).
struct DemBackendInfo {
  std::string name;
  std::string doc;
  std::vector<std::string> keys;
  std::function<std::unique_ptr<DemBackend>(const config::Config&)> make;
};

/// Every backend, in the order of the dem.backend choice (native first: the default).
[[nodiscard]] const std::vector<DemBackendInfo>& dem_backends();

/// The backend of dem.backend, built (particles inserted, walls set) from the config.
[[nodiscard]] std::unique_ptr<DemBackend> make_backend(const config::Config& cfg);

/// The refusals of dem.backend's engine without building it (ConfigError naming the key,
/// its value and what the engine offers): what `wurster check` and `wurster run` check
/// before anything starts. Nothing to check for native.
void check_backend(const config::Config& cfg);

/// True when this build has the LIGGGHTS backend (libliggghts-dev found at build time).
[[nodiscard]] bool have_liggghts();

}  // namespace wurster::dem
