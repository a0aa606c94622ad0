// Neighbour-list build benchmark (issue 14): the cost of one DemSolver list build (cells,
// pairs with their springs carried over, the threads' blocks, the wall candidates) on a
// saved DEM state, e.g. the circulating STREA-1 bed of the coater benchmark's cache.
//
//   neighbour_build_bench CONFIG DEM_STATE [--builds N] [--set KEY=VALUE ...]
//
// CONFIG: the run config the state was made with (its walls, law and neighbour settings;
// the insertion is replaced by the state's particles); DEM_STATE: a checkpoint's dem.state.
// Prints the time of each of N builds (after one untimed), their median and minimum, and
// checksums of the list (pair ids in list order) and of the springs (DemSolver::state()),
// so two builds of the code can be checked to list the same pairs and carry the same springs.
// dem-node/bench/run-build-bench.sh finds the coater state and runs this under perf stat.
#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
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

int run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(
        stderr,
        "usage: neighbour_build_bench CONFIG DEM_STATE [--builds N] [--set KEY=VALUE ...]\n");
    return 2;
  }
  const std::string config = argv[1], state = argv[2];
  int builds = 20;
  std::vector<std::string> sets;
  for (int a = 3; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--builds" && a + 1 < argc) {
      builds = std::max(1, std::atoi(argv[++a]));
    } else if (arg == "--set" && a + 1 < argc) {
      sets.emplace_back(argv[++a]);
    } else {
      std::fprintf(stderr, "neighbour_build_bench: unknown argument '%s'\n", arg.c_str());
      return 2;
    }
  }
  const auto cfg = wurster::runconfig::load_run_config(config, sets);
  auto solver = wurster::dem::make_solver(cfg);
  wurster::dem::load_dem_state(*solver, state);  // builds the list once (restore)
  solver->rebuild_neighbours();                  // untimed: buffers and caches warm
  std::vector<double> ms;
  for (int b = 0; b < builds; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    solver->rebuild_neighbours();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("builds:");
  for (const double t : ms) {
    std::printf(" %.2f", t);
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  std::printf(" ms\nparticles %zu, threads %d, pairs %zu, builds %d: median %.2f ms, min %.2f ms\n",
              solver->size(), solver->threads(), solver->neighbour_pairs(), builds,
              sorted[sorted.size() / 2], sorted.front());
  Fnv list;
  for (const auto& [a, b] : solver->listed_pairs()) {
    list.add(a);
    list.add(b);
  }
  const auto st = solver->state();
  Fnv springs;
  for (const auto& p : st.pairs) {
    springs.add(p.id_a);
    springs.add(p.id_b);
    springs.add(p.shear);
    springs.add(p.rolling);
  }
  for (const auto& w : st.walls) {
    springs.add(w.id);
    springs.add(static_cast<std::uint64_t>(static_cast<std::int64_t>(w.wall)));
    springs.add(static_cast<std::uint64_t>(static_cast<std::int64_t>(w.part)));
    springs.add(w.shear);
    springs.add(w.rolling);
  }
  std::printf("checksums: list %016llx (%zu pairs), springs %016llx (%zu pair, %zu wall)\n",
              static_cast<unsigned long long>(list.h), solver->neighbour_pairs(),
              static_cast<unsigned long long>(springs.h), st.pairs.size(), st.walls.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "neighbour_build_bench: %s\n", e.what());
    return 1;
  }
}
