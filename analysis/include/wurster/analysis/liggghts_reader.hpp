#pragma once
// LIGGGHTS / LAMMPS text dump files ("dump ... custom ... id x y z vx vy vz radius"):
//   ITEM: TIMESTEP / <step> / ITEM: NUMBER OF ATOMS / <n> / ITEM: BOX BOUNDS ... / 3 lines /
//   ITEM: ATOMS <column names> / n lines
// Columns are found by name: id, x y z (or xu yu zu), optional vx vy vz, radius or diameter.
// Time = step * liggghts.timestep_s; lengths in liggghts.length_unit (SI by default). No
// axes/origin mapping is applied (unlike PEPT files): a LIGGGHTS case is set up in vessel
// coordinates. Errors name file, line and column.

#include <functional>
#include <string>

#include "wurster/analysis/analyzer.hpp"
#include "wurster/analysis/params.hpp"

namespace wurster::analysis {

/// True if the file starts with "ITEM:" (a LIGGGHTS/LAMMPS dump).
bool is_liggghts_dump(const std::string& path);

/// Calls on_frame for every snapshot of the dump file(s): `path` is one file or a
/// directory whose regular files are all dumps (ordered by their first timestep).
/// Returns the number of snapshots.
std::size_t read_liggghts(const std::string& path, const LiggghtsParams& params,
                          const std::function<void(const FrameView&)>& on_frame);

}  // namespace wurster::analysis
