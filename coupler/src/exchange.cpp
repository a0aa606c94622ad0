#include "wurster/coupler/exchange.hpp"

#include <omp.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace wurster::coupler {

namespace {

Eigen::Vector3d centre(const ParticleView& p, std::size_t i) {
  return {p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]};
}

[[noreturn]] void outside(const CouplingGrid& grid, const ParticleView& p, std::size_t i) {
  const Eigen::Vector3d x = centre(p, i);
  std::ostringstream os;
  os << "particle " << p.id[i] << " at (" << x.x() << ", " << x.y() << ", " << x.z()
     << ") m left the coupling grid [" << grid.lower().transpose() << "] - ["
     << grid.upper().transpose() << "] m; enlarge grid.lower/grid.upper or add walls";
  throw std::runtime_error(os.str());
}

}  // namespace

void place_worker_threads() {
  if (omp_in_parallel() != 0) return;
  const int team = omp_get_max_threads();
  if (team < 2) return;
  static std::mutex mutex;
  static std::vector<int> cpus;           // the process's CPUs, in order
  static std::vector<pthread_t> workers;  // OpenMP threads 1 .. team - 1
  static int placed_for = -1;             // the master's CPU they were placed for
  const std::lock_guard<std::mutex> lock(mutex);
  if (cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return;
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) cpus.push_back(c);
    }
  }
  if (cpus.size() < static_cast<std::size_t>(team)) return;
  if (workers.size() != static_cast<std::size_t>(team - 1)) {
    // libgomp keeps its pool threads, in thread-number order, from one region to the next.
    workers.assign(static_cast<std::size_t>(team - 1), pthread_t{});
#pragma omp parallel num_threads(team)
    {
      const int t = omp_get_thread_num();
      if (t > 0) workers[static_cast<std::size_t>(t - 1)] = pthread_self();
    }
    placed_for = -1;
  }
  const int here = sched_getcpu();
  if (here < 0 || here == placed_for) return;
  std::size_t k = 0;
  for (const pthread_t worker : workers) {
    if (cpus[k] == here) ++k;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpus[k], &one);
    ++k;
    (void)pthread_setaffinity_np(worker, sizeof one, &one);  // a refusal only costs speed
  }
  placed_for = here;
}

MappingOptions::Kind mapping_kind(const std::string& name) {
  if (name == "pcm") {
    return MappingOptions::Kind::kPcm;
  }
  if (name == "divided") {
    return MappingOptions::Kind::kDivided;
  }
  if (name == "gaussian") {
    return MappingOptions::Kind::kGaussian;
  }
  throw std::invalid_argument("unknown mapping '" + name + "'; valid: pcm, divided, gaussian");
}

ParticleWeights map_particles(const CouplingGrid& grid, const ParticleView& p,
                              const MappingOptions& options) {
  ParticleWeights w;
  map_particles(grid, p, options, w);
  return w;
}

