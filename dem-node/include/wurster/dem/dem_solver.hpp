#pragma once
// Soft-sphere DEM kernel, first slice: particles under gravity and an external force per
// particle (drag and pressure-gradient force from the coupler), with a rigid floor plane.
// The floor contact is Hertz normal force with Tsuji damping (physics.md 2.2-2.3); particle-
// particle contacts, friction and rolling resistance come with the full contact law.
// Integration: velocity Verlet (second order), forces re-evaluated once per step.
// Depends on Eigen and the standard library only.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace wurster::dem {

/// Tsuji damping coefficient alpha for a restitution coefficient e in (0, 1]
/// (physics.md 2.3: alpha = sqrt(5) |ln e| / sqrt(ln^2 e + pi^2), the algebraic identity
/// of Tsuji et al. 1992 with the Hertz-Mindlin damping of LIGGGHTS).
[[nodiscard]] double tsuji_alpha(double restitution);

/// Rayleigh time step of a sphere of radius r (physics.md 2.7).
[[nodiscard]] double rayleigh_time(double radius, double density, double youngs_modulus,
                                   double poisson_ratio);

/// Hertz contact duration of an elastic impact at relative speed v (physics.md 2.6):
/// t_c = 2.86827 (m*^2 / (R* E*^2 v))^(1/5).
[[nodiscard]] double hertz_contact_time(double m_eff, double r_eff, double e_eff, double v);

/// A horizontal rigid plane z = height, particles above it.
struct Floor {
  bool enabled = false;      ///< no floor when false
  double height = 0.0;       ///< m
  double restitution = 0.6;  ///< particle-wall e in (0, 1]
};

/// Material and field settings.
struct DemSettings {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< m/s2
  double youngs_modulus = 1e7;               ///< Pa, particles (the wall is rigid)
  double poisson_ratio = 0.3;                ///< -
  Floor floor;                               ///< optional floor plane
};

/// Particle arrays (structure of arrays) and the integrator.
class DemSolver {
 public:
  /// Builds an empty system.
  explicit DemSolver(DemSettings settings);

  /// Adds a particle; ids must be unique (std::invalid_argument otherwise).
  void add_particle(std::uint64_t id, const Eigen::Vector3d& position,
                    const Eigen::Vector3d& velocity, double diameter, double density);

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
  [[nodiscard]] const std::vector<std::uint64_t>& ids() const { return id_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& positions() const { return x_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& velocities() const { return v_; }
  [[nodiscard]] const std::vector<double>& diameters() const { return d_; }
  [[nodiscard]] const std::vector<double>& densities() const { return rho_; }
  /// Simulated time advanced so far, s.
  [[nodiscard]] double time() const { return time_; }
  /// Largest stable-ish DEM step: 0.2 of the smallest Rayleigh time (physics.md 2.7 practice).
  [[nodiscard]] double recommended_dt() const;
  /// Current total (contact) force on particle i from the floor, N (for tests/diagnostics).
  [[nodiscard]] Eigen::Vector3d floor_force(std::size_t i) const;

 private:
  void compute_accelerations(double fraction);

  DemSettings s_;
  double floor_alpha_ = 0.0;
  double time_ = 0.0;
  std::vector<std::uint64_t> id_;
  std::vector<Eigen::Vector3d> x_, v_, a_, f_ext_, f_ext_end_;
  std::vector<double> d_, rho_, m_;
  std::unordered_map<std::uint64_t, std::size_t> index_;
  bool interpolate_ = false;
};

}  // namespace wurster::dem
