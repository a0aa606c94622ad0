#include "wurster/dem/dem_checkpoint.hpp"

#include <string>

namespace wurster::dem {

namespace {

std::vector<double> flat(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int d = 0; d < 3; ++d) {
      out[3 * i + static_cast<std::size_t>(d)] = v[i][d];
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> vec3(const std::vector<double>& f, std::size_t n,
                                  const std::string& what, const std::string& path) {
  if (f.size() != 3 * n) {
    throw node::CheckpointError("DEM state '" + path + "': " + what + " has " +
                                std::to_string(f.size()) + " values, expected 3 x " +
                                std::to_string(n));
  }
  std::vector<Eigen::Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = Eigen::Vector3d(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
  }
  return out;
}

template <class T>
std::vector<std::uint64_t> as_u64(const std::vector<T>& v) {
  return std::vector<std::uint64_t>(v.begin(), v.end());
}

}  // namespace

struct DemStateAccess {
  static void save(const DemSolver& s, node::StateWriter& w) {
    w.add("format", 1.0);
    w.add("id", std::span<const std::uint64_t>(s.id_));
    w.add("position", flat(s.x_));
    w.add("velocity", flat(s.v_));
    w.add("angular_velocity", flat(s.w_));
    w.add("contact_force", flat(s.fc_));
    w.add("contact_torque", flat(s.tc_));
    w.add("wall_force", flat(s.fw_));
    w.add("position_at_build", flat(s.x_built_));
    w.add("diameter", std::span<const double>(s.d_));
    w.add("density", std::span<const double>(s.rho_));
    w.add("mass", std::span<const double>(s.m_));
    w.add("inertia", std::span<const double>(s.inertia_));
    w.add("time", s.time_);
    w.add("max_diameter", s.max_diameter_);
    w.add_u64("builds", s.builds_);
    w.add_u64("flags", (s.forces_valid_ ? 1U : 0U) | (s.rebuild_needed_ ? 2U : 0U) |
                           (s.interpolate_ ? 4U : 0U) | (s.parallel_ ? 8U : 0U));
    w.add("row_start", as_u64(s.row_start_));
    w.add("pair_j", as_u64(s.pair_j_));
    w.add("rev_start", as_u64(s.rev_start_));
    w.add("rev_pair", as_u64(s.rev_pair_));
    std::vector<double> hist(6 * s.pair_hist_.size());
    for (std::size_t p = 0; p < s.pair_hist_.size(); ++p) {
      for (int d = 0; d < 3; ++d) {
        hist[6 * p + static_cast<std::size_t>(d)] = s.pair_hist_[p].shear[d];
        hist[6 * p + 3 + static_cast<std::size_t>(d)] = s.pair_hist_[p].rolling[d];
      }
    }
    w.add("pair_history", hist);
    std::vector<std::uint64_t> slot_keys(2 * s.wall_slots_.size());
    std::vector<double> slot_hist(6 * s.wall_slots_.size());
    for (std::size_t k = 0; k < s.wall_slots_.size(); ++k) {
      const auto& sl = s.wall_slots_[k];
      slot_keys[2 * k] = static_cast<std::uint64_t>(static_cast<std::int64_t>(sl.wall));
      slot_keys[2 * k + 1] = static_cast<std::uint64_t>(static_cast<std::int64_t>(sl.part));
      for (int d = 0; d < 3; ++d) {
        slot_hist[6 * k + static_cast<std::size_t>(d)] = sl.history.shear[d];
        slot_hist[6 * k + 3 + static_cast<std::size_t>(d)] = sl.history.rolling[d];
      }
    }
    w.add("wall_slot_keys", slot_keys);
    w.add("wall_slot_history", slot_hist);
    w.add_u64("wall_count", s.walls_.size());
  }

