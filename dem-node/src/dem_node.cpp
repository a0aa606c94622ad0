#include "wurster/dem/dem_node.hpp"

#include <cmath>
#include <iostream>
#include <sstream>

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
    return PairCoefficients{cfg.get_double(base + ".restitution"), cfg.get_double(base + ".friction"),
                            cfg.get_double(base + ".rolling_friction")};
  };
  s.particle_particle = pair("dem.contact.particle_particle");
  s.particle_wall = pair("dem.contact.particle_wall");
  // dem.floor.restitution is the older name of the particle-wall restitution (check_dem
  // refuses the two set to different values).
  if (cfg.was_set("dem.floor.restitution") && !cfg.was_set("dem.contact.particle_wall.restitution")) {
    s.particle_wall.restitution = cfg.get_double("dem.floor.restitution");
  }
  try {
    s.law.models = resolve_contact_models(
        cfg.get_string("dem.contact.normal"), cfg.get_string("dem.contact.damping"),
        cfg.get_string("dem.contact.tangential"), cfg.get_string("dem.contact.rolling"));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(e.what());
  }
  if (s.law.models.normal == NormalModel::kLinear) {
    s.law.linear_stiffness = cfg.get_double("dem.contact.linear.stiffness");
    s.law.linear_tangential_ratio = cfg.get_double("dem.contact.linear.tangential_ratio");
  }
  s.floor.enabled = cfg.get_bool("dem.floor.enabled");
  s.floor.height = cfg.get_double("dem.floor.z");
  s.box.enabled = cfg.get_bool("dem.box.enabled");
  const auto bl = cfg.get_vec3("dem.box.lower");
  const auto bu = cfg.get_vec3("dem.box.upper");
  s.box.lower = Eigen::Vector3d(bl[0], bl[1], bl[2]);
  s.box.upper = Eigen::Vector3d(bu[0], bu[1], bu[2]);
  s.skin = cfg.get_double("dem.neighbor.skin");
  s.threads = static_cast<int>(cfg.get_int("dem.threads"));
  return s;
}

std::unique_ptr<DemSolver> make_solver(const config::Config& cfg) {
  const DemSettings s = make_settings(cfg);
  auto solver = std::make_unique<DemSolver>(s);
  const auto n = cfg.get_int3("dem.insertion.lattice.count");
  const auto o = cfg.get_vec3("dem.insertion.lattice.origin");
  const auto sp = cfg.get_vec3("dem.insertion.lattice.spacing");
  const auto v = cfg.get_vec3("dem.insertion.velocity");
  const double d = cfg.get_double("dem.particle.diameter");
  const double rho = cfg.get_double("dem.particle.density");
  for (int d_ax = 0; d_ax < 3; ++d_ax) {
    if (n[d_ax] > 1 && sp[d_ax] < d) {
      std::ostringstream os;
      os << "dem.insertion.lattice.spacing: " << "xyz"[d_ax] << " spacing " << sp[d_ax]
         << " m is smaller than the particle diameter " << d << " m (particles would overlap)";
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
        solver->add_particle(id++, x, Eigen::Vector3d(v[0], v[1], v[2]), d, rho);
      }
    }
  }
  return solver;
}

void fill_state(const DemSolver& solver, v1::ParticleState& out) {
  const auto n = solver.size();
  out.set_count(static_cast<std::uint32_t>(n));
  out.mutable_id()->Assign(solver.ids().begin(), solver.ids().end());
  auto* pos = out.mutable_position();
  auto* vel = out.mutable_velocity();
  pos->Reserve(static_cast<int>(3 * n));
  vel->Reserve(static_cast<int>(3 * n));
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      pos->AddAlreadyReserved(solver.positions()[i][d]);
      vel->AddAlreadyReserved(solver.velocities()[i][d]);
    }
  }
  out.mutable_diameter()->Assign(solver.diameters().begin(), solver.diameters().end());
  out.mutable_density()->Assign(solver.densities().begin(), solver.densities().end());
}

double check_time_step(const DemSolver& solver, const config::Config& cfg) {
  const double coupling_dt = cfg.get_double("run.coupling_dt");
  const double dt = coupling_dt / static_cast<double>(cfg.get_int("dem.substeps"));
  const auto c = solver.check_time_step(dt, cfg.get_double("dem.max_impact_speed"));
  if (c.refuse) {
    // Smallest substep count that meets both limits (0.5 Rayleigh, 5 steps per contact).
    const double limit = std::min(0.5 * c.rayleigh, c.hertz / 5.0);
    std::ostringstream os;
    os << "dem.substeps: " << c.message << " (run.coupling_dt / dem.substeps); raise "
       << "dem.substeps to at least " << static_cast<long long>(std::ceil(coupling_dt / limit));
    throw config::ConfigError(os.str());
  }
  if (c.warn) {
    std::cerr << "[dem-node] warning: " << c.message << "\n";
  }
  return dt;
}

std::vector<std::string> DemNode::capabilities() const {
  return {"wall:plane", "wall:surface", "contact:hertz", "contact:linear", "damping:tsuji",
          "damping:linear_viscous", "tangential:history", "rolling:cdt", "rolling:epsd",
          "integrator:velocity-verlet", "force:time-interpolation", "threads:deterministic"};
}

v1::Ready DemNode::init(const config::Config& cfg) {
  solver_ = make_solver(cfg);
  dt_ = cfg.get_double("run.coupling_dt") / static_cast<double>(cfg.get_int("dem.substeps"));
  check_time_step(*solver_, cfg);
  v1::Ready ready;
  fill_state(*solver_, *ready.mutable_particles());
  return ready;
}

v1::Envelope DemNode::handle(const v1::Envelope& request) {
  if (!request.has_dem_advance()) {
    throw node::NodeError("envelope.payload", "dem-node cannot serve a " +
                                                  std::string(request.GetDescriptor()->name()) +
                                                  " payload other than dem_advance");
  }
  const auto& a = request.dem_advance();
  try {
    solver_->set_external_forces({a.id().data(), static_cast<std::size_t>(a.id_size())},
                                 {a.force().data(), static_cast<std::size_t>(a.force_size())},
                                 {a.force_end().data(), static_cast<std::size_t>(a.force_end_size())});
  } catch (const std::invalid_argument& e) {
    throw node::NodeError("dem_advance.id", e.what());
  }
  solver_->advance(a.dt_dem(), a.substeps());
  v1::Envelope reply;
  fill_state(*solver_, *reply.mutable_particle_state());
  return reply;
}

}  // namespace wurster::dem
