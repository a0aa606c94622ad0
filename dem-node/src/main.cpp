// dem-node: the particle solver process. See `dem-node --help`.
#include "wurster/dem/dem_node.hpp"

int main(int argc, char** argv) {
  wurster::dem::DemNode node;
  return wurster::node::run_node(argc, argv, node, "dem-node");
}
