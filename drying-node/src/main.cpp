// drying-node: per-particle heat (and later liquid and coating) state. See --help.
#include <memory>

#include "wurster/drying/lumped_heat.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/node/node_runtime.hpp"

namespace {

namespace v1 = wurster::v1;

class DryingNode final : public wurster::node::NodeLogic {
 public:
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_DRYING; }
  [[nodiscard]] std::vector<std::string> capabilities() const override {
    return {"model:lumped_heat"};
  }
  v1::Ready init(const wurster::config::Config& cfg) override {
    wurster::drying::GasProperties gas;
    gas.conductivity = cfg.get_double("gas.conductivity");
    gas.heat_capacity = cfg.get_double("gas.heat_capacity");
    gas.viscosity = cfg.get_double("gas.viscosity");
    model_ = std::make_unique<wurster::drying::LumpedHeat>(
        gas, cfg.get_double("drying.heat_capacity"), cfg.get_double("drying.initial_temperature"));
    v1::Ready ready;
    ready.mutable_drying()->set_count(0);
    return ready;
  }
  v1::Envelope handle(const v1::Envelope& request) override {
    if (!request.has_drying_advance()) {
      throw wurster::node::NodeError("envelope.payload",
                                     "drying-node serves drying_advance only, got " +
                                         wurster::messages::payload_name(request));
    }
    const auto& a = request.drying_advance();
    const auto n = static_cast<std::size_t>(a.count());
    v1::Envelope reply;
    auto* s = reply.mutable_drying_state();
    s->set_count(a.count());
    s->mutable_id()->CopyFrom(a.id());
    s->mutable_heat_to_gas()->Resize(static_cast<int>(n), 0.0);
    model_->advance(a.dt(), {a.id().data(), n}, {a.diameter().data(), n}, {a.density().data(), n},
                    {a.gas_temperature().data(), n}, {a.reynolds().data(), n},
                    {s->mutable_heat_to_gas()->mutable_data(), n});
    for (std::size_t i = 0; i < n; ++i) {
      s->add_temperature(model_->temperature(a.id(static_cast<int>(i))));
      s->add_liquid_mass(0.0);
      s->add_coating_mass(0.0);
      s->add_vapour_to_gas(0.0);
    }
    return reply;
  }

 private:
  std::unique_ptr<wurster::drying::LumpedHeat> model_;
};

}  // namespace

int main(int argc, char** argv) {
  DryingNode node;
  return wurster::node::run_node(argc, argv, node, "drying-node");
}
