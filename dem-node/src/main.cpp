// dem-node: the particle solver process. Coupled: `dem-node --connect ENDPOINT` (started by
// `wurster run`); alone: `dem-node --standalone CONFIG --output DIR [--set KEY=VALUE]...`
// runs a pure DEM case without a coupler. See `dem-node --help`.
#include <malloc.h>

#include <cstdio>
#include <iostream>

#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/standalone.hpp"
#include "wurster/node/node_runtime.hpp"
#include "wurster/parallel/communicator.hpp"

int main(int argc, char** argv) {
  // Keep freed large blocks in the heap for reuse (as every process that opens a channel
  // does, libs/transport): glibc otherwise serves blocks over 128 kB with mmap and returns
  // them on free, so each neighbour-list build (~9 MB of arrays at 48k pellets) faulted
  // fresh zeroed pages, ~11 us a page on the 2-core VM: ~25 ms per build, 3-5 % of a
  // settled-bed run, serial (the faults do not get faster with threads).
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  namespace node = wurster::node;
  return node::node_main(
      argc, argv,
      {.name = "dem-node",
       .description = "dem-node: the DEM particle solver. Serves a coupler (--connect, as "
                      "`wurster run` starts it) or runs the DEM case of a run config alone "
                      "(--standalone: gravity, walls, contacts, no gas) and writes "
                      "DIR/particles.h5 + .xmf.",
       .standalone_doc = "Run the DEM case of CONFIG without a coupler",
       .standalone =
           [](const node::StandaloneOptions& alone) {
             // Under mpirun: one rank of a decomposed run (docs/parallel-dem.md).
             const auto comm = wurster::parallel::make_communicator();
             return wurster::dem::run_standalone(alone.config, alone.output, alone.sets,
                                                 comm.get());
           },
       .serve =
           [](node::NodeOptions options) {
             // Under mpirun: each rank connects to the coupler itself and exchanges its own
             // particles (docs/parallel-dem.md, coupled).
             const auto comm = wurster::parallel::make_communicator();
             if (comm->size() > 1) {
               options.channel.name += " rank " + std::to_string(comm->rank());
               // The ranks share one log (mpirun forwards their stderr): whole lines, one
               // write each, so no rank's line is cut by another's.
               std::setvbuf(stderr, nullptr, _IOLBF, 1 << 16);
               std::cerr.unsetf(std::ios_base::unitbuf);
             }
             wurster::dem::DemNode logic(comm.get());
             const int rc = node::run_node(options, logic);
             // One write of the whole line: the ranks share one log (mpirun forwards their
             // stderr), and pieces written apart interleave with the other ranks' lines.
             std::cerr << ("[" + options.channel.name + "] " + logic.summary() + "\n");
             return rc;
           }});
}
