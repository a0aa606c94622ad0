#pragma once
// The command lines of a run's processes: the one place that builds them, for `wurster run`
// (which starts them here, launcher.cpp) and `wurster slurm` (which writes them into a batch
// script, slurm.cpp). Keys are not part of them: each launcher adds its own (`--key-fd` on
// this host, `--key FILE` for processes on other hosts).

#include <cstdint>
#include <string>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/transport/keys.hpp"

namespace wurster::launcher {

/// The executable `name` on PATH ("" when there is none).
std::string find_on_path(const std::string& name);

/// The folder of this program's executable (where coupler and the nodes are built too).
std::string self_dir();

/// `ranks_key` (dem.ranks, cfd.ranks) > 1 under `wurster run`: the mpirun command line that
/// starts that role's ranks (prefix of its node's own). Throws config::ConfigError naming
/// the key when mpirun or run.hostfile is missing.
std::vector<std::string> mpirun_prefix(const config::Config& cfg, const std::string& ranks_key);

/// What the coupler's command line names.
struct CouplerArgs {
  std::string bin_dir;       ///< where the executables are
  std::string config;        ///< the resolved config (RUN_DIR/config.resolved.yaml)
  std::string bind;          ///< the endpoint it binds
  std::string run_dir;       ///< the run directory
  std::string run_id;        ///< the run's id (the run directory's marker)
  std::string restart_from;  ///< checkpoint folder to continue from ("" = none; the coupler
                             ///< also takes an empty value as none)
};

/// The coupler's command line.
std::vector<std::string> coupler_command(const CouplerArgs& a);

/// The command line of the node `name` (dem-node, cfd-node, drying-node) connecting to
/// `connect`: the heartbeat and connect timeouts of run.*, and --no-shared-memory with
/// run.shared_memory false.
std::vector<std::string> node_command(const config::Config& cfg, const std::string& bin_dir,
                                      const std::string& name, const std::string& connect);

/// The role of the node `name` (dem-node, cfd-node, drying-node).
v1::Role node_role(const std::string& name);

/// How many ranks (processes) the node `name` runs on: dem.ranks for dem-node, 1 otherwise.
std::int64_t node_ranks(const config::Config& cfg, const std::string& name);

/// The nodes the config enables, in start order: dem-node, cfd-node, drying-node (with
/// drying.enabled).
std::vector<std::string> enabled_nodes(const config::Config& cfg);

}  // namespace wurster::launcher
