// dem-node: the particle solver process. See `dem-node --help`; `dem-node --standalone
// CONFIG --output DIR` runs a pure DEM case without a coupler.
#include <cstring>
#include <iostream>
#include <string>

#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/standalone.hpp"

int main(int argc, char** argv) {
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
