#pragma once
// cfd-node without a coupler: runs the gas backend of a run config alone (no particles:
// gas fraction 1, no drag) from t = 0 to run.end_time and writes the gas fields.

#include <string>
#include <vector>

namespace wurster::cfd {

/// Runs CONFIG standalone into output_dir (created; gas.h5 + gas.xmf), with `overrides`
/// ("KEY=VALUE", the command line's --set) applied after the file. Returns a process exit
/// code (0 done, 1 failure, 2 config error); the flow split, pressure-drop, screen and
/// tube-flow diagnostics of every output time go to stderr, the final diagnostics to stdout.
int run_standalone(const std::string& config_path, const std::string& output_dir,
                   const std::vector<std::string>& overrides = {});

}  // namespace wurster::cfd
