#pragma once
// `wurster study STUDY.yaml` (study.cpp): a list of runs (presets plus overrides, seeds,
// end times), each from its settled bed (made once per distinct bed recipe and reused),
// resumable, then one comparison table, a markdown summary and plots. The study file's
// schema is in docs/studies.md.

#include <string>
#include <vector>

#include "sweep.hpp"

namespace wurster::launcher {

/// The whole `wurster study` command: `args` are the words after "study", `bin_dir` the
/// folder of the wurster executable and its siblings (dem-node, wurster-analyze), `load`
/// loads one run config (file + --set overrides, every check of `wurster check`). Returns
/// 0 when every run (and the report) succeeded, 1 when one failed, 2 for a usage or study
/// file error (nothing started), 130 when interrupted.
int study_command(const std::vector<std::string>& args, const std::string& bin_dir,
                  const LoadConfig& load);

}  // namespace wurster::launcher
