#pragma once
// drying-node's protocol side: the model of drying.model (drying_model.hpp) behind the node
// runtime, serving DryingAdvance requests with DryingState replies.

#include <memory>
#include <string>
#include <vector>

#include "wurster/drying/drying_model.hpp"
#include "wurster/node/node_runtime.hpp"

namespace wurster::drying {

/// NodeLogic of the drying-node.
class DryingNode final : public node::NodeLogic {
 public:
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_DRYING; }
  /// "model:NAME" for every registered drying model.
  [[nodiscard]] std::vector<std::string> capabilities() const override;
  /// Builds the model of drying.model; its Ready carries the model's DryingReport.
  v1::Ready init(const config::Config& cfg) override;
  /// DryingAdvance -> DryingState; any other payload, or a bad input the model refuses, is
  /// a node::NodeError naming it.
  v1::Envelope handle(const v1::Envelope& request) override;
  /// drying.state in the checkpoint folder (the model's save_state).
  std::vector<std::string> checkpoint(const std::string& dir) override;
  v1::Ready restore(const std::string& dir) override;

 private:
  /// Ready: no pellets yet, and the model's DryingReport.
  [[nodiscard]] v1::Ready ready_message() const;
  std::unique_ptr<DryingModel> model_;
};

}  // namespace wurster::drying
