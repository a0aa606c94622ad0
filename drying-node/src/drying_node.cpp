#include "wurster/drying/drying_node.hpp"

#include <stdexcept>

#include "wurster/messages/protocol.hpp"

namespace wurster::drying {

std::vector<std::string> DryingNode::capabilities() const {
  std::vector<std::string> out;
  for (const auto& info : drying_model_infos()) {
    out.push_back("model:" + info.name);
  }
  return out;
}

v1::Ready DryingNode::init(const config::Config& cfg) {
  model_ = make_drying_model(cfg);
  return ready_message();
}

v1::Envelope DryingNode::handle(const v1::Envelope& request) {
  if (!request.has_drying_advance()) {
    throw node::NodeError("envelope.payload", "drying-node serves drying_advance only, got " +
                                                  messages::payload_name(request));
  }
  const auto& a = request.drying_advance();
  const auto n = static_cast<int>(a.count());
  v1::Envelope reply;
  auto* s = reply.mutable_drying_state();
  s->set_count(a.count());
  s->mutable_id()->CopyFrom(a.id());
  s->mutable_heat_to_gas()->Resize(n, 0.0);
  s->mutable_vapour_to_gas()->Resize(n, 0.0);
  try {
    model_->advance(a, *s);
  } catch (const std::invalid_argument& e) {
    throw node::NodeError("drying_advance", e.what());
  }
  return reply;
}

std::vector<std::string> DryingNode::checkpoint(const std::string& dir) {
  model_->save_state(dir + "/drying.state");
  return {"drying.state"};
}

v1::Ready DryingNode::restore(const std::string& dir) {
  model_->load_state(dir + "/drying.state");
  return ready_message();
}

v1::Ready DryingNode::ready_message() const {
  v1::Ready ready;
  ready.mutable_drying()->set_count(0);
  *ready.mutable_drying()->mutable_report() = model_->report();
  return ready;
}

}  // namespace wurster::drying
