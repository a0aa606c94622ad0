#include "wurster/dem/dem_solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace wurster::dem {

DemSolver::DemSolver(DemSettings settings) : s_(std::move(settings)) {
  pp_ = make_material_pair(s_.particle, s_.particle, s_.particle_particle, s_.law);
  pw_ = make_material_pair(s_.particle, s_.wall, s_.particle_wall, s_.law);
  if (!(s_.skin >= 0.0)) {
    throw std::invalid_argument("neighbour skin must be >= 0");
  }
  if (s_.skin_model == SkinModel::kPerParticle) {
    if (!(s_.skin_steps > 0.0)) {
      throw std::invalid_argument(
          "per-particle skins: skin_steps (dem.neighbor.per_particle.steps) must be > 0, got " +
          std::to_string(s_.skin_steps));
    }
    if (!(s_.skin_max_half >= 0.5 * s_.skin)) {
      throw std::invalid_argument(
          "per-particle skins: skin_max_half (dem.neighbor.per_particle.max_half_skin) must be "
          ">= skin/2 = " +
          std::to_string(0.5 * s_.skin) + " m (dem.neighbor.skin " + std::to_string(s_.skin) +
          " m), got " + std::to_string(s_.skin_max_half) + " m");
    }
    if (!(s_.skin_min_fraction > 0.0 && s_.skin_min_fraction <= 1.0)) {
      throw std::invalid_argument(
          "per-particle skins: skin_min_fraction (dem.neighbor.per_particle.min_fraction) "
          "must be in (0, 1], got " +
          std::to_string(s_.skin_min_fraction));
    }
  }
  if (s_.sort_interval < 0) {
    throw std::invalid_argument("sort interval must be >= 0");
  }
  threads_ = s_.threads > 0 ? s_.threads : omp_get_num_procs();
  pair_busy_.assign(static_cast<std::size_t>(std::max(threads_, 1)), 0.0);
  if (!(s_.floor.amplitude >= 0.0) || (s_.floor.amplitude > 0.0 && !(s_.floor.frequency > 0.0))) {
    throw std::invalid_argument(
        "floor oscillation: amplitude must be >= 0 and, when > 0, "
        "the frequency > 0");
  }
  if (s_.cylinder.enabled && !(s_.cylinder.radius > 0.0)) {
    throw std::invalid_argument("cylinder wall: radius must be > 0");
  }
  add_settings_walls();
}

namespace {
/// Fibonacci hashing of a particle id into a table of 2^bits slots.
inline std::size_t id_hash(std::uint64_t id, std::size_t mask) {
  return static_cast<std::size_t>((id * 0x9E3779B97F4A7C15ull) >> 20) & mask;
}
}  // namespace

std::size_t DemSolver::find_index(std::uint64_t id) const {
  if (id_table_.empty()) {
    return static_cast<std::size_t>(-1);
  }
  const std::size_t mask = id_table_.size() - 1;
  for (std::size_t h = id_hash(id, mask);; h = (h + 1) & mask) {
    const std::uint32_t k = id_table_[h];
    if (k == kEmpty) {
      return static_cast<std::size_t>(-1);
    }
    if (id_[k] == id) {
      return k;
    }
  }
}

void DemSolver::insert_index(std::uint64_t id, std::size_t index) {
  // Keep the load at most 1/2 (short probes); rehash into a table twice the size.
  if (2 * (index + 1) > id_table_.size()) {
    std::size_t cap = 16;
    while (cap < 4 * (index + 1)) {
      cap *= 2;
    }
    id_table_.assign(cap, kEmpty);
    for (std::size_t k = 0; k < index; ++k) {
      insert_index(id_[k], k);
    }
  }
  const std::size_t mask = id_table_.size() - 1;
  std::size_t h = id_hash(id, mask);
  while (id_table_[h] != kEmpty) {
    h = (h + 1) & mask;
  }
  id_table_[h] = static_cast<std::uint32_t>(index);
}

