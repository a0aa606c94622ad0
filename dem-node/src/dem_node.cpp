#include "wurster/dem/dem_node.hpp"

#include <iostream>
#include <sstream>

namespace wurster::dem {

std::unique_ptr<DemSolver> make_solver(const config::Config& cfg) {
  DemSettings s;
  const auto g = cfg.get_vec3("gravity");
  s.gravity = Eigen::Vector3d(g[0], g[1], g[2]);
  s.youngs_modulus = cfg.get_double("dem.particle.youngs_modulus");
  s.poisson_ratio = cfg.get_double("dem.particle.poisson_ratio");
  s.floor.enabled = cfg.get_bool("dem.floor.enabled");
  s.floor.height = cfg.get_double("dem.floor.z");
  s.floor.restitution = cfg.get_double("dem.floor.restitution");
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

std::vector<std::string> DemNode::capabilities() const {
  return {"wall:plane", "contact:hertz-tsuji-normal", "integrator:velocity-verlet",
          "force:time-interpolation"};
}

v1::Ready DemNode::init(const config::Config& cfg) {
  solver_ = make_solver(cfg);
  dt_ = cfg.get_double("run.coupling_dt") / static_cast<double>(cfg.get_int("dem.substeps"));
  const double rec = solver_->recommended_dt();
  if (dt_ > 2.5 * rec) {
    // More than half the Rayleigh time: contacts would be resolved by a handful of steps.
    std::ostringstream os;
    os << "dem.substeps: DEM step " << dt_ << " s (run.coupling_dt / dem.substeps) exceeds 0.5 "
       << "of the Rayleigh time " << rec / 0.2
       << " s; raise dem.substeps to at least "
       << static_cast<long long>(std::ceil(cfg.get_double("run.coupling_dt") / rec));
    throw config::ConfigError(os.str());
  }
  if (dt_ > rec) {
    std::cerr << "[dem-node] warning: DEM step " << dt_ << " s is above 0.2 of the Rayleigh time ("
              << rec << " s)\n";
  }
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
