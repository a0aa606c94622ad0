#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver_parts.hpp"
#include "wurster/dem/dem_solver.hpp"

namespace wurster::dem {

DemState DemSolver::state() const {
  DemState st;
  const std::size_t n = id_.size();
  st.time = time_;
  st.id = id_;
  st.position = x_;
  st.velocity = v_;
  st.angular_velocity = w_;
  st.diameter = d_;
  st.density = rho_;
  // Forces of the last evaluation; zeros when none was made yet (restore then recomputes).
  st.force = fc_;
  st.torque = tc_;
  st.wall_force = fw_;
  if (!forces_valid_) {
    st.force.clear();
    st.torque.clear();
    st.wall_force.clear();
  }
  if (row_start_.size() == n + 1) {
    st.position_at_build = x_built_;
    st.half_skin = half_skin_;  // empty for the uniform skin
  }
  st.builds = builds_;
  const bool rolling = !pair_rolling_.empty();
  if (row_start_.size() == n + 1) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
        const Eigen::Vector3d r = rolling ? pair_rolling_[p] : Eigen::Vector3d::Zero();
        if (pair_shear_[p] != Eigen::Vector3d::Zero() || r != Eigen::Vector3d::Zero()) {
          st.pairs.push_back(PairSpring{id_[i], id_[pair_j_[p]], pair_shear_[p], r});
        }
      }
    }
  }
  if (row_start_.size() != n + 1) {
    st.pairs = pending_.pairs;  // adopted, not yet built: the springs it came with
  }
  if (wall_start_.size() != n + 1) {
    st.walls = pending_.walls;
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q) {
        for (const auto& slot : wall_cand_[q].slot) {
          if (slot.used) {
            st.walls.push_back(WallSpring{id_[i], wall_cand_[q].wall, slot.part, slot.history.shear,
                                          slot.history.rolling});
          }
        }
      }
    }
  }
  for (const auto& w : walls_) {
    st.wall_names.push_back(w->name());
  }
  st.particle = s_.particle;
  st.wall = s_.wall;
  st.particle_particle = s_.particle_particle;
  st.particle_wall = s_.particle_wall;
  st.models = s_.law.models;
  return st;
}

void DemSolver::check_restorable(const DemState& st) const {
  const std::size_t n = st.id.size();
  auto check = [&](std::size_t size, std::size_t want, const char* what) {
    if (size != want) {
      throw std::invalid_argument(std::string("DEM state: ") + what + " has " +
                                  std::to_string(size) + " entries, expected " +
                                  std::to_string(want));
    }
  };
  check(st.position.size(), n, "position");
  check(st.velocity.size(), n, "velocity");
  check(st.angular_velocity.size(), n, "angular_velocity");
  check(st.diameter.size(), n, "diameter");
  check(st.density.size(), n, "density");
  if (!st.force.empty()) {
    check(st.force.size(), n, "force");
    check(st.torque.size(), n, "torque");
    check(st.wall_force.size(), n, "wall_force");
  }
  if (!st.walls.empty() || !st.wall_names.empty()) {
    std::vector<std::string> names;
    for (const auto& w : walls_) {
      names.push_back(w->name());
    }
    if (names != st.wall_names) {
      auto join = [](const std::vector<std::string>& v) {
        std::string s;
        for (const auto& x : v) {
          s += (s.empty() ? "" : ", ") + x;
        }
        return "[" + s + "]";
      };
      throw std::invalid_argument("DEM state: its walls " + join(st.wall_names) +
                                  " are not this solver's walls " + join(names) +
                                  " (the wall contact springs would attach to other walls)");
    }
  }
  if (!st.position_at_build.empty()) {
    check(st.position_at_build.size(), n, "position_at_build");
  }
  if (!st.half_skin.empty()) {
    check(st.half_skin.size(), n, "half_skin");
    for (const double h : st.half_skin) {
      if (!(h > 0.0) || !std::isfinite(h)) {
        throw std::invalid_argument("DEM state: half_skin holds " + std::to_string(h) +
                                    " m, expected a finite value > 0");
      }
    }
  }
}

void DemSolver::clear_particles() {
  for (auto* v : {&x_, &v_, &w_, &fc_, &tc_, &fw_, &f_ext_, &f_ext_end_, &x_built_, &gf_, &gt_,
                  &pair_shear_, &pair_rolling_}) {
    v->clear();
  }
  for (auto* v : {&d_, &rho_, &m_, &inertia_}) {
    v->clear();
  }
  for (auto* v : {&id_table_, &row_start_, &pair_i_, &pair_j_, &pair_slot_, &out_start_,
                  &block_start_, &part_start_, &wall_start_}) {
    v->clear();
  }
  id_.clear();
  out_.clear();
  pair_live_.clear();
  wall_cand_.clear();
  interpolate_ = false;
  max_diameter_ = 0.0;
  contacts_ = 0;
  ghost_.clear();
}

