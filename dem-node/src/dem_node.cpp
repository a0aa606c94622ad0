#include "wurster/dem/dem_node.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "wurster/dem/bed_file.hpp"
#include "wurster/dem/contact_models.hpp"
#include "wurster/geometry/vessel_config.hpp"

namespace wurster::dem {

DemSettings make_settings(const config::Config& cfg) {
  DemSettings s;
  const auto g = cfg.get_vec3("gravity");
  s.gravity = Eigen::Vector3d(g[0], g[1], g[2]);
  s.particle = Material{cfg.get_double("dem.particle.youngs_modulus"),
                        cfg.get_double("dem.particle.poisson_ratio"), false};
  if (cfg.get_string("dem.wall.model") == "elastic") {
    s.wall = Material{cfg.get_double("dem.wall.elastic.youngs_modulus"),
                      cfg.get_double("dem.wall.elastic.poisson_ratio"), false};
  } else {
    s.wall = Material{0.0, 0.0, true};
  }
  auto pair = [&](const std::string& base) {
    return PairCoefficients{cfg.get_double(base + ".restitution"),
                            cfg.get_double(base + ".friction"),
                            cfg.get_double(base + ".rolling_friction")};
  };
  s.particle_particle = pair("dem.contact.particle_particle");
  s.particle_wall = pair("dem.contact.particle_wall");
  // dem.floor.restitution is the older name of the particle-wall restitution (check_dem
  // refuses the two set to different values).
  if (cfg.was_set("dem.floor.restitution") &&
      !cfg.was_set("dem.contact.particle_wall.restitution")) {
    s.particle_wall.restitution = cfg.get_double("dem.floor.restitution");
  }
  try {
    s.law.models = resolve_contact_models(
        cfg.get_string("dem.contact.normal"), cfg.get_string("dem.contact.damping"),
        cfg.get_string("dem.contact.tangential"), cfg.get_string("dem.contact.rolling"));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(e.what());
  }
  if (s.law.models.normal == LinearNormal::kId) {
    s.law.linear_stiffness = cfg.get_double("dem.contact.linear.stiffness");
    s.law.linear_tangential_ratio = cfg.get_double("dem.contact.linear.tangential_ratio");
  }
  // A vessel brings its own base and side walls (check_dem refuses floor or box set true
  // with a vessel), so the default floor plane is off then.
  const bool vessel = cfg.get_string("geometry.vessel") != "none";
  s.floor.enabled = cfg.get_bool("dem.floor.enabled") && !vessel;
  s.floor.height = cfg.get_double("dem.floor.z");
  s.box.enabled = cfg.get_bool("dem.box.enabled") && !vessel;
  const auto bl = cfg.get_vec3("dem.box.lower");
  const auto bu = cfg.get_vec3("dem.box.upper");
  s.box.lower = Eigen::Vector3d(bl[0], bl[1], bl[2]);
  s.box.upper = Eigen::Vector3d(bu[0], bu[1], bu[2]);
  s.floor.amplitude = cfg.get_double("dem.floor.oscillation.amplitude");
  s.floor.frequency = cfg.get_double("dem.floor.oscillation.frequency");
  s.cylinder.enabled = cfg.get_bool("dem.cylinder.enabled") && !vessel;
  s.cylinder.radius = cfg.get_double("dem.cylinder.radius");
  const auto cc = cfg.get_vec3("dem.cylinder.center");
  s.cylinder.center = Eigen::Vector3d(cc[0], cc[1], cc[2]);
  s.skin = cfg.get_double("dem.neighbor.skin");
  s.sort_interval = static_cast<int>(cfg.get_int("dem.neighbor.sort_interval"));
  s.skin_model = cfg.get_string("dem.neighbor.skin_model") == "per_particle"
                     ? dem::SkinModel::kPerParticle
                     : dem::SkinModel::kUniform;
  s.skin_steps = cfg.get_double("dem.neighbor.per_particle.steps");
  s.skin_max_half = cfg.get_double("dem.neighbor.per_particle.max_half_skin");
  s.skin_min_fraction = cfg.get_double("dem.neighbor.per_particle.min_fraction");
  s.skin_speed = cfg.get_string("dem.neighbor.per_particle.speed") == "relative"
                     ? dem::SkinSpeed::kRelative
                     : dem::SkinSpeed::kOwn;
  s.threads = static_cast<int>(cfg.get_int("dem.threads"));
  return s;
}

std::shared_ptr<const geometry::Vessel> make_vessel(const config::Config& cfg) {
  if (cfg.get_string("geometry.vessel") == "none") {
    return nullptr;
  }
  try {
    return std::make_shared<const geometry::Vessel>(geometry::build_vessel(cfg));
  } catch (const geometry::GeometryError& e) {
    throw config::ConfigError(e.what());
  }
}

void add_vessel_walls(DemSolver& solver, const std::shared_ptr<const geometry::Vessel>& vessel) {
  if (!vessel) {
    return;
  }
  for (const auto& surface : vessel->surfaces()) {
    // Aliasing constructor: the wall shares ownership of the whole vessel, which owns it.
    // Vessel walls from the config never move (no motion keys): static.
    solver.add_wall(std::shared_ptr<geometry::Surface>(
                        std::const_pointer_cast<geometry::Vessel>(vessel), surface.get()),
                    true);
  }
}

namespace {

void add_lattice(DemSolver& solver, const config::Config& cfg) {
  const auto n = cfg.get_int3("dem.insertion.lattice.count");
  const auto o = cfg.get_vec3("dem.insertion.lattice.origin");
  const auto sp = cfg.get_vec3("dem.insertion.lattice.spacing");
  const auto v = cfg.get_vec3("dem.insertion.velocity");
  const double d = cfg.get_double("dem.particle.diameter");
  const double rho = cfg.get_double("dem.particle.density");
  for (int d_ax = 0; d_ax < 3; ++d_ax) {
    if (n[d_ax] > 1 && sp[d_ax] < d) {
      std::ostringstream os;
      os << "dem.insertion.lattice.spacing: "
         << "xyz"[d_ax] << " spacing " << sp[d_ax] << " m is smaller than the particle diameter "
         << d << " m (particles would overlap)";
      throw config::ConfigError(os.str());
    }
  }
  std::uint64_t id = 0;
  for (std::int64_t k = 0; k < n[2]; ++k) {
    for (std::int64_t j = 0; j < n[1]; ++j) {
      for (std::int64_t i = 0; i < n[0]; ++i) {
        const Eigen::Vector3d x(o[0] + static_cast<double>(i) * sp[0],
                                o[1] + static_cast<double>(j) * sp[1],
                                o[2] + static_cast<double>(k) * sp[2]);
        solver.add_particle(id++, x, Eigen::Vector3d(v[0], v[1], v[2]), d, rho);
      }
    }
  }
}

void add_bed_file(DemSolver& solver, const config::Config& cfg) {
  const std::string path = cfg.get_string("dem.insertion.bed_file.path");
  const std::string key = "dem.insertion.bed_file.path: ";
  bool state_file = false;
  try {
    state_file = is_state_file(path);
  } catch (const BedFileError& e) {
    throw config::ConfigError(key + e.what());
  }
  if (state_file) {
    // The complete state (bed_file.hpp): spin, forces and springs come back, so the bed
    // continues without a jolt. A new run starts at t = 0 from it.
    DemState st;
    try {
      st = read_state_file(path);
    } catch (const BedFileError& e) {
      throw config::ConfigError(key + e.what());
    }
    if (!cfg.get_bool("dem.insertion.bed_file.keep_time")) {
      st.time = 0.0;  // a new run from the bed; with keep_time a restart at the saved time
    }
    const DemSettings& s = solver.settings();
    auto same_pair = [](const PairCoefficients& a, const PairCoefficients& b) {
      return a.restitution == b.restitution && a.friction == b.friction &&
             a.rolling_friction == b.rolling_friction;
    };
    const bool same_law =
        st.particle.youngs_modulus == s.particle.youngs_modulus &&
        st.particle.poisson_ratio == s.particle.poisson_ratio && st.wall.rigid == s.wall.rigid &&
        (st.wall.rigid || (st.wall.youngs_modulus == s.wall.youngs_modulus &&
                           st.wall.poisson_ratio == s.wall.poisson_ratio)) &&
        same_pair(st.particle_particle, s.particle_particle) &&
        same_pair(st.particle_wall, s.particle_wall) && st.models.normal == s.law.models.normal &&
        st.models.damping == s.law.models.damping &&
        st.models.tangential == s.law.models.tangential &&
        st.models.rolling == s.law.models.rolling;
    if (!same_law) {
      // Springs carry over; the forces are evaluated again with this run's law.
      std::cerr << "[dem-node] note: " << path << " was written with other contact settings "
                << "(e pp/pw " << st.particle_particle.restitution << "/"
                << st.particle_wall.restitution << ", mu pp/pw " << st.particle_particle.friction
                << "/" << st.particle_wall.friction << "); its forces are recomputed with "
                << "this run's contact law\n";
      st.force.clear();
      st.torque.clear();
      st.wall_force.clear();
    }
    try {
      solver.restore(st);
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(key + path + ": " + e.what());
    }
    return;
  }
  if (cfg.get_bool("dem.insertion.bed_file.keep_time")) {
    throw config::ConfigError(key + path + " is a particles.h5 (no time, forces or springs); " +
                              "dem.insertion.bed_file.keep_time: true needs a dem_state.h5");
  }
  Bed bed;
  try {
    bed = read_last_frame(path);
  } catch (const BedFileError& e) {
    throw config::ConfigError(e.what());
  }
  // A particles.h5 frame holds positions and velocities only.
  std::cerr << "[dem-node] note: " << path << " is a particles.h5 (no angular velocities or "
            << "contact springs): pellets start without spin and with relaxed springs; a "
            << "dem_state.h5 (written at the end of a standalone run) continues exactly\n";
  const double rho = cfg.get_double("dem.particle.density");
  for (std::size_t i = 0; i < bed.id.size(); ++i) {
    const Eigen::Vector3d x(bed.position[3 * i], bed.position[3 * i + 1], bed.position[3 * i + 2]);
    const Eigen::Vector3d v(bed.velocity[3 * i], bed.velocity[3 * i + 1], bed.velocity[3 * i + 2]);
    try {
      solver.add_particle(bed.id[i], x, v, bed.diameter[i], rho);
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError("dem.insertion.bed_file.path: " + path + ": " + e.what());
    }
  }
}

}  // namespace

SizeDistribution size_distribution(const config::Config& cfg) {
  SizeDistribution dist;
  const std::string m = cfg.get_string("dem.insertion.size.model");
  const std::string b = "dem.insertion.size." + m + ".";
  dist.diameter = cfg.get_double("dem.particle.diameter");
  try {
    if (m == "monodisperse") {
      dist.model = SizeModel::kMonodisperse;
    } else if (m == "mixture" || m == "table") {
      dist.model = m == "mixture" ? SizeModel::kMixture : SizeModel::kTable;
      dist.diameters = parse_number_list(cfg.get_string(b + "diameters"), b + "diameters");
      dist.mass_fractions =
          parse_number_list(cfg.get_string(b + "mass_fractions"), b + "mass_fractions");
    } else {
      dist.model = m == "normal" ? SizeModel::kNormal : SizeModel::kLognormal;
      dist.mean = cfg.get_double(b + "mean");
      dist.std = cfg.get_double(b + "std");
      dist.min = cfg.get_double(b + "min");
      dist.max = cfg.get_double(b + "max");
    }
    dist.validate();
  } catch (const InsertionError& e) {
    throw config::ConfigError(e.what());
  }
  return dist;
}

FillRegion fill_region(const config::Config& cfg,
                       const std::shared_ptr<const geometry::Vessel>& vessel) {
  if (cfg.get_string("dem.insertion.fill.region") == "box") {
    const auto l = cfg.get_vec3("dem.insertion.fill.box.lower");
    const auto u = cfg.get_vec3("dem.insertion.fill.box.upper");
    FillRegion r = box_region(Eigen::Vector3d(l[0], l[1], l[2]), Eigen::Vector3d(u[0], u[1], u[2]));
    if (cfg.get_bool("dem.cylinder.enabled") && !vessel) {
      // The box inside the cylinder wall: spheres wholly inside the cylinder too; the
      // volume (for the capacity check) of the intersection by the midpoint rule on a
      // 200 x 200 grid of the box's cross-section (error ~ perimeter x cell, < 1 %).
      const double rc = cfg.get_double("dem.cylinder.radius");
      const auto c3 = cfg.get_vec3("dem.cylinder.center");
      const double cx = c3[0], cy = c3[1];
      auto in_box = r.fits;
      r.fits = [in_box, rc, cx, cy](const Eigen::Vector3d& x, double rad) {
        return in_box(x, rad) && std::hypot(x.x() - cx, x.y() - cy) + rad <= rc;
      };
      const int k = 200;
      std::size_t inside = 0;
      for (int iy = 0; iy < k; ++iy) {
        for (int ix = 0; ix < k; ++ix) {
          const double x = l[0] + (ix + 0.5) * (u[0] - l[0]) / k;
          const double y = l[1] + (iy + 0.5) * (u[1] - l[1]) / k;
          inside += std::hypot(x - cx, y - cy) <= rc ? 1 : 0;
        }
      }
      r.volume *= static_cast<double>(inside) / (k * k);
      r.name = "box inside the cylinder";
    }
    if (vessel) {
      // The box inside a vessel: the spheres must also clear its walls.
      auto in_box = r.fits;
      r.fits = [in_box, vessel](const Eigen::Vector3d& x, double rad) {
        return in_box(x, rad) && clear_of_walls(*vessel, x, rad);
      };
    }
    return r;
  }
  if (!vessel) {
    throw config::ConfigError("dem.insertion.fill.region: 'vessel' needs a geometry.vessel");
  }
  const double z0 = cfg.get_double("dem.insertion.fill.vessel.z_min");
  const double z1 = cfg.get_double("dem.insertion.fill.vessel.z_max");
  FillRegion r;
  r.name = "vessel";
  r.lower = vessel->lower.cwiseMax(Eigen::Vector3d(-1e3, -1e3, z0));
  r.upper = vessel->upper.cwiseMin(Eigen::Vector3d(1e3, 1e3, z1));
  r.lower.z() = std::max(r.lower.z(), z0);
  r.upper.z() = std::min(r.upper.z(), z1);
  if (!(r.upper.array() > r.lower.array()).all()) {
    std::ostringstream os;
    os << "dem.insertion.fill.vessel: z in [" << z0 << ", " << z1
       << "] m does not meet the vessel (z in [" << vessel->lower.z() << ", " << vessel->upper.z()
       << "] m)";
    throw config::ConfigError(os.str());
  }
  r.fits = [vessel, z0, z1](const Eigen::Vector3d& x, double rad) {
    return x.z() - rad >= z0 && x.z() + rad <= z1 && clear_of_walls(*vessel, x, rad);
  };
  // Volume of the region between the heights: midpoint rule on a 100^3 grid of the box,
  // an error of order the wall area times a cell (about 1 % here), enough for the
  // capacity check (the RSA limit itself is approached only asymptotically).
  const int k = 100;
  const Eigen::Vector3d h = (r.upper - r.lower) / k;
  std::size_t inside = 0;
  for (int iz = 0; iz < k; ++iz) {
    for (int iy = 0; iy < k; ++iy) {
      for (int ix = 0; ix < k; ++ix) {
        const Eigen::Vector3d x =
            r.lower + Eigen::Vector3d(ix + 0.5, iy + 0.5, iz + 0.5).cwiseProduct(h);
        inside += vessel->contains(x) ? 1 : 0;
      }
    }
  }
  r.volume = static_cast<double>(inside) * h.prod();
  return r;
}

bool clear_of_walls(const geometry::Vessel& vessel, const Eigen::Vector3d& x, double radius) {
  if (!vessel.contains(x)) {
    return false;
  }
  thread_local std::vector<geometry::SurfaceContact> hits;
  hits.clear();
  vessel.contacts(x, radius, hits);
  return std::none_of(hits.begin(), hits.end(), [&](const geometry::SurfaceContact& c) {
    return c.inside_solid || c.distance < radius;
  });
}

namespace {

void add_fill(DemSolver& solver, const config::Config& cfg,
              const std::shared_ptr<const geometry::Vessel>& vessel) {
  const SizeDistribution dist = size_distribution(cfg);
  const FillRegion region = fill_region(cfg, vessel);
  const double rho = cfg.get_double("dem.particle.density");
  Rng rng(static_cast<std::uint64_t>(cfg.get_int("dem.insertion.seed")));
  try {
    const std::vector<double> d =
        cfg.get_string("dem.insertion.fill.target") == "mass"
            ? draw_diameters_for_mass(dist, rho, cfg.get_double("dem.insertion.fill.mass"), rng)
            : draw_diameters(
                  dist, static_cast<std::size_t>(cfg.get_int("dem.insertion.fill.count")), rng);
    const Placement p = place_random(
        d, region, rng, static_cast<std::uint64_t>(cfg.get_int("dem.insertion.fill.max_attempts")));
    const auto v = cfg.get_vec3("dem.insertion.velocity");
    for (std::size_t i = 0; i < p.position.size(); ++i) {
      solver.add_particle(i, p.position[i], Eigen::Vector3d(v[0], v[1], v[2]), p.diameter[i], rho);
    }
  } catch (const InsertionError& e) {
    throw config::ConfigError(e.what());
  }
}

}  // namespace

std::unique_ptr<DemSolver> make_solver(const config::Config& cfg) {
  const DemSettings s = make_settings(cfg);
  auto solver = std::make_unique<DemSolver>(s);
  const auto vessel = make_vessel(cfg);
  add_vessel_walls(*solver, vessel);
  const std::string model = cfg.get_string("dem.insertion.model");
  if (model == "fill") {
    add_fill(*solver, cfg, vessel);
  } else if (model == "bed_file") {
    add_bed_file(*solver, cfg);
  } else {
    add_lattice(*solver, cfg);
  }
  return solver;
}

std::vector<std::uint64_t> owned_ids(const DemSolver& solver) {
  const std::vector<char>& ghost = solver.ghosts();
  if (ghost.empty()) {
    return solver.ids();
  }
  std::vector<std::uint64_t> out;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (ghost[i] == 0) out.push_back(solver.ids()[i]);
  }
  return out;
}

