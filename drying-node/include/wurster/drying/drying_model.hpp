#pragma once
// One drying model behind drying-node's protocol: it answers a DryingAdvance with the
// pellets' new states (heat and vapour to the gas, temperature, liquid, coating) and
// checkpoints its state. The models are registered by name in drying_models.hpp.

#include <memory>
#include <string>

#include "wurster/config/schema.hpp"
#include "wurster/drying/drying_models.hpp"
#include "wurster/v1/wurster.pb.h"

namespace wurster::drying {

/// A drying model of drying.model, built from the run config by its make_model.
class DryingModel {
 public:
  virtual ~DryingModel() = default;
  /// Advances the pellets of `a` by a.dt() and fills `s`: count, id, heat_to_gas and
  /// vapour_to_gas are set by the caller (the latter two sized n, zero). A bad input
  /// throws std::invalid_argument (the node reports it as a NodeError).
  virtual void advance(const v1::DryingAdvance& a, v1::DryingState& s) = 0;
  /// What the model carries, for the coupler (DryingReport in the node's Ready): whether it
  /// takes part in the implicit exchange and keeps the pellets' enthalpy, the pellets'
  /// initial temperature and liquid, the solids fraction of the spray, the coating's density
  /// and size classes. The coupler reads none of the model's keys.
  [[nodiscard]] virtual v1::DryingReport report() const = 0;
  /// Writes the whole state to `file` atomically (drying_checkpoint.hpp).
  virtual void save_state(const std::string& file) const = 0;
  /// Replaces the state by the one save_state wrote (node::CheckpointError if damaged).
  virtual void load_state(const std::string& file) = 0;
};

/// The model drying.model names, built from `cfg`. An unknown name (possible only for a
/// config not checked by the run schema) throws config::ConfigError naming the key and the
/// registered names.
[[nodiscard]] std::unique_ptr<DryingModel> make_drying_model(const config::Config& cfg);

}  // namespace wurster::drying