void DemSolver::add_particle(std::uint64_t id, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& velocity, double diameter, double density,
                             const Eigen::Vector3d& angular_velocity) {
  if (find_index(id) != static_cast<std::size_t>(-1)) {
    throw std::invalid_argument("duplicate particle id " + std::to_string(id));
  }
  if (id_.size() >= std::size_t{0xfffffffeu}) {
    throw std::invalid_argument("more than 2^32 - 2 particles");
  }
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  id_.push_back(id);
  insert_index(id, id_.size() - 1);
  x_.push_back(position);
  v_.push_back(velocity);
  w_.push_back(angular_velocity);
  for (auto* arr : {&fc_, &tc_, &fw_}) {
    arr->push_back(zero);
  }
  if (!f_ext_.empty()) {
    f_ext_.push_back(zero);
  }
  if (!f_ext_end_.empty()) {
    f_ext_end_.push_back(zero);
  }
  x_built_.push_back(position);
  if (!ghost_.empty()) {
    ghost_.push_back(0);
  }
  if (s_.skin_model == SkinModel::kPerParticle) {
    half_skin_.push_back(0.5 * s_.skin);  // chosen at the next build
  }
  d_.push_back(diameter);
  rho_.push_back(density);
  const double m = density * std::numbers::pi * diameter * diameter * diameter / 6.0;
  m_.push_back(m);
  // Solid sphere: I = 2/5 m R^2.
  inertia_.push_back(0.4 * m * 0.25 * diameter * diameter);
  max_diameter_ = std::max(max_diameter_, diameter);
  forces_valid_ = false;
  rebuild_needed_ = true;
}

void DemSolver::set_external_forces(std::span<const std::uint64_t> ids,
                                    std::span<const double> force,
                                    std::span<const double> force_end) {
  if (force.size() != 3 * ids.size() || (!force_end.empty() && force_end.size() != force.size())) {
    throw std::invalid_argument("force arrays do not match the id count");
  }
  std::vector<std::size_t> idx(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    idx[k] = find_index(ids[k]);
    if (idx[k] == static_cast<std::size_t>(-1)) {
      throw std::invalid_argument("unknown particle id " + std::to_string(ids[k]));
    }
  }
  f_ext_.assign(id_.size(), Eigen::Vector3d::Zero());
  interpolate_ = !force_end.empty();
  if (interpolate_) {
    f_ext_end_.assign(id_.size(), Eigen::Vector3d::Zero());
  } else {
    f_ext_end_.clear();
    f_ext_end_.shrink_to_fit();
  }
  for (std::size_t k = 0; k < ids.size(); ++k) {
    f_ext_[idx[k]] = Eigen::Vector3d(force[3 * k], force[3 * k + 1], force[3 * k + 2]);
    if (interpolate_) {
      f_ext_end_[idx[k]] =
          Eigen::Vector3d(force_end[3 * k], force_end[3 * k + 1], force_end[3 * k + 2]);
    }
  }
}

double DemSolver::recommended_dt() const {
  double t = 1e300;
  for (std::size_t i = 0; i < id_.size(); ++i) {
    t = std::min(t, 0.2 * rayleigh_time(0.5 * d_[i], rho_[i], s_.particle.youngs_modulus,
                                        s_.particle.poisson_ratio));
  }
  return t;
}

TimeStepCheck DemSolver::check_time_step(double dt, double impact_speed) const {
  TimeStepCheck c;
  c.dt = dt;
  c.impact_speed = impact_speed;
  c.rayleigh = recommended_dt() / 0.2;
  c.hertz = 1e300;
  // Contacts are possible only with two particles or one particle and a wall.
  const bool contacts = id_.size() > 1 || (!id_.empty() && !walls_.empty());
  if (contacts) {
    for (std::size_t i = 0; i < id_.size(); ++i) {
      const double r = 0.5 * d_[i];
      // The normal model's shortest contact: with an identical partner and, if there are
      // walls, with a wall (e.g. docs/models/contact.md, elastic head-on impact).
      for_each_type(NormalModels{}, [&]<class N>() {
        if (s_.law.models.normal == N::kId) {
          c.hertz =
              std::min(c.hertz, N::shortest_contact_time(
                                    m_[i], r, pp_, walls_.empty() ? nullptr : &pw_, impact_speed));
        }
      });
    }
  }
  const double steps = c.hertz / dt;
  std::ostringstream os;
  os << "DEM step " << dt << " s is " << dt / c.rayleigh << " of the Rayleigh time " << c.rayleigh
     << " s";
  if (contacts) {
    os << " and resolves the shortest contact (" << c.hertz << " s at " << impact_speed
       << " m/s) with " << steps << " steps";
  }
  // docs/models/contact.md, time step: common practice is 0.1-0.2 of the Rayleigh time and 20-50
  // steps per contact; beyond half the Rayleigh time or under 5 steps per contact the overlap
  // overshoots by a large fraction and energy is not conserved.
  c.refuse = dt > 0.5 * c.rayleigh || (contacts && steps < 5.0);
  c.warn = dt > 0.2 * c.rayleigh || (contacts && steps < 20.0);
  os << (c.refuse ? " (limits: <= 0.5 Rayleigh time, >= 5 steps per contact)"
         : c.warn ? " (recommended: <= 0.2 Rayleigh time, >= 20 steps per contact)"
                  : "");
  c.message = os.str();
  return c;
}

Eigen::Vector3d DemSolver::wall_force(std::size_t i) const { return fw_[i]; }

}  // namespace wurster::dem
