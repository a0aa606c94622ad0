#pragma once
// Parts of DemSolver that more than one of its source files need (not installed): the
// vibrating floor and the sums of what a particle gets as j.
//   dem_solver.cpp       construction, the particle table, external forces, time-step checks
//   contact_setup.cpp    material pairs and damping from restitution
//   neighbour_list.cpp   the Verlet list and wall candidates, reordering
//   pair_contacts.cpp    the particle-particle pass
//   walls.cpp            the walls of the settings and the particle-wall pass
//   integrator.cpp       velocity Verlet and the stepping loop (one parallel region)
//   state_io.cpp         state() and restore()

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "wurster/dem/dem_solver.hpp"

namespace wurster::dem {

/// The floor plane z = z0 + A sin(2 pi f t), moving with dz/dt = 2 pi f A cos(2 pi f t):
/// the solver sets t (set_time) to the time its positions are at before each force
/// evaluation, so the floor follows the solver clock exactly (also after a restore).
class OscillatingFloor final : public geometry::Surface {
 public:
  OscillatingFloor(double z0, double amplitude, double frequency)
      : z0_(z0), a_(amplitude), w_(2.0 * std::numbers::pi * frequency) {}
  [[nodiscard]] const std::string& name() const override { return name_; }
  void set_time(double t) {
    z_ = z0_ + a_ * std::sin(w_ * t);
    vz_ = a_ * w_ * std::cos(w_ * t);
  }
  [[nodiscard]] std::optional<geometry::SurfaceContact> nearest(
      const Eigen::Vector3d& x, double max_distance) const override {
    const double d = x.z() - z_;
    if (d > max_distance) {
      return std::nullopt;
    }
    geometry::SurfaceContact c;
    c.point = Eigen::Vector3d(x.x(), x.y(), z_);
    c.normal = Eigen::Vector3d::UnitZ();
    c.distance = std::max(d, 0.0);
    c.velocity = Eigen::Vector3d(0.0, 0.0, vz_);
    return c;
  }
  [[nodiscard]] bool crosses(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override {
    return (a.z() - z_) * (b.z() - z_) <= 0.0;
  }

 private:
  double z0_, a_, w_;
  double z_ = z0_, vz_ = 0.0;
  std::string name_ = "floor";  // the same name as the fixed floor (state files match)
};

// Inlined: called once per particle and step from two sweeps.
[[gnu::always_inline]] inline void DemSolver::pair_sums(std::uint32_t i, Eigen::Vector3d& f,
                                                        Eigen::Vector3d& t) {
  Eigen::Vector3d gf = gf_[i], gt = gt_[i];
  if (out_start_[i + 1] > out_start_[i]) {
    for (std::uint32_t k = out_start_[i]; k < out_start_[i + 1]; ++k) {
      gf -= out_[k].force;
      gt += out_[k].torque_j;
    }
  }
  gf_[i].setZero();
  gt_[i].setZero();
  f = fc_[i] + gf;
  t = tc_[i] + gt;
}

}  // namespace wurster::dem
