// Vessel walls from the config, insertion from size distributions (fill) and bed files.
// Statistical tolerances are 4 standard deviations of the estimator for the drawn N (a
// normal tail of 6e-5; the seed is fixed, so each test is deterministic and the margin
// only guards against a seed that happens to be unlucky).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "wurster/dem/bed_file.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/insertion.hpp"
#include "wurster/io/particle_writer.hpp"
#include "wurster/runconfig/run_schema.hpp"

using Eigen::Vector3d;
using wurster::dem::Rng;
using wurster::dem::SizeDistribution;
using wurster::dem::SizeModel;

namespace {

constexpr double kPi = std::numbers::pi;

wurster::config::Config parse(const std::string& yaml) {
  auto cfg = wurster::runconfig::parse_run_config(yaml, "test.yaml");
  wurster::runconfig::check_cross_keys(cfg);
  return cfg;
}

std::string error_of(const std::string& yaml) {
  try {
    (void)wurster::dem::make_solver(parse(yaml));
  } catch (const wurster::config::ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

double mass_of(double d, double rho) { return rho * kPi / 6.0 * d * d * d; }

}  // namespace

TEST(DemVessel, WallsComeFromTheGeometryConfig) {
  const auto cfg = parse("geometry: {vessel: strea1}\n");
  const auto vessel = wurster::dem::make_vessel(cfg);
  ASSERT_TRUE(vessel);
  EXPECT_EQ(vessel->surfaces().size(), 2u);                      // vessel_wall and wurster_tube
  EXPECT_FALSE(wurster::dem::make_settings(cfg).floor.enabled);  // the base is the floor
  EXPECT_EQ(wurster::dem::make_vessel(parse("run: {name: x}\n")), nullptr);
  EXPECT_NE(error_of("geometry: {vessel: strea1}\ndem: {floor: {enabled: true}}\n")
                .find("dem.floor.enabled: true together with geometry.vessel = strea1"),
            std::string::npos);
}

// Two pellets released just above the STREA-1 bowl: one over the flat base under the
// tube, one over the sloped bowl wall (28.7 deg). Rolling resistance cdt (the MCC set,
// mu_r = 0.45, docs/models/contact.md, material data) so that a rolling sphere stops. Both must
// come to rest inside the vessel, on the wall and not through it.
TEST(DemVessel, PelletsDroppedIntoTheBowlRestInsideTheVessel) {
  const auto cfg = parse(
      "geometry: {vessel: strea1}\n"
      "dem: {contact: {rolling: cdt},\n"
      "      insertion: {lattice: {count: [2, 1, 1], origin: [0.010, 0.0, 0.010],\n"
      "                            spacing: [0.025, 0.0, 0.0]}}}\n");
  auto solver = wurster::dem::make_solver(cfg);
  const auto vessel = wurster::dem::make_vessel(cfg);
  ASSERT_EQ(solver->size(), 2u);
  for (int k = 0; k < 60; ++k) {
    solver->advance(1e-5, 1000);  // 0.6 s
    for (std::size_t i = 0; i < 2; ++i) {
      // Never through a wall at any time: the centre stays in the vessel.
      ASSERT_TRUE(vessel->contains(solver->positions()[i])) << "particle " << i << " at step " << k;
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const Vector3d x = solver->positions()[i];
    const double r = 0.5 * solver->diameters()[i];
    // At rest: below 1 mm/s after 0.6 s (it hit the wall at ~0.4 m/s).
    EXPECT_LT(solver->velocities()[i].norm(), 1e-3) << i;
    // On a wall: the static Hertz overlap under its own weight is ~2e-7 m (0.02 % of R);
    // 1 % of R bounds it with room, and the sphere's centre is at least 0.99 R from
    // every wall.
    EXPECT_TRUE(wurster::dem::clear_of_walls(*vessel, x, 0.99 * r)) << i;
    EXPECT_FALSE(wurster::dem::clear_of_walls(*vessel, x, 1.01 * r))
        << i << " is not resting on a wall";
    EXPECT_GT(x.z(), 0.99 * r);
    EXPECT_LT(x.z(), 0.017);  // in the bowl
  }
  // The first one rests on the flat base under the tube (z = R up to the overlap).
  EXPECT_NEAR(solver->positions()[0].z(), 0.5 * solver->diameters()[0],
              0.01 * solver->diameters()[0]);
}

TEST(DemInsertion, MixtureMassFractionsMatchWithinStatisticalTolerance) {
  SizeDistribution dist;
  dist.model = SizeModel::kMixture;
  dist.diameters = {1.749e-3, 2.665e-3};
  dist.mass_fractions = {0.25, 0.75};
  Rng rng(7);
  const double rho = 1500.0;
  const auto d = wurster::dem::draw_diameters_for_mass(dist, rho, 0.2, rng);
  const double ms = mass_of(1.749e-3, rho), ml = mass_of(2.665e-3, rho);
  // Number probability of a large pellet: w_L/m_L / (w_S/m_S + w_L/m_L).
  const double p = (0.75 / ml) / (0.25 / ms + 0.75 / ml);
  double n_large = 0.0, m_large = 0.0, m_total = 0.0;
  for (const double x : d) {
    ASSERT_TRUE(x == 1.749e-3 || x == 2.665e-3);
    const double m = mass_of(x, rho);
    m_total += m;
    if (x == 2.665e-3) {
      n_large += 1.0;
      m_large += m;
    }
  }
  const auto n = static_cast<double>(d.size());
  const double sigma_p = std::sqrt(p * (1.0 - p) / n);  // binomial
  EXPECT_NEAR(n_large / n, p, 4.0 * sigma_p);
  // Mass fraction f(p) = p m_L / (p m_L + (1 - p) m_S); delta method: sigma_f = f'(p) sigma_p.
  const double mean_m = p * ml + (1.0 - p) * ms;
  const double sigma_f = ml * ms / (mean_m * mean_m) * sigma_p;
  EXPECT_NEAR(m_large / m_total, 0.75, 4.0 * sigma_f);
  EXPECT_LT(4.0 * sigma_f, 0.02);  // the test has teeth: N is large enough
}

TEST(DemInsertion, TableClassesMatchWithinStatisticalTolerance) {
  SizeDistribution dist;
  dist.model = SizeModel::kTable;
  dist.diameters = {1.5e-3, 1.75e-3, 2.0e-3};
  dist.mass_fractions = {2.0, 5.0, 3.0};  // normalised to 0.2 / 0.5 / 0.3
  Rng rng(11);
  const auto d = wurster::dem::draw_diameters(dist, 40000, rng);
  double total = 0.0;
  for (std::size_t k = 0; k < 3; ++k)
    total += dist.mass_fractions[k] / std::pow(dist.diameters[k], 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const double p = dist.mass_fractions[k] / std::pow(dist.diameters[k], 3) / total;
    const double count = static_cast<double>(std::count(d.begin(), d.end(), dist.diameters[k]));
    EXPECT_NEAR(count / 40000.0, p, 4.0 * std::sqrt(p * (1.0 - p) / 40000.0)) << k;
  }
}

TEST(DemInsertion, NormalAndLognormalMomentsMatchWithinStatisticalTolerance) {
  const std::size_t n = 40000;
  const double nn = static_cast<double>(n);
  {
    SizeDistribution dist;
    dist.model = SizeModel::kNormal;
    dist.mean = 1.75e-3;
    dist.std = 1.0e-4;
    dist.min =
        1.25e-3;  // +-5 std: the truncation removes 6e-7 of the mass, far below the tolerance
    dist.max = 2.25e-3;
    Rng rng(3);
    const auto d = wurster::dem::draw_diameters(dist, n, rng);
    double s = 0.0, s2 = 0.0;
    for (const double x : d) {
      EXPECT_GE(x, dist.min);
      EXPECT_LE(x, dist.max);
      s += x;
    }
    const double mean = s / nn;
    for (const double x : d) s2 += (x - mean) * (x - mean);
    const double sd = std::sqrt(s2 / (nn - 1.0));
    EXPECT_NEAR(mean, dist.mean, 4.0 * dist.std / std::sqrt(nn));
    // Standard error of a normal sample's std: sigma / sqrt(2 (N - 1)).
    EXPECT_NEAR(sd, dist.std, 4.0 * dist.std / std::sqrt(2.0 * (nn - 1.0)));
  }
  {
    SizeDistribution dist;
    dist.model = SizeModel::kLognormal;
    dist.mean = 1.75e-3;
    dist.std = 2.0e-4;
    dist.min = 1e-4;
    dist.max = 1e-2;  // ln-space more than 8 sigma away: no effective truncation
    Rng rng(5);
    const auto d = wurster::dem::draw_diameters(dist, n, rng);
    // ln d is normal with sigma^2 = ln(1 + s^2/m^2), mu = ln m - sigma^2/2.
    const double sigma = std::sqrt(std::log1p(0.04 / (1.75 * 1.75)));
    const double mu = std::log(1.75e-3) - 0.5 * sigma * sigma;
    double s = 0.0, s2 = 0.0, mean_lin = 0.0;
    for (const double x : d) {
      s += std::log(x);
      mean_lin += x;
    }
    const double mean = s / nn;
    mean_lin /= nn;
    for (const double x : d) {
      s2 += (std::log(x) - mean) * (std::log(x) - mean);
    }
    EXPECT_NEAR(mean, mu, 4.0 * sigma / std::sqrt(nn));
    EXPECT_NEAR(std::sqrt(s2 / (nn - 1.0)), sigma, 4.0 * sigma / std::sqrt(2.0 * (nn - 1.0)));
    // And the diameter's own mean (CLT: s / sqrt(N)).
    EXPECT_NEAR(mean_lin, dist.mean, 4.0 * dist.std / std::sqrt(nn));
  }
}

TEST(DemInsertion, MonodisperseIsExactAndMassIsWithinOneParticle) {
  SizeDistribution dist;
  dist.diameter = 1.75e-3;
  Rng rng(1);
  const double rho = 1500.0, target = 0.2;
  const auto d = wurster::dem::draw_diameters_for_mass(dist, rho, target, rng);
  // 200 g of 1.75 mm pellets at 1500 kg/m3: ceil(0.2 / m) = 47,515 (docs/cases.md, Pellets:
  // "about 47,600" for 1.749 mm).
  const double m = mass_of(1.75e-3, rho);
  EXPECT_EQ(d.size(), static_cast<std::size_t>(std::ceil(target / m)));
  double total = 0.0;
  for (const double x : d) total += mass_of(x, rho);
  EXPECT_GE(total, target);
  EXPECT_LT(total - target, m);
}

TEST(DemInsertion, FillIsWithoutOverlapsInsideTheBoxAndBitwiseReproducible) {
  const std::string yaml =
      "dem: {insertion: {model: fill, seed: 42,\n"
      "  fill: {region: box, box: {lower: [-0.01, -0.01, 0.0], upper: [0.01, 0.01, 0.02]},\n"
      "         target: mass, mass: 0.002},\n"
      "  size: {model: mixture, mixture: {diameters: \"1.749e-3, 2.665e-3\", mass_fractions: "
      "\"0.5, 0.5\"}}}}\n";
  const auto a = wurster::dem::make_solver(parse(yaml));
  const auto b = wurster::dem::make_solver(parse(yaml));
  ASSERT_GT(a->size(), 250u);
  ASSERT_EQ(a->size(), b->size());
  double total = 0.0, m_max = 0.0;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const Vector3d& x = a->positions()[i];
    const double r = 0.5 * a->diameters()[i];
    total += a->masses()[i];
    m_max = std::max(m_max, a->masses()[i]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(x[k] - r, k == 2 ? 0.0 : -0.01);
      EXPECT_LE(x[k] + r, k == 2 ? 0.02 : 0.01);
    }
    // Same seed: bitwise the same bed.
    EXPECT_EQ(x, b->positions()[i]);
    EXPECT_EQ(a->diameters()[i], b->diameters()[i]);
    // No overlaps (exact: the placement rejects with the same inequality).
    for (std::size_t j = i + 1; j < a->size(); ++j) {
      const double reach = r + 0.5 * a->diameters()[j];
      ASSERT_GE((x - a->positions()[j]).squaredNorm(), reach * reach) << i << " " << j;
    }
  }
  EXPECT_GE(total, 0.002);
  EXPECT_LT(total - 0.002, m_max);
  const auto c = wurster::dem::make_solver(
      parse("dem: {insertion: {model: fill, seed: 43,\n"
            "  fill: {region: box, box: {lower: [-0.01, -0.01, 0.0], upper: [0.01, 0.01, 0.02]},\n"
            "         target: mass, mass: 0.002},\n"
            "  size: {model: mixture, mixture: {diameters: \"1.749e-3, 2.665e-3\", mass_fractions: "
            "\"0.5, 0.5\"}}}}\n"));
  EXPECT_NE(c->positions()[0], a->positions()[0]);
}

TEST(DemInsertion, FillInTheVesselClearsTheWallsAndTube) {
  const auto cfg = parse(
      "geometry: {vessel: strea1}\n"
      "dem: {insertion: {model: fill, seed: 9, fill: {region: vessel, vessel: {z_min: 0.0, z_max: "
      "0.03},\n"
      "  target: count, count: 2000}}}\n");
  const auto s = wurster::dem::make_solver(cfg);
  const auto vessel = wurster::dem::make_vessel(cfg);
  ASSERT_EQ(s->size(), 2000u);
  for (std::size_t i = 0; i < s->size(); ++i) {
    const double r = 0.5 * s->diameters()[i];
    EXPECT_TRUE(wurster::dem::clear_of_walls(*vessel, s->positions()[i], r)) << i;
    EXPECT_GE(s->positions()[i].z() - r, 0.0);
    EXPECT_LE(s->positions()[i].z() + r, 0.03);
  }
}

TEST(DemInsertion, RegionThatCannotHoldTheMassIsRefused) {
  // 5 g in 1 cm3: a solids fraction of 3.3, refused before any attempt.
  EXPECT_NE(error_of("dem: {insertion: {model: fill, fill: {region: box,\n"
                     "  box: {lower: [0, 0, 0], upper: [0.01, 0.01, 0.01]}, mass: 0.005}}}\n")
                .find("cannot hold"),
            std::string::npos);
  // 0.3 of the box: below the RSA limit but with 10 tries per sphere the box fills up first.
  const std::string e = error_of(
      "dem: {insertion: {model: fill, fill: {region: box, max_attempts: 10,\n"
      "  box: {lower: [0, 0, 0], upper: [0.01, 0.01, 0.01]}, mass: 4.5e-4}}}\n");
  EXPECT_NE(e.find("is full after"), std::string::npos) << e;
  EXPECT_NE(error_of("dem: {insertion: {model: fill, size: {model: mixture,\n"
                     "  mixture: {diameters: \"1e-3, 2e-3\", mass_fractions: \"1\"}}}}\n")
                .find("1 fractions for 2 diameters"),
            std::string::npos);
  EXPECT_NE(error_of("dem: {insertion: {model: fill, fill: {region: vessel}}}\n")
                .find("needs a geometry.vessel"),
            std::string::npos);
}

TEST(DemBedFile, LastFrameRoundTripsIntoTheSolver) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("dem_bed_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto src = wurster::dem::make_solver(
      parse("dem: {insertion: {model: fill, seed: 5, velocity: [0.1, 0.0, -0.2],\n"
            "  fill: {region: box, box: {lower: [-0.01, -0.01, 0.0], upper: [0.01, 0.01, 0.02]},\n"
            "         target: count, count: 500},\n"
            "  size: {model: normal, normal: {mean: 1.75e-3, std: 1.0e-4, min: 1.5e-3, max: "
            "2.0e-3}}}}\n"));
  const std::size_t n = src->size();
  std::vector<double> x(3 * n), v(3 * n), zero(3 * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      x[3 * i + static_cast<std::size_t>(k)] = src->positions()[i][k];
      v[3 * i + static_cast<std::size_t>(k)] = src->velocities()[i][k];
    }
  }
  {
    wurster::io::ParticleWriter w(dir.string(), "particles", {});
    std::vector<std::uint64_t> ids0(n, 0);
    for (std::size_t i = 0; i < n; ++i) ids0[i] = 1000 + i;
    wurster::io::ParticleFrame f0;  // an earlier frame that must not be read
    f0.time = 0.0;
    f0.id = ids0;
    f0.position = zero;
    f0.velocity = zero;
    f0.diameter = src->diameters();
    w.write(f0);
    wurster::io::ParticleFrame f;
    f.time = 0.25;
    f.step = 125;
    f.id = src->ids();
    f.position = x;
    f.velocity = v;
    f.diameter = src->diameters();
    w.write(f);
    w.close();
  }
  const auto path = (dir / "particles.h5").string();
  const auto bed = wurster::dem::read_last_frame(path);
  EXPECT_EQ(bed.time, 0.25);
  EXPECT_EQ(bed.step, 125u);
  EXPECT_EQ(bed.id, src->ids());
  EXPECT_EQ(bed.position, x);
  EXPECT_EQ(bed.velocity, v);
  EXPECT_EQ(bed.diameter, src->diameters());
  const auto s = wurster::dem::make_solver(
      parse("dem: {particle: {density: 1200.0}, insertion: {model: bed_file, bed_file: {path: \"" +
            path + "\"}}}\n"));
  ASSERT_EQ(s->size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(s->ids()[i], src->ids()[i]);
    EXPECT_EQ(s->positions()[i], src->positions()[i]);
    EXPECT_EQ(s->velocities()[i], src->velocities()[i]);
    EXPECT_EQ(s->diameters()[i], src->diameters()[i]);
    EXPECT_EQ(s->densities()[i], 1200.0);
  }
  EXPECT_NE(error_of("dem: {insertion: {model: bed_file, bed_file: {path: /nonexistent/p.h5}}}\n")
                .find("/nonexistent/p.h5: cannot open"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}
