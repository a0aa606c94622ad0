// Config keys of the dem section.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sections.hpp"
#include "wurster/dem/contact_models.hpp"

namespace wurster::runconfig::sections {

using config::Schema;

// Comma-separated positive numbers (the mixture and table lists).
std::vector<double> number_list(const config::Config& cfg, const std::string& key) {
  std::vector<double> out;
  std::stringstream ss(cfg.get_string(key));
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    const bool rest_blank = item.find_first_not_of(" \t", used) == std::string::npos;
    if (used == 0 || !rest_blank || !(v > 0.0) || !std::isfinite(v)) {
      throw config::ConfigError(key + ": '" + item +
                                "' is not a positive number (expected a "
                                "comma-separated list, e.g. \"1.749e-3, 2.665e-3\")");
    }
    out.push_back(v);
  }
  if (out.empty()) {
    throw config::ConfigError(key + ": empty list");
  }
  return out;
}

namespace {

// dem.insertion.fill.*, dem.insertion.size.*, dem.insertion.bed_file.*
// (dem-node/src/insertion.cpp).
void add_insertion(Schema& s) {
  const config::When fill{"dem.insertion.model", "fill"};
  s.add_int("dem.insertion.seed", 1, "",
            "Seed of the insertion's random numbers (std::mt19937_64): the same seed gives "
            "bitwise the same bed",
            0.0)
      .when = fill;
  s.add_choice("dem.insertion.fill.region", "box", {"box", "vessel"},
               "Region filled: box = dem.insertion.fill.box.lower/upper; vessel = the inside of "
               "the geometry.vessel between dem.insertion.fill.vessel.z_min and z_max")
      .when = fill;
  const config::When box{"dem.insertion.fill.region", "box"};
  const config::When vessel{"dem.insertion.fill.region", "vessel"};
  s.add_vec3("dem.insertion.fill.box.lower", {-0.01, -0.01, 0.0}, "m",
             "Lower corner of the fill box (particles lie wholly inside)")
      .when = box;
  s.add_vec3("dem.insertion.fill.box.upper", {0.01, 0.01, 0.02}, "m",
             "Upper corner of the fill box")
      .when = box;
  s.add_double("dem.insertion.fill.vessel.z_min", 0.0, "m",
               "Lowest height of the filled part of the vessel (particles lie wholly above)")
      .when = vessel;
  s.add_double("dem.insertion.fill.vessel.z_max", 0.1, "m",
               "Highest height of the filled part of the vessel (particles lie wholly below)")
      .when = vessel;
  s.add_choice("dem.insertion.fill.target", "mass", {"mass", "count"},
               "What is inserted: mass = particles until their total mass reaches "
               "dem.insertion.fill.mass (within one particle); count = dem.insertion.fill.count "
               "particles")
      .when = fill;
  {
    auto& k =
        s.add_double("dem.insertion.fill.mass", 0.01, "kg", "Total particle mass to insert", 0.0);
    k.min_exclusive = true;
    k.when = config::When{"dem.insertion.fill.target", "mass"};
  }
  s.add_int("dem.insertion.fill.count", 100, "", "Number of particles to insert", 1.0, 1e9).when =
      config::When{"dem.insertion.fill.target", "count"};
  s.add_int("dem.insertion.fill.max_attempts", 20000, "",
            "Random positions tried per particle before the region is declared full", 1.0, 1e9)
      .when = fill;
  s.add_choice("dem.insertion.size.model", "monodisperse",
               {"monodisperse", "mixture", "normal", "lognormal", "table"},
               "Diameter distribution: monodisperse = dem.particle.diameter; mixture = discrete "
               "components by mass fraction; normal / lognormal = by number, with mean, std and "
               "truncation [min, max]; table = size classes (diameter, mass fraction)")
      .when = fill;
  const config::When mixture{"dem.insertion.size.model", "mixture"};
  const config::When table{"dem.insertion.size.model", "table"};
  s.add_string("dem.insertion.size.mixture.diameters", "1.749e-3, 2.665e-3",
               "Component diameters, m, comma-separated")
      .when = mixture;
  s.add_string("dem.insertion.size.mixture.mass_fractions", "0.5, 0.5",
               "Mass fraction of each component, comma-separated (normalised to sum 1)")
      .when = mixture;
  s.add_string("dem.insertion.size.table.diameters", "1.6e-3, 1.75e-3, 1.9e-3",
               "Class diameters, m, comma-separated")
      .when = table;
  s.add_string("dem.insertion.size.table.mass_fractions", "0.25, 0.5, 0.25",
               "Mass fraction of each class, comma-separated (normalised to sum 1)")
      .when = table;
  for (const char* m : {"normal", "lognormal"}) {
    const config::When w{"dem.insertion.size.model", m};
    const std::string b = std::string("dem.insertion.size.") + m + ".";
    auto& mean = s.add_double(b + "mean", 1.75e-3, "m", "Number-mean diameter", 0.0);
    mean.min_exclusive = true;
    mean.when = w;
    s.add_double(b + "std", 1.0e-4, "m", "Standard deviation of the diameter (by number)", 0.0)
        .when = w;
    auto& lo = s.add_double(b + "min", 1.0e-3, "m", "Truncation: smallest diameter drawn", 0.0);
    lo.min_exclusive = true;
    lo.when = w;
    s.add_double(b + "max", 3.0e-3, "m", "Truncation: largest diameter drawn", 0.0).when = w;
  }
  s.add_string("dem.insertion.bed_file.path", "particles.h5",
               "Initial bed: a dem_state.h5 (complete state of a standalone run: spin, forces and "
               "contact springs too, so it continues without a jolt) or a particles.h5 whose "
               "last frame gives id, position, velocity, diameter (density from "
               "dem.particle.density, no spin, relaxed springs)")
      .when = config::When{"dem.insertion.model", "bed_file"};
  s.add_bool("dem.insertion.bed_file.keep_time", false,
             "dem-node --standalone restart: true starts at the time and step of the "
             "dem_state.h5 (run.end_time is then the end of the whole run, the output continues "
             "its step numbers, moving walls their phase), on any number of MPI ranks; false "
             "starts a new run at t = 0 from it. Needs a state file; a coupled run refuses it "
             "(wurster run --restart continues a coupled run)")
      .when = config::When{"dem.insertion.model", "bed_file"};
}

void check_insertion(const config::Config& cfg) {
  if (cfg.get_string("dem.insertion.model") != "fill") {
    return;
  }
  const std::string size = cfg.get_string("dem.insertion.size.model");
  if (size == "mixture" || size == "table") {
    const std::string b = "dem.insertion.size." + size + ".";
    const auto d = number_list(cfg, b + "diameters");
    const auto w = number_list(cfg, b + "mass_fractions");
    if (d.size() != w.size()) {
      std::ostringstream os;
      os << b << "mass_fractions: " << w.size() << " fractions for " << d.size() << " diameters";
      throw config::ConfigError(os.str());
    }
  } else if (size == "normal" || size == "lognormal") {
    const std::string b = "dem.insertion.size." + size + ".";
    const double lo = cfg.get_double(b + "min"), hi = cfg.get_double(b + "max");
    const double mean = cfg.get_double(b + "mean");
    if (!(hi > lo)) {
      std::ostringstream os;
      os << b << "max: " << hi << " m is not above " << b << "min " << lo << " m";
      throw config::ConfigError(os.str());
    }
    if (size == "lognormal" && !(cfg.get_double(b + "std") > 0.0)) {
      throw config::ConfigError(b + "std: must be > 0 for a lognormal distribution");
    }
    if (cfg.get_double(b + "std") == 0.0 && !(mean >= lo && mean <= hi)) {
      throw config::ConfigError(b + "mean: outside [min, max] with std 0");
    }
  }
  if (cfg.get_string("dem.insertion.fill.region") == "box") {
    const auto bl = cfg.get_vec3("dem.insertion.fill.box.lower");
    const auto bu = cfg.get_vec3("dem.insertion.fill.box.upper");
    const auto gl = cfg.get_vec3("grid.lower");
    const auto gu = cfg.get_vec3("grid.upper");
    for (int a = 0; a < 3; ++a) {
      if (!(bu[a] > bl[a])) {
        std::ostringstream os;
        os << "dem.insertion.fill.box.upper: "
           << "xyz"[a] << " = " << bu[a] << " m is not above dem.insertion.fill.box.lower " << bl[a]
           << " m";
        throw config::ConfigError(os.str());
      }
      // As for the lattice: every particle starts inside the grid, or it has no gas to feel.
      if (bl[a] < gl[a] || bu[a] > gu[a]) {
        std::ostringstream os;
        os << "dem.insertion.fill.box: spans "
           << "xyz"[a] << " in [" << bl[a] << ", " << bu[a] << "] m, outside the grid [" << gl[a]
           << ", " << gu[a] << "] m (grid.lower/grid.upper)";
        throw config::ConfigError(os.str());
      }
    }
  } else {
    if (cfg.get_string("geometry.vessel") == "none") {
      throw config::ConfigError(
          "dem.insertion.fill.region: 'vessel' needs a geometry.vessel (it is 'none')");
    }
    if (!(cfg.get_double("dem.insertion.fill.vessel.z_max") >
          cfg.get_double("dem.insertion.fill.vessel.z_min"))) {
      throw config::ConfigError(
          "dem.insertion.fill.vessel.z_max: not above dem.insertion.fill.vessel.z_min");
    }
  }
}

}  // namespace