void map_particles(const CouplingGrid& grid, const ParticleView& p, const MappingOptions& options,
                   ParticleWeights& out) {
  const std::size_t n = p.size();
  if (options.kind == MappingOptions::Kind::kPcm) {
    // One cell per particle: rows of length 1, filled in parallel (every entry is written,
    // so storage of the right size is reused as it is).
    out.offset.resize(n + 1);
    out.cell.resize(n);
    out.weight.resize(n);
    out.offset[0] = 0;
    const auto sn = static_cast<std::int64_t>(n);
    std::int64_t first_outside = sn;
    place_worker_threads();
    // Dynamic chunks: a worker that wakes late (tens of microseconds on this VM) takes fewer
    // (every entry is its own particle's, whoever computes it).
#pragma omp parallel for schedule(dynamic, 2048) reduction(min : first_outside)
    for (std::int64_t si = 0; si < sn; ++si) {
      const auto i = static_cast<std::size_t>(si);
      const auto home = grid.cell_of(centre(p, i));
      out.offset[i + 1] = i + 1;
      out.cell[i] = home.value_or(0);
      out.weight[i] = 1.0;
      if (!home) {
        first_outside = std::min(first_outside, si);
      }
    }
    if (first_outside < sn) {
      outside(grid, p, static_cast<std::size_t>(first_outside));
    }
    return;
  }
  // Other mappings: a particle's row depends on it alone, so the rows are computed in
  // parallel over contiguous chunks of particles, each into its own buffer, and joined in
  // chunk order: the same rows as one loop over the particles, for any thread count.
  struct Chunk {
    std::vector<std::size_t> length, cell;
    std::vector<double> weight;
  };
  const auto sn = static_cast<std::int64_t>(n);
  const std::int64_t chunks = std::min<std::int64_t>(sn, 8 * omp_get_max_threads());
  std::vector<Chunk> parts(static_cast<std::size_t>(std::max<std::int64_t>(chunks, 0)));
  std::int64_t first_outside = sn;
  place_worker_threads();
#pragma omp parallel
  {
    std::vector<std::pair<std::size_t, double>> scratch;
    std::vector<double> axis_off;         // divided: offsets along x, y, z
    std::vector<std::size_t> axis_index;  // divided: their cell indices per axis
#pragma omp for schedule(dynamic, 1) reduction(min : first_outside)
    for (std::int64_t ch = 0; ch < chunks; ++ch) {
      Chunk& part = parts[static_cast<std::size_t>(ch)];
      const auto begin = static_cast<std::size_t>(ch * sn / chunks);
      const auto end = static_cast<std::size_t>((ch + 1) * sn / chunks);
      for (std::size_t i = begin; i < end; ++i) {
        const Eigen::Vector3d x = centre(p, i);
        const auto home = grid.cell_of(x);
        if (!home) {
          first_outside = std::min(first_outside, static_cast<std::int64_t>(i));
          break;  // the chunk's first; earlier chunks report theirs
        }
        scratch.clear();
        switch (options.kind) {
          case MappingOptions::Kind::kPcm:
            scratch.emplace_back(*home, 1.0);
            break;
          case MappingOptions::Kind::kDivided: {
            // Sub-cube centres inside the sphere, equal weights; points past the grid faces
            // are held at the face (their volume stays in the boundary cell). Each point adds
            // 1 to its cell's entry (counts are exact in a double, so the sums and weights
            // are those of one entry per point, without sorting ~k^3/2 entries).
            // A point's coordinate along an axis depends on its index along that axis only, so
            // the k offsets and cell indices of each axis are found once (3k divisions, not
            // 3 per point); the same values as cell_of(x + off held inside the box).
            const int k = options.divided_k;
            const double r = 0.5 * p.diameter[i];
            const double h = 2.0 * r / k;
            const auto uk = static_cast<std::size_t>(k);
            axis_off.resize(3 * uk);
            axis_index.resize(3 * uk);
            for (int d = 0; d < 3; ++d) {
              for (int a = 0; a < k; ++a) {
                const double o = -r + (a + 0.5) * h;
                const double xc = std::clamp(x[d] + o, grid.lower()[d], grid.upper()[d]);
                axis_off[uk * d + a] = o;
                axis_index[uk * d + a] = grid.index_along(d, xc);
              }
            }
            const std::size_t nx = grid.cells()[0], ny = grid.cells()[1];
            for (std::size_t a = 0; a < uk; ++a) {
              for (std::size_t b = 0; b < uk; ++b) {
                for (std::size_t c = 0; c < uk; ++c) {
                  const Eigen::Vector3d off(axis_off[a], axis_off[uk + b], axis_off[2 * uk + c]);
                  if (off.squaredNorm() <= r * r) {
                    const std::size_t cell =
                        axis_index[a] + nx * (axis_index[uk + b] + ny * axis_index[2 * uk + c]);
                    auto e = scratch.rbegin();
                    while (e != scratch.rend() && e->first != cell) ++e;
                    if (e != scratch.rend()) {
                      e->second += 1.0;
                    } else {
                      scratch.emplace_back(cell, 1.0);
                    }
                  }
                }
              }
            }
            break;
          }
          case MappingOptions::Kind::kGaussian: {
            const double s = options.sigma;
            const auto& hcell = grid.spacing();
            const auto& nc = grid.cells();
            std::size_t lo[3], hi[3];
            for (int d = 0; d < 3; ++d) {
              const double a = (x[d] - 3 * s - grid.lower()[d]) / hcell[d];
              const double b = (x[d] + 3 * s - grid.lower()[d]) / hcell[d];
              lo[d] = static_cast<std::size_t>(std::clamp(std::floor(a), 0.0, double(nc[d] - 1)));
              hi[d] = static_cast<std::size_t>(std::clamp(std::floor(b), 0.0, double(nc[d] - 1)));
            }
            for (std::size_t kz = lo[2]; kz <= hi[2]; ++kz) {
              for (std::size_t ky = lo[1]; ky <= hi[1]; ++ky) {
                for (std::size_t kx = lo[0]; kx <= hi[0]; ++kx) {
                  const Eigen::Vector3d c(grid.lower()[0] + (double(kx) + 0.5) * hcell[0],
                                          grid.lower()[1] + (double(ky) + 0.5) * hcell[1],
                                          grid.lower()[2] + (double(kz) + 0.5) * hcell[2]);
                  const double q = (c - x).squaredNorm() / (2 * s * s);
                  if (q <= 4.5) {  // within 3 sigma
                    scratch.emplace_back(kx + nc[0] * (ky + nc[1] * kz), std::exp(-q));
                  }
                }
              }
            }
            if (scratch.empty()) {
              scratch.emplace_back(*home,
                                   1.0);  // kernel narrower than a cell: all in the home cell
            }
            break;
          }
        }
        double total = 0;
        for (const auto& e : scratch) {
          total += e.second;
        }
        // Merge repeated cells so each particle lists a cell once.
        const std::size_t row_start = part.cell.size();
        std::sort(scratch.begin(), scratch.end());
        for (std::size_t k = 0; k < scratch.size();) {
          const std::size_t cell = scratch[k].first;
          double sum = 0;
          for (; k < scratch.size() && scratch[k].first == cell; ++k) {
            sum += scratch[k].second;
          }
          part.cell.push_back(cell);
          part.weight.push_back(sum / total);
        }
        part.length.push_back(part.cell.size() - row_start);
      }
    }
  }
  if (first_outside < sn) {
    outside(grid, p, static_cast<std::size_t>(first_outside));
  }
  std::size_t total_entries = 0;
  for (const auto& part : parts) total_entries += part.cell.size();
  out.offset.resize(n + 1);
  out.cell.resize(total_entries);
  out.weight.resize(total_entries);
  out.offset[0] = 0;
  std::size_t row = 0, at = 0;
  for (const auto& part : parts) {
    for (const std::size_t len : part.length) {
      out.offset[row + 1] = out.offset[row] + len;
      ++row;
    }
    std::copy(part.cell.begin(), part.cell.end(),
              out.cell.begin() + static_cast<std::ptrdiff_t>(at));
    std::copy(part.weight.begin(), part.weight.end(),
              out.weight.begin() + static_cast<std::ptrdiff_t>(at));
    at += part.cell.size();
  }
}

