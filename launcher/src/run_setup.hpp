#pragma once
// The run directory as `wurster run` prepares it before any process starts, for `wurster
// run` (launcher.cpp) and for the processes a batch script starts itself (`wurster prepare`,
// which the script of `wurster slurm` calls; slurm.cpp): the refusals (a file, a folder
// wurster did not make, a run still going, a restart with another config), the restart's
// checkpoint, the marker with its lock, logs/ and config.resolved.yaml.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/io/run_dir.hpp"
#include "wurster/transport/keys.hpp"

namespace wurster::launcher {

/// Exit codes of the launcher's commands.
inline constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2, kExitInterrupted = 130;

/// Writes `text` to `path` through a temporary file and a rename.
void write_atomically(const std::filesystem::path& path, const std::string& text);

/// A prepared run directory.
struct PreparedRun {
  std::string restart_from;  ///< the checkpoint to continue from ("" = from the start)
  io::RunLock lock;          ///< the lock on the marker, held until destruction
};

/// Prepares `dir` for a run of `cfg` with the id `run_id`: refuses (printing why, returning
/// the exit status) a file, a non-empty folder without `restart` or `overwrite`, one not made
/// by wurster or still in use; with `restart`, the same config as before (the keys of
/// may_differ_on_restart aside) and its latest complete checkpoint (none: the outputs go, the
/// run starts over). Then writes the marker (locked), logs/ and config.resolved.yaml.
int prepare_run_dir(const config::Config& cfg, const std::filesystem::path& dir, bool restart,
                    bool overwrite, const std::string& run_id, PreparedRun& out);

/// Keys that may differ between a run and its restart.
bool may_differ_on_restart(const std::string& key);

/// The keys of the run schema in which `a` and `b` differ, in schema order, but those for
/// which `ignore` is true (a restart's check, a study's runs and beds).
std::vector<std::string> differing_keys(const config::Config& a, const config::Config& b,
                                        const std::function<bool(const std::string&)>& ignore);

/// `wurster repair RUN_DIR`.
int repair_command(const std::filesystem::path& dir);

/// Writes the key files of a run over tcp into `dir` (made with mode 0700 if missing): the
/// coupler's and one per role of `nodes`, each mode 0600, named as `wurster keys` names them
/// (coupler.key, dem-node.key, ...). Refuses (exit 2) to replace a file. Returns the exit
/// status.
int write_key_files(const std::filesystem::path& dir, const std::vector<v1::Role>& nodes);

/// The file name of a role's key file (coupler.key, dem-node.key, ...).
std::string key_file_name(v1::Role role);

}  // namespace wurster::launcher
