// cfd-node: the gas solver process; backend chosen by cfd.backend. Coupled: `cfd-node
// --connect ENDPOINT` (started by `wurster run`); alone: `cfd-node --standalone CONFIG
// --output DIR [--set KEY=VALUE]...` runs the backend alone (no particles: eps = 1, no
// drag) to run.end_time and writes DIR/gas.h5 + gas.xmf. See `cfd-node --help`.
#include <sys/resource.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "wurster/cfd/cfd_node.hpp"
#include "wurster/cfd/hypre_pressure.hpp"
#include "wurster/cfd/slab_halo.hpp"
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
             // Under mpirun: each rank connects to the coupler itself, exchanges the cells of
             // its z-planes and holds its slab (docs/parallel-cfd.md, the coupled side).
             namespace wc = wurster::cfd;
             std::unique_ptr<wurster::parallel::Communicator> comm;
             wc::SlabRanks slabs;
             if (wc::launched_as_ranks()) {  // starts MPI and hypre
               comm = wurster::parallel::make_communicator();
               slabs.rank = comm->rank();
               slabs.size = comm->size();
               slabs.make = [&comm](int n_z) {
                 return std::make_shared<wc::CommunicatorSlabs>(*comm, n_z);
               };
               slabs.peak_memory_mib = [] {
                 rusage ru{};
                 getrusage(RUSAGE_SELF, &ru);
                 return static_cast<double>(ru.ru_maxrss) / 1024.0;
               };
               slabs.bytes_sent = [&comm] { return comm->traffic().bytes; };
               options.channel.name += " rank " + std::to_string(slabs.rank);
               // The ranks share one log (mpirun forwards their stderr): whole lines.
               std::setvbuf(stderr, nullptr, _IOLBF, 1 << 16);
               std::cerr.unsetf(std::ios_base::unitbuf);
             }
             const bool ranks = comm != nullptr;
             wc::CfdNode logic(std::cerr, std::move(slabs));
             const int rc = node::run_node(options, logic);
             if (ranks) {
               // One write of the whole line, so that no other rank's line cuts it.
               std::cerr << ("[" + options.channel.name + "] " + logic.summary() + "\n");
             }
             return rc;
           }});
}