  static void load(DemSolver& s, const node::StateReader& r) {
    const std::string& path = r.path();
    auto bad = [&](const std::string& what) {
      throw node::CheckpointError("DEM state '" + path + "': " + what);
    };
    if (r.scalar("format") != 1.0) {
      bad("unknown format version");
    }
    if (r.scalar_u64("wall_count") != s.walls_.size()) {
      bad("saved with " + std::to_string(r.scalar_u64("wall_count")) + " walls, the config gives " +
          std::to_string(s.walls_.size()) + " (was the geometry changed?)");
    }
    const auto id = r.u64("id");
    const std::size_t n = id.size();
    s.id_ = id;
    s.x_ = vec3(r.f64("position"), n, "position", path);
    s.v_ = vec3(r.f64("velocity"), n, "velocity", path);
    s.w_ = vec3(r.f64("angular_velocity"), n, "angular_velocity", path);
    s.fc_ = vec3(r.f64("contact_force"), n, "contact_force", path);
    s.tc_ = vec3(r.f64("contact_torque"), n, "contact_torque", path);
    s.fw_ = vec3(r.f64("wall_force"), n, "wall_force", path);
    s.x_built_ = vec3(r.f64("position_at_build"), n, "position_at_build", path);
    s.d_ = r.f64("diameter");
    s.rho_ = r.f64("density");
    s.m_ = r.f64("mass");
    s.inertia_ = r.f64("inertia");
    for (const auto* v : {&s.d_, &s.rho_, &s.m_, &s.inertia_}) {
      if (v->size() != n) {
        bad("per-particle arrays of unequal length");
      }
    }
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    s.a_.assign(n, zero);
    s.alpha_.assign(n, zero);
    s.f_ext_.assign(n, zero);
    s.f_ext_end_.assign(n, zero);
    s.index_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (!s.index_.emplace(id[i], i).second) {
        bad("duplicate particle id " + std::to_string(id[i]));
      }
    }
    s.time_ = r.scalar("time");
    s.max_diameter_ = r.scalar("max_diameter");
    s.builds_ = r.scalar_u64("builds");
    const auto flags = r.scalar_u64("flags");
    s.forces_valid_ = (flags & 1U) != 0;
    s.rebuild_needed_ = (flags & 2U) != 0;
    s.interpolate_ = (flags & 4U) != 0;
    s.parallel_ = s.threads_ > 1 && n >= 1000;  // as build_neighbours() decides it
    const auto rs = r.u64("row_start");
    const auto pj = r.u64("pair_j");
    const auto rvs = r.u64("rev_start");
    const auto rvp = r.u64("rev_pair");
    s.row_start_.assign(rs.begin(), rs.end());
    s.pair_j_.assign(pj.begin(), pj.end());
    s.rev_start_.assign(rvs.begin(), rvs.end());
    s.rev_pair_.assign(rvp.begin(), rvp.end());
    const std::size_t np = s.pair_j_.size();
    if ((!s.row_start_.empty() && (s.row_start_.size() != n + 1 || s.row_start_.back() != np)) ||
        s.rev_pair_.size() != np || (!s.rev_start_.empty() && s.rev_start_.size() != n + 1)) {
      bad("neighbour list does not match the particle count");
    }
    const auto hist = r.f64("pair_history");
    if (hist.size() != 6 * np) {
      bad("pair_history does not match the neighbour list");
    }
    s.pair_hist_.assign(np, ContactHistory{});
    for (std::size_t p = 0; p < np; ++p) {
      s.pair_hist_[p].shear = Eigen::Vector3d(hist[6 * p], hist[6 * p + 1], hist[6 * p + 2]);
      s.pair_hist_[p].rolling = Eigen::Vector3d(hist[6 * p + 3], hist[6 * p + 4], hist[6 * p + 5]);
    }
    s.pair_out_.assign(np, ContactResult{});
    const auto keys = r.u64("wall_slot_keys");
    const auto sh = r.f64("wall_slot_history");
    const std::size_t ns = n * DemSolver::kWallSlots;
    if (keys.size() != 2 * ns || sh.size() != 6 * ns) {
      bad("wall contact slots do not match the particle count");
    }
    s.wall_slots_.assign(ns, DemSolver::WallSlot{});
    for (std::size_t k = 0; k < ns; ++k) {
      auto& sl = s.wall_slots_[k];
      sl.wall = static_cast<std::int32_t>(static_cast<std::int64_t>(keys[2 * k]));
      sl.part = static_cast<std::int32_t>(static_cast<std::int64_t>(keys[2 * k + 1]));
      sl.history.shear = Eigen::Vector3d(sh[6 * k], sh[6 * k + 1], sh[6 * k + 2]);
      sl.history.rolling = Eigen::Vector3d(sh[6 * k + 3], sh[6 * k + 4], sh[6 * k + 5]);
    }
  }
};

void save_dem_state(const DemSolver& solver, const std::filesystem::path& file) {
  node::StateWriter w;
  DemStateAccess::save(solver, w);
  w.commit(file);
}

void load_dem_state(DemSolver& solver, const std::filesystem::path& file) {
  const node::StateReader r(file);
  DemStateAccess::load(solver, r);
}

}  // namespace wurster::dem

#include "wurster/dem/dem_node.hpp"

namespace wurster::dem {

std::vector<std::string> DemNode::checkpoint(const std::string& dir) {
  save_dem_state(*solver_, std::filesystem::path(dir) / "dem.state");
  return {"dem.state"};
}

v1::Ready DemNode::restore(const std::string& dir) {
  load_dem_state(*solver_, std::filesystem::path(dir) / "dem.state");
  v1::Ready ready;
  fill_state(*solver_, *ready.mutable_particles());
  return ready;
}

}  // namespace wurster::dem
