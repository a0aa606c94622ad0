// Our config keys as LIGGGHTS 3.8 commands (docs/dem-backends.md, key mapping), and the
// refusals where LIGGGHTS has no equivalent. No LIGGGHTS header: liggghts_backend.cpp runs
// what this writes.
#include "wurster/dem/liggghts_input.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "wurster/dem/contact_law.hpp"
#include "wurster/dem/contact_model_list.hpp"

namespace wurster::dem {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

[[noreturn]] void refuse(const std::string& key, const std::string& value, const std::string& why) {
  throw config::ConfigError(key + ": " + value + " with dem.backend = liggghts: " + why);
}

// LIGGGHTS refuses a Young's modulus below 5e6 Pa in SI units unless told
// `soft_particles yes` (its error message says so: a guard, not a model).
constexpr double kLiggghtsSoftModulus = 5e6;
// ... and above 1e9 Pa unless `hard_particles yes` (its error message too): our rigid wall.
constexpr double kLiggghtsHardModulus = 1e9;

// Particle counts up to which the neighbour list is built all with all (nsq), not binned.
constexpr std::size_t kNsqParticles = 100;

// A rigid wall (ours: it drops out of E* and G*) as a LIGGGHTS material: its modulus this
// many times the particles', so (1 - nu^2)/E_wall is 1e-16 of the particles' term, below
// the round-off of the sum (docs/dem-backends.md, walls).
constexpr double kRigidWallFactor = 1e16;

bool rigid_wall(const config::Config& cfg) { return cfg.get_string("dem.wall.model") == "rigid"; }

std::string rolling_keyword(const config::Config& cfg) {
  const std::string& r = cfg.get_string("dem.contact.rolling");
  return r == "none" ? std::string() : " rolling_friction " + r;
}

// model/tangential/rolling words shared by pair_style gran and every fix wall/gran.
std::string models(const config::Config& cfg) {
  const bool history = cfg.get_string("dem.contact.tangential") == "history";
  return std::string("model hertz tangential ") + (history ? "history" : "no_history") +
         rolling_keyword(cfg);
}

}  // namespace

void check_liggghts_config(const config::Config& cfg) {
  const std::string& normal = cfg.get_string("dem.contact.normal");
  if (normal != "hertz") {
    refuse("dem.contact.normal", "'" + normal + "'",
           "not mapped; LIGGGHTS' hooke models set their damping from e by another rule than "
           "our linear_viscous, and hooke/stiffness takes kn, kt, gamman, gammat directly. "
           "The backend offers hertz (Hertz-Mindlin, LIGGGHTS model hertz)");
  }
  if (cfg.get_string("dem.neighbor.skin_model") == "per_particle") {
    refuse("dem.neighbor.skin_model", "'per_particle'",
           "LIGGGHTS has one skin for all particles (neighbor SKIN bin); use uniform "
           "(dem.neighbor.skin)");
  }
  const bool vessel = cfg.get_string("geometry.vessel") != "none";
  if (!vessel && cfg.get_bool("dem.floor.enabled") &&
      cfg.get_double("dem.floor.oscillation.amplitude") > 0.0) {
    refuse("dem.floor.oscillation.amplitude",
           num(cfg.get_double("dem.floor.oscillation.amplitude")),
           "a moving floor is not mapped; LIGGGHTS moves only mesh walls (fix move/mesh), its "
           "primitive plane walls are fixed. Set the amplitude to 0");
  }
  if (cfg.get_double("run.checkpoint_interval") > 0.0) {
    refuse("run.checkpoint_interval", num(cfg.get_double("run.checkpoint_interval")),
           "checkpoints of the LIGGGHTS backend are not written yet (LIGGGHTS' write_restart "
           "would hold them); set it to 0");
  }
  for (const char* pair : {"particle_particle", "particle_wall"}) {
    const std::string key = std::string("dem.contact.") + pair + ".restitution";
    (void)liggghts_restitution(cfg.get_double(key), cfg.get_string("dem.contact.damping") != "none",
                               key);
  }
}

double liggghts_restitution(double e, bool damped, const std::string& key) {
  if (!damped) {
    return 1.0;  // beta = 0: no damping, as our "none"
  }
  const double alpha = damping_for_restitution(HertzNormal::kId, e);
  const double b = alpha / std::sqrt(5.0);
  if (!(b < 1.0)) {
    refuse(key, num(e),
           "LIGGGHTS' Hertz damping cannot be as strong as ours at this restitution (alpha = " +
               num(alpha) + " >= sqrt(5)); use a larger restitution");
  }
  return std::exp(-std::numbers::pi * b / std::sqrt(1.0 - b * b));
}

