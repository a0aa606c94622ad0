// Per-pellet Verlet skins (DemSettings::skin_model = kPerParticle): the contacts and
// forces are those of the uniform list, step by step, in a dense box with fast pellets
// shot through it; the result does not depend on the thread count; a saved run restored
// (bed file and checkpoint) continues bitwise.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

#include "wurster/dem/bed_file.hpp"
#include "wurster/dem/dem_checkpoint.hpp"
#include "wurster/dem/dem_solver.hpp"
#include "wurster/dem/sub_models/epsd.hpp"

using Eigen::Vector3d;
using wurster::dem::DemSettings;
using wurster::dem::DemSolver;
using wurster::dem::DemState;
using wurster::dem::RollingModel;
using wurster::dem::SkinModel;
using wurster::dem::SkinSpeed;

namespace {

constexpr double kDt = 2e-6;

// A box (floor and side walls) with a jittered 12 x 12 x 12 lattice (2.1 mm) of 1.75-2.05 mm
// spheres: most fall at < 1 m/s into a dense heap, every 8th is shot at 2-8 m/s in a
// random direction (the fast tail that sets the build interval of a uniform list).
DemSettings box_settings(SkinModel model, int threads, int sort_interval) {
  DemSettings s;
  s.particle = {1e7, 0.3, false};
  s.law.models.rolling = wurster::dem::EpsdRolling::kId;
  s.particle_particle = {0.85, 0.38, 0.2};
  s.particle_wall = {0.6, 0.6, 0.2};
  s.floor = {true, 0.0};
  s.box = {true, Vector3d(-0.0135, -0.0135, 0), Vector3d(0.0135, 0.0135, 0)};
  s.skin_model = model;
  s.skin_steps = 100.0;  // h_i = |v| 2e-4 s: 0.4-1.6 mm for the fast ones, clamped to 1.375
  s.sort_interval = sort_interval;
  s.threads = threads;
  return s;
}

void fill(DemSolver& dem) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uint64_t id = 10;
  int k_all = 0;
  for (int k = 0; k < 12; ++k) {
    for (int j = 0; j < 12; ++j) {
      for (int i = 0; i < 12; ++i, ++k_all) {
        const Vector3d x = 2.1e-3 * Vector3d(i - 5.5, j - 5.5, k + 0.6) +
                           5e-5 * Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        Vector3d v(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 1.0);
        if (k_all % 8 == 0) {
          v = (2.0 + 6.0 * u(rng)) * v.normalized();
        }
        dem.add_particle(id, x, v, 1.75e-3 + 3.0e-4 * u(rng), 1500);
        id += 3;
      }
    }
  }
}

// Particles whose id, position, velocity, spin, contact force or torque differ (values
// compared with ==: -0 and +0 are equal; see SameContactsAndForcesAsTheUniformList).
std::size_t differing(const DemSolver& a, const DemSolver& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    n += a.ids()[i] != b.ids()[i] || a.positions()[i] != b.positions()[i] ||
         a.velocities()[i] != b.velocities()[i] ||
         a.angular_velocities()[i] != b.angular_velocities()[i] ||
         a.contact_force(i) != b.contact_force(i) || a.contact_torque(i) != b.contact_torque(i);
  }
  return n;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "_" + std::to_string(::getpid()) + ".h5"))
      .string();
}

}  // namespace

TEST(PerParticleSkins, SameContactsAndForcesAsTheUniformList) {
  // Without reordering (sort_interval 0) the storage order is fixed and every row of both
  // lists is sorted by j, so the pairs that touch are evaluated in the same order; the
  // extra pairs of the per-particle list never touch (a pair that can touch before the
  // next build is in both lists) and add nothing (pair_contacts.cpp: no-op for apart
  // pairs). So the forces and the trajectories must be equal after every step, whatever
  // the (different) build steps; the only freedom is the sign of a zero (an apart pair
  // stored for a mixed j adds +0 to a torque sum), hence == rather than a bit compare.
  DemSolver uniform(box_settings(SkinModel::kUniform, 2, 0));
  DemSolver per(box_settings(SkinModel::kPerParticle, 2, 0));
  fill(uniform);
  fill(per);
  std::size_t max_diff = 0, contacts = 0;
  for (int chunk = 0; chunk < 40; ++chunk) {
    uniform.advance(kDt, 50);
    per.advance(kDt, 50);
    max_diff = std::max(max_diff, differing(uniform, per));
    EXPECT_EQ(uniform.particle_contacts(), per.particle_contacts()) << "chunk " << chunk;
    contacts += per.particle_contacts();
  }
  EXPECT_EQ(max_diff, 0u);
  const DemState st = per.state();
  std::size_t fast = 0;
  for (const double h : st.half_skin) {
    fast += h > 0.5 * per.settings().skin ? 1 : 0;
  }
  std::printf(
      "[Skins] builds uniform %llu, per-particle %llu; pairs %zu vs %zu; fast %zu; "
      "contacts/step %.1f\n",
      static_cast<unsigned long long>(uniform.neighbour_builds()),
      static_cast<unsigned long long>(per.neighbour_builds()), uniform.neighbour_pairs(),
      per.neighbour_pairs(), fast, static_cast<double>(contacts) / 40.0);
  // The case is worth testing: contacts (about 480 a step in this run, 0.28 per pellet;
  // the coater's bed has 0.41), fast pellets with wider skins, fewer builds.
  EXPECT_GT(contacts / 40, 300u);
  EXPECT_GT(fast, 20u);
  EXPECT_LT(per.neighbour_builds() * 2, uniform.neighbour_builds());
  EXPECT_GE(per.neighbour_pairs(), uniform.neighbour_pairs());
  // Control: the case is chaotic enough that a contact missed or evaluated differently
  // shows: one pellet moved by 1e-12 m at the start ends with many particles elsewhere.
  DemSolver nudged(box_settings(SkinModel::kUniform, 2, 0));
  fill(nudged);
  DemState s0 = nudged.state();
  s0.position[500].x() += 1e-12;
  nudged.restore(s0);
  DemSolver again(box_settings(SkinModel::kUniform, 2, 0));
  fill(again);
  again.restore(again.state());  // the same path through restore(), unperturbed
  nudged.advance(kDt, 2000);
  again.advance(kDt, 2000);
  EXPECT_GT(differing(uniform, nudged), 100u);
}

