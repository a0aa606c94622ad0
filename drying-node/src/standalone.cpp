// drying-node's standalone driver (standalone.hpp): the film model on fixed pellets in a
// prescribed gas, without a coupler.
#include "wurster/drying/standalone.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "wurster/config/schema.hpp"
#include "wurster/drying/film_config.hpp"
#include "wurster/node/node_runtime.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wurster::drying {

namespace {

/// The pellets of dem.insertion.lattice, x fastest.
struct Pellets {
  std::vector<std::uint64_t> ids;
  std::vector<double> pos;  ///< x, y, z per pellet, m
};

Pellets lattice_pellets(const config::Config& cfg) {
  const auto count = cfg.get_int3("dem.insertion.lattice.count");
  const auto origin = cfg.get_vec3("dem.insertion.lattice.origin");
  const auto spacing = cfg.get_vec3("dem.insertion.lattice.spacing");
  Pellets p;
  for (std::int64_t k = 0; k < count[2]; ++k)
    for (std::int64_t j = 0; j < count[1]; ++j)
      for (std::int64_t i = 0; i < count[0]; ++i) {
        p.ids.push_back(p.ids.size());
        p.pos.push_back(origin[0] + static_cast<double>(i) * spacing[0]);
        p.pos.push_back(origin[1] + static_cast<double>(j) * spacing[1]);
        p.pos.push_back(origin[2] + static_cast<double>(k) * spacing[2]);
      }
  return p;
}

/// Prints the solvent and energy balances of the model's run.
void print_balances(const FilmDrying& model, const std::string& out_path) {
  const auto& tot = model.totals();
  double solvent = 0.0, energy = 0.0;
  for (const auto& [id, st] : model.states()) {
    solvent += st.solvent_mass;
    energy += pellet_enthalpy(model.parameters(), st);
  }
  const double solvent_in = tot.initial_solvent + tot.sprayed_solvent;
  const double energy_in = tot.initial_enthalpy + tot.spray_enthalpy;
  std::cerr << "[drying-node] standalone: solvent on pellets " << solvent << " kg + vapour "
            << tot.vapour << " kg = " << solvent + tot.vapour << " kg; initial + sprayed "
            << solvent_in << " kg\n"
            << "[drying-node] standalone: pellet enthalpy " << energy << " J + vapour "
            << tot.vapour_enthalpy << " J + heat to gas " << tot.heat_to_gas
            << " J = " << energy + tot.vapour_enthalpy + tot.heat_to_gas << " J; initial + sprayed "
            << energy_in << " J\n"
            << "[drying-node] standalone: wrote " << out_path << "\n";
}

void run(const config::Config& cfg, const std::string& out_path) {
  const Pellets pellets = lattice_pellets(cfg);
  const auto& ids = pellets.ids;
  const auto& pos = pellets.pos;
  const double d = cfg.get_double("dem.particle.diameter");
  const double rho_p = cfg.get_double("dem.particle.density");
  const std::size_t n = ids.size();
  std::vector<double> diam(n, d), dens(n, rho_p);
  // Prescribed gas; pellets at rest, so the slip speed is the gas speed.
  const auto u = cfg.get_vec3("cfd.prescribed.velocity");
  const double w = cfg.get_string("cfd.prescribed.profile") == "uniform"
                       ? std::hypot(u[0], u[1], u[2])
                       : cfg.get_double("cfd.prescribed.mean_velocity");
  const double re = cfg.get_double("gas.density") * d * w / cfg.get_double("gas.viscosity");
  std::vector<double> tg(n, cfg.get_double("cfd.prescribed.temperature"));
  std::vector<double> yv(n, cfg.get_double("cfd.prescribed.vapour_fraction"));
  std::vector<double> eps(n, 1.0), rey(n, re);
  const auto spray = spray_model(cfg).distribute(spray_rate(cfg), pos, diam);
  std::cerr << "[drying-node] standalone: " << n << " pellets, " << spray.receivers
            << " in the spray cone, " << spray.deposited * 6e4 << " g/min deposited, "
            << spray.overspray * 6e4 << " g/min overspray, Re_s = " << re << "\n";

  FilmDrying model(film_parameters(cfg));
  const double dt = cfg.get_double("run.coupling_dt");
  const double end = cfg.get_double("run.end_time");
  const double every = cfg.get_double("run.output_interval");
  std::ofstream csv(out_path);
  if (!csv) throw std::runtime_error("cannot write " + out_path);
  csv << "time_s,id,x_m,y_m,z_m,temperature_K,solvent_kg,coating_kg,film_thickness_m,"
         "spray_kg_s,heat_to_gas_W,vapour_to_gas_kg_s\n";
  csv.precision(10);
  std::vector<double> q(n), mv(n);
  model.ensure(ids, diam, dens);
  const auto steps = static_cast<std::int64_t>(std::llround(end / dt));
  double next_out = 0.0;
  for (std::int64_t step = 0; step <= steps; ++step) {
    const double t = static_cast<double>(step) * dt;
    if (step > 0) {
      model.advance(dt, ids, diam, dens, tg, yv, eps, rey, spray.rate, q, mv, {});
    }
    if (step == 0 || t + 0.5 * dt >= next_out || step == steps) {
      for (std::size_t i = 0; i < n; ++i) {
        const auto& st = model.state(ids[i]);
        csv << t << ',' << ids[i] << ',' << pos[3 * i] << ',' << pos[3 * i + 1] << ','
            << pos[3 * i + 2] << ',' << st.temperature << ',' << st.solvent_mass << ','
            << st.polymer_mass << ',' << film_thickness(model.parameters(), st) << ','
            << spray.rate[i] << ',' << q[i] << ',' << mv[i] << '\n';
      }
      next_out = t + every;
    }
  }
  print_balances(model, out_path);
}

}  // namespace

int run_standalone(const std::string& config_path, const std::string& output_dir,
                   const std::vector<std::string>& overrides) {
  try {
    const auto cfg = runconfig::load_run_config(config_path, overrides);
    if (cfg.get_string("drying.model") != "film") {
      throw config::ConfigError("drying.model: standalone mode needs 'film', got '" +
                                cfg.get_string("drying.model") + "'");
    }
    std::filesystem::create_directories(output_dir);
    run(cfg, (std::filesystem::path(output_dir) / "drying.csv").string());
    return 0;
  } catch (const config::ConfigError& e) {
    std::cerr << "drying-node: " << e.what() << "\n";
    return node::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "drying-node: " << e.what() << "\n";
    return node::kExitFailure;
  }
}

}  // namespace wurster::drying