std::vector<std::string> liggghts_commands(const config::Config& cfg, const LiggghtsFiles& files,
                                           double dt) {
  check_liggghts_config(cfg);
  // The box is shrink-wrapped with the data file's box as the least (m): no particle is
  // lost at a face. LIGGGHTS sweeps every neighbour bin (half the cutoff wide) at each
  // build, so a few particles that travel far (a falling one: the box grows 45 m, the list
  // is rebuilt every step) cost 1 ms a build binned; up to kNsqParticles they are paired
  // all with all (nsq, at most ~5000 distance tests a build) instead.
  const std::string style = files.particles <= kNsqParticles ? " nsq" : " bin";
  std::vector<std::string> c = {
      "atom_style granular", "atom_modify map array", "boundary m m m", "newton off",
      "communicate single vel yes", "units si", "read_data " + files.data,
      // A list check every step, rebuilt when a particle moved half the skin (as ours).
      "neighbor " + num(cfg.get_double("dem.neighbor.skin")) + style, "neigh_modify delay 0"};
  const double e_p = cfg.get_double("dem.particle.youngs_modulus");
  const double nu_p = cfg.get_double("dem.particle.poisson_ratio");
  const bool rigid = rigid_wall(cfg);
  const double e_w =
      rigid ? kRigidWallFactor * e_p : cfg.get_double("dem.wall.elastic.youngs_modulus");
  if (std::max(e_p, e_w) > kLiggghtsHardModulus) {
    c.insert(c.begin() + 6, "hard_particles yes");  // after units si
  }
  if (std::min(e_p, e_w) < kLiggghtsSoftModulus) {
    c.insert(c.begin() + 6, "soft_particles yes");
  }
  const double nu_w = rigid ? nu_p : cfg.get_double("dem.wall.elastic.poisson_ratio");
  const bool damped = cfg.get_string("dem.contact.damping") != "none";
  double e_pp = liggghts_restitution(cfg.get_double("dem.contact.particle_particle.restitution"),
                                     damped, "dem.contact.particle_particle.restitution");
  double e_pw_in = cfg.get_double("dem.contact.particle_wall.restitution");
  if (cfg.was_set("dem.floor.restitution") &&
      !cfg.was_set("dem.contact.particle_wall.restitution")) {
    e_pw_in = cfg.get_double("dem.floor.restitution");  // the older name (make_settings)
  }
  const double e_pw =
      liggghts_restitution(e_pw_in, damped, "dem.contact.particle_wall.restitution");
  const bool friction = cfg.get_string("dem.contact.tangential") == "history";
  const double mu_pp = friction ? cfg.get_double("dem.contact.particle_particle.friction") : 0.0;
  const double mu_pw = friction ? cfg.get_double("dem.contact.particle_wall.friction") : 0.0;
  // Type 1: particles, type 2: walls; the wall-wall entries are never used.
  auto pair_matrix = [](const std::string& name, double pp, double pw) {
    return "fix m_" + name + " all property/global " + name + " peratomtypepair 2 " + num(pp) +
           " " + num(pw) + " " + num(pw) + " " + num(pw);
  };
  c.push_back("fix m_youngs all property/global youngsModulus peratomtype " + num(e_p) + " " +
              num(e_w));
  c.push_back("fix m_poisson all property/global poissonsRatio peratomtype " + num(nu_p) + " " +
              num(nu_w));
  c.push_back(pair_matrix("coefficientRestitution", e_pp, e_pw));
  c.push_back(pair_matrix("coefficientFriction", mu_pp, mu_pw));
  const std::string& rolling = cfg.get_string("dem.contact.rolling");
  if (rolling != "none") {
    c.push_back(pair_matrix("coefficientRollingFriction",
                            cfg.get_double("dem.contact.particle_particle.rolling_friction"),
                            cfg.get_double("dem.contact.particle_wall.rolling_friction")));
  }
  if (rolling == "epsd") {
    // LIGGGHTS' epsd adds a viscous rolling dashpot; ours is model C without it.
    c.push_back(pair_matrix("coefficientRollingViscousDamping", 0.0, 0.0));
  }
  // limitForce: the normal force is clipped at zero, as ours (and as our damping is
  // calibrated: liggghts_restitution).
  const std::string law = models(cfg);
  c.push_back("pair_style gran " + law + " limitForce on");
  c.push_back("pair_coeff * *");
  c.push_back("timestep " + num(dt));
  const auto g = cfg.get_vec3("gravity");
  const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  if (gn > 0.0) {
    c.push_back("fix gravity all gravity " + num(gn) + " vector " + num(g[0] / gn) + " " +
                num(g[1] / gn) + " " + num(g[2] / gn));
  }
  // Walls (make_settings: a vessel replaces the floor, box and cylinder).
  const std::string wall = "all wall/gran " + law;
  const std::string limit = " limitForce on";
  if (!files.stl_parts.empty()) {
    std::string ids;
    for (const auto& part : files.stl_parts) {
      c.push_back("fix mesh_" + part + " all mesh/surface file " + files.stl_dir + "/" + part +
                  ".stl type 2");
      ids += " mesh_" + part;
    }
    c.push_back("fix walls " + wall + " mesh n_meshes " + std::to_string(files.stl_parts.size()) +
                " meshes" + ids + limit);
  } else {
    if (cfg.get_bool("dem.floor.enabled")) {
      c.push_back("fix floor " + wall + " primitive type 2 zplane " +
                  num(cfg.get_double("dem.floor.z")) + limit);
    }
    if (cfg.get_bool("dem.box.enabled")) {
      const auto lo = cfg.get_vec3("dem.box.lower");
      const auto hi = cfg.get_vec3("dem.box.upper");
      const char* axis[2] = {"x", "y"};  // the box is four side walls (walls.cpp)
      for (int a = 0; a < 2; ++a) {
        c.push_back(std::string("fix box_") + axis[a] + "_lower " + wall + " primitive type 2 " +
                    axis[a] + "plane " + num(lo[static_cast<std::size_t>(a)]) + limit);
        c.push_back(std::string("fix box_") + axis[a] + "_upper " + wall + " primitive type 2 " +
                    axis[a] + "plane " + num(hi[static_cast<std::size_t>(a)]) + limit);
      }
    }
    if (cfg.get_bool("dem.cylinder.enabled")) {
      const auto cc = cfg.get_vec3("dem.cylinder.center");
      c.push_back("fix cylinder " + wall + " primitive type 2 zcylinder " +
                  num(cfg.get_double("dem.cylinder.radius")) + " " + num(cc[0]) + " " + num(cc[1]) +
                  limit);
    }
  }
  // The coupler's forces: fix external calls the backend every step (pf/callback 1 1) for
  // the force to add to each atom it owns (docs/dem-backends.md, forces).
  if (files.external_forces) {
    c.push_back("fix ext all external pf/callback 1 1");
  }
  c.push_back("fix integrate all nve/sphere");
  return c;
}

