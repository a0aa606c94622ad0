#include "wurster/cfd/cfd_node.hpp"

#include <filesystem>
#include <ostream>
#include <stdexcept>

#include "wurster/messages/protocol.hpp"

namespace wurster::cfd {

std::unique_ptr<Backend> make_backend(const config::Config& cfg) {
  BackendRegistry registry;
  register_builtin_backends(registry);
  try {
    return registry.create(cfg.get_string("cfd.backend"));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(std::string("cfd.backend: ") + e.what());
  }
}

CfdNode::CfdNode(std::ostream& log) : log_(log) {}

std::vector<std::string> CfdNode::capabilities() const {
  std::vector<std::string> out;
  for (const auto& info : backend_infos()) {
    out.push_back("backend:" + info.name);
  }
  out.push_back("grid:uniform-cartesian");
  return out;
}

v1::Ready CfdNode::init(const config::Config& cfg) {
  backend_ = make_backend(cfg);
  report_interval_ = cfg.get_double("run.output_interval");
  v1::Ready ready;
  *ready.mutable_gas() = backend_->init(cfg);
  grid_ = ready.gas().grid();
  return ready;
}

v1::Envelope CfdNode::handle(const v1::Envelope& request) {
  if (!request.has_cfd_advance()) {
    throw node::NodeError("envelope.payload", "cfd-node serves cfd_advance only, got " +
                                                  messages::payload_name(request));
  }
  const auto& g = request.cfd_advance().grid();
  for (int d = 0; d < 3; ++d) {
    if (g.cells(d) != grid_.cells(d) || g.lower(d) != grid_.lower(d) ||
        g.upper(d) != grid_.upper(d)) {
      throw node::NodeError("cfd_advance.grid", "grid differs from the one cfd-node reported");
    }
  }
  v1::Envelope reply;
  const auto phases_before = backend_->phase_seconds();
  try {
    *reply.mutable_gas_fields() = backend_->advance(request.cfd_advance());
  } catch (const std::invalid_argument& e) {
    throw node::NodeError("cfd_advance", e.what());
  }
  node::add_phase_seconds(reply, phases_before, backend_->phase_seconds());
  // A computed distributor split is logged every output interval, with the tube flow.
  since_report_ += request.cfd_advance().dt();
  if (since_report_ >= report_interval_ - 1e-9 * request.cfd_advance().dt()) {
    since_report_ = 0.0;
    const std::string split = backend_->summary({Diagnostic::Topic::kDistributorSplit});
    if (!split.empty()) {
      log_ << backend_->summary(
          {Diagnostic::Topic::kDistributorSplit, Diagnostic::Topic::kTubeFlow});
    }
    // The pressure drop with the time it holds at, "cfd-node: t = T s: fv: pressure drop
    // ... P Pa" (bench/run-schemes.sh averages it over its window).
    const std::string dp = backend_->summary({Diagnostic::Topic::kPressureDrop});
    if (!dp.empty()) {
      log_ << "cfd-node: t = " << request.time() + request.cfd_advance().dt() << " s: " << dp;
    }
  }
  return reply;
}

std::vector<std::string> CfdNode::checkpoint(const std::string& dir) {
  backend_->save_state((std::filesystem::path(dir) / "cfd.state").string());
  return {"cfd.state"};
}

v1::Ready CfdNode::restore(const std::string& dir) {
  v1::Ready ready;
  try {
    *ready.mutable_gas() =
        backend_->load_state((std::filesystem::path(dir) / "cfd.state").string());
  } catch (const std::logic_error& e) {
    throw node::NodeError("welcome.restart_directory", e.what());
  }
  return ready;
}

}  // namespace wurster::cfd