void DemSolver::adopt(const DemState& local, std::vector<char> ghost) {
  check_restorable(local);
  const std::size_t n = local.id.size();
  if (ghost.size() != n) {
    throw std::invalid_argument("DEM adopt: " + std::to_string(ghost.size()) + " ghost flags for " +
                                std::to_string(n) + " particles");
  }
  clear_particles();
  for (std::size_t i = 0; i < n; ++i) {
    add_particle(local.id[i], local.position[i], local.velocity[i], local.diameter[i],
                 local.density[i], local.angular_velocity[i]);
  }
  // With forces (those of the last evaluation: a restored state dealt to the ranks, or
  // the particles of a running decomposition) the next advance builds the list and does
  // not evaluate again; without (add_particle made them invalid) it evaluates.
  if (!local.force.empty()) {
    fc_ = local.force;
    tc_ = local.torque;
    fw_ = local.wall_force;
    forces_valid_ = true;
  }
  ghost_ = std::move(ghost);
  pending_ = DemState{};
  pending_.pairs = local.pairs;
  pending_.walls = local.walls;
  rebuild_needed_ = true;
}

void DemSolver::restore(const DemState& st) {
  check_restorable(st);
  const std::size_t n = st.id.size();
  const bool forces = !st.force.empty();
  const bool at_build = !st.position_at_build.empty();
  // Whatever the solver held is replaced (a solver built from a config has its inserted
  // particles already).
  clear_particles();
  for (std::size_t i = 0; i < n; ++i) {
    add_particle(st.id[i], st.position[i], st.velocity[i], st.diameter[i], st.density[i],
                 st.angular_velocity[i]);
  }
  time_ = st.time;
  if (floor_ != nullptr) {
    floor_->set_time(time_);
  }
  // The list as the saved solver built it (from the positions at its last build, so the
  // next rebuild comes at the same step), in the state's order (no reordering now: the
  // forces below are indexed by it); then the springs of every listed contact.
  if (at_build) {
    x_ = st.position_at_build;
  }
  const int sort = s_.sort_interval;
  s_.sort_interval = 0;
  // Per-particle skins: those of the saved build (from the velocities then, not now), so
  // the list and the next rebuild are the saved solver's. Without them (a state of a
  // uniform run, or of none built yet) they are chosen from the velocities now.
  keep_skins_ = s_.skin_model == SkinModel::kPerParticle && at_build && !st.half_skin.empty();
  if (keep_skins_) {
    half_skin_ = st.half_skin;
  }
  build_neighbours();
  keep_skins_ = false;
  s_.sort_interval = sort;
  if (at_build) {
    x_ = st.position;
    x_built_ = st.position_at_build;
  }
  builds_ = at_build ? st.builds : st.builds + 1;
  restore_springs(st);
  if (forces) {
    fc_ = st.force;
    tc_ = st.torque;
    fw_ = st.wall_force;
    forces_valid_ = true;
  }
}

void DemSolver::restore_springs(const DemState& st) {
  const bool rolling = !pair_rolling_.empty();
  for (const auto& ps : st.pairs) {
    const std::size_t a = find_index(ps.id_a), b = find_index(ps.id_b);
    if (a == static_cast<std::size_t>(-1) || b == static_cast<std::size_t>(-1)) {
      throw std::invalid_argument(
          "DEM state: a contact names unknown particle id " +
          std::to_string(a == static_cast<std::size_t>(-1) ? ps.id_a : ps.id_b));
    }
    const std::size_t i = std::min(a, b), j = std::max(a, b);
    const double sign = a < b ? 1.0 : -1.0;
    const auto first = pair_j_.begin() + row_start_[i], last = pair_j_.begin() + row_start_[i + 1];
    const auto it = std::lower_bound(first, last, static_cast<std::uint32_t>(j));
    if (it == last || *it != j) {
      // Farther apart than R_i + R_j + skin: not in contact, nothing to carry.
      continue;
    }
    const auto p = static_cast<std::size_t>(it - pair_j_.begin());
    pair_shear_[p] = sign * ps.shear;
    if (rolling) {
      pair_rolling_[p] = sign * ps.rolling;
    }
  }
  for (const auto& ws : st.walls) {
    const std::size_t i = find_index(ws.id);
    if (i == static_cast<std::size_t>(-1)) {
      throw std::invalid_argument("DEM state: a wall contact names unknown particle id " +
                                  std::to_string(ws.id));
    }
    for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q) {
      WallCandidate& c = wall_cand_[q];
      if (c.wall != ws.wall) {
        continue;
      }
      for (auto& slot : c.slot) {
        if (!slot.used) {
          slot = WallSlot{ws.part, true, ContactHistory{ws.shear, ws.rolling}};
          break;
        }
      }
    }
  }
}

}  // namespace wurster::dem
