#pragma once
// The mapping of our config keys to LIGGGHTS 3.8 input commands (docs/dem-backends.md, the
// key table): the one place it is written. The LIGGGHTS backend (liggghts_backend.cpp) runs
// these commands; dem-node/bench/run-coater-liggghts.sh writes them with the liggghts_input
// tool (dem-node/bench/liggghts_input_main.cpp) for the speed comparison. No LIGGGHTS header here:
// the mapping and its refusals build and are tested without libliggghts.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/dem/contact_models.hpp"

namespace wurster::dem {

/// Where the case's files are and what the simulation box is: the caller writes them.
struct LiggghtsFiles {
  std::string data;                    ///< read_data file (write_liggghts_data)
  std::string stl_dir;                 ///< folder of the vessel's STL parts ("" without vessel)
  std::vector<std::string> stl_parts;  ///< part names, each stl_dir/NAME.stl
  std::size_t particles = 0;           ///< atoms in the data file (sets the neighbour style)
  /// The fix of the coupler's forces (fix external, whose callback a library caller sets);
  /// false for an input run by LIGGGHTS' own binary, which has no caller to set it.
  bool external_forces = true;
};

/// The refusals (ConfigError naming the key, the value and what LIGGGHTS offers) of a
/// validated run config for dem.backend = liggghts; nothing for a config it can run.
void check_liggghts_config(const config::Config& cfg);

/// The restitution to give LIGGGHTS for a contact of our restitution `e` so that its
/// Hertz damping (gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*), beta = ln e_L / sqrt(ln^2 e_L +
/// pi^2)) equals ours (eta = alpha sqrt(m* k_n), alpha = damping_for_restitution(e) of the
/// clipped law, docs/models/contact.md, damping): with S_n = 3/2 k_n, alpha = sqrt(5)
/// |beta|, so e_L = exp(-pi b / sqrt(1 - b^2)), b = alpha / sqrt(5). `damped` false (the
/// damping model none): 1. ConfigError when alpha >= sqrt(5) (no e_L gives it).
[[nodiscard]] double liggghts_restitution(double e, bool damped, const std::string& key);

/// The LIGGGHTS commands of a validated run config that check_liggghts_config passed, from
/// `atom_style` to the integrator, in order (no `run`): units, box from `files.data`,
/// materials (type 1 the particles, type 2 the walls), pair style, time step `dt`,
/// gravity, walls, the external-force fix `ext` (fix external pf/callback 1 1: the backend
/// sets its callback) and fix nve/sphere.
[[nodiscard]] std::vector<std::string> liggghts_commands(const config::Config& cfg,
                                                         const LiggghtsFiles& files, double dt);

/// A particle handed to LIGGGHTS (atom tag = its index + 1).
struct LiggghtsParticle {
  Eigen::Vector3d x, v, w;
  double diameter = 0.0, density = 0.0;
};

/// Writes a LIGGGHTS data file (atom_style granular: Atoms "tag type diameter density x y
/// z", Velocities "tag vx vy vz wx wy wz") of the particles, tags 1..n, with the box
/// [lower, upper]. Throws std::runtime_error naming the file when it cannot be written.
void write_liggghts_data(const std::string& path, const std::vector<LiggghtsParticle>& particles,
                         const Eigen::Vector3d& lower, const Eigen::Vector3d& upper);

}  // namespace wurster::dem
