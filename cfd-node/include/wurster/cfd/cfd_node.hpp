#pragma once
// cfd-node's protocol side: the gas backend of cfd.backend behind the node runtime, serving
// CfdAdvance requests with GasFields replies.

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "wurster/cfd/backend.hpp"
#include "wurster/node/node_runtime.hpp"

namespace wurster::cfd {

/// The backend named by cfd.backend (ConfigError naming the key and the valid names for an
/// unknown one).
[[nodiscard]] std::unique_ptr<Backend> make_backend(const config::Config& cfg);

/// NodeLogic of the cfd-node. A computed distributor split is logged (with the tube flow)
/// to `log` every run.output_interval of gas time.
class CfdNode final : public node::NodeLogic {
 public:
  explicit CfdNode(std::ostream& log);
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_CFD; }
  [[nodiscard]] std::vector<std::string> capabilities() const override;
  v1::Ready init(const config::Config& cfg) override;
  v1::Envelope handle(const v1::Envelope& request) override;
  /// cfd.state in the checkpoint folder (the backend's save_state).
  std::vector<std::string> checkpoint(const std::string& dir) override;
  v1::Ready restore(const std::string& dir) override;

 private:
  std::ostream& log_;
  std::unique_ptr<Backend> backend_;
  v1::GridDescriptor grid_;
  double report_interval_ = 0.0, since_report_ = 0.0;
};

}  // namespace wurster::cfd