CouplingGrid coarsen(const CouplingGrid& fine, const std::array<std::uint32_t, 3>& factor) {
  std::array<std::uint32_t, 3> n{};
  static const char* axis[] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d) {
    const auto nf = static_cast<std::uint32_t>(fine.cells()[d]);
    if (factor[d] < 1 || nf % factor[d] != 0) {
      std::ostringstream os;
      os << "coupling.coarsening: factor " << factor[d] << " in " << axis[d]
         << " does not divide the " << nf << " fluid cells of grid.cells (allowed: a divisor "
         << "of each grid.cells entry)";
      throw std::invalid_argument(os.str());
    }
    n[d] = nf / factor[d];
  }
  return {fine.lower(), fine.upper(), n};
}

namespace {

// Fluid cells of coarse cell `cc`, appended to out.
void fine_cells_of(const CouplingGrid& fine, const CouplingGrid& coarse, const Coarsening& c,
                   std::size_t cc, std::vector<std::size_t>& out) {
  const auto& nc = coarse.cells();
  const auto& nf = fine.cells();
  const std::size_t ci = cc % nc[0], cj = (cc / nc[0]) % nc[1], ck = cc / (nc[0] * nc[1]);
  for (std::size_t k = ck * c.factor[2]; k < (ck + 1) * c.factor[2]; ++k) {
    for (std::size_t j = cj * c.factor[1]; j < (cj + 1) * c.factor[1]; ++j) {
      for (std::size_t i = ci * c.factor[0]; i < (ci + 1) * c.factor[0]; ++i) {
        out.push_back(i + nf[0] * (j + nf[1] * k));
      }
    }
  }
}

Eigen::Vector3d cell_centre(const CouplingGrid& g, std::size_t cell) {
  const auto& n = g.cells();
  const std::size_t idx[3] = {cell % n[0], (cell / n[0]) % n[1], cell / (n[0] * n[1])};
  Eigen::Vector3d x;
  for (int d = 0; d < 3; ++d) {
    x[d] = g.lower()[d] + (static_cast<double>(idx[d]) + 0.5) * g.spacing()[d];
  }
  return x;
}

bool is_open(const Coarsening& c, std::size_t fine_cell) {
  return c.open.empty() || c.open[fine_cell] != 0;
}

}  // namespace

