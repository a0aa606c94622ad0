// The decomposed DEM (docs/parallel-dem.md) without MPI: SlabHalo over a Communicator whose
// ranks are threads of this test. A jittered bed in a box with sliding and rolling
// springs, thrown about so that particles and their contacts cross the slab boundaries,
// gives on 2 and 3 ranks bitwise the positions, velocities, spins and springs of one
// solver with the particles in id order (tolerance 0: each rank sums the same forces in the
// same order; the claim is bitwise, so is the check).
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "wurster/dem/dem_solver.hpp"
#include "wurster/dem/parallel/slab_halo.hpp"
#include "wurster/parallel/thread_communicator.hpp"

using Eigen::Vector3d;
using wurster::dem::DemSettings;
using wurster::dem::DemSolver;
using wurster::dem::DemState;
namespace par = wurster::dem::parallel;

namespace {

// Ranks as threads (libs/parallel, shared with the gas solver's slab tests).
using Group = wurster::parallel::ThreadGroup;
using wurster::parallel::ThreadCommunicator;

// A box with floor and side walls, a jittered 10 x 10 x 10 lattice (2.1 mm) of 1.75-2.05 mm
// spheres with random velocities up to ~1 m/s (down and sideways): many particle and wall
// contacts, sliding (history) and rolling (epsd springs).
DemSettings box_settings() {
  DemSettings s;
  s.particle = {1e7, 0.3, false};
  s.law.models.rolling = wurster::dem::EpsdRolling::kId;
  s.particle_particle = {0.85, 0.38, 0.2};
  s.particle_wall = {0.6, 0.6, 0.2};
  s.floor = {true, 0.0};
  s.box = {true, Vector3d(-0.0115, -0.0115, 0), Vector3d(0.0115, 0.0115, 0)};
  s.threads = 1;
  return s;
}

void fill(DemSolver& dem) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uint64_t id = 7;
  for (int k = 0; k < 10; ++k) {
    for (int j = 0; j < 10; ++j) {
      for (int i = 0; i < 10; ++i) {
        const Vector3d x = 2.1e-3 * Vector3d(i - 4.5, j - 4.5, k + 0.6) +
                           5e-5 * Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        dem.add_particle(id, x, Vector3d(2.0 * u(rng) - 1.0, u(rng) - 0.5, u(rng) - 1.0),
                         1.75e-3 + 3.0e-4 * u(rng), 1500);
        id += 2;
      }
    }
  }
}

constexpr double kDt = 1e-5;
constexpr std::uint32_t kSteps = 100;  // per advance
constexpr int kAdvances = 12;          // 12 ms

struct Ranked {
  DemState state;        // gathered on rank 0
  par::HaloStats stats;  // summed over the ranks
};

/// `advances` x kSteps on `ranks` thread ranks, from the box fill or from `from` (a
/// restart: every rank restores the whole state, decompose deals it out).
Ranked run_ranked(int ranks, int advances = kAdvances, const DemState* from = nullptr) {
  Group g(ranks);
  Ranked out;
  std::vector<par::HaloStats> stats(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      ThreadCommunicator comm(g, r);
      DemSolver dem(box_settings());
      if (from != nullptr) {
        dem.restore(*from);
      } else {
        fill(dem);
      }
      par::SlabHalo halo(comm, par::ghost_cutoff(dem));
      par::decompose(dem, halo, comm);
      for (int a = 0; a < advances; ++a) {
        dem.advance(kDt, kSteps);
      }
      DemState st = par::gather_state(dem, comm);
      if (r == 0) {
        out.state = std::move(st);
      }
      stats[static_cast<std::size_t>(r)] = halo.stats();
    });
  }
  for (auto& t : threads) {
    t.join();
  }
  for (const auto& s : stats) {
    out.stats.crossed += s.crossed;
    out.stats.springs_crossed += s.springs_crossed;
    out.stats.ghosts_sent += s.ghosts_sent;
    out.stats.redistributions = s.redistributions;
  }
  return out;
}