namespace {

// Where the 3n positions and velocities of a state go: into the channel's room for the
// reply's arrays (the coupler copies them from there: no copy at send), or into the message.
// The caller writes every value.
std::pair<std::span<double>, std::span<double>> kinematics_room(v1::ParticleState& out,
                                                                transport::NodeChannel* channel,
                                                                std::size_t n) {
  if (channel != nullptr) {
    return {channel->place("particle_state.position", 3 * n),
            channel->place("particle_state.velocity", 3 * n)};
  }
  const int m = static_cast<int>(3 * n);
  out.mutable_position()->Reserve(m);
  out.mutable_velocity()->Reserve(m);
  return {{out.mutable_position()->AddNAlreadyReserved(m), 3 * n},
          {out.mutable_velocity()->AddNAlreadyReserved(m), 3 * n}};
}

// A rank's own particles (no ghosts) into `out`.
void fill_owned_state(const DemSolver& solver, v1::ParticleState& out, bool with_properties,
                      transport::NodeChannel* channel) {
  const std::vector<char>& ghost = solver.ghosts();
  std::vector<std::size_t> own;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (ghost[i] == 0) own.push_back(i);
  }
  const std::size_t n = own.size();
  out.set_count(static_cast<std::uint32_t>(n));
  if (with_properties) {
    for (const std::size_t i : own) {
      out.add_id(solver.ids()[i]);
      out.add_diameter(solver.diameters()[i]);
      out.add_density(solver.densities()[i]);
    }
  } else {
    out.set_properties_unchanged(true);
  }
  const auto [pos, vel] = kinematics_room(out, channel, n);
  for (std::size_t k = 0; k < n; ++k) {
    for (int d = 0; d < 3; ++d) {
      pos[3 * k + d] = solver.positions()[own[k]][d];
      vel[3 * k + d] = solver.velocities()[own[k]][d];
    }
  }
}

}  // namespace

