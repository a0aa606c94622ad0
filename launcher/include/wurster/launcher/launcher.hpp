#pragma once
// The `wurster` command: validates a run config, starts the coupler and the enabled nodes
// as separate processes, shows progress, and makes sure that no process outlives the run.

#include <string>
#include <vector>

namespace wurster::launcher {

/// Options of `wurster run`.
struct RunOptions {
  std::string config_path;             ///< the run config file
  std::string output_dir;              ///< run directory ("" = runs/<run.name>)
  bool overwrite = false;              ///< replace an existing run directory
  std::vector<std::string> overrides;  ///< "key=value" applied after the file
  std::string bin_dir;                 ///< where coupler and node executables live
  int progress = -1;                   ///< 1 on, 0 off, -1 auto (on when stderr is a tty)
  bool restart = false;                ///< continue the run in output_dir from its latest
                                       ///< complete checkpoint (from the start if none)
};

/// Runs a whole coupled simulation; returns the process exit code (0 only when every
/// process exited 0; 1 a process failed; 2 config or usage error; 130 interrupted).
int run(const RunOptions& options);

/// `wurster` main with sub-commands run, check, config-reference.
int main_entry(int argc, char** argv);

}  // namespace wurster::launcher
