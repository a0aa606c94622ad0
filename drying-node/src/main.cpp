// drying-node: per-particle heat, liquid and coating state; model chosen by drying.model.
// Coupled: `drying-node --connect ENDPOINT` (started by `wurster run`) serves DryingAdvance
// -> DryingState; alone: `drying-node --standalone CONFIG --output DIR [--set KEY=VALUE]...`
// integrates the pellets of dem.insertion.lattice, fixed in the gas of cfd.prescribed, and
// writes DIR/drying.csv (standalone.hpp). See `drying-node --help`.
#include "wurster/drying/drying_node.hpp"
#include "wurster/drying/standalone.hpp"
#include "wurster/node/node_runtime.hpp"

int main(int argc, char** argv) {
  namespace node = wurster::node;
  return node::node_main(
      argc, argv,
      {.name = "drying-node",
       .description = "drying-node: pellet drying and coating (drying.model). Serves a coupler "
                      "(--connect, as `wurster run` starts it) or runs drying alone "
                      "(--standalone: the pellets of dem.insertion.lattice fixed in the gas "
                      "of cfd.prescribed, sprayed by drying.spray, drying.model film), "
                      "writing DIR/drying.csv, one row per pellet every "
                      "run.output_interval, and printing the solvent and energy balances.",
       .standalone_doc = "Run the drying of CONFIG without a coupler",
       .standalone =
           [](const node::StandaloneOptions& alone) {
             return wurster::drying::run_standalone(alone.config, alone.output, alone.sets);
           },
       .serve =
           [](const node::NodeOptions& options) {
             wurster::drying::DryingNode logic;
             return node::run_node(options, logic);
           }});
}