void fill_state(const DemBackend& solver, v1::ParticleState& out, bool with_properties,
                transport::NodeChannel* channel) {
  const auto n = solver.size();
  out.set_count(static_cast<std::uint32_t>(n));
  if (with_properties) {
    out.mutable_id()->Assign(solver.ids().begin(), solver.ids().end());
    out.mutable_diameter()->Assign(solver.diameters().begin(), solver.diameters().end());
    out.mutable_density()->Assign(solver.densities().begin(), solver.densities().end());
  } else {
    out.set_properties_unchanged(true);
  }
  const auto [pos, vel] = kinematics_room(out, channel, n);
  const auto& x = solver.positions();
  const auto& v = solver.velocities();
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      pos[3 * i + d] = x[i][d];
      vel[3 * i + d] = v[i][d];
    }
  }
}

void DemNode::fill_sent_state(v1::ParticleState& out, bool always_full, bool placing) {
  if (ranked()) {
    // A rank's own particles: the same ids as last time (no migration) means the same
    // particles with the same properties (a particle's diameter and density never change).
    const std::vector<std::uint64_t> own = owned_ids(*native_);
    const bool same = !always_full && !sent_ids_.empty() && own == sent_ids_;
    fill_owned_state(*native_, out, !same, placing ? reply_channel : nullptr);
    sent_ids_ = own;
    return;
  }
  const auto& ids = dem_->ids();
  const auto& d = dem_->diameters();
  const auto& rho = dem_->densities();
  const bool unchanged =
      !always_full && !sent_ids_.empty() &&
      std::equal(ids.begin(), ids.end(), sent_ids_.begin(), sent_ids_.end()) &&
      std::equal(d.begin(), d.end(), sent_diameter_.begin(), sent_diameter_.end()) &&
      std::equal(rho.begin(), rho.end(), sent_density_.begin(), sent_density_.end());
  fill_state(*dem_, out, !unchanged, placing ? reply_channel : nullptr);
  if (!unchanged) {
    sent_ids_.assign(ids.begin(), ids.end());
    sent_diameter_.assign(d.begin(), d.end());
    sent_density_.assign(rho.begin(), rho.end());
  }
}

