// cfd-node: the gas solver process; backend chosen by cfd.backend. See `cfd-node --help`.
#include <iostream>

#include "wurster/cfd/backend.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/node/node_runtime.hpp"

namespace {

class CfdNode final : public wurster::node::NodeLogic {
 public:
  [[nodiscard]] wurster::v1::Role role() const override { return wurster::v1::ROLE_CFD; }
  [[nodiscard]] std::vector<std::string> capabilities() const override {
    return {"backend:prescribed", "grid:uniform-cartesian"};
  }
  wurster::v1::Ready init(const wurster::config::Config& cfg) override {
    wurster::cfd::BackendRegistry registry;
    wurster::cfd::register_builtin_backends(registry);
    try {
      backend_ = registry.create(cfg.get_string("cfd.backend"));
    } catch (const std::invalid_argument& e) {
      throw wurster::config::ConfigError(std::string("cfd.backend: ") + e.what());
    }
    wurster::v1::Ready ready;
    *ready.mutable_gas() = backend_->init(cfg);
    grid_ = ready.gas().grid();
    return ready;
  }
  wurster::v1::Envelope handle(const wurster::v1::Envelope& request) override {
    if (!request.has_cfd_advance()) {
      throw wurster::node::NodeError("envelope.payload",
                                     "cfd-node serves cfd_advance only, got " +
                                         wurster::messages::payload_name(request));
    }
    const auto& g = request.cfd_advance().grid();
    for (int d = 0; d < 3; ++d) {
      if (g.cells(d) != grid_.cells(d) || g.lower(d) != grid_.lower(d) ||
          g.upper(d) != grid_.upper(d)) {
        throw wurster::node::NodeError("cfd_advance.grid",
                                       "grid differs from the one cfd-node reported");
      }
    }
    wurster::v1::Envelope reply;
    *reply.mutable_gas_fields() = backend_->advance(request.cfd_advance());
    return reply;
  }

 private:
  std::unique_ptr<wurster::cfd::Backend> backend_;
  wurster::v1::GridDescriptor grid_;
};

}  // namespace

int main(int argc, char** argv) {
  CfdNode node;
  return wurster::node::run_node(argc, argv, node, "cfd-node");
}
