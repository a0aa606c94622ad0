#pragma once
// `wurster study STUDY.yaml` (study.cpp): a list of runs (presets plus overrides, seeds,
// end times), each from its settled bed (made once per distinct bed recipe and reused),
// resumable, then one comparison table, a markdown summary and plots. The study file's
// schema is in docs/studies.md.

#include <string>
#include <vector>

#include "sweep.hpp"

namespace wurster::launcher {

// The command is add_study_command (commands.hpp): it returns 0 when every run (and the
// report) succeeded, 1 when one failed, 2 for a usage or study file error (nothing
// started), 130 when interrupted. Each run config is read with load_with_overrides (every
// check of `wurster check`).

}  // namespace wurster::launcher