TimeStep check_time_step(const DemSolver& solver, const config::Config& cfg) {
  const double coupling_dt = cfg.get_double("run.coupling_dt");
  const std::int64_t substeps = cfg.get_int("dem.substeps");
  TimeStep t;
  t.dt = coupling_dt / static_cast<double>(substeps);
  const auto c = solver.check_time_step(t.dt, cfg.get_double("dem.max_impact_speed"));
  if (c.refuse) {
    // Smallest substep count that meets both limits (0.5 Rayleigh, 5 steps per contact).
    const double limit = std::min(0.5 * c.rayleigh, c.hertz / 5.0);
    std::ostringstream os;
    os << "dem.substeps: value " << substeps << " (with run.coupling_dt = " << coupling_dt
       << " s) is too few: " << c.message << "; raise dem.substeps to at least "
       << static_cast<long long>(std::ceil(coupling_dt / limit)) << " (a DEM step of at most "
       << limit << " s)";
    throw config::ConfigError(os.str());
  }
  if (c.warn) {
    t.warning = c.message;
  }
  return t;
}

TimeStep check_time_step(const config::Config& cfg) {
  const auto solver = make_solver(cfg);
  return check_time_step(*solver, cfg);
}

std::vector<std::string> DemNode::capabilities() const {
  std::vector<std::string> c = {"wall:plane", "wall:surface"};
  // Every registered contact sub-model but the "none" of a slot, e.g. "rolling:cdt".
  const std::pair<SubModelKind, const char*> slots[] = {{SubModelKind::kNormal, "contact"},
                                                        {SubModelKind::kDamping, "damping"},
                                                        {SubModelKind::kTangential, "tangential"},
                                                        {SubModelKind::kRolling, "rolling"}};
  for (const auto& [kind, prefix] : slots) {
    for (const auto& m : builtin_contact_models().models(kind)) {
      if (m.name != "none") {
        c.push_back(std::string(prefix) + ":" + m.name);
      }
    }
  }
  for (const char* more :
       {"integrator:velocity-verlet", "force:time-interpolation", "threads:deterministic"}) {
    c.emplace_back(more);
  }
  return c;
}

