// Config keys of the dem section.
#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sections.hpp"
#include "wurster/dem/contact_models.hpp"

namespace wurster::runconfig::sections {

using config::Schema;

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
               "Alias of dem.contact.particle_wall.restitution (kept for older configs), e in "
               "(0, 1]", 0.0, 1.0)
      .min_exclusive = true;

  // Contact law: one named sub-model per slot (dem-node/include/wurster/dem/contact_models.hpp).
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
               "solid spheres)", 0.0)
      .when = config::When{"dem.contact.normal", "linear"};
  // Defaults: the MCC set of physics.md 7 (ACCES granudrum, LIGGGHTS Hertz + history + CDT).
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
  s.add_bool("dem.box.enabled", false,
             "Four rigid vertical side walls at x and y = dem.box.lower/upper (a box on the floor)");
  s.add_vec3("dem.box.lower", {-0.05, -0.05, 0.0}, "m", "Lower corner of the box (z unused)");
  s.add_vec3("dem.box.upper", {0.05, 0.05, 0.0}, "m", "Upper corner of the box (z unused)");
  s.add_double("dem.neighbor.skin", 2.5e-4, "m",
               "Verlet skin: pairs closer than R_i + R_j + skin are listed; the list is rebuilt "
               "when a particle moved more than skin/2",
               0.0);
  s.add_int("dem.threads", 0, "", "Threads of the DEM force loop (0 = all cores); results do "
            "not depend on it", 0.0, 4096.0);
  s.add_double("dem.max_impact_speed", 5.0, "m/s",
               "Largest relative impact speed expected, for the Hertz contact-time check of the "
               "DEM step (physics.md 2.7)", 0.0)
      .min_exclusive = true;
}

void check_dem(const config::Config& cfg) {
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
  try {
    (void)dem::resolve_contact_models(cfg.get_string("dem.contact.normal"),
                                      cfg.get_string("dem.contact.damping"),
                                      cfg.get_string("dem.contact.tangential"),
                                      cfg.get_string("dem.contact.rolling"));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(e.what());
  }
  // dem.floor.restitution predates the particle-wall pair and stays as its alias.
  if (cfg.was_set("dem.floor.restitution") && cfg.was_set("dem.contact.particle_wall.restitution") &&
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
