#pragma once
// Soft-sphere DEM kernel: spheres with translational and rotational degrees of freedom
// under gravity, an external force per particle (drag and pressure-gradient force from the
// coupler), particle-particle contacts and particle-wall contacts against
// geometry::Surface walls (a rigid floor plane among them).
//
// Contact law: composed of named sub-models (contact_models.hpp, contact_law.hpp) with
// separate particle-particle and particle-wall material pairs.
// Neighbour search: linked cells of size (largest diameter + skin) with a Verlet list of
// pairs closer than R_i + R_j + skin, rebuilt when a particle moved more than skin/2, so
// polydisperse beds are handled exactly.
// Per-contact state (tangential spring, rolling spring) lives with the pair in the list
// and is carried over to the new list at each rebuild.
// Threads (OpenMP): each pair is computed once by the thread owning its first particle and
// stored with the pair; each particle then sums its own pairs in a fixed order. No atomics,
// so the result is bitwise the same for any thread count.
// Integration: velocity Verlet for translation and rotation, one force evaluation per step.
// Depends on Eigen, OpenMP and the standard library only.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "wurster/dem/contact_law.hpp"
#include "wurster/geometry/surface.hpp"

namespace wurster::dem {

/// Tsuji damping coefficient alpha for a restitution coefficient e in (0, 1]
/// (physics.md 2.3: alpha = sqrt(5) |ln e| / sqrt(ln^2 e + pi^2), the algebraic identity
/// of Tsuji et al. 1992 with the Hertz-Mindlin damping of LIGGGHTS).
[[nodiscard]] double tsuji_alpha(double restitution);

/// Damping ratio zeta = |ln e| / sqrt(ln^2 e + pi^2) of a linear spring-dashpot with
/// restitution e (exact solution of the damped oscillator); eta = 2 zeta sqrt(m k).
[[nodiscard]] double linear_damping_ratio(double restitution);

/// Rayleigh time step of a sphere of radius r (physics.md 2.7).
[[nodiscard]] double rayleigh_time(double radius, double density, double youngs_modulus,
                                   double poisson_ratio);

/// Hertz contact duration of an elastic impact at relative speed v (physics.md 2.6):
/// t_c = 2.86827 (m*^2 / (R* E*^2 v))^(1/5).
[[nodiscard]] double hertz_contact_time(double m_eff, double r_eff, double e_eff, double v);

/// A horizontal rigid plane z = height, particles above it.
struct Floor {
  bool enabled = false;  ///< no floor when false
  double height = 0.0;   ///< m
};

/// Four vertical side walls x = lower.x, upper.x and y = lower.y, upper.y (a box with the
/// floor as its bottom).
struct Box {
  bool enabled = false;                                ///< no side walls when false
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();     ///< m (z unused)
  Eigen::Vector3d upper = Eigen::Vector3d::Ones();     ///< m (z unused)
};

/// Material, contact-law, field and numerical settings.
struct DemSettings {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< m/s2
  Material particle{1e7, 0.3, false};        ///< pellet material
  Material wall{0.0, 0.3, true};             ///< wall material (rigid by default)
  PairCoefficients particle_particle{0.85, 0.38, 0.0};  ///< e, mu_s, mu_r between particles
  PairCoefficients particle_wall{0.6, 0.6, 0.0};        ///< e, mu_s, mu_r particle-wall
  ContactLawSettings law;                    ///< sub-models and linear-spring parameters
  Floor floor;                               ///< optional floor plane (a wall)
  Box box;                                   ///< optional side walls
  double skin = 2.5e-4;                      ///< Verlet skin, m (>= 0)
  int threads = 1;                           ///< OpenMP threads; 0 = all cores
};

/// Result of the time-step check against the Rayleigh and Hertz times (physics.md 2.7).
struct TimeStepCheck {
  double dt = 0.0;              ///< the step checked, s
  double rayleigh = 0.0;        ///< smallest Rayleigh time, s
  double hertz = 0.0;           ///< shortest Hertz contact time at the given speed, s
  double impact_speed = 0.0;    ///< relative impact speed used for the Hertz time, m/s
  bool refuse = false;          ///< dt > 0.5 Rayleigh or fewer than 5 steps per contact
  bool warn = false;            ///< dt > 0.2 Rayleigh or fewer than 20 steps per contact
  std::string message;          ///< the numbers, for a warning or an error
};

/// Particle arrays (structure of arrays), walls, contacts and the integrator.
class DemSolver {
 public:
  /// Builds an empty system; throws std::invalid_argument for bad material coefficients.
  explicit DemSolver(DemSettings settings);

  /// Adds a particle; ids must be unique (std::invalid_argument otherwise).
  void add_particle(std::uint64_t id, const Eigen::Vector3d& position,
                    const Eigen::Vector3d& velocity, double diameter, double density,
                    const Eigen::Vector3d& angular_velocity = Eigen::Vector3d::Zero());

  /// Adds a wall (particle-wall material pair); the solver advances moving walls.
  void add_wall(std::shared_ptr<geometry::Surface> wall);

