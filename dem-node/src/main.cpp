// dem-node: the particle solver process. See `dem-node --help`; `dem-node --standalone
// CONFIG --output DIR` runs a pure DEM case without a coupler.
#include <malloc.h>

#include <csignal>
#include <cstring>
#include <iostream>
#include <string>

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
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--standalone") == 0) {
      std::string config, output;
      for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--standalone" && k + 1 < argc) {
          config = argv[++k];
        } else if (a == "--output" && k + 1 < argc) {
          output = argv[++k];
        } else {
          std::cerr << "dem-node: unexpected argument '" << a
                    << "'; usage: dem-node --standalone CONFIG --output DIR\n";
          return 2;
        }
      }
      if (config.empty() || output.empty()) {
        std::cerr << "dem-node: usage: dem-node --standalone CONFIG --output DIR\n";
        return 2;
      }
      return wurster::dem::run_standalone(config, output);
    }
  }
  wurster::dem::DemNode node;
  return wurster::node::run_node(argc, argv, node, "dem-node");
}
