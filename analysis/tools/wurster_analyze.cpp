// wurster-analyze: cycle and residence times, spray statistics, growth model, PEPT.
#include <iostream>
#include <string>
#include <vector>

#include "wurster/analysis/cli.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return wurster::analysis::run_cli(args, std::cout, std::cerr);
}
