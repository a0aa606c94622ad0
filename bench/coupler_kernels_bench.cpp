// Coupler kernel benchmark: the per-step work of the coupler on N particles spread over a
// bubbling-bed grid (10 x 10 x 40 cells of 7 mm, the bench/bubbling-48k.yaml case), one
// kernel at a time: mapping (weights + gas fraction), forces (interpolation + drag law +
// cell sums), the cell terms after a DEM step (sequential scheme) and the third-law sums.
// Prints ns per particle for each, so a change to a kernel is measured, not assumed, and a
// hash of every output bit (forces, K_p, Re, gas temperature, cell fields): a change meant to
// be bitwise neutral must print the same hash as the binary before it.
//   coupler_kernels_bench [--particles N] [--iterations K] [--mapping pcm|divided|gaussian]
//                         [--order random|sorted]
// --order sorted puts the particles in coupling-cell order (z slowest), as dem-node's spatial
// sort (dem.neighbor.sort_interval) leaves them in a run; random is the worst case for caches.
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "wurster/coupler/exchange.hpp"

namespace wc = wurster::coupler;
using Clock = std::chrono::steady_clock;

namespace {
// FNV-1a over the bytes of the values.
template <class T>
void hash_into(std::uint64_t& h, const std::vector<T>& v) {
  static_assert(sizeof(T) == 8);
  for (const T x : v) {
    std::uint64_t b = 0;
    std::memcpy(&b, &x, sizeof b);
    for (int k = 0; k < 8; ++k) {
      h ^= (b >> (8 * k)) & 0xffU;
      h *= 1099511628211ULL;
    }
  }
}
}  // namespace

int main(int argc, char** argv) {
  // As in the coupler process (libs/transport keeps large blocks in the heap for every
  // process that opens a channel): without it every iteration pays fresh zeroed pages for
  // the weight arrays, which the coupler does not.
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  std::size_t n = 48000;
  int iters = 20;
  std::string mapping = "pcm";
  std::string order = "random";
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--particles") {
      n = std::stoul(argv[a + 1]);
    } else if (k == "--iterations") {
      iters = std::stoi(argv[a + 1]);
    } else if (k == "--mapping") {
      mapping = argv[a + 1];
    } else if (k == "--order") {
      order = argv[a + 1];
      if (order != "random" && order != "sorted") {
        std::cerr << "--order " << order << ": allowed random, sorted\n";
        return 2;
      }
    } else {
      std::cerr << "unknown option " << k
                << " (allowed: --particles, --iterations, --mapping, --order)\n";
      return 2;
    }
  }
  const wc::CouplingGrid grid({-0.035, -0.035, 0.0}, {0.035, 0.035, 0.28}, {10, 10, 40});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(-0.034, 0.034), uz(0.001, 0.06), uv(-0.5, 0.5);
  std::vector<std::uint64_t> id(n);
  std::vector<double> pos(3 * n), vel(3 * n), dia(n, 1.75e-3);
  for (std::size_t i = 0; i < n; ++i) {
    id[i] = i;
    pos[3 * i] = ux(rng);
    pos[3 * i + 1] = ux(rng);
    pos[3 * i + 2] = uz(rng);
    for (int d = 0; d < 3; ++d) vel[3 * i + d] = uv(rng);
  }
  if (order == "sorted") {
    std::vector<std::size_t> cell(n), perm(n);
    for (std::size_t i = 0; i < n; ++i) {
      cell[i] = *grid.cell_of({pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]});
    }
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    std::stable_sort(perm.begin(), perm.end(),
                     [&](std::size_t a, std::size_t b) { return cell[a] < cell[b]; });
    std::vector<double> p2(3 * n), v2(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      for (int d = 0; d < 3; ++d) {
        p2[3 * i + d] = pos[3 * perm[i] + d];
        v2[3 * i + d] = vel[3 * perm[i] + d];
      }
    }
    pos.swap(p2);
    vel.swap(v2);
  }
  const std::size_t nc = grid.size();
  std::vector<double> gu(3 * nc), ggp(3 * nc), gt(nc, 330.0);
  for (auto& v : gu) v = 1.0 + uv(rng);
  for (auto& v : ggp) v = -9000.0 + 100.0 * uv(rng);
  wc::ParticleView pv{id, pos, vel, dia};
  wc::GasView gv{gu, ggp, gt, 1.2041, 1.813e-5};
  const wc::MappingOptions opt =
      wc::mapping_options(mapping, mapping == "divided"    ? wc::MappingParams{{"resolution", 5}}
                                   : mapping == "gaussian" ? wc::MappingParams{{"sigma", 2e-3}}
                                                           : wc::MappingParams{});
  wurster::drag::DragRegistry reg;
  wurster::drag::register_builtin_drag_laws(reg);
  const auto law = reg.create("gidaspow");
  std::vector<double> force(3 * n), kp(n), re(n), tg(n), drag_only(3 * n);
  double t_map = 0, t_forces = 0, t_terms = 0, t_third = 0, sink = 0;
  std::uint64_t bits = 0;
  for (int it = 0; it < iters; ++it) {
    auto t0 = Clock::now();
    wc::CellFields cells;
    const auto w = wc::map_particles(grid, pv, opt);
    wc::map_gas_fraction(grid, pv, w, 0.0, cells);
    auto t1 = Clock::now();
    wc::compute_forces({.grid = grid,
                        .particles = pv,
                        .weights = w,
                        .gas = gv,
                        .law = *law,
                        .cells = cells,
                        .force = force,
                        .k_p = kp,
                        .reynolds = re,
                        .gas_temperature = tg,
                        .interpolate_with_weights = false,
                        .drag_force = drag_only});
    auto t2 = Clock::now();
    wc::CellFields cells2 = cells;
    wc::add_cell_terms(grid, pv, w, kp, gv, cells2, false, drag_only);
    auto t3 = Clock::now();
    const auto m = wc::momentum_exchange(grid, gv, cells2, drag_only);
    auto t4 = Clock::now();
    sink += m.on_particles[2] + force[5];
    if (it == 0) {
      bits = 14695981039346656037ULL;
      for (const std::vector<double>* v : std::initializer_list<const std::vector<double>*>{
               &force, &kp, &re, &tg, &drag_only, &cells.gas_fraction, &cells.drag_implicit,
               &cells.drag_explicit, &cells2.drag_implicit, &cells2.drag_explicit, &w.weight}) {
        hash_into(bits, *v);
      }
      hash_into(bits, w.cell);
      hash_into(bits, w.offset);
    }
    // The fastest of the iterations: on a shared machine the others include preemption.
    auto keep = [](double& best, Clock::duration d) {
      const double s = std::chrono::duration<double>(d).count();
      best = best == 0 ? s : std::min(best, s);
    };
    keep(t_map, t1 - t0);
    keep(t_forces, t2 - t1);
    keep(t_terms, t3 - t2);
    keep(t_third, t4 - t3);
  }
  const double per = 1e9 / static_cast<double>(n);
  std::cout << std::fixed << std::setprecision(1) << n << " particles (" << order << "), "
            << mapping << " mapping, ns per particle (fastest of " << iters
            << " iterations): mapping " << t_map * per << ", forces " << t_forces * per
            << ", cell terms " << t_terms * per << ", third law " << t_third * per << "; total "
            << (t_map + t_forces + t_terms + t_third) * per << " (checksum " << std::setprecision(6)
            << sink << ", output bits " << std::hex << bits << std::dec << ")\n";
  return 0;
}