ParticleWeights map_particles_coarse(const CouplingGrid& fine, const CouplingGrid& coarse,
                                     const ParticleView& p, const MappingOptions& options,
                                     const Coarsening& c) {
  const ParticleWeights wc = map_particles(coarse, p, options);
  // Coarse cells that a wall cuts: some open fluid cell is separated from the first open one.
  std::vector<std::uint8_t> cut(coarse.size(), 0);
  std::vector<std::size_t> cells;
  if (c.wall_between) {
    for (std::size_t cc = 0; cc < coarse.size(); ++cc) {
      cells.clear();
      fine_cells_of(fine, coarse, c, cc, cells);
      const std::size_t* ref = nullptr;
      for (const auto& f : cells) {
        if (!is_open(c, f)) continue;
        if (ref == nullptr) {
          ref = &f;
        } else if (c.wall_between(cell_centre(fine, *ref), cell_centre(fine, f))) {
          cut[cc] = 1;
          break;
        }
      }
    }
  }
  const Eigen::Vector3d& L = coarse.spacing();
  ParticleWeights w;
  w.offset.reserve(p.size() + 1);
  w.offset.push_back(0);
  std::vector<std::pair<std::size_t, double>> scratch;
  std::vector<double> share;
  // First open fluid cell of each coarse cell: its representative for the wall test of
  // coarse cells that no wall cuts (the whole cell lies on one side).
  std::vector<std::size_t> rep(coarse.size(), SIZE_MAX);
  if (c.wall_between) {
    for (std::size_t cc = 0; cc < coarse.size(); ++cc) {
      cells.clear();
      fine_cells_of(fine, coarse, c, cc, cells);
      for (const auto f : cells) {
        if (is_open(c, f)) {
          rep[cc] = f;
          break;
        }
      }
    }
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d x = centre(p, i);
    const std::size_t home_coarse = *coarse.cell_of(x);  // map_particles checked x is inside
    scratch.clear();
    // Spreads `weight` over the fluid cells of coarse cell cc; false if no cell qualifies.
    // ignore_walls: the last resort (open cells regardless of walls).
    auto spread = [&](std::size_t cc, double weight, bool ignore_walls) {
      cells.clear();
      fine_cells_of(fine, coarse, c, cc, cells);
      if (!ignore_walls && c.wall_between && cut[cc] == 0 && cc != home_coarse &&
          rep[cc] != SIZE_MAX && c.wall_between(x, cell_centre(fine, rep[cc]))) {
        return false;  // the whole coarse cell lies beyond a wall
      }
      share.assign(cells.size(), 0.0);
      double total = 0.0;
      // Pass 0: the configured weighting; pass 1: uniform (the length-scale kernel is zero
      // on every cell of a share more than one coupling length away).
      for (int pass = 0; pass < 2 && total <= 0.0; ++pass) {
        for (std::size_t m = 0; m < cells.size(); ++m) {
          const std::size_t f = cells[m];
          double wf = 0.0;
          if (is_open(c, f)) {
            const Eigen::Vector3d xf = cell_centre(fine, f);
            if (ignore_walls || cut[cc] == 0 || !c.wall_between(x, xf)) {
              wf = 1.0;
              if (pass == 0 && c.weighting == Coarsening::Weighting::kLengthScale) {
                for (int d = 0; d < 3; ++d) {
                  wf *= std::max(0.0, 1.0 - std::abs(xf[d] - x[d]) / L[d]);
                }
              }
            }
          }
          share[m] = wf;
          total += wf;
        }
      }
      if (total <= 0.0) return false;
      for (std::size_t m = 0; m < cells.size(); ++m) {
        if (share[m] > 0.0) scratch.emplace_back(cells[m], weight * share[m] / total);
      }
      return true;
    };
    double rerouted = 0.0;  // shares that found no cell in their coarse cell
    for (std::size_t k = wc.offset[i]; k < wc.offset[i + 1]; ++k) {
      if (!spread(wc.cell[k], wc.weight[k], false)) rerouted += wc.weight[k];
    }
    if (rerouted > 0.0 && !spread(home_coarse, rerouted, false) &&
        !spread(home_coarse, rerouted, true)) {
      // Not a single open fluid cell in the particle's coarse cell: its own fluid cell.
      scratch.emplace_back(*fine.cell_of(x), rerouted);
    }
    std::sort(scratch.begin(), scratch.end());
    double sum = 0.0;
    for (const auto& e : scratch) sum += e.second;
    for (std::size_t k = 0; k < scratch.size();) {
      const std::size_t cell = scratch[k].first;
      double v = 0;
      for (; k < scratch.size() && scratch[k].first == cell; ++k) v += scratch[k].second;
      w.cell.push_back(cell);
      w.weight.push_back(v / sum);  // renormalised: the coarse weights sum to 1 up to round-off
    }
    w.offset.push_back(w.cell.size());
  }
  return w;
}

void restrict_to_coarse(const CouplingGrid& fine, const CouplingGrid& coarse, const Coarsening& c,
                        std::span<const double> fine_field, int components,
                        std::vector<double>& out) {
  const auto nc = static_cast<std::size_t>(components);
  out.assign(nc * coarse.size(), 0.0);
  std::vector<double> count(coarse.size(), 0.0);
  const auto& n = fine.cells();
  for (std::size_t f = 0; f < fine.size(); ++f) {
    if (!is_open(c, f)) continue;
    const std::size_t i = f % n[0], j = (f / n[0]) % n[1], k = f / (n[0] * n[1]);
    const std::size_t cc =
        i / c.factor[0] +
        coarse.cells()[0] * (j / c.factor[1] + coarse.cells()[1] * (k / c.factor[2]));
    for (std::size_t m = 0; m < nc; ++m) out[nc * cc + m] += fine_field[nc * f + m];
    count[cc] += 1.0;
  }
  for (std::size_t cc = 0; cc < coarse.size(); ++cc) {
    if (count[cc] > 0.0) {
      for (std::size_t m = 0; m < nc; ++m) out[nc * cc + m] /= count[cc];
    }
  }
}