void add_dem(Schema& s) {
  s.add_int("dem.substeps", 10, "",
            "DEM time steps per coupling step (dt_dem = coupling_dt / substeps)", 1.0, 1e7);
  s.add_choice("dem.insertion.model", "lattice", {"lattice", "fill", "bed_file"},
               "How the initial particles are placed: lattice = a regular block of "
               "dem.particle.diameter; fill = random non-overlapping placement in a region of "
               "a target mass or count, diameters from dem.insertion.size; bed_file = a saved "
               "bed (dem_state.h5, or the last frame of a particles.h5)");
  add_insertion(s);
  s.add_int3("dem.insertion.lattice.count", {1, 1, 1}, "", "Particles along x, y, z", 1.0).when =
      config::When{"dem.insertion.model", "lattice"};
  s.add_vec3("dem.insertion.lattice.origin", {0.0, 0.0, 0.1}, "m",
             "Centre of the first particle of the lattice")
      .when = config::When{"dem.insertion.model", "lattice"};
  s.add_vec3("dem.insertion.lattice.spacing", {0.005, 0.005, 0.005}, "m",
             "Centre-to-centre spacing along x, y, z")
      .when = config::When{"dem.insertion.model", "lattice"};
  s.add_vec3("dem.insertion.velocity", {0.0, 0.0, 0.0}, "m/s",
             "Initial velocity of every particle");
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
               "Alias of dem.contact.particle_wall.restitution (kept for older configs), e in "
               "(0, 1]",
               0.0, 1.0)
      .min_exclusive = true;

  // Contact law: one named sub-model per slot
  // (libs/contact_models/include/wurster/dem/contact_models.hpp).
  const auto& reg = dem::builtin_contact_models();
  auto docs = [&](dem::SubModelKind kind, const char* what) {
    std::string d = what;
    for (const auto& m : reg.models(kind)) {
      d += "; " + m.name + " = " + m.doc;
    }
    return d;
  };
  s.add_choice("dem.contact.normal", "hertz", reg.names(dem::SubModelKind::kNormal),
               docs(dem::SubModelKind::kNormal, "Normal elastic force"));
  s.add_choice("dem.contact.damping", "tsuji", reg.names(dem::SubModelKind::kDamping),
               docs(dem::SubModelKind::kDamping, "Normal and tangential dissipation from e"));
  s.add_choice("dem.contact.tangential", "history", reg.names(dem::SubModelKind::kTangential),
               docs(dem::SubModelKind::kTangential, "Tangential (friction) force"));
  s.add_choice("dem.contact.rolling", "none", reg.names(dem::SubModelKind::kRolling),
               docs(dem::SubModelKind::kRolling, "Rolling resistance torque"));
  {
    auto& k = s.add_double("dem.contact.linear.stiffness", 1e3, "N/m",
                           "Normal spring constant k_n of the linear model", 0.0);
    k.min_exclusive = true;
    k.when = config::When{"dem.contact.normal", "linear"};
  }
  s.add_double("dem.contact.linear.tangential_ratio", 2.0 / 7.0, "",
               "k_t / k_n of the linear model (2/7: equal normal and tangential periods for "
               "solid spheres)",
               0.0)
      .when = config::When{"dem.contact.normal", "linear"};
  // Defaults: the MCC set of docs/models/contact.md, material data (ACCES granudrum, LIGGGHTS Hertz
  // + history + CDT).
  struct Pair {
    const char* key;
    const char* what;
    double e, mu, mu_r;
  };
  for (const Pair& p : {Pair{"particle_particle", "between two pellets", 0.85, 0.38, 0.45},
                        Pair{"particle_wall", "between a pellet and a wall", 0.6, 0.6, 0.45}}) {
    const std::string base = std::string("dem.contact.") + p.key + ".";
    s.add_double(base + "restitution", p.e, "",
                 std::string("Coefficient of restitution ") + p.what + ", e in (0, 1]", 0.0, 1.0)
        .min_exclusive = true;
    s.add_double(base + "friction", p.mu, "",
                 std::string("Sliding friction coefficient mu_s ") + p.what, 0.0);
    s.add_double(base + "rolling_friction", p.mu_r, "",
                 std::string("Rolling friction coefficient mu_r ") + p.what +
                     " (used by rolling cdt and epsd)",
                 0.0);
  }
  s.add_choice("dem.wall.model", "rigid", {"rigid", "elastic"},
               "Wall material: rigid = infinitely stiff (drops out of E*), elastic = the "
               "modulus and Poisson ratio below");
  {
    auto& k = s.add_double("dem.wall.elastic.youngs_modulus", 1e7, "Pa",
                           "Young's modulus of the walls", 0.0);
    k.min_exclusive = true;
    k.when = config::When{"dem.wall.model", "elastic"};
  }
  s.add_double("dem.wall.elastic.poisson_ratio", 0.3, "", "Poisson's ratio of the walls", 0.0, 0.5)
      .when = config::When{"dem.wall.model", "elastic"};
  s.add_bool(
      "dem.box.enabled", false,
      "Four rigid vertical side walls at x and y = dem.box.lower/upper (a box on the floor)");
  s.add_vec3("dem.box.lower", {-0.05, -0.05, 0.0}, "m", "Lower corner of the box (z unused)");
  s.add_vec3("dem.box.upper", {0.05, 0.05, 0.0}, "m", "Upper corner of the box (z unused)");
  s.add_double("dem.floor.oscillation.amplitude", 0.0, "m",
               "Vertical oscillation of the floor, z(t) = dem.floor.z + A sin(2 pi f t) at the "
               "run time t (a vibrating floor); 0 = fixed",
               0.0);
  s.add_double("dem.floor.oscillation.frequency", 50.0, "Hz",
               "Frequency f of the floor oscillation (used when the amplitude is > 0)", 0.0)
      .min_exclusive = true;
  s.add_bool("dem.cylinder.enabled", false,
             "Rigid vertical cylinder wall of radius dem.cylinder.radius about the vertical axis "
             "through dem.cylinder.center, particles inside (a cylinder on the floor)");
  s.add_double("dem.cylinder.radius", 0.057, "m",
               "Radius of the cylinder wall (0.057: the STREA-1 bottom diameter of 114 mm)", 0.0)
      .min_exclusive = true;
  s.add_vec3("dem.cylinder.center", {0.0, 0.0, 0.0}, "m",
             "A point on the cylinder's vertical axis (z unused)");
  s.add_double("dem.neighbor.skin", 2.5e-4, "m",
               "Verlet skin: pairs closer than R_i + R_j + skin are listed; the list is rebuilt "
               "when a particle moved more than skin/2",
               0.0);
  s.add_choice("dem.neighbor.skin_model", "uniform", {"uniform", "per_particle"},
               "Verlet skin: 'uniform' (every particle half skin dem.neighbor.skin/2) or "
               "'per_particle' (at each list build particle i gets the half skin h_i = "
               "clamp(|v_i| steps dt, skin/2, max_half_skin); pairs closer than R_i + R_j + h_i "
               "+ h_j are listed and the list is rebuilt when a particle moved more than its "
               "h_i: fewer builds when a few particles are fast; the same contacts and forces, "
               "docs/performance.md)");
  s.add_double("dem.neighbor.per_particle.steps", 50.0, "",
               "per_particle skins: DEM steps a particle at its build speed keeps the list "
               "(T in h_i = |v_i| T dt)",
               0.0, 1e9)
      .min_exclusive = true;
  s.add_double("dem.neighbor.per_particle.max_half_skin", 1.375e-3, "m",
               "per_particle skins: the largest half skin h_i (at least dem.neighbor.skin/2); "
               "a fast particle searches its neighbours within R + h_i + R_max + h_max",
               0.0);
  s.add_double("dem.neighbor.per_particle.min_fraction", 1.0, "",
               "per_particle skins: the smallest half skin h_i as a fraction of "
               "dem.neighbor.skin/2 (1: skin/2)",
               0.0, 1.0)
      .min_exclusive = true;
  s.add_choice("dem.neighbor.per_particle.speed", "own", {"own", "relative"},
               "per_particle skins: the speed u_i of h_i = clamp(u_i steps dt, ...): 'own' "
               "(|v_i|) or 'relative' (also at least |v_i - v_j| for each partner j of the last "
               "list: a slow particle beside a fast one, which a collision may set moving, "
               "gets a wider skin; fewer builds, docs/performance.md). With dem.ranks > 1 "
               "'relative' acts as 'own'");
  s.add_bool("dem.write_state", true,
             "dem-node --standalone: write the complete final state (dem_state.h5: spin, forces, "
             "contact springs) next to particles.h5, for beds and restarts");
  s.add_int("dem.neighbor.sort_interval", 20, "",
            "Reorder the particles by neighbour cell every this many neighbour-list builds "
            "(0 = never): neighbours close in memory, faster for beds inserted or mixed in "
            "random order; changes only the storage order of the output and the summation "
            "order of the forces",
            0.0, 1e9);
  s.add_int("dem.threads", 0, "",
            "Threads of the DEM force loop (0 = all cores); results do "
            "not depend on it",
            0.0, 4096.0);
  s.add_int("dem.ranks", 1, "",
            "Processes (MPI ranks) the coupled DEM is divided over: `wurster run` starts "
            "dem-node with `mpirun -np N` when N > 1 (on this host, or on the hosts of "
            "run.hostfile), each rank owning the particles of one slab and exchanging them "
            "with the coupler itself (docs/parallel-dem.md). Results equal one rank's with "
            "dem.neighbor.sort_interval 0, which ranks set. Without dem.threads each rank "
            "gets the cores divided by N. dem-node --standalone takes mpirun's count instead",
            1.0, 4096.0);
  s.add_double("dem.max_impact_speed", 5.0, "m/s",
               "Largest relative impact speed expected, for the Hertz contact-time check of the "
               "DEM step (docs/models/contact.md, time step)",
               0.0)
      .min_exclusive = true;
  // The engine behind dem-node (dem-node/include/wurster/dem/dem_backend.hpp registers the
  // same names; dem_tests checks that the two lists agree).
  s.add_choice("dem.backend", "native", {"native", "liggghts"},
               "DEM engine of the dem role: native = Wurster's own DEM (every dem.* key); "
               "liggghts = LIGGGHTS 3.8 as a library (Debian libliggghts-dev) behind the same "
               "protocol, the same keys where the models coincide and a refusal naming the key "
               "where LIGGGHTS has no equivalent (docs/dem-backends.md)");
  const config::When liggghts{"dem.backend", "liggghts"};
  auto& tol = s.add_double(
      "dem.liggghts.mesh_tolerance", 2e-6, "m",
      "liggghts: largest distance of the vessel's STL mesh (fix mesh/surface) from the "
      "analytic walls; with 2e-5 m a settled bed was squeezed by the mesh lying inside the "
      "curved walls (dem-node/bench/run-coater-liggghts.sh, STL_TOL)",
      0.0, 1e-3);
  tol.when = liggghts;
  tol.min_exclusive = true;
  s.add_double("dem.liggghts.mesh_max_edge", 0.04, "m",
               "liggghts: largest triangle edge of the vessel's STL mesh (0: one row of "
               "triangles per wall part, which LIGGGHTS refuses for the STREA-1 cone); 4 cm "
               "was the fastest of 2, 4 and 8 cm in the coater benchmark",
               0.0, 10.0)
      .when = liggghts;
}

