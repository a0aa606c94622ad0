// The mapping of particles to cells (exchange.hpp): the weights of each particle's cells
// on the coupling grid (the registered methods of mappings/, driven here in parallel
// chunks), the coarse coupling grid (coupling.coarsening) and the shares moved out of solid
// cells.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "mapping_rows.hpp"
#include "particle_centre.hpp"
#include "wurster/coupler/exchange.hpp"

namespace wurster::coupler {

using detail::centre;

namespace {

[[noreturn]] void outside(const CouplingGrid& grid, const ParticleView& p, std::size_t i) {
  const Eigen::Vector3d x = centre(p, i);
  std::ostringstream os;
  os << "particle " << p.id[i] << " at (" << x.x() << ", " << x.y() << ", " << x.z()
     << ") m left the coupling grid [" << grid.lower().transpose() << "] - ["
     << grid.upper().transpose() << "] m; enlarge grid.lower/grid.upper or add walls";
  throw std::runtime_error(os.str());
}

}  // namespace

void detail::append_row(Shares& shares, MappingRows& out) {
  double total = 0;
  for (const auto& e : shares) {
    total += e.second;
  }
  // Merge repeated cells so each particle lists a cell once.
  const std::size_t row_start = out.cell.size();
  std::sort(shares.begin(), shares.end());
  for (std::size_t k = 0; k < shares.size();) {
    const std::size_t cell = shares[k].first;
    double sum = 0;
    for (; k < shares.size() && shares[k].first == cell; ++k) {
      sum += shares[k].second;
    }
    out.cell.push_back(cell);
    out.weight.push_back(sum / total);
  }
  out.length.push_back(out.cell.size() - row_start);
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
  if (options.method->home_cell_only) {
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
  const auto sn = static_cast<std::int64_t>(n);
  const std::int64_t chunks = std::min<std::int64_t>(sn, std::int64_t{8} * omp_get_max_threads());
  std::vector<MappingRows> parts(static_cast<std::size_t>(std::max<std::int64_t>(chunks, 0)));
  std::int64_t first_outside = sn;
  const MappingMethod& method = *options.method;
  place_worker_threads();
  // One call of the method per chunk (its per-particle code is inlined there).
#pragma omp parallel for schedule(dynamic, 1) reduction(min : first_outside)
  for (std::int64_t ch = 0; ch < chunks; ++ch) {
    const auto begin = static_cast<std::size_t>(ch * sn / chunks);
    const auto end = static_cast<std::size_t>((ch + 1) * sn / chunks);
    const std::size_t stop =
        method.map_range(grid, p, options.params, begin, end, parts[static_cast<std::size_t>(ch)]);
    if (stop < end) {
      // The chunk's first; earlier chunks report theirs.
      first_outside = std::min(first_outside, static_cast<std::int64_t>(stop));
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

}  // namespace wurster::coupler