v1::Ready DemNode::init(const config::Config& cfg_in) {
  if (cfg_in.get_string("dem.insertion.model") == "bed_file" &&
      cfg_in.get_bool("dem.insertion.bed_file.keep_time")) {
    // The coupler keeps the time of a coupled run (its checkpoints, wurster run --restart).
    throw config::ConfigError(
        "dem.insertion.bed_file.keep_time: true is for dem-node --standalone restarts; a "
        "coupled run starts from the bed at t = 0 (false) and restarts with wurster run --restart");
  }
  config::Config cfg = cfg_in;
  const bool root = !ranked() || comm_->rank() == 0;
  if (ranked() && cfg.get_string("dem.backend") != "native") {
    throw config::ConfigError("dem.backend: '" + cfg.get_string("dem.backend") +
                              "' under mpirun: only the native DEM runs over ranks "
                              "(docs/parallel-dem.md, docs/dem-backends.md)");
  }
  if (ranked() && cfg.get_int("dem.neighbor.sort_interval") != 0) {
    // Each rank keeps its particles in id order (the sums of an undivided run in id order).
    cfg.set_from_string("dem.neighbor.sort_interval", "0");
    if (root) {
      std::cerr << "[dem-node] ranks keep their particles in id order: "
                   "dem.neighbor.sort_interval 0\n";
    }
  }
  native_ = nullptr;
  if (cfg.get_string("dem.backend") == "native") {
    auto solver = make_solver(cfg);
    const TimeStep step = check_time_step(*solver, cfg);
    dt_ = step.dt;
    if (!step.warning.empty() && root) {
      std::cerr << "[dem-node] warning: " << step.warning << "\n";
    }
    auto native = std::make_unique<NativeBackend>(std::move(solver));
    native_ = &native->solver();
    dem_ = std::move(native);
  } else {
    // Another engine checks the step (check_time_step) on the particles it is given.
    dem_ = make_backend(cfg);
  }
  if (ranked()) {
    // Every rank built the whole system; each keeps its share (the first build moves the
    // particles to their slabs).
    halo_ = std::make_unique<parallel::SlabHalo>(*comm_, parallel::ghost_cutoff(*native_));
    parallel::decompose(*native_, *halo_, *comm_);
  }
  v1::Ready ready;
  fill_sent_state(*ready.mutable_particles(), true);
  return ready;
}

