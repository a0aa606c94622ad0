#pragma once
// dem-node without a coupler: runs the DEM case of a run config (gravity, walls, contacts;
// no gas) from t = 0 to run.end_time and writes the particles with io::ParticleWriter.

#include <string>

namespace wurster::dem {

/// Runs CONFIG standalone into output_dir (created; particles.h5/.xmf, config.resolved.yaml).
/// Returns a process exit code (0 done, 1 failure, 2 config error); messages go to stderr,
/// progress and the final particle-steps per second to stdout.
int run_standalone(const std::string& config_path, const std::string& output_dir);

}  // namespace wurster::dem