void expect_bitwise(const DemState& a, const DemState& b) {
  ASSERT_EQ(a.id, b.id);
  for (std::size_t i = 0; i < a.id.size(); ++i) {
    ASSERT_EQ(a.position[i], b.position[i]) << "particle " << a.id[i];
    ASSERT_EQ(a.velocity[i], b.velocity[i]) << "particle " << a.id[i];
    ASSERT_EQ(a.angular_velocity[i], b.angular_velocity[i]) << "particle " << a.id[i];
  }
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (std::size_t k = 0; k < a.pairs.size(); ++k) {
    EXPECT_EQ(a.pairs[k].id_a, b.pairs[k].id_a);
    EXPECT_EQ(a.pairs[k].id_b, b.pairs[k].id_b);
    EXPECT_EQ(a.pairs[k].shear, b.pairs[k].shear);
    EXPECT_EQ(a.pairs[k].rolling, b.pairs[k].rolling);
  }
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t k = 0; k < a.walls.size(); ++k) {
    EXPECT_EQ(a.walls[k].id, b.walls[k].id);
    EXPECT_EQ(a.walls[k].shear, b.walls[k].shear);
  }
}

DemState one_solver(int advances = kAdvances, const DemState* from = nullptr) {
  DemSolver dem(box_settings());
  if (from != nullptr) {
    dem.restore(*from);
  } else {
    fill(dem);
  }
  for (int a = 0; a < advances; ++a) {
    dem.advance(kDt, kSteps);
  }
  DemState st = dem.state();
  // In id order with each pair seen from its lower id, as gather_state gives them.
  std::sort(st.pairs.begin(), st.pairs.end(), [](const auto& x, const auto& y) {
    return x.id_a != y.id_a ? x.id_a < y.id_a : x.id_b < y.id_b;
  });
  return st;
}

}  // namespace

TEST(SlabHalo, RanksGiveBitwiseTheOneSolverResult) {
  const DemState one = one_solver();
  ASSERT_GT(one.pairs.size(), 100u) << "the bed has sliding contacts";
  for (const int ranks : {2, 3}) {
    SCOPED_TRACE(std::to_string(ranks) + " ranks");
    const Ranked r = run_ranked(ranks);
    expect_bitwise(one, r.state);
    // Particles with contact springs crossed slab boundaries after the first build.
    EXPECT_GT(r.stats.crossed, 0u);
    EXPECT_GT(r.stats.springs_crossed, 0u);
    EXPECT_GT(r.stats.redistributions, 1u);
  }
}

namespace {

/// The external force (and its end value) of a lone pellet, set on every rank for the
/// particles it owns (as the coupler does each coupling step: a rank that owns nothing gets
/// none), then one advance.
void push_and_advance(DemSolver& dem) {
  std::vector<std::uint64_t> ids;
  std::vector<double> f, f_end;
  for (std::size_t i = 0; i < dem.size(); ++i) {
    if (dem.ghosts().empty() || dem.ghosts()[i] == 0) {
      ids.push_back(dem.ids()[i]);
      f.insert(f.end(), {1e-5, 0.0, 6e-5});
      f_end.insert(f_end.end(), {2e-5, 0.0, 7e-5});
    }
  }
  dem.set_external_forces(ids, f, f_end);
  dem.advance(kDt, kSteps);
}

void lone_pellet(DemSolver& dem) {
  dem.add_particle(1, Vector3d(0.0, 0.0, 5e-3), Vector3d(0.1, 0.0, -0.2), 1.75e-3, 1500);
}

}  // namespace