void map_gas_fraction(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                      double min_gas_fraction, CellFields& out) {
  const std::size_t nc = grid.size();
  out.gas_fraction.assign(nc, 0.0);
  out.drag_implicit.assign(nc, 0.0);
  out.drag_explicit.assign(3 * nc, 0.0);
  out.clamped_cells = 0;
  // In particle order, as `gas_fraction[cell] += share`; while consecutive entries hit the
  // same cell (the particles come sorted by position) its sum stays in a register: the same
  // additions in the same order, without a store and reload between them.
  std::size_t run = SIZE_MAX;
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = p.diameter[i];
    const double vp = std::numbers::pi * d * d * d / 6.0;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      if (c != run) {
        if (run != SIZE_MAX) out.gas_fraction[run] = sum;
        run = c;
        sum = out.gas_fraction[c];
      }
      sum += w.weight[k] * vp;
    }
  }
  if (run != SIZE_MAX) out.gas_fraction[run] = sum;
  const double vc = grid.cell_volume();
  out.min_gas_fraction = 1.0;
  for (std::size_t c = 0; c < nc; ++c) {
    const double eps = 1.0 - out.gas_fraction[c] / vc;
    out.min_gas_fraction = std::min(out.min_gas_fraction, eps);
    if (min_gas_fraction > 0.0 && eps < min_gas_fraction) {
      out.gas_fraction[c] = min_gas_fraction;
      ++out.clamped_cells;
    } else if (eps <= 0.0) {
      std::ostringstream os;
      os << "coupling cell " << c << " holds more particle volume than its own volume (gas "
         << "fraction " << eps << "); use larger coupling cells (grid.cells), a smoothing "
         << "mapping, or set coupling.min_gas_fraction";
      throw std::runtime_error(os.str());
    } else {
      out.gas_fraction[c] = eps;
    }
  }
}

namespace {

// The implicit and explicit drag terms of the cells, sum(K_p)/V and sum(K_p v_p)/V, in
// particle order (serial: the sums are bitwise the same however K_p was computed). As in
// map_gas_fraction, a run of entries in one cell is summed in registers (the same additions
// in the same order).
void add_drag_to_cells(const ParticleView& p, const ParticleWeights& w, std::span<const double> k_p,
                       double vc, CellFields& cells) {
  std::size_t run = SIZE_MAX;
  double a = 0.0, e0 = 0.0, e1 = 0.0, e2 = 0.0;
  auto store = [&] {
    if (run == SIZE_MAX) return;
    cells.drag_implicit[run] = a;
    cells.drag_explicit[3 * run] = e0;
    cells.drag_explicit[3 * run + 1] = e1;
    cells.drag_explicit[3 * run + 2] = e2;
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double kp = k_p[i];
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      if (c != run) {
        store();
        run = c;
        a = cells.drag_implicit[c];
        e0 = cells.drag_explicit[3 * c];
        e1 = cells.drag_explicit[3 * c + 1];
        e2 = cells.drag_explicit[3 * c + 2];
      }
      const double share = w.weight[k] * kp / vc;
      a += share;
      e0 += share * p.velocity[3 * i];
      e1 += share * p.velocity[3 * i + 1];
      e2 += share * p.velocity[3 * i + 2];
    }
  }
  store();
}

}  // namespace

namespace {

// Particles per drag-law batch in compute_forces (one virtual call and one validation pass
// each; the block's inputs stay in L1).
constexpr std::int64_t kForceBlock = 64;

}  // namespace

