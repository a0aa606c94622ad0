#pragma once
// The DEM state of a checkpoint: DemSolver::state() (dem_state.hpp: particles with spin,
// the contact forces of the last evaluation, every contact's springs, the positions at the
// last neighbour build) in a node::StateWriter file, so that a restored solver continues
// exactly as the saved one would have (DemSolver::restore). The HDF5 bed files of
// bed_file.hpp hold the same DemState.

#include <filesystem>

#include "wurster/dem/dem_solver.hpp"
#include "wurster/node/checkpoint.hpp"

namespace wurster::dem {

/// Writes the solver's state as a state file.
void save_dem_state(const DemSolver& solver, const std::filesystem::path& file);
/// Writes a state (e.g. the ranks' state gathered on rank 0) as a state file.
void save_dem_state(const DemState& state, const std::filesystem::path& file);

/// Replaces the solver's particles and contact state by those of a state file. The walls
/// and settings stay those the solver was built with (from the same config; the walls are
/// checked by name).
void load_dem_state(DemSolver& solver, const std::filesystem::path& file);

}  // namespace wurster::dem
