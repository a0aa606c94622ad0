// cfd-node: the gas solver process; backend chosen by cfd.backend. Coupled: `cfd-node
// --connect ENDPOINT` (started by `wurster run`); alone: `cfd-node --standalone CONFIG
// --output DIR [--set KEY=VALUE]...` runs the backend alone (no particles: eps = 1, no
// drag) to run.end_time and writes DIR/gas.h5 + gas.xmf. See `cfd-node --help`.
#include <cstdio>
#include <iostream>
#include <string>

#include "wurster/cfd/cell_ranks.hpp"
#include "wurster/cfd/cfd_node.hpp"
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
           [](node::NodeOptions options) {
             // Under mpirun: each rank connects to the coupler itself and exchanges the cells
             // of its z-planes (docs/parallel-cfd.md, the coupled side).
             const auto ranks = wurster::cfd::make_mpi_cell_ranks();
             if (ranks) {
               options.channel.name += " rank " + std::to_string(ranks->rank());
               // The ranks share one log (mpirun forwards their stderr): whole lines.
               std::setvbuf(stderr, nullptr, _IOLBF, 1 << 16);
               std::cerr.unsetf(std::ios_base::unitbuf);
             }
             wurster::cfd::CfdNode logic(std::cerr, ranks.get());
             const int rc = node::run_node(options, logic);
             if (ranks) {
               // One write of the whole line, so that no other rank's line cuts it.
               std::cerr << ("[" + options.channel.name + "] " + logic.summary() + "\n");
             }
             return rc;
           }});
}
