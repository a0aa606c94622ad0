#pragma once
// dem-node without a coupler: runs the DEM case of a run config (gravity, walls, contacts;
// no gas) from t = 0 to run.end_time and writes the particles with io::ParticleWriter.

#include <string>
#include <vector>

namespace wurster::parallel {
class Communicator;
}  // namespace wurster::parallel

namespace wurster::dem {

/// Runs CONFIG standalone into output_dir (created; particles.h5/.xmf, config.resolved.yaml),
/// with `overrides` ("KEY=VALUE", the command line's --set) applied after the file.
/// Returns a process exit code (0 done, 1 failure, 2 config error); messages go to stderr,
/// progress and the final particle-steps per second to stdout.
/// With `comm` of several ranks (mpirun, docs/parallel-dem.md) the particles are divided
/// into slabs (parallel::SlabHalo); rank 0 gathers and writes the output and the log.
int run_standalone(const std::string& config_path, const std::string& output_dir,
                   const std::vector<std::string>& overrides = {},
                   wurster::parallel::Communicator* comm = nullptr);

}  // namespace wurster::dem