void compute_forces(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                    const GasView& gas, const drag::DragLaw& law, CellFields& cells,
                    std::span<double> force, std::span<double> k_p, std::span<double> reynolds,
                    std::span<double> gas_temperature, bool interpolate_with_weights,
                    std::span<double> drag_force, const CouplingGrid* interp_grid,
                    const GasView* interp_gas, bool cell_terms) {
  const CouplingGrid& ig = interp_grid != nullptr ? *interp_grid : grid;
  const GasView& igas = interp_gas != nullptr ? *interp_gas : gas;
  const double vc = grid.cell_volume();
  const bool has_t = !igas.temperature.empty();
  // The gas the trilinear interpolation reads, interleaved per cell (u, grad p, and T and a
  // pad if there is a temperature): each stencil corner is one gather of adjacent values,
  // and the sums run side by side (the same sums as interpolate()'s, so bitwise the same).
  std::vector<double> packed;
  const std::size_t stride = has_t ? 8 : 6;
  if (!interpolate_with_weights) {
    packed.assign(stride * ig.size(), 0.0);
    for (std::size_t c = 0; c < ig.size(); ++c) {
      for (std::size_t j = 0; j < 3; ++j) {
        packed[stride * c + j] = igas.velocity[3 * c + j];
        packed[stride * c + 3 + j] = igas.pressure_gradient[3 * c + j];
      }
      if (has_t) packed[stride * c + 6] = igas.temperature[c];
    }
  }
  // Pass 1, per block of particles and in parallel (each writes only its own entries):
  // interpolation, the drag law on the whole block, forces. Pass 2, serial in particle
  // order: the cell sums, so that they and every result are bitwise the same for any
  // thread count. An input the drag law refuses is reported for the lowest such block,
  // after the parallel loop (an exception may not leave an OpenMP region).
  const auto n = static_cast<std::int64_t>(p.size());
  const std::int64_t blocks = (n + kForceBlock - 1) / kForceBlock;
  std::int64_t failed_block = blocks;
  std::string failure;
  place_worker_threads();
#pragma omp parallel
  {
    std::array<drag::DragInput, kForceBlock> in;
    std::array<drag::DragResult, kForceBlock> out;
    std::array<Eigen::Vector3d, kForceBlock> slip, grad_p;
    // Dynamic: a worker that starts late takes fewer blocks (results do not depend on who
    // computes a block).
#pragma omp for schedule(dynamic, 4)
    for (std::int64_t b = 0; b < blocks; ++b) {
      const std::int64_t first = b * kForceBlock;
      const auto m = static_cast<std::size_t>(std::min(kForceBlock, n - first));
      for (std::size_t j = 0; j < m; ++j) {
        const auto i = static_cast<std::size_t>(first) + j;
        const Eigen::Vector3d x = centre(p, i);
        const Eigen::Vector3d v(p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
        double g[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // u, grad p, T, pad
        if (interpolate_with_weights) {
          for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
            for (std::size_t c = 0; c < 3; ++c) {
              g[c] += w.weight[k] * gas.velocity[3 * w.cell[k] + c];
              g[3 + c] += w.weight[k] * gas.pressure_gradient[3 * w.cell[k] + c];
            }
          }
          if (has_t) ig.interpolate(igas.temperature, 1, x, {&g[6], 1});
        } else if (has_t) {
          ig.interpolate_pairs<4>(x, packed.data(), g);
        } else {
          ig.interpolate_pairs<3>(x, packed.data(), g);
        }
        double eps = 0.0;
        for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
          eps += w.weight[k] * cells.gas_fraction[w.cell[k]];
        }
        slip[j] = Eigen::Vector3d(g[0], g[1], g[2]) - v;
        grad_p[j] = Eigen::Vector3d(g[3], g[4], g[5]);
        drag::DragInput& d = in[j];
        d.gas_fraction = std::min(eps, 1.0);  // round-off of a weighted mean of values <= 1
        d.slip_speed = slip[j].norm();
        d.diameter = p.diameter[i];
        d.gas_density = gas.density;
        d.gas_viscosity = gas.viscosity;
        if (has_t) gas_temperature[i] = g[6];
      }
      try {
        law.evaluate_batch({in.data(), m}, {out.data(), m});
      } catch (const std::exception& e) {
        // The first refused particle of the block, named (evaluate throws the same message).
        std::size_t j = 0;
        std::string what = e.what();
        for (; j < m; ++j) {
          try {
            (void)law.evaluate(in[j]);
          } catch (const std::exception& ej) {
            what = ej.what();
            break;
          }
        }
        const std::size_t i = static_cast<std::size_t>(first) + std::min(j, m - 1);
#pragma omp critical(wurster_compute_forces_failure)
        if (b < failed_block) {
          failed_block = b;
          failure = "drag law '" + std::string(law.name()) + "' at particle " +
                    std::to_string(p.id[i]) + ": " + what;
        }
        continue;
      }
      double d_last = -1.0, vp = 0.0;  // V_p of the last diameter (beds are monodisperse)
      for (std::size_t j = 0; j < m; ++j) {
        const auto i = static_cast<std::size_t>(first) + j;
        const double d = p.diameter[i];
        if (d != d_last) {
          vp = std::numbers::pi * d * d * d / 6.0;
          d_last = d;
        }
        const double kp = out[j].k_p;
        const Eigen::Vector3d f = kp * slip[j] - vp * grad_p[j];
        for (int c = 0; c < 3; ++c) {
          force[3 * i + c] = f[c];
          if (!drag_force.empty()) {
            drag_force[3 * i + c] = kp * slip[j][c];
          }
        }
        k_p[i] = kp;
        reynolds[i] = in[j].gas_fraction * gas.density * d * in[j].slip_speed / gas.viscosity;
      }
    }
  }
  if (failed_block < blocks) {
    throw std::invalid_argument(failure);
  }
  if (cell_terms) {
    add_drag_to_cells(p, w, k_p, vc, cells);
  }
}

