#pragma once
// The wurster-analyze command line, as a library function so tests can call it.
//
//   wurster-analyze analyze INPUT --out DIR [--format auto|run|pept] [--label NAME]
//                   [--config FILE.yaml] [--set key=value]...
//   wurster-analyze compare --out DIR [options] [LABEL=]INPUT [LABEL=]INPUT...
//   wurster-analyze locate LOR_FILE --out LOCATIONS.csv [--config FILE] [--set key=value]...
//   wurster-analyze params            (parameter reference, Markdown)
// Exit codes: 0 done, 1 failure (I/O, bug), 2 usage, parameter or input-format error.

#include <iosfwd>
#include <string>
#include <vector>

namespace wurster::analysis {

/// Runs the command line `args` (without the program name); returns the exit code.
int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace wurster::analysis
