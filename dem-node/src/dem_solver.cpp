#include "wurster/dem/dem_solver.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace wurster::dem {

double tsuji_alpha(double restitution) {
  if (!(restitution > 0.0 && restitution <= 1.0)) {
    throw std::invalid_argument("restitution " + std::to_string(restitution) +
                                " is outside (0, 1]");
  }
  const double l = std::log(restitution);
  return std::sqrt(5.0) * std::abs(l) / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

double rayleigh_time(double radius, double density, double youngs_modulus, double poisson_ratio) {
  const double shear = youngs_modulus / (2.0 * (1.0 + poisson_ratio));
  return std::numbers::pi * radius * std::sqrt(density / shear) /
         (0.1631 * poisson_ratio + 0.8766);
}

double hertz_contact_time(double m_eff, double r_eff, double e_eff, double v) {
  return 2.86827 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2);
}

DemSolver::DemSolver(DemSettings settings) : s_(std::move(settings)) {
  if (s_.floor.enabled) {
    floor_alpha_ = tsuji_alpha(s_.floor.restitution);
  }
}

void DemSolver::add_particle(std::uint64_t id, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& velocity, double diameter, double density) {
  if (!index_.emplace(id, id_.size()).second) {
    throw std::invalid_argument("duplicate particle id " + std::to_string(id));
  }
  id_.push_back(id);
  x_.push_back(position);
  v_.push_back(velocity);
  a_.emplace_back(Eigen::Vector3d::Zero());
  f_ext_.emplace_back(Eigen::Vector3d::Zero());
  f_ext_end_.emplace_back(Eigen::Vector3d::Zero());
  d_.push_back(diameter);
  rho_.push_back(density);
  m_.push_back(density * std::numbers::pi * diameter * diameter * diameter / 6.0);
}

void DemSolver::set_external_forces(std::span<const std::uint64_t> ids,
                                    std::span<const double> force,
                                    std::span<const double> force_end) {
  if (force.size() != 3 * ids.size() || (!force_end.empty() && force_end.size() != force.size())) {
    throw std::invalid_argument("force arrays do not match the id count");
  }
  for (auto& f : f_ext_) {
    f.setZero();
  }
  interpolate_ = !force_end.empty();
  for (auto& f : f_ext_end_) {
    f.setZero();
  }
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto it = index_.find(ids[k]);
    if (it == index_.end()) {
      throw std::invalid_argument("unknown particle id " + std::to_string(ids[k]));
    }
    f_ext_[it->second] = Eigen::Vector3d(force[3 * k], force[3 * k + 1], force[3 * k + 2]);
    if (interpolate_) {
      f_ext_end_[it->second] =
          Eigen::Vector3d(force_end[3 * k], force_end[3 * k + 1], force_end[3 * k + 2]);
    }
  }
  compute_accelerations(0.0);
}

Eigen::Vector3d DemSolver::floor_force(std::size_t i) const {
  if (!s_.floor.enabled) {
    return Eigen::Vector3d::Zero();
  }
  const double r = 0.5 * d_[i];
  const double overlap = r - (x_[i].z() - s_.floor.height);
  if (overlap <= 0.0) {
    return Eigen::Vector3d::Zero();
  }
  // Rigid wall: 1/E* = (1 - nu^2)/E (physics.md 2.1); R* = R, m* = m.
  const double e_eff = s_.youngs_modulus / (1.0 - s_.poisson_ratio * s_.poisson_ratio);
  const double k_hertz = 4.0 / 3.0 * e_eff * std::sqrt(r);
  // Tsuji et al. (1992): repulsive F_n = K delta^(3/2) + eta d(delta)/dt (damping opposes the
  // overlap rate), eta = alpha sqrt(m K) delta^(1/4); physics.md 2.3 writes it with the
  // opposite sign convention for F_n.
  const double eta = floor_alpha_ * std::sqrt(m_[i] * k_hertz) * std::pow(overlap, 0.25);
  const double overlap_rate = -v_[i].z();
  const double fn = k_hertz * std::pow(overlap, 1.5) + eta * overlap_rate;
  return Eigen::Vector3d(0.0, 0.0, fn);
}

void DemSolver::compute_accelerations(double fraction) {
  for (std::size_t i = 0; i < id_.size(); ++i) {
    Eigen::Vector3d f = f_ext_[i];
    if (interpolate_) {
      f += fraction * (f_ext_end_[i] - f_ext_[i]);
    }
    f += floor_force(i);
    a_[i] = s_.gravity + f / m_[i];
  }
}

void DemSolver::advance(double dt, std::uint32_t substeps) {
  for (std::uint32_t k = 0; k < substeps; ++k) {
    // Velocity Verlet; the damping force is evaluated with the half-step velocity.
    for (std::size_t i = 0; i < id_.size(); ++i) {
      v_[i] += 0.5 * dt * a_[i];
      x_[i] += dt * v_[i];
    }
    compute_accelerations(static_cast<double>(k + 1) / substeps);
    for (std::size_t i = 0; i < id_.size(); ++i) {
      v_[i] += 0.5 * dt * a_[i];
    }
    time_ += dt;
  }
}

double DemSolver::recommended_dt() const {
  double t = 1e300;
  for (std::size_t i = 0; i < id_.size(); ++i) {
    t = std::min(t, 0.2 * rayleigh_time(0.5 * d_[i], rho_[i], s_.youngs_modulus, s_.poisson_ratio));
  }
  return t;
}

}  // namespace wurster::dem
