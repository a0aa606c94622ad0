// cfd-node: the gas solver process; backend chosen by cfd.backend. Coupled: `cfd-node
// --connect ENDPOINT` (started by `wurster run`); alone: `cfd-node --standalone CONFIG
// --output DIR [--set KEY=VALUE]...` runs the backend alone (no particles: eps = 1, no
// drag) to run.end_time and writes DIR/gas.h5 + gas.xmf. See `cfd-node --help`.
#include <csignal>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "wurster/cfd/cfd_node.hpp"
#include "wurster/cfd/standalone.hpp"
#include "wurster/cli/cli.hpp"

int main(int argc, char** argv) {
  // A write to a pipe or socket whose reader is gone (a peer process died; output piped into a
  // program that quit) must fail with EPIPE, which is reported, and not kill the process
  // with SIGPIPE before it can say anything.
  std::signal(SIGPIPE, SIG_IGN);
  try {
    CLI::App app{
        "cfd-node: the gas solver (backend cfd.backend). Serves a coupler (--connect, as "
        "`wurster run` starts it) or runs the backend of a run config alone "
        "(--standalone: no particles) and writes DIR/gas.h5 + gas.xmf.",
        "cfd-node"};
    wurster::cli::init(app);
    wurster::node::NodeOptions node_options;
    node_options.channel.name = "cfd-node";
    auto* connect = wurster::node::add_node_options(app, node_options);
    wurster::node::StandaloneOptions alone;
    wurster::node::add_standalone_options(app, alone, connect,
                                          "Run the gas backend of CONFIG without a coupler");
    if (const auto rc = wurster::cli::parse(app, argc, argv)) {
      return *rc;
    }
    if (*alone.flag) {
      if (wurster::node::standalone_lacks_output(alone, "cfd-node")) {
        return wurster::cli::kExitUsage;
      }
      return wurster::cfd::run_standalone(alone.config, alone.output, alone.sets);
    }
    wurster::cfd::CfdNode node(std::cerr);
    return wurster::node::run_node(node_options, node);
  } catch (const std::exception& e) {
    // What the node's run loop does not report itself (e.g. out of memory while setting up).
    std::cerr << "[cfd-node] error: " << e.what() << "\n";
    return wurster::node::kExitFailure;
  }
}