void check_lattice(const config::Config& cfg);
void check_cylinder_lattice(const config::Config& cfg);
void check_contact(const config::Config& cfg);

void check_dem(const config::Config& cfg) {
  check_insertion(cfg);
  // With a vessel its base is the floor and its walls the sides: the plane floor at z = 0
  // would add a second contact under every pellet on the base, so it is off unless set.
  if (cfg.get_string("geometry.vessel") != "none") {
    for (const char* k : {"dem.floor.enabled", "dem.box.enabled", "dem.cylinder.enabled"}) {
      if (cfg.was_set(k) && cfg.get_bool(k)) {
        throw config::ConfigError(std::string(k) + ": true together with geometry.vessel = " +
                                  cfg.get_string("geometry.vessel") +
                                  " (the vessel has its own walls; remove the key)");
      }
    }
  }
  if (cfg.get_string("dem.insertion.model") == "lattice") {
    check_lattice(cfg);
    check_cylinder_lattice(cfg);
  }
  check_contact(cfg);
}

void check_lattice(const config::Config& cfg) {
  const auto lo = cfg.get_vec3("grid.lower");
  const auto hi = cfg.get_vec3("grid.upper");
  const char* axis = "xyz";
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
  if (cfg.get_bool("dem.box.enabled")) {
    const auto bl = cfg.get_vec3("dem.box.lower");
    const auto bu = cfg.get_vec3("dem.box.upper");
    const double r = 0.5 * cfg.get_double("dem.particle.diameter");
    for (int d = 0; d < 2; ++d) {
      const double first = std::min(o[d], o[d] + static_cast<double>(n[d] - 1) * sp[d]);
      const double last = std::max(o[d], o[d] + static_cast<double>(n[d] - 1) * sp[d]);
      if (!(bu[d] > bl[d]) || first - r < bl[d] || last + r > bu[d]) {
        std::ostringstream os;
        os << "dem.box: particles span " << axis[d] << " in [" << first - r << ", " << last + r
           << "] m, not inside the box [" << bl[d] << ", " << bu[d]
           << "] m (dem.box.lower/dem.box.upper)";
        throw config::ConfigError(os.str());
      }
    }
  }
}