void add_cell_terms(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                    std::span<const double> k_p, const GasView& gas, CellFields& cells,
                    bool interpolate_with_weights, std::span<double> drag_force,
                    const CouplingGrid* interp_grid, const GasView* interp_gas) {
  const CouplingGrid& ig = interp_grid != nullptr ? *interp_grid : grid;
  const GasView& igas = interp_gas != nullptr ? *interp_gas : gas;
  add_drag_to_cells(p, w, k_p, grid.cell_volume(), cells);
  if (drag_force.empty()) {
    return;
  }
  // Per particle and in parallel (each writes only its own entries).
  const auto n = static_cast<std::int64_t>(p.size());
  place_worker_threads();
#pragma omp parallel for schedule(static)
  for (std::int64_t si = 0; si < n; ++si) {
    const auto i = static_cast<std::size_t>(si);
    const double v[3] = {p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]};
    double u[3] = {0, 0, 0};
    if (interpolate_with_weights) {
      for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
        for (int j = 0; j < 3; ++j) {
          u[j] += w.weight[k] * gas.velocity[3 * w.cell[k] + j];
        }
      }
    } else {
      ig.interpolate(igas.velocity, 3, centre(p, i), u);
    }
    for (int j = 0; j < 3; ++j) {
      drag_force[3 * i + j] = k_p[i] * (u[j] - v[j]);
    }
  }
}

MomentumExchange momentum_exchange(const CouplingGrid& grid, const GasView& gas,
                                   const CellFields& cells, std::span<const double> drag_force) {
  MomentumExchange m;
  for (std::size_t i = 0; i < drag_force.size() / 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      m.on_particles[j] += drag_force[3 * i + j];
    }
  }
  const double vc = grid.cell_volume();
  for (std::size_t c = 0; c < grid.size(); ++c) {
    for (int j = 0; j < 3; ++j) {
      m.from_gas[j] +=
          vc * (cells.drag_implicit[c] * gas.velocity[3 * c + j] - cells.drag_explicit[3 * c + j]);
    }
  }
  return m;
}

void redirect_solid_shares(
    const CouplingGrid& grid, std::span<const std::uint8_t> open, const ParticleView& p,
    ParticleWeights& w,
    const std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>& wall_between) {
  if (open.empty()) return;
  if (open.size() != grid.size()) {
    throw std::invalid_argument("solid cells: mask has " + std::to_string(open.size()) +
                                " cells, the grid " + std::to_string(grid.size()));
  }
  const std::size_t n = w.offset.empty() ? 0 : w.offset.size() - 1;
  std::size_t first = n;  // first particle with a share in a solid cell
  for (std::size_t i = 0; i < n && first == n; ++i) {
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      if (!open[w.cell[k]]) {
        first = i;
        break;
      }
    }
  }
  if (first == n) return;  // the common case: nothing to move, nothing rewritten
  const auto& nc = grid.cells();
  // The open cell for a share of the particle at x in solid cell c: nearest centre within
  // a 5x5x5 block around c (first pass: not across a wall; second: any).
  auto target = [&](std::size_t c, const Eigen::Vector3d& x, std::size_t particle) {
    const std::int64_t ci[3] = {static_cast<std::int64_t>(c % nc[0]),
                                static_cast<std::int64_t>((c / nc[0]) % nc[1]),
                                static_cast<std::int64_t>(c / (nc[0] * nc[1]))};
    for (int pass = 0; pass < 2; ++pass) {
      std::size_t best = grid.size();
      double best_d = 0.0;
      for (std::int64_t dk = -2; dk <= 2; ++dk) {
        for (std::int64_t dj = -2; dj <= 2; ++dj) {
          for (std::int64_t di = -2; di <= 2; ++di) {
            const std::int64_t q[3] = {ci[0] + di, ci[1] + dj, ci[2] + dk};
            bool inside = true;
            for (int d = 0; d < 3; ++d) {
              inside &= q[d] >= 0 && q[d] < static_cast<std::int64_t>(nc[d]);
            }
            if (!inside) continue;
            const auto cc =
                static_cast<std::size_t>(q[0]) +
                nc[0] * (static_cast<std::size_t>(q[1]) + nc[1] * static_cast<std::size_t>(q[2]));
            if (!open[cc]) continue;
            const Eigen::Vector3d y = cell_centre(grid, cc);
            if (pass == 0 && wall_between && wall_between(x, y)) continue;
            const double d2 = (y - x).squaredNorm();
            if (best == grid.size() || d2 < best_d || (d2 == best_d && cc < best)) {
              best = cc;
              best_d = d2;
            }
          }
        }
      }
      if (best != grid.size()) return best;
    }
    throw std::runtime_error(
        "particle " + std::to_string(p.id[particle]) + " at (" + std::to_string(x[0]) + ", " +
        std::to_string(x[1]) + ", " + std::to_string(x[2]) +
        ") m: no open gas cell within two cells of its solid cell " + std::to_string(c));
  };
  ParticleWeights out;
  out.offset.assign(w.offset.begin(), w.offset.begin() + static_cast<std::ptrdiff_t>(first) + 1);
  out.cell.assign(w.cell.begin(), w.cell.begin() + static_cast<std::ptrdiff_t>(w.offset[first]));
  out.weight.assign(w.weight.begin(),
                    w.weight.begin() + static_cast<std::ptrdiff_t>(w.offset[first]));
  out.cell.reserve(w.cell.size());
  out.weight.reserve(w.weight.size());
  for (std::size_t i = first; i < n; ++i) {
    const std::size_t row = out.cell.size();
    bool solid = false;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) solid |= !open[w.cell[k]];
    if (!solid) {  // copied as it is
      out.cell.insert(out.cell.end(), w.cell.begin() + static_cast<std::ptrdiff_t>(w.offset[i]),
                      w.cell.begin() + static_cast<std::ptrdiff_t>(w.offset[i + 1]));
      out.weight.insert(out.weight.end(),
                        w.weight.begin() + static_cast<std::ptrdiff_t>(w.offset[i]),
                        w.weight.begin() + static_cast<std::ptrdiff_t>(w.offset[i + 1]));
      out.offset.push_back(out.cell.size());
      continue;
    }
    const Eigen::Vector3d x(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      std::size_t c = w.cell[k];
      if (!open[c]) c = target(c, x, i);
      std::size_t at = row;
      while (at < out.cell.size() && out.cell[at] != c) ++at;
      if (at < out.cell.size()) {
        out.weight[at] += w.weight[k];
      } else {
        out.cell.push_back(c);
        out.weight.push_back(w.weight[k]);
      }
    }
    out.offset.push_back(out.cell.size());
  }
  w = std::move(out);
}

