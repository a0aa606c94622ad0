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

std::vector<double> flat(const std::vector<PairSpring>& v, bool rolling) {
  std::vector<double> out(3 * v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    for (int d = 0; d < 3; ++d) {
      out[3 * k + static_cast<std::size_t>(d)] = rolling ? v[k].rolling[d] : v[k].shear[d];
    }
  }
  return out;
}

std::vector<double> flat(const std::vector<WallSpring>& v, bool rolling) {
  std::vector<double> out(3 * v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    for (int d = 0; d < 3; ++d) {
      out[3 * k + static_cast<std::size_t>(d)] = rolling ? v[k].rolling[d] : v[k].shear[d];
    }
  }
  return out;
}

// Format 2: the solver's DemState (dem_state.hpp) through its public state()/restore(),
// so the kernel's internal layout (neighbour list, wall candidates) is free to change.
constexpr double kFormat = 2.0;

}  // namespace

void save_dem_state(const DemSolver& solver, const std::filesystem::path& file) {
  save_dem_state(solver.state(), file);
}

void save_dem_state(const DemState& st, const std::filesystem::path& file) {
  node::StateWriter w;
  w.add("format", kFormat);
  w.add("time", st.time);
  w.add_u64("builds", st.builds);
  w.add("id", std::span<const std::uint64_t>(st.id));
  w.add("position", flat(st.position));
  w.add("velocity", flat(st.velocity));
  w.add("angular_velocity", flat(st.angular_velocity));
  w.add("diameter", std::span<const double>(st.diameter));
  w.add("density", std::span<const double>(st.density));
  w.add("contact_force", flat(st.force));
  w.add("contact_torque", flat(st.torque));
  w.add("wall_force", flat(st.wall_force));
  w.add("position_at_build", flat(st.position_at_build));
  w.add("half_skin", std::span<const double>(st.half_skin));
  std::vector<std::uint64_t> pair_ids(2 * st.pairs.size());
  for (std::size_t k = 0; k < st.pairs.size(); ++k) {
    pair_ids[2 * k] = st.pairs[k].id_a;
    pair_ids[2 * k + 1] = st.pairs[k].id_b;
  }
  w.add("pair_ids", pair_ids);
  w.add("pair_shear", flat(st.pairs, false));
  w.add("pair_rolling", flat(st.pairs, true));
  std::vector<std::uint64_t> wall_keys(3 * st.walls.size());
  for (std::size_t k = 0; k < st.walls.size(); ++k) {
    wall_keys[3 * k] = st.walls[k].id;
    wall_keys[3 * k + 1] = static_cast<std::uint64_t>(static_cast<std::int64_t>(st.walls[k].wall));
    wall_keys[3 * k + 2] = static_cast<std::uint64_t>(static_cast<std::int64_t>(st.walls[k].part));
  }
  w.add("wall_keys", wall_keys);
  w.add("wall_shear", flat(st.walls, false));
  w.add("wall_rolling", flat(st.walls, true));
  std::string names;
  for (const auto& n : st.wall_names) {
    names += n + '\n';
  }
  w.add_bytes("wall_names", names);
  w.commit(file);
}

void load_dem_state(DemSolver& solver, const std::filesystem::path& file) {
  const node::StateReader r(file);
  const std::string& path = r.path();
  auto bad = [&](const std::string& what) {
    throw node::CheckpointError("DEM state '" + path + "': " + what);
  };
  if (r.scalar("format") != kFormat) {
    bad("format " + std::to_string(r.scalar("format")) + ", this dem-node reads format 2");
  }
  DemState st;
  st.time = r.scalar("time");
  st.builds = r.scalar_u64("builds");
  st.id = r.u64("id");
  const std::size_t n = st.id.size();
  st.position = vec3(r.f64("position"), n, "position", path);
  st.velocity = vec3(r.f64("velocity"), n, "velocity", path);
  st.angular_velocity = vec3(r.f64("angular_velocity"), n, "angular_velocity", path);
  st.diameter = r.f64("diameter");
  st.density = r.f64("density");
  auto optional3 = [&](const char* name) {
    const auto f = r.f64(name);
    return vec3(f, f.empty() ? 0 : n, name, path);
  };
  st.force = optional3("contact_force");
  st.torque = optional3("contact_torque");
  st.wall_force = optional3("wall_force");
  st.position_at_build = optional3("position_at_build");
  if (r.has("half_skin")) {  // checkpoints before the per-particle skins have none
    st.half_skin = r.f64("half_skin");
  }
  const auto pair_ids = r.u64("pair_ids");
  const std::size_t m = pair_ids.size() / 2;
  const auto ps = vec3(r.f64("pair_shear"), m, "pair_shear", path);
  const auto pr = vec3(r.f64("pair_rolling"), m, "pair_rolling", path);
  for (std::size_t k = 0; k < m; ++k) {
    st.pairs.push_back(PairSpring{pair_ids[2 * k], pair_ids[2 * k + 1], ps[k], pr[k]});
  }
  const auto keys = r.u64("wall_keys");
  const std::size_t kw = keys.size() / 3;
  const auto ws = vec3(r.f64("wall_shear"), kw, "wall_shear", path);
  const auto wr = vec3(r.f64("wall_rolling"), kw, "wall_rolling", path);
  for (std::size_t k = 0; k < kw; ++k) {
    st.walls.push_back(WallSpring{
        keys[3 * k], static_cast<std::int32_t>(static_cast<std::int64_t>(keys[3 * k + 1])),
        static_cast<std::int32_t>(static_cast<std::int64_t>(keys[3 * k + 2])), ws[k], wr[k]});
  }
  const std::string names = r.bytes("wall_names");
  std::size_t start = 0;
  for (std::size_t e = names.find('\n'); e != std::string::npos; e = names.find('\n', start)) {
    st.wall_names.push_back(names.substr(start, e - start));
    start = e + 1;
  }
  try {
    solver.restore(st);
  } catch (const std::invalid_argument& e) {
    bad(e.what());
  }
}

}  // namespace wurster::dem

#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/parallel/slab_halo.hpp"

namespace wurster::dem {

std::vector<std::string> DemNode::checkpoint(const std::string& dir) {
  if (ranked()) {
    // The ranks' particles gathered on rank 0, which writes the one file (the same format
    // as one process's; without the positions at the last build, so a restart rebuilds its
    // neighbour list at once: the same contacts). The other ranks write nothing.
    const DemState st = parallel::gather_state(*native_, *comm_);
    if (comm_->rank() != 0) {
      return {};
    }
    save_dem_state(st, std::filesystem::path(dir) / "dem.state");
    return {"dem.state"};
  }
  return dem_->checkpoint(std::filesystem::path(dir));
}

v1::Ready DemNode::restore(const std::string& dir) {
  dem_->restore(std::filesystem::path(dir));
  if (ranked()) {
    // Every rank read the whole state; each keeps its share, as at the start of a run, with
    // the saved forces of the last evaluation: the first advance builds its slab, ghosts
    // and list without evaluating them again, and its half kick uses them, as an
    // uninterrupted run does.
    parallel::decompose(*native_, *halo_, *comm_);
  }
  v1::Ready ready;
  fill_sent_state(*ready.mutable_particles(), true);
  return ready;
}

}  // namespace wurster::dem
