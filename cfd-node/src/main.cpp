// cfd-node: the gas solver process; backend chosen by cfd.backend. Coupled: `cfd-node
// --connect ENDPOINT` (started by `wurster run`); alone: `cfd-node --standalone CONFIG
// --output DIR [--set KEY=VALUE]...` runs the backend alone (no particles: eps = 1, no
// drag) to run.end_time and writes DIR/gas.h5 + gas.xmf. See `cfd-node --help`.
#include <iostream>

#include "wurster/cfd/cfd_node.hpp"
#include "wurster/cfd/hypre_pressure.hpp"
#include "wurster/cfd/standalone.hpp"
#include "wurster/node/node_runtime.hpp"

int main(int argc, char** argv) {
  namespace node = wurster::node;
  return node::node_main(
      argc, argv,
      {.name = "cfd-node",
       .description = "cfd-node: the gas solver (backend cfd.backend). Serves a coupler "
                      "(--connect, as `wurster run` starts it) or runs the backend of a run "
                      "config alone (--standalone: no particles) and writes DIR/gas.h5 + "
                      "gas.xmf.",
       .standalone_doc = "Run the gas backend of CONFIG without a coupler",
       .standalone =
           [](const node::StandaloneOptions& alone) {
             return wurster::cfd::run_standalone(alone.config, alone.output, alone.sets);
           },
       .serve =
           [](const node::NodeOptions& options) {
             if (wurster::cfd::launched_as_ranks()) {
               std::cerr << "cfd-node: error: a coupled cfd-node runs as one process for now; "
                            "only --standalone runs over mpirun ranks (docs/parallel-cfd.md)\n";
               return static_cast<int>(node::kExitUsage);
             }
             wurster::cfd::CfdNode logic(std::cerr);
             return node::run_node(options, logic);
           }});
}
