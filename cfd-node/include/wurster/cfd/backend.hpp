#pragma once
// Gas-solver backends, chosen by name (cfd.backend). A backend owns the gas on the
// coupling grid: it takes the particle-side fields of CfdAdvance and returns GasFields.
//
// What a new backend must implement (docs/architecture.md, "Adding a gas backend"):
//   * init(cfg): build from the run config, return the initial GasFields on the coupling
//     grid given by grid.lower/upper/cells (cell-centred, x fastest).
//   * advance(request): advance request.dt with the gas fraction and the implicit/explicit
//     drag terms (and heat/vapour sources if present) and return the new GasFields.
//   * its create_backend and its entry in visit_backends() (backend_table.hpp): name, doc,
//     parameter block and what it supports; register_builtin_backends() and the cfd.backend
//     choices of the schema both come from there.

#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "wurster/cfd/backend_table.hpp"
#include "wurster/config/schema.hpp"
#include "wurster/v1/wurster.pb.h"

namespace wurster::cfd {

/// One section of a backend's diagnostics, tagged so that a caller selects what it reports
/// by topic, never by the wording of the text.
struct Diagnostic {
  enum class Topic {
    kSolver,            ///< time, substeps, cells, solver cost, inflow, continuity residual
    kScalars,           ///< heat and vapour contents, sources, outflow
    kPressureDrop,      ///< pressure drop bottom-to-outlet
    kDistributor,       ///< the distributor's flows and inlet faces (and an imposed split's loss)
    kDistributorSplit,  ///< a computed distributor split (its first line carries the gas time)
    kScreen,            ///< the screen layer's loss
    kTubeFlow,          ///< the flow up the tube and the annulus at mid-tube height
    kJet,               ///< the sub-grid nozzle jet
  };
  Topic topic;
  std::string text;  ///< one or more lines, each ending in '\n'
};

/// One gas solver.
class Backend {
 public:
  virtual ~Backend() = default;
  /// Builds the state; returns the initial fields.
  virtual v1::GasFields init(const config::Config& cfg) = 0;
  /// Advances one coupling step.
  virtual v1::GasFields advance(const v1::CfdAdvance& request) = 0;
  /// Diagnostics of the current state (flow split, pressure drop, solver cost), by topic;
  /// empty when the backend has none.
  [[nodiscard]] virtual std::vector<Diagnostic> diagnostics() const { return {}; }
  /// The texts of diagnostics() of the topics given (all when `topics` is empty), in order.
  [[nodiscard]] std::string summary(std::initializer_list<Diagnostic::Topic> topics = {}) const;
  /// Wall seconds spent since init() per phase of the solver (name, s), e.g. "pressure";
  /// empty when the backend does not time its phases.
  [[nodiscard]] virtual std::vector<std::pair<std::string, double>> phase_seconds() const {
    return {};
  }
  /// Writes the whole state to `file` atomically, for a checkpoint (fv_checkpoint.cpp).
  /// Default: std::logic_error (the backend cannot checkpoint).
  virtual void save_state(const std::string& file) const;
  /// Replaces the state (after init() from the same config) by the one save_state wrote;
  /// returns the fields of the restored state.
  virtual v1::GasFields load_state(const std::string& file);
};

/// Name-to-factory registry of backends, filled by register_builtin_backends().
class BackendRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Backend>()>;
  /// Entry for one backend.
  struct Entry {
    BackendInfo info;  ///< name, doc, parameter block, what it supports
    Factory factory;   ///< builds an instance
  };
  /// Adds a backend; an empty name, no factory or a duplicate name is a bug
  /// (std::logic_error).
  void add(Entry entry);
  /// Builds a backend; an unknown name throws std::invalid_argument listing the valid ones.
  [[nodiscard]] std::unique_ptr<Backend> create(const std::string& name) const;
  /// All entries in order of registration.
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  /// Entry by name, or nullptr.
  [[nodiscard]] const Entry* find(const std::string& name) const;
  /// Comma-separated names, in order of registration.
  [[nodiscard]] std::string names() const;

 private:
  std::vector<Entry> entries_;
};

/// Registers every backend of visit_backends() (backend_table.hpp), in its order.
void register_builtin_backends(BackendRegistry& registry);

/// Analytic gas fields (no solve): uniform velocity, or laminar Poiseuille flow in a pipe
/// along z centred on x = y = 0. The pressure gradient is the one that drives that flow
/// plus hydrostatics: grad p = rho g (+ (0, 0, -8 mu U_mean / R^2) for the pipe).
class PrescribedBackend final : public Backend {
 public:
  v1::GasFields init(const config::Config& cfg) override;
  v1::GasFields advance(const v1::CfdAdvance& request) override;
  /// Stateless (the fields never change): the file only marks the backend.
  void save_state(const std::string& file) const override;
  v1::GasFields load_state(const std::string& file) override;

 private:
  v1::GasFields fields_;
};

}  // namespace wurster::cfd
