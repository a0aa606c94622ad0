#pragma once
// The complete state of a DemSolver, for bed files and checkpoint/restart: everything a
// solver needs to continue a run as if it had not stopped (particles with their spin, the
// forces of the last evaluation, the springs of every contact). Eigen and std only; the
// HDF5 file format is in bed_file.hpp.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "wurster/dem/contact_law.hpp"

namespace wurster::dem {

/// Springs of one particle-particle contact, seen from particle id_a (the tangential
/// spring of id_b is the negative).
struct PairSpring {
  std::uint64_t id_a = 0, id_b = 0;
  Eigen::Vector3d shear = Eigen::Vector3d::Zero();    ///< tangential spring xi, m
  Eigen::Vector3d rolling = Eigen::Vector3d::Zero();  ///< epsd rolling spring torque, N m
};

/// Springs of one particle-wall contact.
struct WallSpring {
  std::uint64_t id = 0;    ///< particle id
  std::int32_t wall = 0;   ///< index of the wall in the solver (order of add_wall)
  std::int32_t part = -1;  ///< SurfaceContact::part (triangle or profile segment)
  Eigen::Vector3d shear = Eigen::Vector3d::Zero();
  Eigen::Vector3d rolling = Eigen::Vector3d::Zero();
};

/// Everything of a DemSolver that changes during a run, in storage order.
struct DemState {
  double time = 0.0;       ///< simulated time, s
  std::uint64_t step = 0;  ///< caller's step counter (coupling steps); the solver ignores it
  std::vector<std::uint64_t> id;
  std::vector<Eigen::Vector3d> position, velocity, angular_velocity;  ///< m, m/s, rad/s
  std::vector<double> diameter, density;                              ///< m, kg/m3
  /// Contact force, contact torque and wall force of the last evaluation (N, N m, N): the
  /// first half kick after a restore uses them, as an uninterrupted run would.
  std::vector<Eigen::Vector3d> force, torque, wall_force;
  /// Positions at the last neighbour-list build and the builds so far (empty/0: none
  /// yet): with them a restored solver rebuilds and reorders at the same steps as the
  /// saved one would have, so a restart is bitwise exact.
  std::vector<Eigen::Vector3d> position_at_build;
  std::uint64_t builds = 0;
  /// Per-particle half skins of the last build (SkinModel::kPerParticle), m; empty for the
  /// uniform skin. Restored with position_at_build, so the rebuilt list is the saved one.
  std::vector<double> half_skin;
  std::vector<PairSpring> pairs;        ///< contacts with a non-zero spring
  std::vector<WallSpring> walls;        ///< wall contacts of the last evaluation
  std::vector<std::string> wall_names;  ///< names of the solver's walls, in order
  // Materials and sub-models of the run that wrote the state (for messages on load).
  Material particle, wall;
  PairCoefficients particle_particle, particle_wall;
  ContactModels models;
};

}  // namespace wurster::dem