// One pellet under an external force: dealt to rank 1 (id 1), it goes at the first build to
// rank 0 (a lone point has nothing to divide: rank 0 keeps all), which owned nothing and so
// held no external forces; the force and its end value go with the pellet, and the
// trajectory is bitwise one solver's (a lost force of one coupling step was 1.6e-5 m/s of
// buoyancy in the coupled terminal-velocity case). From then on the ranks go solo.
TEST(SlabHalo, AMigrantKeepsItsExternalForceOnARankThatHadNone) {
  DemSolver one(box_settings());
  lone_pellet(one);
  for (int a = 0; a < 3; ++a) {
    push_and_advance(one);
  }
  Group g(2);
  std::vector<DemState> got(2);
  std::vector<std::uint64_t> builds(2);
  std::vector<std::thread> threads;
  threads.reserve(2);
  for (int r = 0; r < 2; ++r) {
    threads.emplace_back([&, r] {
      ThreadCommunicator comm(g, r);
      DemSolver dem(box_settings());
      lone_pellet(dem);
      par::SlabHalo halo(comm, par::ghost_cutoff(dem));
      par::decompose(dem, halo, comm);
      for (int a = 0; a < 3; ++a) {
        push_and_advance(dem);
      }
      got[static_cast<std::size_t>(r)] = par::gather_state(dem, comm);
      builds[static_cast<std::size_t>(r)] = halo.stats().redistributions;
    });
  }
  for (auto& t : threads) {
    t.join();
  }
  ASSERT_EQ(got[0].id, one.state().id);
  EXPECT_EQ(got[0].position[0], one.positions()[0]);
  EXPECT_EQ(got[0].velocity[0], one.state().velocity[0]);
  // Rank 0 rebuilt at the one solver's steps, alone after the first build (solo); rank 1,
  // empty since, never again.
  EXPECT_EQ(got[0].builds, one.state().builds);
  EXPECT_GT(builds[0], 1u);
  EXPECT_EQ(builds[1], 1u);
}

TEST(SlabHalo, OneRankChangesNothing) {
  par::SerialCommunicator comm;
  DemSolver dem(box_settings());
  fill(dem);
  par::SlabHalo halo(comm, par::ghost_cutoff(dem));
  par::decompose(dem, halo, comm);  // one rank: no halo set
  for (int a = 0; a < kAdvances; ++a) {
    dem.advance(kDt, kSteps);
  }
  DemState st = par::gather_state(dem, comm);
  std::sort(st.pairs.begin(), st.pairs.end(), [](const auto& x, const auto& y) {
    return x.id_a != y.id_a ? x.id_a < y.id_a : x.id_b < y.id_b;
  });
  expect_bitwise(one_solver(), st);
  EXPECT_EQ(halo.stats().redistributions, 0u);
}

TEST(SlabHalo, RefusesABadCutoff) {
  par::SerialCommunicator comm;
  EXPECT_THROW(par::SlabHalo(comm, 0.0), std::invalid_argument);
  EXPECT_THROW(par::SlabHalo(comm, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

// A restart on another rank count (docs/parallel-dem.md): the state after 6 ms, of one
// solver or gathered from ranks, continued 6 ms on another number of ranks, gives bitwise
// the uninterrupted one-solver result (positions, velocities, spins, every spring): the
// state carries the forces of the last evaluation, which the ranks keep (not evaluated
// again from the closed step's velocities), and each spring reaches the rank that computes
// its pair. Tolerance 0 as above: a spring lost or a force re-evaluated changes last bits,
// which 600 steps of contacts grow far past zero.
TEST(SlabHalo, RestartOnAnotherRankCountContinuesBitwise) {
  const DemState whole = one_solver();
  const DemState half_one = one_solver(kAdvances / 2);
  ASSERT_GT(half_one.pairs.size(), 100u) << "the restart has springs to carry";
  ASSERT_GT(half_one.walls.size(), 10u);
  {
    SCOPED_TRACE("1 -> 3 ranks");
    expect_bitwise(whole, run_ranked(3, kAdvances / 2, &half_one).state);
  }
  const DemState half_two = run_ranked(2, kAdvances / 2).state;
  {
    SCOPED_TRACE("2 -> 1 rank");
    expect_bitwise(whole, one_solver(kAdvances / 2, &half_two));
  }
  {
    SCOPED_TRACE("2 -> 3 ranks");
    expect_bitwise(whole, run_ranked(3, kAdvances / 2, &half_two).state);
  }
}