void check_cylinder_lattice(const config::Config& cfg) {
  if (!cfg.get_bool("dem.cylinder.enabled")) {
    return;
  }
  const auto n = cfg.get_int3("dem.insertion.lattice.count");
  const auto o = cfg.get_vec3("dem.insertion.lattice.origin");
  const auto sp = cfg.get_vec3("dem.insertion.lattice.spacing");
  const auto c = cfg.get_vec3("dem.cylinder.center");
  const double rc = cfg.get_double("dem.cylinder.radius");
  const double r = 0.5 * cfg.get_double("dem.particle.diameter");
  // The lattice's xy footprint is a rectangle: its corners are its farthest points.
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      const double x = o[0] + a * static_cast<double>(n[0] - 1) * sp[0];
      const double y = o[1] + b * static_cast<double>(n[1] - 1) * sp[1];
      if (std::hypot(x - c[0], y - c[1]) + r > rc) {
        std::ostringstream os;
        os << "dem.insertion.lattice: the particle at (" << x << ", " << y
           << ") m is not inside the cylinder wall of radius " << rc << " m (dem.cylinder)";
        throw config::ConfigError(os.str());
      }
    }
  }
}

void check_contact(const config::Config& cfg) {
  if (cfg.get_double("dem.floor.oscillation.amplitude") > 0.0 &&
      !cfg.get_bool("dem.floor.enabled")) {
    std::ostringstream os;
    os << "dem.floor.oscillation.amplitude: " << cfg.get_double("dem.floor.oscillation.amplitude")
       << " m with dem.floor.enabled false (only the plane floor can oscillate)";
    throw config::ConfigError(os.str());
  }
  try {
    (void)dem::resolve_contact_models(
        cfg.get_string("dem.contact.normal"), cfg.get_string("dem.contact.damping"),
        cfg.get_string("dem.contact.tangential"), cfg.get_string("dem.contact.rolling"));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(e.what());
  }
  // dem.floor.restitution predates the particle-wall pair and stays as its alias.
  if (cfg.was_set("dem.floor.restitution") &&
      cfg.was_set("dem.contact.particle_wall.restitution") &&
      cfg.get_double("dem.floor.restitution") !=
          cfg.get_double("dem.contact.particle_wall.restitution")) {
    std::ostringstream os;
    os << "dem.floor.restitution: " << cfg.get_double("dem.floor.restitution")
       << " contradicts dem.contact.particle_wall.restitution "
       << cfg.get_double("dem.contact.particle_wall.restitution")
       << " (the floor is a wall: set only dem.contact.particle_wall.restitution)";
    throw config::ConfigError(os.str());
  }
}

}  // namespace wurster::runconfig::sections
