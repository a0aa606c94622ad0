#pragma once
// Bed files: the complete solver state (DemState, written and read atomically below),
// or, for older beds, the last frame of a particles.h5 written by io::ParticleWriter, layout in
// libs/io/include/wurster/io/particle_writer.hpp) as the initial state of a run. The HDF5
// C API stays in the implementation: this header has no HDF5 dependency.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "wurster/dem/dem_solver.hpp"
#include "wurster/dem/dem_state.hpp"

namespace wurster::dem {

/// A bed file that cannot be read; the message names the file and the dataset.
class BedFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One frame of particles.
struct Bed {
  double time = 0.0;              ///< simulation time of the frame, s
  std::uint64_t step = 0;         ///< its coupling step
  std::vector<std::uint64_t> id;  ///< [n]
  std::vector<double> position;   ///< [3n], m
  std::vector<double> velocity;   ///< [3n], m/s
  std::vector<double> diameter;   ///< [n], m
};

/// The last complete frame of `path` (the first min(extent of /frames/*) frames are
/// complete, particle_writer.hpp). Opened with H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, so a
/// file still being written, or left by a killed writer, is read too. Throws BedFileError.
[[nodiscard]] Bed read_last_frame(const std::string& path);

// ---------------------------------------------------------------------------------------
// DEM state files: the complete state of a DemSolver (dem_state.hpp) for bed files that
// continue without a jolt and for checkpoint/restart. Layout (HDF5):
//   /dem_state                 attributes: format "wurster-dem-state", version 1, time (s),
//                              step, builds, wall_count, wall_names ('\n'-separated),
//                              particle_material / wall_material [E Pa, nu, rigid 0|1],
//                              particle_particle / particle_wall [e, mu_s, mu_r],
//                              models [normal, damping, tangential, rolling] (enum values)
//   /dem_state/particles/      id [n] u64, position velocity angular_velocity [n x 3],
//                              diameter density [n], force torque wall_force [n x 3] (or
//                              [0 x 3]: none evaluated yet), position_at_build [n x 3]
//                              (or [0 x 3]: no list built yet), half_skin [n] (per-particle
//                              skins of that build; [0] or absent: the uniform skin)
//   /dem_state/pair_contacts/  id [m x 2] u64 (a, b), shear rolling [m x 3] (a's side)
//   /dem_state/wall_contacts/  id [k] u64, wall part [k] i32, shear rolling [k x 3]

/// True if `path` is a DEM state file, false if it is another HDF5 file (a particles.h5).
/// Throws BedFileError if it cannot be opened.
[[nodiscard]] bool is_state_file(const std::string& path);

/// Writes `state` to `path` atomically: a temporary file next to it, flushed and fsync'ed,
/// then renamed over `path` (and the directory fsync'ed), so `path` always holds either
/// the previous complete state or the new one. Throws BedFileError.
void write_state_file(const std::string& path, const DemState& state);

/// Reads a state written by write_state_file. Throws BedFileError naming the file and the
/// dataset or attribute that is missing or malformed.
[[nodiscard]] DemState read_state_file(const std::string& path);

/// Checkpoint: the solver's state with the caller's step counter, written atomically.
void save_bed_file(const std::string& path, const DemSolver& solver, std::uint64_t step);

/// Restart: restores the state of `path` into `solver`, which must have its walls (the same
/// as when it was saved, checked by name); its particles, if any, are replaced. Returns
/// the saved step.
/// Throws BedFileError (also for a solver that does not fit the state).
std::uint64_t load_bed_file(const std::string& path, DemSolver& solver);

}  // namespace wurster::dem