TEST(PerParticleSkins, AFloorBelowHalfTheSkinGivesTheContactsAndForcesOfTheUniformList) {
  // skin_min_fraction 0.2: the slow pellets get h_i = max(u_i T dt, 0.2 skin/2) instead
  // of at least skin/2, so their pairs are listed within R_i + R_j + h_i + h_j (shorter
  // rows) and the list is rebuilt when any pellet moved more than its own h_i. Any h_i > 0
  // keeps every pair that can touch before the next build in the list (a pair left out is
  // farther than R_i + R_j + h_i + h_j, and neither end moves more than its h_i until
  // then), so, as in SameContactsAndForcesAsTheUniformList, the forces and trajectories
  // are those of the uniform list after every step, with u_i the own speed and with the
  // relative speed to the partners (SkinSpeed::kRelative).
  DemSolver uniform(box_settings(SkinModel::kUniform, 2, 0));
  DemSettings low = box_settings(SkinModel::kPerParticle, 2, 0);
  low.skin_min_fraction = 0.2;
  DemSolver own(low);
  low.skin_speed = SkinSpeed::kRelative;
  DemSolver relative(low);
  DemSolver per_half(box_settings(SkinModel::kPerParticle, 2, 0));  // floor skin/2
  for (DemSolver* d : {&uniform, &own, &relative, &per_half}) {
    fill(*d);
  }
  std::size_t max_diff = 0, pairs_own = 0, pairs_relative = 0, pairs_half = 0;
  for (int chunk = 0; chunk < 20; ++chunk) {
    for (DemSolver* d : {&uniform, &own, &relative, &per_half}) {
      d->advance(kDt, 50);
    }
    max_diff = std::max({max_diff, differing(uniform, own), differing(uniform, relative)});
    EXPECT_EQ(uniform.particle_contacts(), own.particle_contacts()) << "chunk " << chunk;
    EXPECT_EQ(uniform.particle_contacts(), relative.particle_contacts()) << "chunk " << chunk;
    pairs_own += own.neighbour_pairs();
    pairs_relative += relative.neighbour_pairs();
    pairs_half += per_half.neighbour_pairs();
  }
  EXPECT_EQ(max_diff, 0u);
  std::printf(
      "[Skins] floor 0.2: builds %llu (own speed), %llu (relative), %llu (floor skin/2); "
      "pairs %zu, %zu, %zu\n",
      static_cast<unsigned long long>(own.neighbour_builds()),
      static_cast<unsigned long long>(relative.neighbour_builds()),
      static_cast<unsigned long long>(per_half.neighbour_builds()), pairs_own / 20,
      pairs_relative / 20, pairs_half / 20);
  // The floor is in force: shorter lists and, with the own speed, more builds (slow
  // pellets set moving by a collision reach their smaller h_i sooner). The relative speed
  // widens the skins of the neighbours of fast pellets: fewer builds; here, where an
  // eighth of the pellets fly at 2-8 m/s through the heap, at the price of about twice the
  // pairs (in the coater's bed, with few fast pellets, the list is shorter:
  // docs/performance.md).
  EXPECT_LT(pairs_own, pairs_half);
  EXPECT_GT(own.neighbour_builds(), per_half.neighbour_builds());
  EXPECT_LT(relative.neighbour_builds(), own.neighbour_builds());
  const DemState st = own.state();
  EXPECT_EQ(*std::min_element(st.half_skin.begin(), st.half_skin.end()),
            0.2 * (0.5 * own.settings().skin));
}

