// drying-node: per-particle heat, liquid and coating state; model chosen by drying.model.
// Coupled: `drying-node --connect ENDPOINT` (started by `wurster run`) serves DryingAdvance
// -> DryingState; alone: `drying-node --standalone CONFIG --output DIR [--set KEY=VALUE]...`
// integrates the pellets of dem.insertion.lattice, fixed in the gas of cfd.prescribed, and
// writes DIR/drying.csv (standalone.hpp). See `drying-node --help`.
#include <csignal>
#include <iostream>

#include "wurster/cli/cli.hpp"
#include "wurster/drying/drying_node.hpp"
#include "wurster/drying/standalone.hpp"

int main(int argc, char** argv) {
  // A write to a pipe or socket whose reader is gone (a peer process died; output piped into a
  // program that quit) must fail with EPIPE, which is reported, and not kill the process
  // with SIGPIPE before it can say anything.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{
      "drying-node: pellet drying and coating (drying.model). Serves a coupler "
      "(--connect, as `wurster run` starts it) or runs drying alone (--standalone: the "
      "pellets of dem.insertion.lattice fixed in the gas of cfd.prescribed, sprayed by "
      "drying.spray, drying.model film), writing DIR/drying.csv, one row per pellet every "
      "run.output_interval, and printing the solvent and energy balances.",
      "drying-node"};
  wurster::cli::init(app);
  wurster::node::NodeOptions node_options;
  node_options.channel.name = "drying-node";
  auto* connect = wurster::node::add_node_options(app, node_options);
  wurster::node::StandaloneOptions alone;
  wurster::node::add_standalone_options(app, alone, connect,
                                        "Run the drying of CONFIG without a coupler");
  if (const auto rc = wurster::cli::parse(app, argc, argv)) {
    return *rc;
  }
  if (*alone.flag) {
    if (wurster::node::standalone_lacks_output(alone, "drying-node")) {
      return wurster::cli::kExitUsage;
    }
    return wurster::drying::run_standalone(alone.config, alone.output, alone.sets);
  }
  wurster::drying::DryingNode node;
  return wurster::node::run_node(node_options, node);
}