void map_heat_exchange(const CouplingGrid& grid, const ParticleWeights& w,
                       const ParticleTransfer& t, HeatCellFields& out) {
  const std::size_t n = w.offset.empty() ? 0 : w.offset.size() - 1;
  auto need = [n](std::size_t size, const char* name, bool optional) {
    if (size != n && !(optional && size == 0)) {
      throw std::invalid_argument(std::string("heat exchange: ") + name + " has " +
                                  std::to_string(size) + " values, expected " + std::to_string(n) +
                                  " (one per particle)");
    }
  };
  need(t.heat_conductance.size(), "heat_conductance", false);
  need(t.surface_temperature.size(), "surface_temperature", false);
  need(t.mass_conductance.size(), "mass_conductance", false);
  need(t.surface_vapour_fraction.size(), "surface_vapour_fraction", false);
  need(t.vapour_enthalpy.size(), "vapour_enthalpy", true);
  const std::size_t nc = grid.size();
  for (auto* v : {&out.heat_implicit, &out.heat_explicit, &out.vapour_implicit,
                  &out.vapour_explicit, &out.enthalpy_implicit, &out.enthalpy_explicit}) {
    v->assign(nc, 0.0);
  }
  const double inv_v = 1.0 / grid.cell_volume();
  for (std::size_t i = 0; i < n; ++i) {
    const double ha = t.heat_conductance[i];
    const double g = t.mass_conductance[i];
    if (!(ha >= 0.0) || !(g >= 0.0)) {
      throw std::invalid_argument("heat exchange: particle index " + std::to_string(i) +
                                  " has a negative or NaN conductance (hA " + std::to_string(ha) +
                                  " W/K, G " + std::to_string(g) + " kg/s)");
    }
    const double ts = t.surface_temperature[i];
    const double ys = t.surface_vapour_fraction[i];
    const double e = t.vapour_enthalpy.empty() ? 0.0 : t.vapour_enthalpy[i];
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      const double wh = w.weight[k] * ha * inv_v;
      const double wg = w.weight[k] * g * inv_v;
      out.heat_implicit[c] += wh;
      out.heat_explicit[c] += wh * ts;
      out.vapour_implicit[c] += wg;
      out.vapour_explicit[c] += wg * ys;
      out.enthalpy_implicit[c] += wg * e;
      out.enthalpy_explicit[c] += wg * ys * e;
    }
  }
}

void distribute_heat_exchange(const ParticleWeights& w, const ParticleTransfer& t,
                              std::span<const double> exchange_temperature,
                              std::span<const double> exchange_vapour_fraction,
                              std::span<double> heat, std::span<double> vapour) {
  const std::size_t n = w.offset.empty() ? 0 : w.offset.size() - 1;
  if (heat.size() != n || vapour.size() != n) {
    throw std::invalid_argument("heat exchange: output arrays differ from the particle count");
  }
  for (std::size_t i = 0; i < n; ++i) {
    double q = 0.0, m = 0.0;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      if (c >= exchange_temperature.size() || c >= exchange_vapour_fraction.size()) {
        throw std::invalid_argument("heat exchange: cfd-node returned no exchange means for cell " +
                                    std::to_string(c));
      }
      q += w.weight[k] * (t.surface_temperature[i] - exchange_temperature[c]);
      m += w.weight[k] * (t.surface_vapour_fraction[i] - exchange_vapour_fraction[c]);
    }
    heat[i] = t.heat_conductance[i] * q;
    vapour[i] = t.mass_conductance[i] * m;
  }
}

}  // namespace wurster::coupler