void write_liggghts_data(const std::string& path, const std::vector<LiggghtsParticle>& particles,
                         const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) {
  std::ofstream f(path);
  if (!f) {
    throw std::runtime_error("cannot write the LIGGGHTS data file " + path);
  }
  f << std::setprecision(17);
  f << "Wurster particles for LIGGGHTS (dem.backend = liggghts)\n\n"
    << particles.size() << " atoms\n2 atom types\n\n";
  const char* names[3][2] = {{"xlo", "xhi"}, {"ylo", "yhi"}, {"zlo", "zhi"}};
  for (int a = 0; a < 3; ++a) {
    f << lower[a] << " " << upper[a] << " " << names[a][0] << " " << names[a][1] << "\n";
  }
  f << "\nAtoms\n\n";
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const auto& p = particles[k];
    f << k + 1 << " 1 " << p.diameter << " " << p.density << " " << p.x.x() << " " << p.x.y() << " "
      << p.x.z() << "\n";
  }
  f << "\nVelocities\n\n";
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const auto& p = particles[k];
    f << k + 1 << " " << p.v.x() << " " << p.v.y() << " " << p.v.z() << " " << p.w.x() << " "
      << p.w.y() << " " << p.w.z() << "\n";
  }
  if (!f.flush()) {
    throw std::runtime_error("cannot write the LIGGGHTS data file " + path);
  }
}

}  // namespace wurster::dem
