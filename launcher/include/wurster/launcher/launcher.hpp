#pragma once
// The `wurster` command: validates a run config, starts the coupler and the enabled nodes
// as separate processes, shows progress, and makes sure that no process outlives the run.

#include <string>
#include <vector>

#include "wurster/config/schema.hpp"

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

/// Reads a run config with every check a run makes before it starts: the schema and its
/// ranges (libs/config), the overrides ("KEY=VALUE", --set), the cross-key checks, the
/// memory estimate against this machine and the DEM time step against the Rayleigh time and
/// the contact duration (dem::check_time_step, the one dem-node applies). Throws
/// config::ConfigError naming the key; `warnings` (when given) receives what is accepted
/// but marginal. time_step false leaves the DEM time-step check out, for a config whose
/// particles do not exist yet (a study run's bed file, made by an earlier step); the run
/// makes the check when it starts.
config::Config load_with_overrides(const std::string& path,
                                   const std::vector<std::string>& overrides,
                                   std::vector<std::string>* warnings = nullptr,
                                   bool time_step = true);

/// load_with_overrides without the checks against this host (the memory estimate, mpirun on
/// PATH, run.hostfile), for a run whose processes start on other hosts (wurster slurm, and
/// wurster prepare in its batch script).
config::Config load_for_cluster(const std::string& path, const std::vector<std::string>& overrides,
                                std::vector<std::string>* warnings = nullptr);

/// `wurster` main with the subcommands of commands.hpp.
int main_entry(int argc, char** argv);

}  // namespace wurster::launcher
