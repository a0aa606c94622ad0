#pragma once
// The DEM state of a checkpoint: everything DemSolver::advance reads from one call to the
// next, bit for bit, so that a restored solver continues exactly as the saved one would
// have: particles (id, position, velocity, spin, diameter, density, mass, inertia), the
// contact forces and torques of the last evaluation (advance reuses them), the Verlet
// list with each pair's history and the positions at its build (the next rebuild comes at
// the same step), the wall contact slots with their histories, the clock and counters.
// Not saved: the last per-pair results (recomputed in every force evaluation; only
// particle_contacts() reads them between steps) and moving-wall state (the vessel walls
// of geometry.* are static).

#include <filesystem>

#include "wurster/dem/dem_solver.hpp"
#include "wurster/node/checkpoint.hpp"

namespace wurster::dem {

/// Writes the solver's state as a state file.
void save_dem_state(const DemSolver& solver, const std::filesystem::path& file);

/// Replaces the solver's particles and contact state by those of a state file. The walls
/// and settings stay those the solver was built with (from the same config).
void load_dem_state(DemSolver& solver, const std::filesystem::path& file);

}  // namespace wurster::dem
