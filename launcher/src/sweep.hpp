#pragma once
// `wurster sweep` (sweep.cpp): runs a family of presets and writes a comparison report.

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "wurster/config/schema.hpp"

namespace wurster::launcher {

struct SweepOptions {
  std::vector<std::string> presets;       ///< config files, one run each (times --vary values)
  std::string output_dir;                 ///< one folder per run below it, plus compare/
  int parallel = 1;                       ///< runs side by side
  std::vector<std::string> overrides;     ///< --set KEY=VALUE for every run
  std::string vary;                       ///< KEY=V1,V2,...: one run per value ("" = none)
  bool restart = false;                   ///< continue members from their checkpoints
  bool compare = true;                    ///< run wurster-analyze compare at the end
  std::vector<std::string> analyze_args;  ///< extra arguments of wurster-analyze compare
  std::string self_exe;                   ///< path of the wurster executable
};

/// Loads one member's config (preset + overrides), throwing ConfigError when invalid.
using LoadConfig =
    std::function<config::Config(const std::string&, const std::vector<std::string>&)>;

/// Runs the sweep; 0 when every run succeeded (what the analysis can compare is compared;
/// a run it cannot use, e.g. too short for a bed surface, is named with the reason, on
/// stderr and in DIR/sweep.csv's `compared` column), 1 when a run or the analysis failed,
/// 2 usage, 130 interrupted.
int sweep(const SweepOptions& options, const LoadConfig& load);

/// Starts `argv` (argv[0] a path) as a child that dies with this process, stdout and stderr
/// into `log` (truncated, or appended to with `append`), in the folder `cwd` ("" = this
/// process's). Used by `wurster sweep` and `wurster study` for their members.
pid_t start_child(const std::vector<std::string>& argv, const std::filesystem::path& log,
                  const std::filesystem::path& cwd = {}, bool append = false);

/// How a child ended, in words ("finished", "failed (exit 1)", "stopped (interrupted, exit
/// 130)", "killed by signal 9").
std::string describe_child_exit(int status);

}  // namespace wurster::launcher
