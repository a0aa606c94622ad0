// drying.model lumped_heat: LumpedHeat (lumped_heat.hpp) behind the DryingModel interface.
#include "wurster/drying/lumped_heat.hpp"

#include <memory>

#include "wurster/drying/drying_checkpoint.hpp"
#include "wurster/drying/drying_model.hpp"

namespace wurster::drying {

/// Pellet temperature only: no liquid, no coating.
class LumpedHeatModel final : public DryingModel {
 public:
  explicit LumpedHeatModel(const config::Config& cfg)
      : model_(gas_properties(cfg), cfg.get_double("drying.heat_capacity"),
               cfg.get_double("drying.initial_temperature")),
        initial_temperature_(cfg.get_double("drying.initial_temperature")) {}

  void advance(const v1::DryingAdvance& a, v1::DryingState& s) override {
    const auto n = static_cast<std::size_t>(a.count());
    model_.advance(a.dt(), {a.id().data(), n}, {a.diameter().data(), n}, {a.density().data(), n},
                   {a.gas_temperature().data(), n}, {a.reynolds().data(), n},
                   {s.mutable_heat_to_gas()->mutable_data(), n});
    for (std::size_t i = 0; i < n; ++i) {
      s.add_temperature(model_.temperature(a.id(static_cast<int>(i))));
      s.add_liquid_mass(0.0);
      s.add_coating_mass(0.0);
    }
  }
  // No liquid, no coating, no enthalpy bookkeeping, no implicit exchange: only the start.
  [[nodiscard]] v1::DryingReport report() const override {
    v1::DryingReport r;
    r.set_initial_temperature(initial_temperature_);
    return r;
  }
  void save_state(const std::string& file) const override { save_lumped_state(model_, file); }
  void load_state(const std::string& file) override { load_lumped_state(model_, file); }

 private:
  static GasProperties gas_properties(const config::Config& cfg) {
    GasProperties gas;
    gas.conductivity = cfg.get_double("gas.conductivity");
    gas.heat_capacity = cfg.get_double("gas.heat_capacity");
    gas.viscosity = cfg.get_double("gas.viscosity");
    return gas;
  }
  LumpedHeat model_;
  double initial_temperature_;  // K
};

std::unique_ptr<DryingModel> make_model(const LumpedHeatModel* /*tag*/, const config::Config& cfg) {
  return std::make_unique<LumpedHeatModel>(cfg);
}

}  // namespace wurster::drying