v1::Envelope DemNode::handle(const v1::Envelope& request) {
  if (!request.has_dem_advance()) {
    throw node::NodeError("envelope.payload", "dem-node cannot serve a " +
                                                  std::string(request.GetDescriptor()->name()) +
                                                  " payload other than dem_advance");
  }
  const auto& a = request.dem_advance();
  std::span<const std::uint64_t> ids{a.id().data(), static_cast<std::size_t>(a.id_size())};
  if (a.ids_as_last_state()) {
    // The forces follow the order of the state this node sent last.
    if (sent_ids_.size() != a.count()) {
      throw node::NodeError("dem_advance.ids_as_last_state",
                            "set for " + std::to_string(a.count()) +
                                " particles, but the last state this node sent had " +
                                std::to_string(sent_ids_.size()));
    }
    ids = sent_ids_;
  }
  try {
    dem_->set_external_forces(ids, {a.force().data(), static_cast<std::size_t>(a.force_size())},
                              {a.force_end().data(), static_cast<std::size_t>(a.force_end_size())});
  } catch (const std::invalid_argument& e) {
    throw node::NodeError("dem_advance.id", e.what());
  }
  const auto phases_before = dem_->phase_seconds();
  if (advances_++ == 0) {
    dem_->start_counting();
  }
  dem_->advance(a.dt_dem(), a.substeps());
  v1::Envelope reply;
  node::add_phase_seconds(reply, phases_before, dem_->phase_seconds());
  fill_sent_state(*reply.mutable_particle_state(), false, /*placing=*/true);
  return reply;
}

std::string DemNode::summary() const {
  if (!dem_ || advances_ == 0) {
    return "no advance served";
  }
  std::string out = dem_->summary(advances_);
  if (halo_) {
    // This rank's part of the decomposition (the tests read it: particles did change rank).
    const parallel::HaloStats& h = halo_->stats();
    out += "; this rank sent " + std::to_string(h.crossed) +
           " particles to another rank after the first build (" +
           std::to_string(h.springs_crossed) + " springs with them), owns " +
           std::to_string(h.owned) + " and holds " + std::to_string(h.ghosts) + " ghosts";
  }
  return out;
}

}  // namespace wurster::dem