  /// Sets the external force of each listed particle (N), held until the next call.
  /// Throws std::invalid_argument naming the first unknown id. Particles not listed keep
  /// a zero external force. `force_end`, if not empty, is the force at the end of the
  /// next advance() interval: the force then varies linearly across the substeps.
  void set_external_forces(std::span<const std::uint64_t> ids, std::span<const double> force,
                           std::span<const double> force_end = {});

  /// Advances `substeps` steps of `dt` each.
  void advance(double dt, std::uint32_t substeps);

  /// Number of particles.
  [[nodiscard]] std::size_t size() const { return id_.size(); }
  /// Particle ids, in storage order.
  [[nodiscard]] const std::vector<std::uint64_t>& ids() const { return id_; }
  /// Centre positions, m.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& positions() const { return x_; }
  /// Velocities, m/s.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& velocities() const { return v_; }
  /// Angular velocities, rad/s.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& angular_velocities() const { return w_; }
  /// Diameters, m.
  [[nodiscard]] const std::vector<double>& diameters() const { return d_; }
  /// Densities, kg/m3.
  [[nodiscard]] const std::vector<double>& densities() const { return rho_; }
  /// Masses, kg.
  [[nodiscard]] const std::vector<double>& masses() const { return m_; }
  /// Simulated time advanced so far, s.
  [[nodiscard]] double time() const { return time_; }
  /// Largest stable-ish DEM step: 0.2 of the smallest Rayleigh time (physics.md 2.7 practice).
  [[nodiscard]] double recommended_dt() const;
  /// Checks dt against the Rayleigh time and the Hertz time at `impact_speed` (m/s).
  [[nodiscard]] TimeStepCheck check_time_step(double dt, double impact_speed) const;
  /// Wall contact force on particle i at the last force evaluation, N.
  [[nodiscard]] Eigen::Vector3d wall_force(std::size_t i) const;
  /// Kept for older callers: the wall force (the floor is a wall).
  [[nodiscard]] Eigen::Vector3d floor_force(std::size_t i) const { return wall_force(i); }
  /// Total contact force (particles and walls) on particle i at the last evaluation, N.
  [[nodiscard]] Eigen::Vector3d contact_force(std::size_t i) const { return fc_[i]; }
  /// Total contact torque on particle i at the last evaluation, N m.
  [[nodiscard]] Eigen::Vector3d contact_torque(std::size_t i) const { return tc_[i]; }
  /// Particle pairs overlapping at the last force evaluation.
  [[nodiscard]] std::size_t particle_contacts() const;
  /// Pairs in the Verlet list.
  [[nodiscard]] std::size_t neighbour_pairs() const { return pair_j_.size(); }
  /// Neighbour-list builds so far.
  [[nodiscard]] std::uint64_t neighbour_builds() const { return builds_; }
  /// Threads used by the force loop.
  [[nodiscard]] int threads() const { return threads_; }
  /// Settings in force.
  [[nodiscard]] const DemSettings& settings() const { return s_; }

 private:
  friend struct DemStateAccess;  // checkpoint save/restore (dem-node/src/dem_checkpoint.cpp)
  void build_neighbours();
  void compute_forces(double dt_history);
  template <NormalModel N, RollingModel R>
  void compute_forces_impl(double dt_history);
  void update_accelerations(double fraction);

  DemSettings s_;
  MaterialPair pp_, pw_;
  int threads_ = 1;
  bool parallel_ = false;  // threads_ > 1 and enough particles to be worth it
  double time_ = 0.0;
  std::vector<std::shared_ptr<geometry::Surface>> walls_;
  // Per particle.
  std::vector<std::uint64_t> id_;
  std::vector<Eigen::Vector3d> x_, v_, w_, a_, alpha_, f_ext_, f_ext_end_, fc_, tc_, fw_;
  std::vector<Eigen::Vector3d> x_built_;  // positions at the last neighbour build
  std::vector<double> d_, rho_, m_, inertia_;
  std::unordered_map<std::uint64_t, std::size_t> index_;
  bool interpolate_ = false;
  bool forces_valid_ = false;
  bool rebuild_needed_ = true;
  double max_diameter_ = 0.0;
  std::uint64_t builds_ = 0;
  // Verlet list of pairs (i, j > i), rows by i sorted by j (CSR), with the history and
  // the last result of each pair; reverse index: for each j the pairs (i < j) naming it.
  std::vector<std::size_t> row_start_;
  std::vector<std::uint32_t> pair_j_;
  std::vector<ContactHistory> pair_hist_;
  std::vector<ContactResult> pair_out_;
  std::vector<std::size_t> rev_start_, rev_pair_;
  // Particle-wall contacts of each particle: up to kWallSlots, keyed by (wall, part) so a
  // sphere touching two faces of one mesh keeps two histories.
  struct WallSlot {
    std::int32_t wall = -1;  // index in walls_, -1 = free
    std::int32_t part = -1;  // SurfaceContact::part
    ContactHistory history;
  };
  static constexpr std::size_t kWallSlots = 4;
  std::vector<WallSlot> wall_slots_;  // [particle * kWallSlots + k]
};

}  // namespace wurster::dem
