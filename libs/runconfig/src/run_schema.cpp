#include "wurster/runconfig/run_schema.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sections.hpp"
#include "wurster/cfd/backend_table.hpp"

namespace wurster::runconfig {

using config::Schema;

namespace sections {

void add_run(Schema& s) {
  s.add_string("run.name", "wurster",
               "Run name; the default run directory is runs/<name> (so one plain folder name: "
               "no '/', not empty, not '.' or '..')")
      .file_name = true;
  s.add_double("run.end_time", 0.1, "s", "Simulated time at which the run ends", 0.0)
      .min_exclusive = true;
  s.add_double("run.coupling_dt", 1e-3, "s", "Coupling time step (one exchange per step)", 0.0)
      .min_exclusive = true;
  s.add_double("run.output_interval", 0.01, "s",
               "Simulated time between particle output frames (0: every coupling step)", 0.0);
  s.add_string("run.endpoint", "auto",
               "Coupler endpoint nodes connect to: auto (a private ipc socket), "
               "tcp://HOST:PORT or ipc://PATH");
  s.add_string("run.hostfile", "",
               "With dem.ranks or cfd.ranks > 1: an Open MPI hostfile (one host a line, "
               "`HOST slots=N`) that `wurster run` passes to mpirun (--hostfile), so the DEM's "
               "or the gas's ranks run on those hosts; the coupler's run.endpoint must then be "
               "tcp:// reachable from them. Empty: all ranks on this host (README, cluster "
               "hosts)");
  s.add_bool("run.insecure_tcp", false,
             "Allow a tcp:// run.endpoint without keys: no authentication and no encryption, "
             "anyone who reaches the port can join or stop the run. false: over tcp every "
             "process holds a CURVE key of the run (`wurster run` makes them itself; for "
             "processes started by hand `wurster keys DIR` writes them)");
  s.add_double("run.max_message_size", 256.0, "MB",
               "Largest message part (one array) the coupler accepts from a peer; a peer "
               "that sends a larger one is disconnected before its bytes are stored. The "
               "largest array is 3 values of 8 bytes per particle or cell: 256 MB holds "
               "10.6 million particles (the upper limit is the protocol's 1e8 particles)",
               1.0, 2400.0);
  s.add_double("run.heartbeat_interval", 0.2, "s", "Interval between heartbeats of each process",
               1e-3, 10.0);
  s.add_double("run.heartbeat_timeout", 2.0, "s",
               "Silence after which a process counts as crashed or hung", 0.01, 600.0);
  s.add_bool("run.shared_memory", true,
             "Large arrays between processes on one host go through shared memory (the "
             "socket carries headers; falls back to the socket by itself where a peer cannot "
             "map it); false: everything through the socket");
  s.add_bool("run.strict_balances", false,
             "With drying: a solvent or energy balance that does not close to "
             "run.balance_tolerance at an output frame stops the run with an error naming "
             "the balance and the frame (false: a warning in run.log; the test suite runs "
             "with true)");
  s.add_double("run.balance_tolerance", 1.0e-6, "",
               "Largest residual of a balance, relative to what has passed through it so far "
               "(the exchange is conservative by construction, so residuals are round-off: "
               "~1e-10 of the throughput after 1e6 steps; docs/models/balances.md)",
               1e-15, 1.0);
  s.add_double("run.connect_timeout", 30.0, "s",
               "Time the coupler waits for every enabled node to say hello", 0.1, 3600.0);
  s.add_double("run.checkpoint_interval", 0.0, "s",
               "Simulated time between checkpoints (every process saves its state; "
               "`wurster run --restart` continues from the latest); 0: no checkpoints",
               0.0);
  s.add_int("run.checkpoint_keep", 2, "",
            "Complete checkpoints kept in <run dir>/checkpoints (older ones are removed)", 1.0);
  s.add_string("run.description", "",
               "Free text: what the run is, e.g. the source row of a preset");
  std::string names;
  for (const std::string& n : optional_output_arrays()) {
    names += (names.empty() ? "" : ", ") + n;
  }
  s.add_string("run.output.fields", "all",
               "Optional arrays written to particles.h5 and gas.h5: all, or a comma-separated "
               "list of " +
                   names +
                   " (particles.* exist with drying on). Particle id, position, velocity "
                   "(unless run.output.particle_velocity is false), diameter, the frame "
                   "tables and gas.h5's blocked mask are always written. "
                   "The run.output keys apply to coupled runs (wurster run), not to the "
                   "nodes' --standalone modes");
  s.add_choice("run.output.precision", "double", {"double", "single"},
               "Float arrays of particles.h5 and gas.h5 (not the frame times): double = "
               "64-bit, exact; single = 32-bit IEEE, about 7 significant digits, half the size");
  s.add_int("run.output.compression", 0, "",
            "gzip (deflate, after byte shuffle) level of the per-particle and field datasets: "
            "1 fastest to 9 smallest; 0: none. Lossless; costs output time per frame",
            0.0, 9.0);
  s.add_bool("run.output.particle_velocity", true,
             "Write the particle velocities to particles.h5 (false: no /particles/velocity; "
             "wurster-analyze uses them only for its velocity map, so a study that needs no "
             "map saves about half of particles.h5 in single precision)");
  s.add_double("run.output.gas_interval", 0.0, "s",
               "Simulated time between gas.h5 frames: a gas frame is written with the first "
               "particle frame at or after each multiple of it (so a multiple of "
               "run.output_interval spaces them evenly); 0: with every particle frame. The "
               "analysis reads only particles.h5, so a study can keep the gas at a coarser "
               "interval (docs/output.md, output size). Not shorter than run.output_interval",
               0.0);
  s.add_choice("run.scheme", "sequential", {"sequential", "parallel"},
               "Coupling scheme: sequential = DEM, then CFD on the new particles, then drying; "
               "parallel = DEM and CFD at the same time on the previous step's exchange");
}

void add_gas(Schema& s) {
  s.add_double("gas.density", 1.2041, "kg/m3", "Gas density (air at 20 degC, 1 atm)", 0.0)
      .min_exclusive = true;
  s.add_double("gas.viscosity", 1.813e-5, "Pa s",
               "Gas dynamic viscosity (air, Sutherland, 20 degC)", 0.0)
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

}  // namespace sections

const std::vector<std::string>& optional_output_arrays() {
  // The coupler's extras (with drying) and gas fields; coupler.cpp declares each of these
  // and refuses to start if it declares one that is not listed here.
  static const std::vector<std::string> names{
      "particles.temperature",    "particles.liquid_mass", "particles.coating_mass",
      "particles.film_thickness", "gas.velocity",          "gas.pressure_gradient",
      "gas.gas_fraction",         "gas.temperature",       "gas.vapour_fraction"};
  return names;
}

std::set<std::string> output_selection(const config::Config& cfg) {
  const auto& known = optional_output_arrays();
  const std::string text = cfg.get_string("run.output.fields");
  std::set<std::string> chosen;
  std::string trimmed_all;
  for (const char c : text) {
    if (c != ' ') {
      trimmed_all += c;
    }
  }
  if (trimmed_all == "all") {
    return {known.begin(), known.end()};
  }
  std::string allowed = "all, or a comma-separated list of:";
  for (const std::string& n : known) {
    allowed += " " + n;
  }
  std::size_t start = 0;
  while (start <= trimmed_all.size()) {
    const std::size_t comma = std::min(trimmed_all.find(',', start), trimmed_all.size());
    const std::string name = trimmed_all.substr(start, comma - start);
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      throw config::ConfigError("run.output.fields: '" + name + "' in '" + text +
                                "' is not an optional output array (allowed: " + allowed + ")");
    }
    chosen.insert(name);
    start = comma + 1;
  }
  return chosen;
}

config::Schema build_run_schema() {
  using namespace sections;
  Schema s;
  add_run(s);
  add_gas(s);
  add_grid(s);
  add_dem(s);
  add_cfd(s);
  add_coupling(s);
  add_drying(s);
  add_geometry(s);
  Schema bounded;
  for (config::KeySpec k : s.keys()) {
    bound_physically(k);
    bounded.add(std::move(k));
  }
  return bounded;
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
  (void)output_selection(cfg);  // refuses names that are not output arrays
  const double gas_every = cfg.get_double("run.output.gas_interval");
  const double out_every = cfg.get_double("run.output_interval");
  if (gas_every > 0.0 && gas_every < out_every) {
    std::ostringstream os;
    os << "run.output.gas_interval: " << gas_every << " s is shorter than run.output_interval ("
       << out_every
       << " s); gas frames are written only with particle frames: give 0 (with every one) "
          "or at least "
       << out_every << " s";
    throw config::ConfigError(os.str());
  }
  const double dt_c = cfg.get_double("run.coupling_dt");
  if (dt_c > cfg.get_double("run.end_time")) {
    throw config::ConfigError("run.coupling_dt: " + std::to_string(dt_c) +
                              " s is longer than run.end_time");
  }
  sections::check_dem(cfg);
  sections::check_cfd(cfg);
  sections::check_coupling(cfg);
  sections::check_drying(cfg);
  sections::check_geometry(cfg);
}

// Values that follow from others, made explicit so the resolved config (which every node
// parses, with every key "set") says what is in force: with a vessel its base is the floor,
// so the plane floor is off unless the file set it (check_dem refuses that combination).
// With the parallel scheme the DEM and a threaded gas backend (one whose registration names
// its threads key, libs/cfd_backends/include/wurster/cfd/backend_table.hpp) run at the same time,
// so each gets half of the cores unless the file says otherwise (0 = all cores would put two
// threads on every core; results do not depend on either thread count).
void apply_implied_values(config::Config& cfg) {
  const bool dem_threads_given = cfg.was_set("dem.threads");
  const cfd::BackendInfo* gas = cfd::find_backend_info(cfg.get_string("cfd.backend"));
  const bool gas_threads_given =
      gas != nullptr && !gas->threads_key.empty() && cfg.was_set(gas->threads_key);
  if (cfg.get_string("geometry.vessel") != "none" && !cfg.was_set("dem.floor.enabled")) {
    cfg.set_from_string("dem.floor.enabled", "false");
  }
  if (cfg.get_string("run.scheme") == "parallel" && gas != nullptr && !gas->threads_key.empty() &&
      !cfg.was_set("dem.threads") && !cfg.was_set(gas->threads_key)) {
    const long cores = std::max(1L, static_cast<long>(std::thread::hardware_concurrency()));
    cfg.set_from_string("dem.threads", std::to_string(std::max(1L, cores / 2)));
    cfg.set_from_string(gas->threads_key, std::to_string(std::max(1L, cores - cores / 2)));
  }
  // DEM ranks on one host share its cores: each gets its part of the DEM's threads unless
  // the file set them.
  const std::int64_t ranks = cfg.get_int("dem.ranks");
  if (ranks > 1 && !dem_threads_given) {
    const long cores = std::max(1L, static_cast<long>(std::thread::hardware_concurrency()));
    const std::int64_t dem = cfg.get_int("dem.threads") > 0 ? cfg.get_int("dem.threads") : cores;
    cfg.set_from_string("dem.threads", std::to_string(std::max<std::int64_t>(1, dem / ranks)));
  }
  // Likewise the gas ranks (stage 1: every rank runs the whole substep's loops).
  const std::int64_t gas_ranks = cfg.get_int("cfd.ranks");
  if (gas_ranks > 1 && gas != nullptr && !gas->threads_key.empty() && !gas_threads_given) {
    const long cores = std::max(1L, static_cast<long>(std::thread::hardware_concurrency()));
    const std::int64_t t =
        cfg.get_int(gas->threads_key) > 0 ? cfg.get_int(gas->threads_key) : cores;
    cfg.set_from_string(gas->threads_key, std::to_string(std::max<std::int64_t>(1, t / gas_ranks)));
  }
}

config::Config load_run_config(const std::string& path, const std::vector<std::string>& overrides) {
  auto cfg = config::Config::load_file(path, run_schema());
  for (const auto& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) {
      throw config::ConfigError("--set " + kv + ": expected KEY=VALUE");
    }
    cfg.set_from_string(kv.substr(0, eq), kv.substr(eq + 1));
  }
  apply_implied_values(cfg);
  check_cross_keys(cfg);
  return cfg;
}

config::Config parse_run_config(const std::string& yaml, const std::string& source) {
  auto cfg = config::Config::parse(yaml, run_schema(), source);
  apply_implied_values(cfg);
  check_cross_keys(cfg);
  return cfg;
}

}  // namespace wurster::runconfig
