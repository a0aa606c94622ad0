// DEM step benchmark (issue 14): the cost of DemSolver steps on a saved DEM state, e.g. the
// circulating STREA-1 bed of the coater benchmark's cache, without the gas (no external
// forces: over a few coupling steps the bed's contacts change little).
//
//   step_bench CONFIG DEM_STATE [--steps N] [--substeps K] [--set KEY=VALUE ...]
//
// CONFIG: the run config the state was made with (walls, law, neighbour settings, DEM step
// = run.coupling_dt / dem.substeps); DEM_STATE: a checkpoint's dem.state. Runs N advance()
// calls of K steps (default: N = 5, K = dem.substeps) and prints the phases
// (DemSolver::phase_seconds), the per-thread busy time of the pair pass
// (DemSolver::pair_busy_seconds), the listed and touching pairs, and a checksum of the
// final positions, velocities, spins and contact forces in id order, so two builds or two
// thread counts can be checked to give bitwise the same result.
// dem-node/bench/run-step-bench.sh finds the coater state and runs this.
#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <numeric>
#include <string>
#include <unordered_map>
#include <vector>

#include "wurster/dem/dem_checkpoint.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace {

struct Fnv {
  std::uint64_t h = 14695981039346656037ull;
  void add(std::uint64_t v) {
    for (int b = 0; b < 8; ++b) {
      h = (h ^ ((v >> (8 * b)) & 0xffu)) * 1099511628211ull;
    }
  }
  void add(const Eigen::Vector3d& v) {
    for (int d = 0; d < 3; ++d) {
      add(std::bit_cast<std::uint64_t>(v[d]));
    }
  }
};

// The list after the restore: pairs by the half skins of their particles, and how many of
// each kind touch.
void print_list_stats(const wurster::dem::DemSolver& solver) {
  const auto st = solver.state();
  const double h_min = 0.5 * solver.settings().skin;
  std::unordered_map<std::uint64_t, std::size_t> index;
  for (std::size_t i = 0; i < st.id.size(); ++i) {
    index[st.id[i]] = i;
  }
  std::size_t fast = 0;
  for (const double h : st.half_skin) {
    fast += h > h_min ? 1 : 0;
  }
  // kinds: 0 slow-slow, 1 slow-fast, 2 fast-fast
  std::size_t listed[3] = {}, touching[3] = {};
  for (const auto& [a, b] : solver.listed_pairs()) {
    const std::size_t i = index[a], j = index[b];
    const bool fi = !st.half_skin.empty() && st.half_skin[i] > h_min;
    const bool fj = !st.half_skin.empty() && st.half_skin[j] > h_min;
    const int kind = (fi ? 1 : 0) + (fj ? 1 : 0);
    ++listed[kind];
    const double reach = 0.5 * (st.diameter[i] + st.diameter[j]);
    touching[kind] += (st.position[i] - st.position[j]).squaredNorm() < reach * reach ? 1 : 0;
  }
  std::printf(
      "fast particles %zu of %zu; listed (touching) pairs: slow-slow %zu (%zu), "
      "slow-fast %zu (%zu), fast-fast %zu (%zu)\n",
      fast, st.id.size(), listed[0], touching[0], listed[1], touching[1], listed[2], touching[2]);
}

int run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: step_bench CONFIG DEM_STATE [--steps N] [--substeps K] "
                 "[--set KEY=VALUE ...]\n");
    return 2;
  }
  const std::string config = argv[1], state = argv[2];
  int steps = 5;
  int substeps = 0;
  bool stats = false;
  std::vector<std::string> sets;
  for (int a = 3; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--steps" && a + 1 < argc) {
      steps = std::max(1, std::atoi(argv[++a]));
    } else if (arg == "--substeps" && a + 1 < argc) {
      substeps = std::max(1, std::atoi(argv[++a]));
    } else if (arg == "--stats") {
      stats = true;
    } else if (arg == "--set" && a + 1 < argc) {
      sets.emplace_back(argv[++a]);
    } else {
      std::fprintf(stderr, "step_bench: unknown argument '%s'\n", arg.c_str());
      return 2;
    }
  }
  const auto cfg = wurster::runconfig::load_run_config(config, sets);
  if (substeps == 0) {
    substeps = static_cast<int>(cfg.get_int("dem.substeps"));
  }
  const double dt =
      cfg.get_double("run.coupling_dt") / static_cast<double>(cfg.get_int("dem.substeps"));
  auto solver = wurster::dem::make_solver(cfg);
  wurster::dem::load_dem_state(*solver, state);
  if (stats) {
    print_list_stats(*solver);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < steps; ++s) {
    solver->advance(dt, static_cast<std::uint32_t>(substeps));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) {
    print_list_stats(*solver);
  }
  const double particle_steps =
      static_cast<double>(solver->size()) * static_cast<double>(steps) * substeps;
  std::printf(
      "particles %zu, threads %d, dt %.4g s, %d x %d steps, wall %.3f s (%.1f ns per "
      "particle-step)\n",
      solver->size(), solver->threads(), dt, steps, substeps, wall, 1e9 * wall / particle_steps);
  std::printf("pairs listed %zu, touching %zu, builds %llu\n", solver->neighbour_pairs(),
              solver->particle_contacts(),
              static_cast<unsigned long long>(solver->neighbour_builds()));
  std::printf("phases (ns per particle-step):");
  for (const auto& [name, sec] : solver->phase_seconds()) {
    std::printf(" %s %.1f", name.c_str(), 1e9 * sec / particle_steps);
  }
  std::printf("\npair pass CPU time per thread (ns per particle-step):");
  for (const double sec : solver->pair_busy_seconds()) {
    std::printf(" %.1f", 1e9 * sec / particle_steps);
  }
  std::printf("\n");
  // Checksum in id order (the storage order depends on the reordering only).
  const auto& ids = solver->ids();
  std::vector<std::size_t> by_id(ids.size());
  std::iota(by_id.begin(), by_id.end(), std::size_t{0});
  std::sort(by_id.begin(), by_id.end(),
            [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  Fnv sum;
  for (const std::size_t i : by_id) {
    sum.add(ids[i]);
    sum.add(solver->positions()[i]);
    sum.add(solver->velocities()[i]);
    sum.add(solver->angular_velocities()[i]);
    sum.add(solver->contact_force(i));
    sum.add(solver->contact_torque(i));
  }
  std::printf("checksum %016llx\n", static_cast<unsigned long long>(sum.h));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "step_bench: %s\n", e.what());
    return 1;
  }
}
