// dem-node: the particle solver process. Coupled: `dem-node --connect ENDPOINT` (started by
// `wurster run`); alone: `dem-node --standalone CONFIG --output DIR [--set KEY=VALUE]...`
// runs a pure DEM case without a coupler. See `dem-node --help`.
#include <malloc.h>

#include <csignal>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "wurster/cli/cli.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/standalone.hpp"

int main(int argc, char** argv) {
  // A write to a pipe or socket whose reader is gone (a peer process died; output piped into a
  // program that quit) must fail with EPIPE, which is reported, and not kill the process
  // with SIGPIPE before it can say anything.
  std::signal(SIGPIPE, SIG_IGN);
  // Keep freed large blocks in the heap for reuse (as every process that opens a channel
  // does, libs/transport): glibc otherwise serves blocks over 128 kB with mmap and returns
  // them on free, so each neighbour-list build (~9 MB of arrays at 48k pellets) faulted
  // fresh zeroed pages, ~11 us a page on the 2-core VM: ~25 ms per build, 3-5 % of a
  // settled-bed run, serial (the faults do not get faster with threads).
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);

  try {
    CLI::App app{
        "dem-node: the DEM particle solver. Serves a coupler (--connect, as `wurster run` "
        "starts it) or runs the DEM case of a run config alone (--standalone: gravity, "
        "walls, contacts, no gas) and writes DIR/particles.h5 + .xmf.",
        "dem-node"};
    wurster::cli::init(app);
    wurster::node::NodeOptions node_options;
    node_options.channel.name = "dem-node";
    auto* connect = wurster::node::add_node_options(app, node_options);
    wurster::node::StandaloneOptions alone;
    wurster::node::add_standalone_options(app, alone, connect,
                                          "Run the DEM case of CONFIG without a coupler");
    if (const auto rc = wurster::cli::parse(app, argc, argv)) {
      return *rc;
    }
    if (*alone.flag) {
      if (wurster::node::standalone_lacks_output(alone, "dem-node")) {
        return wurster::cli::kExitUsage;
      }
      return wurster::dem::run_standalone(alone.config, alone.output, alone.sets);
    }
    wurster::dem::DemNode node;
    const int rc = wurster::node::run_node(node_options, node);
    std::cerr << "[dem-node] " << node.summary() << "\n";
    return rc;
  } catch (const std::exception& e) {
    // What the node's run loop does not report itself (e.g. out of memory while setting up).
    std::cerr << "[dem-node] error: " << e.what() << "\n";
    return wurster::node::kExitFailure;
  }
}
