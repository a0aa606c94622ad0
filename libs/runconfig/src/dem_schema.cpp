// Config keys of the dem section.
#include <algorithm>
#include <sstream>

#include "sections.hpp"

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
               "Particle-wall coefficient of restitution (Tsuji damping), e in (0, 1]", 0.0, 1.0)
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
}

}  // namespace wurster::runconfig::sections
