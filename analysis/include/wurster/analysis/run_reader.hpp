#pragma once
// Reads a Wurster run directory's particles.h5 (layout: libs/io particle_writer.hpp)
// frame by frame, in blocks of rows, so runs larger than memory can be analysed.
// The complete frames are the first min(extent of /frames/*) (what a killed writer
// leaves is readable too). The file is opened for SWMR reading with few metadata read
// attempts, so a damaged file fails at once instead of retrying for hours.

#include <functional>
#include <string>

#include "wurster/analysis/analyzer.hpp"

namespace wurster::analysis {

/// What a run file holds.
struct RunInfo {
  std::string path;               ///< the .h5 file
  std::uint64_t frames = 0;       ///< complete frames
  std::uint64_t rows = 0;         ///< particle rows in the complete frames
  bool has_velocity = false;      ///< /particles/velocity exists
  bool has_coating_mass = false;  ///< /particles/coating_mass exists
};

/// Calls `on_frame` for every stride-th complete frame of <run_dir>/particles.h5 (or of
/// the file itself if `path` names a .h5 file). Throws InputError for a missing file or
/// dataset, naming it.
RunInfo read_run(const std::string& path, const std::function<void(const FrameView&)>& on_frame,
                 std::uint64_t stride = 1);

}  // namespace wurster::analysis
