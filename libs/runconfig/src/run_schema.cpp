#include "wurster/runconfig/run_schema.hpp"

#include <cmath>
#include <sstream>

#include "wurster/drag/drag_law.hpp"

namespace wurster::runconfig {

using config::Schema;

namespace {

void add_run(Schema& s) {
  s.add_string("run.name", "wurster", "Run name; the default run directory is runs/<name>");
  s.add_double("run.end_time", 0.1, "s", "Simulated time at which the run ends", 0.0)
      .min_exclusive = true;
  s.add_double("run.coupling_dt", 1e-3, "s", "Coupling time step (one exchange per step)", 0.0)
      .min_exclusive = true;
  s.add_double("run.output_interval", 0.01, "s",
               "Simulated time between particle output frames (0: every coupling step)", 0.0);
  s.add_string("run.endpoint", "auto",
               "Coupler endpoint nodes connect to: auto (a private ipc socket), "
               "tcp://HOST:PORT or ipc://PATH");
  s.add_double("run.heartbeat_interval", 0.2, "s", "Interval between heartbeats of each process",
               1e-3, 10.0);
  s.add_double("run.heartbeat_timeout", 2.0, "s",
               "Silence after which a process counts as crashed or hung", 0.01, 600.0);
  s.add_double("run.connect_timeout", 30.0, "s",
               "Time the coupler waits for every enabled node to say hello", 0.1, 3600.0);
  s.add_choice("run.scheme", "sequential", {"sequential"},
               "Coupling scheme: sequential = DEM, then CFD, then drying, each step");
}

void add_gas(Schema& s) {
  s.add_double("gas.density", 1.2041, "kg/m3", "Gas density (air at 20 degC, 1 atm)", 0.0)
      .min_exclusive = true;
  s.add_double("gas.viscosity", 1.813e-5, "Pa s", "Gas dynamic viscosity (air, Sutherland, 20 degC)",
               0.0)
      .min_exclusive = true;
  s.add_double("gas.conductivity", 0.0257, "W/(m K)", "Gas thermal conductivity (air, 20 degC)",
               0.0)
      .min_exclusive = true;
  s.add_double("gas.heat_capacity", 1007.0, "J/(kg K)", "Gas specific heat capacity (air)", 0.0)
      .min_exclusive = true;
  s.add_vec3("gravity", {0.0, 0.0, -9.81}, "m/s2", "Gravitational acceleration");
}

void add_grid(Schema& s) {
  s.add_vec3("grid.lower", {-0.05, -0.05, 0.0}, "m", "Lower corner of the coupling grid");
  s.add_vec3("grid.upper", {0.05, 0.05, 0.4}, "m", "Upper corner of the coupling grid");
  s.add_int3("grid.cells", {10, 10, 40}, "", "Coupling-grid cells in x, y, z", 1.0);
}

void add_dem(Schema& s) {
  s.add_int("dem.substeps", 10, "", "DEM time steps per coupling step (dt_dem = coupling_dt / substeps)",
            1.0, 1e7);
  s.add_choice("dem.insertion.model", "lattice", {"lattice"},
               "How the initial particles are placed: lattice = a regular block");
  s.add_int3("dem.insertion.lattice.count", {1, 1, 1}, "", "Particles along x, y, z", 1.0)
      .when = config::When{"dem.insertion.model", "lattice"};
  s.add_vec3("dem.insertion.lattice.origin", {0.0, 0.0, 0.1}, "m",
             "Centre of the first particle of the lattice")
      .when = config::When{"dem.insertion.model", "lattice"};
  s.add_vec3("dem.insertion.lattice.spacing", {0.005, 0.005, 0.005}, "m",
             "Centre-to-centre spacing along x, y, z")
      .when = config::When{"dem.insertion.model", "lattice"};
  s.add_vec3("dem.insertion.velocity", {0.0, 0.0, 0.0}, "m/s", "Initial velocity of every particle");
  s.add_double("dem.particle.diameter", 1.75e-3, "m", "Particle diameter", 0.0).min_exclusive =
      true;
  s.add_double("dem.particle.density", 1500.0, "kg/m3", "Particle (pellet) density", 0.0)
      .min_exclusive = true;
  s.add_double("dem.particle.youngs_modulus", 1e7, "Pa",
               "Young's modulus of the pellets (lowered from ~1e9 for a longer time step)", 0.0)
      .min_exclusive = true;
  s.add_double("dem.particle.poisson_ratio", 0.3, "", "Poisson's ratio of the pellets", 0.0, 0.5);
  s.add_bool("dem.floor.enabled", true, "Rigid horizontal plane wall (the floor)");
  s.add_double("dem.floor.z", 0.0, "m", "Height of the floor plane");
  s.add_double("dem.floor.restitution", 0.6, "",
               "Particle-wall coefficient of restitution (Tsuji damping), e in (0, 1]", 0.0, 1.0)
      .min_exclusive = true;
}

void add_cfd(Schema& s) {
  s.add_choice("cfd.backend", "prescribed", {"prescribed"},
               "Gas solver backend: prescribed = analytic gas field (no solve)");
  const config::When prescribed{"cfd.backend", "prescribed"};
  s.add_choice("cfd.prescribed.profile", "uniform", {"uniform", "pipe_poiseuille"},
               "Prescribed velocity: uniform, or laminar pipe flow along z around x = y = 0")
      .when = prescribed;
  s.add_vec3("cfd.prescribed.velocity", {0.0, 0.0, 0.0}, "m/s", "Gas velocity of the uniform profile")
      .when = prescribed;
  s.add_double("cfd.prescribed.mean_velocity", 1.0, "m/s",
               "Mean axial velocity of the pipe_poiseuille profile (centre: twice this)")
      .when = prescribed;
  s.add_double("cfd.prescribed.pipe_radius", 0.025, "m", "Pipe radius of the pipe_poiseuille profile",
               0.0)
      .when = prescribed;
  s.add_double("cfd.prescribed.temperature", 293.15, "K", "Gas temperature", 0.0).when = prescribed;
  s.add_double("cfd.prescribed.vapour_fraction", 0.0, "", "Vapour mass fraction of the gas", 0.0,
               1.0)
      .when = prescribed;
}

void add_coupling(Schema& s) {
  drag::DragRegistry registry;
  drag::register_builtin_drag_laws(registry);
  std::vector<std::string> names;
  for (const auto& e : registry.entries()) {
    names.push_back(e.name);
  }
  s.add_choice("coupling.drag.model", "schiller_naumann", names,
               "Drag law (see `wurster-drag --list`); parameters in coupling.drag.<model>.*");
  for (const auto& e : registry.entries()) {
    for (const auto& p : e.params) {
      s.add_double("coupling.drag." + e.name + "." + p.name, p.default_value, p.unit, p.doc, p.min,
                   p.max)
          .when = config::When{"coupling.drag.model", e.name};
    }
  }
  s.add_choice("coupling.mapping", "pcm", {"pcm"},
               "Particle-to-grid mapping of solids volume and drag: pcm = particle centre cell");
  s.add_choice("coupling.interpolation", "trilinear", {"trilinear"},
               "Grid-to-particle interpolation of gas fields");
  s.add_double("coupling.min_gas_fraction", 0.0, "",
               "If > 0, cell gas fractions below it are raised to it (and logged); 0 = never clamp "
               "and stop with an error if a cell overfills",
               0.0, 0.99);
}

void add_drying(Schema& s) {
  s.add_bool("drying.enabled", false, "Start the drying-node and exchange heat with the particles");
  s.add_choice("drying.model", "lumped_heat", {"lumped_heat"},
               "Per-particle model: lumped_heat = pellet temperature from convective heat "
               "transfer (Ranz-Marshall), no liquid yet");
  s.add_double("drying.initial_temperature", 293.15, "K", "Initial pellet temperature", 0.0);
  s.add_double("drying.heat_capacity", 1250.0, "J/(kg K)",
               "Pellet specific heat capacity (MCC, order of magnitude; not confirmed)", 0.0);
}

}  // namespace

config::Schema build_run_schema() {
  Schema s;
  add_run(s);
  add_gas(s);
  add_grid(s);
  add_dem(s);
  add_cfd(s);
  add_coupling(s);
  add_drying(s);
  return s;
}

const config::Schema& run_schema() {
  static const Schema schema = build_run_schema();
  return schema;
}

void check_cross_keys(const config::Config& cfg) {
  const auto lo = cfg.get_vec3("grid.lower");
  const auto hi = cfg.get_vec3("grid.upper");
  const char* axis = "xyz";
  for (int d = 0; d < 3; ++d) {
    if (!(hi[d] > lo[d])) {
      std::ostringstream os;
      os << "grid.upper: " << axis[d] << " = " << hi[d] << " must exceed grid.lower " << axis[d]
         << " = " << lo[d];
      throw config::ConfigError(os.str());
    }
  }
  const double dt_c = cfg.get_double("run.coupling_dt");
  if (dt_c > cfg.get_double("run.end_time")) {
    throw config::ConfigError("run.coupling_dt: " + std::to_string(dt_c) +
                              " s is longer than run.end_time");
  }
  // Every initial particle must start inside the grid, or it has no gas to feel.
  const auto n = cfg.get_int3("dem.insertion.lattice.count");
  const auto o = cfg.get_vec3("dem.insertion.lattice.origin");
  const auto sp = cfg.get_vec3("dem.insertion.lattice.spacing");
  for (int d = 0; d < 3; ++d) {
    const double first = o[d];
    const double last = o[d] + static_cast<double>(n[d] - 1) * sp[d];
    if (std::min(first, last) < lo[d] || std::max(first, last) > hi[d]) {
      std::ostringstream os;
      os << "dem.insertion.lattice: particles span " << axis[d] << " in [" << std::min(first, last)
         << ", " << std::max(first, last) << "] m, outside the grid [" << lo[d] << ", " << hi[d]
         << "] m (grid.lower/grid.upper)";
      throw config::ConfigError(os.str());
    }
  }
  if (cfg.get_bool("dem.floor.enabled")) {
    const double zf = cfg.get_double("dem.floor.z");
    const double r = 0.5 * cfg.get_double("dem.particle.diameter");
    if (o[2] - r < zf && n[2] >= 1) {
      std::ostringstream os;
      os << "dem.insertion.lattice.origin: lowest particle (z = " << o[2]
         << " m) overlaps the floor at dem.floor.z = " << zf << " m";
      throw config::ConfigError(os.str());
    }
  }
}

config::Config load_run_config(const std::string& path) {
  auto cfg = config::Config::load_file(path, run_schema());
  check_cross_keys(cfg);
  return cfg;
}

config::Config parse_run_config(const std::string& yaml, const std::string& source) {
  auto cfg = config::Config::parse(yaml, run_schema(), source);
  check_cross_keys(cfg);
  return cfg;
}

}  // namespace wurster::runconfig