TEST(PerParticleSkins, ResultDoesNotDependOnTheThreadCount) {
  // With reordering (the run configs' default, every 20 builds): 1 and 2 threads bitwise,
  // with the own speed and with the relative speed and a lower floor.
  for (const SkinSpeed speed : {SkinSpeed::kOwn, SkinSpeed::kRelative}) {
    DemSettings s1 = box_settings(SkinModel::kPerParticle, 1, 20);
    s1.skin_speed = speed;
    s1.skin_min_fraction = speed == SkinSpeed::kOwn ? 1.0 : 0.2;
    DemSettings s2 = s1;
    s2.threads = 2;
    DemSolver one(s1);
    DemSolver two(s2);
    fill(one);
    fill(two);
    one.advance(kDt, 2000);
    two.advance(kDt, 2000);
    EXPECT_EQ(one.neighbour_builds(), two.neighbour_builds());
    EXPECT_EQ(differing(one, two), 0u);
    EXPECT_EQ(one.state().half_skin, two.state().half_skin);
  }
}

TEST(PerParticleSkins, SavedAndRestoredRunContinuesBitwise) {
  DemSolver whole(box_settings(SkinModel::kPerParticle, 1, 5));
  fill(whole);
  whole.advance(kDt, 2000);
  DemSolver first(box_settings(SkinModel::kPerParticle, 1, 5));
  fill(first);
  first.advance(kDt, 1000);
  const DemState saved = first.state();
  ASSERT_EQ(saved.half_skin.size(), saved.id.size());
  // Bed file (HDF5) and checkpoint, each restored into a 2-thread solver.
  const auto bed = temp_path("skins_state");
  wurster::dem::save_bed_file(bed, first, 3);
  DemSolver from_bed(box_settings(SkinModel::kPerParticle, 2, 5));
  EXPECT_EQ(wurster::dem::load_bed_file(bed, from_bed), 3u);
  EXPECT_EQ(from_bed.state().half_skin, saved.half_skin);
  from_bed.advance(kDt, 1000);
  EXPECT_EQ(from_bed.neighbour_builds(), whole.neighbour_builds());
  EXPECT_EQ(differing(whole, from_bed), 0u);
  const std::filesystem::path ckpt = temp_path("skins_ckpt");
  wurster::dem::save_dem_state(first, ckpt);
  DemSolver from_ckpt(box_settings(SkinModel::kPerParticle, 2, 5));
  wurster::dem::load_dem_state(from_ckpt, ckpt);
  from_ckpt.advance(kDt, 1000);
  EXPECT_EQ(from_ckpt.neighbour_builds(), whole.neighbour_builds());
  EXPECT_EQ(differing(whole, from_ckpt), 0u);
  // Control: without the saved skins the restored list gets skins from the velocities
  // now, its builds (and so its reorderings, every 5th build) come at other steps and
  // the run ends elsewhere (the summation order of the forces): the field matters.
  DemState no_skins = saved;
  no_skins.half_skin.clear();
  DemSolver bare(box_settings(SkinModel::kPerParticle, 1, 5));
  bare.restore(no_skins);
  bare.advance(kDt, 1000);
  EXPECT_GT(differing(whole, bare), 10u);
  std::filesystem::remove(bed);
  std::filesystem::remove(ckpt);
}

TEST(PerParticleSkins, RelativeSkinsRestoredFromACheckpointContinueBitwise) {
  // The relative speed reads the partners of the last list: a restored solver rebuilds
  // that list from the saved positions at the build and skins, so its next build chooses
  // the skins the saved run chose.
  DemSettings s = box_settings(SkinModel::kPerParticle, 1, 5);
  s.skin_speed = SkinSpeed::kRelative;
  s.skin_min_fraction = 0.2;
  DemSolver whole(s);
  fill(whole);
  whole.advance(kDt, 2000);
  DemSolver first(s);
  fill(first);
  first.advance(kDt, 1000);
  const std::filesystem::path ckpt = temp_path("relative_skins_ckpt");
  wurster::dem::save_dem_state(first, ckpt);
  s.threads = 2;
  DemSolver from_ckpt(s);
  wurster::dem::load_dem_state(from_ckpt, ckpt);
  from_ckpt.advance(kDt, 1000);
  EXPECT_EQ(from_ckpt.neighbour_builds(), whole.neighbour_builds());
  EXPECT_EQ(differing(whole, from_ckpt), 0u);
  EXPECT_EQ(from_ckpt.state().half_skin, whole.state().half_skin);
  std::filesystem::remove(ckpt);
}

TEST(PerParticleSkins, BadParametersAreRefused) {
  DemSettings s = box_settings(SkinModel::kPerParticle, 1, 0);
  s.skin_steps = 0.0;
  EXPECT_THROW(DemSolver{s}, std::invalid_argument);
  s = box_settings(SkinModel::kPerParticle, 1, 0);
  s.skin_max_half = 0.4 * s.skin;
  try {
    DemSolver bad(s);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_half_skin"), std::string::npos) << e.what();
  }
  for (const double f : {0.0, -0.5, 1.5}) {
    s = box_settings(SkinModel::kPerParticle, 1, 0);
    s.skin_min_fraction = f;
    try {
      DemSolver bad(s);
      ADD_FAILURE() << "no error for " << f;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("min_fraction"), std::string::npos) << e.what();
    }
  }
}
