// DEM backends (docs/dem-backends.md): the registry against the schema, the mapping of our
// keys to LIGGGHTS commands and its refusals. None of this needs libliggghts; the coupled
// runs through LIGGGHTS are integration tests (tests/integration, *.liggghts).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "wurster/dem/contact_law.hpp"
#include "wurster/dem/dem_backend.hpp"
#include "wurster/dem/liggghts_input.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wd = wurster::dem;

namespace {

wurster::config::Config parse(const std::string& yaml) {
  auto cfg = wurster::runconfig::parse_run_config(yaml, "test.yaml");
  cfg.set_from_string("dem.backend", "liggghts");
  wurster::runconfig::check_cross_keys(cfg);
  return cfg;
}

std::vector<std::string> commands(const std::string& yaml, const wd::LiggghtsFiles& files = {}) {
  wd::LiggghtsFiles f = files;
  if (f.data.empty()) {
    f.data = "p.data";
  }
  return wd::liggghts_commands(parse(yaml), f, 1e-5);
}

bool has(const std::vector<std::string>& c, const std::string& line) {
  return std::find(c.begin(), c.end(), line) != c.end();
}

std::string refusal(const std::string& yaml) {
  try {
    wd::check_liggghts_config(parse(yaml));
  } catch (const wurster::config::ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

// The fluidized-bed test's walls and law (tests/integration/configs/fluidized-bed.yaml).
const std::string kBoxBed =
    "dem:\n"
    "  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}\n"
    "  floor: {enabled: true, z: 0.0}\n"
    "  box: {enabled: true, lower: [-0.014, -0.014, 0.0], upper: [0.014, 0.014, 0.21]}\n";

}  // namespace

TEST(DemBackends, RegistryIsTheSchemasChoice) {
  const auto* spec = wurster::runconfig::run_schema().find("dem.backend");
  ASSERT_NE(spec, nullptr);
  std::vector<std::string> names;
  for (const auto& b : wd::dem_backends()) {
    names.push_back(b.name);
    EXPECT_FALSE(b.doc.empty()) << b.name;
    EXPECT_FALSE(b.keys.empty()) << b.name;
    // Every key it says it honours is a key (or a prefix of keys) of the schema.
    for (const auto& k : b.keys) {
      const auto& all = wurster::runconfig::run_schema().keys();
      const bool known = std::any_of(all.begin(), all.end(), [&](const auto& s) {
        return k.back() == '.' ? s.path.rfind(k, 0) == 0 : s.path == k;
      });
      EXPECT_TRUE(known) << b.name << " honours unknown key " << k;
    }
  }
  EXPECT_EQ(names, spec->choices);
  EXPECT_EQ(std::get<std::string>(spec->default_value), "native");
}

TEST(LiggghtsInput, RestitutionGivesOurDamping) {
  // LIGGGHTS' Hertz damping at e_L is Tsuji's with alpha(e_L) = sqrt(5)|ln e_L| /
  // sqrt(ln^2 e_L + pi^2) (docs/models/contact.md, damping): it must be the coefficient
  // our clipped law uses for e. 1e-12: the inversion is closed-form, round-off only.
  for (double e : {0.14, 0.3, 0.5, 0.6, 0.85, 0.98, 1.0}) {
    const double el = wd::liggghts_restitution(e, true, "k");
    EXPECT_NEAR(wd::tsuji_alpha(el), wd::damping_for_restitution(wd::HertzNormal::kId, e), 1e-12)
        << e;
    EXPECT_LE(el, e) << "clipping raises e, so the calibrated damping is stronger";
  }
  EXPECT_EQ(wd::liggghts_restitution(0.6, false, "k"), 1.0);  // damping none: elastic
  // Below e ~ 0.135 our calibrated alpha exceeds sqrt(5), LIGGGHTS' largest: refused.
  EXPECT_THROW((void)wd::liggghts_restitution(0.1, true, "k"), wurster::config::ConfigError);
}

TEST(LiggghtsInput, BoxBedCommands) {
  const auto c = commands(kBoxBed);
  EXPECT_EQ(c.front(), "atom_style granular");
  EXPECT_TRUE(has(c, "read_data p.data"));
  EXPECT_TRUE(has(c, "boundary m m m"));
  // dem.neighbor.skin's default; all with all for a few particles, else binned.
  EXPECT_TRUE(has(c, "neighbor 0.00025000000000000001 nsq"));
  EXPECT_TRUE(has(c, "pair_style gran model hertz tangential history limitForce on"));
  EXPECT_TRUE(has(c, "timestep 1.0000000000000001e-05"));
  EXPECT_TRUE(has(c, "fix gravity all gravity 9.8100000000000005 vector 0 0 -1"));
  // Rigid walls (dem.wall.model default): E_wall = 1e16 E_p; Poisson ratio as the pellets'.
  const std::string youngs = "fix m_youngs all property/global youngsModulus peratomtype 10000000 ";
  const auto y = std::find_if(c.begin(), c.end(),
                              [&](const std::string& s) { return s.rfind(youngs, 0) == 0; });
  ASSERT_NE(y, c.end());
  EXPECT_DOUBLE_EQ(std::stod(y->substr(youngs.size())), 1e23);
  EXPECT_TRUE(has(c,
                  "fix m_poisson all property/global poissonsRatio peratomtype "
                  "0.29999999999999999 0.29999999999999999"));
  // Default friction 0.38 / 0.6.
  EXPECT_TRUE(has(c,
                  "fix m_coefficientFriction all property/global coefficientFriction "
                  "peratomtypepair 2 0.38 0.59999999999999998 0.59999999999999998 "
                  "0.59999999999999998"));
  const std::string wall = "all wall/gran model hertz tangential history primitive type 2 ";
  EXPECT_TRUE(has(c, "fix floor " + wall + "zplane 0 limitForce on"));
  EXPECT_TRUE(has(c, "fix box_x_lower " + wall + "xplane -0.014 limitForce on"));
  EXPECT_TRUE(has(c, "fix box_x_upper " + wall + "xplane 0.014 limitForce on"));
  EXPECT_TRUE(has(c, "fix box_y_lower " + wall + "yplane -0.014 limitForce on"));
  EXPECT_TRUE(has(c, "fix box_y_upper " + wall + "yplane 0.014 limitForce on"));
  EXPECT_FALSE(std::any_of(c.begin(), c.end(), [](const std::string& s) {
    return s.find("rolling") != std::string::npos || s.find("mesh") != std::string::npos;
  }));
  // The external forces come in after the walls, the integrator last.
  ASSERT_GE(c.size(), 2u);
  EXPECT_EQ(c[c.size() - 2], "fix ext all external pf/callback 1 1");
  EXPECT_EQ(c.back(), "fix integrate all nve/sphere");
  // The restitution handed over is e_L of each pair.
  const std::string e =
      "fix m_coefficientRestitution all property/global coefficientRestitution "
      "peratomtypepair 2 ";
  const auto it =
      std::find_if(c.begin(), c.end(), [&](const std::string& s) { return s.rfind(e, 0) == 0; });
  ASSERT_NE(it, c.end());
  double pp = 0, pw = 0;
  ASSERT_EQ(std::sscanf(it->c_str() + e.size(), "%lf %lf", &pp, &pw), 2);
  EXPECT_EQ(pp, wd::liggghts_restitution(0.85, true, "k"));
  EXPECT_EQ(pw, wd::liggghts_restitution(0.6, true, "k"));
}

TEST(LiggghtsInput, ManyParticlesAreBinned) {
  wd::LiggghtsFiles files;
  files.data = "p.data";
  files.particles = 101;
  EXPECT_TRUE(has(commands(kBoxBed, files), "neighbor 0.00025000000000000001 bin"));
}

TEST(LiggghtsInput, RollingElasticWallsAndVessel) {
  const std::string yaml =
      "dem:\n"
      "  contact:\n"
      "    rolling: epsd\n"
      "    particle_particle: {rolling_friction: 0.3}\n"
      "  wall: {model: elastic, elastic: {youngs_modulus: 2.0e7, poisson_ratio: 0.25}}\n"
      "geometry: {vessel: strea1}\n";
  wd::LiggghtsFiles files{"p.data", "/tmp/stl", {"base", "wurster_tube"}};
  const auto c = commands(yaml, files);
  EXPECT_TRUE(has(c,
                  "pair_style gran model hertz tangential history rolling_friction epsd "
                  "limitForce on"));
  EXPECT_TRUE(has(c,
                  "fix m_coefficientRollingFriction all property/global "
                  "coefficientRollingFriction peratomtypepair 2 0.29999999999999999 "
                  "0.45000000000000001 0.45000000000000001 0.45000000000000001"));
  // LIGGGHTS' epsd has a viscous term that ours (Ai et al. model C without it) has not.
  EXPECT_TRUE(has(c,
                  "fix m_coefficientRollingViscousDamping all property/global "
                  "coefficientRollingViscousDamping peratomtypepair 2 0 0 0 0"));
  EXPECT_TRUE(
      has(c, "fix m_youngs all property/global youngsModulus peratomtype 10000000 20000000"));
  EXPECT_TRUE(has(c, "fix mesh_base all mesh/surface file /tmp/stl/base.stl type 2"));
  EXPECT_TRUE(
      has(c, "fix mesh_wurster_tube all mesh/surface file /tmp/stl/wurster_tube.stl type 2"));
  EXPECT_TRUE(has(c,
                  "fix walls all wall/gran model hertz tangential history rolling_friction "
                  "epsd mesh n_meshes 2 meshes mesh_base mesh_wurster_tube limitForce on"));
  // A vessel replaces the floor (make_settings): no plane.
  EXPECT_FALSE(std::any_of(c.begin(), c.end(), [](const std::string& s) {
    return s.find("primitive") != std::string::npos;
  }));
}

TEST(LiggghtsInput, SoftAndHardOnlyBeyondLiggghtsGuards) {
  // LIGGGHTS stops below 5e6 Pa unless `soft_particles yes` (at 5e6, the base case, it
  // runs) and above 1e9 Pa unless `hard_particles yes` (our rigid wall, 1e16 E_p).
  const std::string elastic = "  wall: {model: elastic}\n";
  const auto at = commands(
      "dem:\n  particle: {youngs_modulus: 5.0e6}\n"
      "  wall: {model: elastic, elastic: {youngs_modulus: 1.0e9}}\n");
  EXPECT_FALSE(has(at, "soft_particles yes"));
  EXPECT_FALSE(has(at, "hard_particles yes"));
  const auto soft = commands("dem:\n  particle: {youngs_modulus: 1.0e6}\n" + elastic);
  ASSERT_GT(soft.size(), 7u);
  EXPECT_EQ(soft[5], "units si");
  EXPECT_EQ(soft[6], "soft_particles yes");
  EXPECT_FALSE(has(soft, "hard_particles yes"));
  EXPECT_TRUE(has(commands(kBoxBed), "hard_particles yes"));  // rigid walls
}

TEST(LiggghtsInput, FrictionlessAndUndamped) {
  const auto c = commands("dem: {contact: {tangential: none, damping: none}}\n");
  EXPECT_TRUE(has(c, "pair_style gran model hertz tangential no_history limitForce on"));
  EXPECT_TRUE(has(c,
                  "fix m_coefficientFriction all property/global coefficientFriction "
                  "peratomtypepair 2 0 0 0 0"));
  EXPECT_TRUE(has(c,
                  "fix m_coefficientRestitution all property/global coefficientRestitution "
                  "peratomtypepair 2 1 1 1 1"));
}

TEST(LiggghtsInput, RefusalsNameKeyValueAndOffer) {
  EXPECT_EQ(refusal(kBoxBed), "(accepted)");
  auto expect = [](const std::string& msg, const std::vector<std::string>& parts) {
    for (const auto& p : parts) {
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    }
  };
  expect(refusal("dem: {contact: {normal: linear, damping: linear_viscous}}\n"),
         {"dem.contact.normal", "'linear'", "hertz"});
  expect(refusal("dem: {neighbor: {skin_model: per_particle}}\n"),
         {"dem.neighbor.skin_model", "'per_particle'", "uniform"});
  expect(refusal("dem: {floor: {oscillation: {amplitude: 1.0e-3}}}\n"),
         {"dem.floor.oscillation.amplitude", "0.001", "fix move/mesh"});
  expect(refusal("run: {checkpoint_interval: 0.1}\n"), {"run.checkpoint_interval", "0.1"});
  // The command list refuses the same (it checks first).
  EXPECT_THROW((void)commands("dem: {neighbor: {skin_model: per_particle}}\n"),
               wurster::config::ConfigError);
}
