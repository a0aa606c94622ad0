#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "wurster/dem/dem_solver.hpp"
#include "wurster/geometry/primitives.hpp"

namespace wurster::dem {

void DemSolver::reorder(const std::vector<std::uint32_t>& order) {
  // order[new] = old. Per-particle arrays are gathered; the pairs and wall candidates of
  // the old list are renumbered (a pair whose ends swap order gets its springs negated:
  // they are kept from the first particle's side) so their histories carry over.
  const std::size_t n = order.size();
  std::vector<std::uint32_t> inv(n);
  for (std::size_t k = 0; k < n; ++k) {
    inv[order[k]] = static_cast<std::uint32_t>(k);
  }
  auto gather = [&](auto& arr) {
    if (arr.empty()) {
      return;
    }
    std::remove_reference_t<decltype(arr)> out(n);
    for (std::size_t k = 0; k < n; ++k) {
      out[k] = arr[order[k]];
    }
    arr.swap(out);
  };
  gather(id_);
  gather(x_);
  gather(v_);
  gather(w_);
  gather(fc_);
  gather(tc_);
  gather(fw_);
  gather(f_ext_);
  gather(f_ext_end_);
  gather(x_built_);
  gather(half_skin_);
  gather(d_);
  gather(rho_);
  gather(m_);
  gather(inertia_);
  gather(ghost_);
  id_table_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    insert_index(id_[k], k);
  }
  const bool rolling = !pair_rolling_.empty();
  if (!row_start_.empty()) {
    // Old pairs in new numbering, each with the smaller index first.
    const std::size_t np = pair_j_.size();
    std::vector<std::uint32_t> count(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
        ++count[std::min(inv[i], inv[pair_j_[p]]) + 1];
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      count[i + 1] += count[i];
    }
    std::vector<std::uint32_t> j_new(np);
    std::vector<Eigen::Vector3d> shear_new(np), rolling_new(rolling ? np : 0);
    std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
        const std::uint32_t a = inv[i], b = inv[pair_j_[p]];
        const double sign = a < b ? 1.0 : -1.0;
        const std::uint32_t q = fill[std::min(a, b)]++;
        j_new[q] = std::max(a, b);
        shear_new[q] = sign * pair_shear_[p];
        if (rolling) {
          rolling_new[q] = sign * pair_rolling_[p];
        }
      }
    }
    // Rows sorted by j (the carry-over in build_neighbours merges sorted rows).
    std::vector<std::uint32_t> perm;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t b = count[i], e = count[i + 1];
      perm.resize(e - b);
      for (std::uint32_t k = b; k < e; ++k) {
        perm[k - b] = k;
      }
      std::sort(perm.begin(), perm.end(),
                [&](std::uint32_t x, std::uint32_t y) { return j_new[x] < j_new[y]; });
      std::vector<std::uint32_t> tj(perm.size());
      std::vector<Eigen::Vector3d> ts(perm.size()), tr(rolling ? perm.size() : 0);
      for (std::size_t k = 0; k < perm.size(); ++k) {
        tj[k] = j_new[perm[k]];
        ts[k] = shear_new[perm[k]];
        if (rolling) {
          tr[k] = rolling_new[perm[k]];
        }
      }
      std::copy(tj.begin(), tj.end(), j_new.begin() + b);
      std::copy(ts.begin(), ts.end(), shear_new.begin() + b);
      if (rolling) {
        std::copy(tr.begin(), tr.end(), rolling_new.begin() + b);
      }
    }
    row_start_ = std::move(count);
    pair_j_ = std::move(j_new);
    pair_shear_ = std::move(shear_new);
    pair_rolling_ = std::move(rolling_new);
  }
  if (!wall_start_.empty()) {
    std::vector<std::uint32_t> start(n + 1, 0);
    std::vector<WallCandidate> cand(wall_cand_.size());
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t o = order[k];
      start[k + 1] = start[k] + (wall_start_[o + 1] - wall_start_[o]);
      std::copy(wall_cand_.begin() + wall_start_[o], wall_cand_.begin() + wall_start_[o + 1],
                cand.begin() + start[k]);
    }
    wall_start_ = std::move(start);
    wall_cand_ = std::move(cand);
  }
}

namespace {
/// Boundaries (nb + 1 of them, from 0 to n) of nb consecutive ranges of [0, n) with about
/// equal sums of weight(i) >= 0: range b starts at the first i whose preceding sum reaches
/// b/nb of the total.
template <class Weight>
std::vector<std::uint32_t> split_by_work(std::size_t n, std::size_t nb, Weight weight) {
  std::vector<std::uint32_t> start(nb + 1, static_cast<std::uint32_t>(n));
  start[0] = 0;
  if (nb > 1) {
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      total += weight(i);
    }
    double sum = 0.0;
    std::size_t b = 1;
    for (std::size_t i = 0; i < n && b < nb; ++i) {
      while (b < nb && sum >= total * static_cast<double>(b) / static_cast<double>(nb)) {
        start[b++] = static_cast<std::uint32_t>(i);
      }
      sum += weight(i);
    }
  }
  return start;
}
}  // namespace

/// The storage order of the particles sorted by cell (stable within a cell) on the grid of
/// the list builds before the search cells (CellGrid): cells of edge >= the largest cutoff
/// that grow 1.25x while the bounding box would need more than 2 n + 64 of them, the cell
/// index running fastest along the axis with the fewest cells. Kept for the reordering
/// only, so that it and every result stay those of that grid.
std::vector<std::uint32_t> DemSolver::sort_order() const {
  const std::size_t n = id_.size();
  const double cutoff_max = max_diameter_ + s_.skin;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (std::size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(x_[i]);
    hi = hi.cwiseMax(x_[i]);
  }
  if (n == 0) {
    lo.setZero();
    hi.setZero();
  }
  // Cells no smaller than the largest cutoff, so every neighbour is in the 27 cells around;
  // cells grow when the particles are spread so thin that the grid would dwarf the list.
  double cell = std::max(cutoff_max, 1e-12);
  std::array<std::int64_t, 3> nc{};
  const double max_cells = 2.0 * static_cast<double>(n) + 64.0;
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      const double k = std::floor((hi[a] - lo[a]) / cell);
      nc[static_cast<std::size_t>(a)] =
          std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(k, 1e6)));
      total *= static_cast<double>(nc[static_cast<std::size_t>(a)]);
    }
    if (total <= max_cells) {
      break;
    }
    cell *= 1.25;
  }
  Eigen::Vector3d inv;
  for (int a = 0; a < 3; ++a) {
    const double size = (hi[a] - lo[a]) / static_cast<double>(nc[static_cast<std::size_t>(a)]);
    inv[a] = size > 0.0 ? 1.0 / size : 0.0;
  }
  // Axes of the cell index from the fastest to the slowest varying: the one with the most
  // cells slowest (ties in x, y, z order). Sorted particles then lie in slabs across the
  // longest extent, and so do the row blocks of the threads, with the smallest faces
  // between them (a shallow bed is cut vertically, not into layers): fewer pairs across a
  // block boundary, whose data moves between the cores every step.
  std::array<int, 3> ax{0, 1, 2};
  std::stable_sort(ax.begin(), ax.end(), [&](int a, int b) {
    return nc[static_cast<std::size_t>(a)] < nc[static_cast<std::size_t>(b)];
  });
  const std::int64_t nx = nc[static_cast<std::size_t>(ax[0])];
  const std::int64_t ny = nc[static_cast<std::size_t>(ax[1])];
  const std::int64_t nz = nc[static_cast<std::size_t>(ax[2])];
  const auto ncell = static_cast<std::size_t>(nx * ny * nz);
  std::vector<std::uint32_t> cell_of(n);
  auto coord = [&](std::size_t i, int a) {
    const auto c = static_cast<std::int64_t>((x_[i][a] - lo[a]) * inv[a]);
    return std::clamp<std::int64_t>(c, 0, nc[static_cast<std::size_t>(a)] - 1);
  };
  std::vector<std::uint32_t> cell_start(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] =
        static_cast<std::uint32_t>((coord(i, ax[2]) * ny + coord(i, ax[1])) * nx + coord(i, ax[0]));
    ++cell_start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) {
    cell_start[c + 1] += cell_start[c];
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    order[cell_start[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  return order;
}

void DemSolver::build_neighbours() {
  const std::size_t n = id_.size();
  // Below ~1000 particles a step takes microseconds and thread start-up would dominate.
  parallel_ = threads_ > 1 && n >= 1000;
  if (s_.sort_interval > 0 && builds_ % static_cast<std::uint64_t>(s_.sort_interval) == 0) {
    // Particles in the order of the sort cells (stable within a cell).
    reorder(sort_order());
  }
  // The search cells: edge the largest cutoff; at most ~4 stored cells per particle (a
  // grid that would be larger gets bigger cells).
  grid_.build(x_, d_, max_diameter_ + s_.skin, 4.0 * static_cast<double>(n) + 4096.0);
  if (s_.skin_model == SkinModel::kPerParticle && !keep_skins_) {
    choose_skins();
  }
  list_pairs();
  assign_pair_blocks();
  list_wall_candidates();
  const std::size_t nb = block_start_.size() - 1;
  // Particle-pass ranges: equal numbers of particles (this pass is bound by the particle
  // arrays; a floor or cylinder wall candidate added no measurable time per particle).
  part_start_.assign(nb + 1, 0);
  for (std::size_t b = 0; b <= nb; ++b) {
    part_start_[b] = static_cast<std::uint32_t>(n * b / nb);
  }
  x_built_ = x_;
  rebuild_needed_ = false;
  ++builds_;
  if (!pending_.pairs.empty() || !pending_.walls.empty()) {
    restore_springs(pending_);  // adopt(): the springs that came with the particles
    pending_ = DemState{};
  }
}

void DemSolver::rebuild_neighbours() { build_neighbours(); }

std::vector<std::pair<std::uint64_t, std::uint64_t>> DemSolver::listed_pairs() const {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> out;
  out.reserve(pair_j_.size());
  for (std::size_t i = 0; i + 1 < row_start_.size(); ++i) {
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      out.emplace_back(id_[i], id_[pair_j_[p]]);
    }
  }
  return out;
}

void DemSolver::choose_skins() {
  // h_i = clamp(u_i T dt, f skin/2, h_max), u_i the speed that may carry i in the next T
  // steps: a particle at constant speed keeps the list for T steps; the slow ones get the
  // floor (docs/performance.md, neighbour lists in the coupled coater). Any h_i > 0 gives
  // the same contacts: the choice sets only how often the list is rebuilt and how many
  // pairs it holds.
  const std::size_t n = id_.size();
  half_skin_.resize(n);
  const double reach = s_.skin_steps * skin_dt_;
  const double h_min = s_.skin_min_fraction * (0.5 * s_.skin);
  std::vector<double> speed(n);
  for (std::size_t i = 0; i < n; ++i) {
    speed[i] = v_[i].norm();
  }
  // SkinSpeed::kRelative: u_i is also at least |v_i - v_j| for each partner j of i in the
  // list of the last build (renumbered by a reordering), the speed a collision with j may
  // give i: a slow pellet beside a fast one is what reaches its h_i first otherwise
  // (docs/performance.md). A maximum, so the order of the pairs does not matter. Not in a
  // decomposed run (a halo): there a ghost's partners are not all on this rank, and every
  // rank must give a particle the h_i its owner gives it, which the own speed does.
  if (s_.skin_speed == SkinSpeed::kRelative && halo_ == nullptr && row_start_.size() == n + 1) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
        const std::uint32_t j = pair_j_[p];
        const double rel = (v_[i] - v_[j]).norm();
        speed[i] = std::max(speed[i], rel);
        speed[j] = std::max(speed[j], rel);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    half_skin_[i] = std::clamp(speed[i] * reach, h_min, s_.skin_max_half);
  }
}

void DemSolver::list_fast_pairs(std::vector<char>& fast, std::vector<std::uint32_t>& extra_start,
                                std::vector<std::uint32_t>& extra_j) const {
  // Per-particle skins. The cells fit the pairs of two particles at the smallest half skin
  // skin/2 (R_i + R_j + skin <= largest diameter + skin), so "slow" particles (h_i = skin/2)
  // find each other in the 27 cells around; every pair with a "fast" particle (h_i > skin/2)
  // is found from the fast one, which scans the cells within R_f + h_f + R_max + h_max of
  // it (extra_*: pairs (a < b) in CSR by a, sorted). The slow rows skip fast partners, so
  // the two sets are disjoint and each row is their union.
  // Uniform skin: no fast particles, no extra pairs (extra_start all 0).
  const std::size_t n = id_.size();
  extra_start.assign(n + 1, 0);
  extra_j.clear();
  fast.clear();
  if (s_.skin_model != SkinModel::kPerParticle) {
    return;
  }
  const double h_min = 0.5 * s_.skin;
  fast.assign(n, 0);
  std::vector<std::uint32_t> fast_list;
  double h_max = h_min;
  for (std::size_t i = 0; i < n; ++i) {
    if (half_skin_[i] > h_min) {
      fast[i] = 1;
      fast_list.push_back(static_cast<std::uint32_t>(i));
      h_max = std::max(h_max, half_skin_[i]);
    }
  }
  if (fast_list.empty()) {
    // No fast particle (e.g. a settled bed): the list of the uniform skin, found as fast.
    fast.clear();
    return;
  }
  const double far = 0.5 * max_diameter_ + h_max;
  const auto nf = static_cast<std::int64_t>(fast_list.size());
  std::vector<std::vector<std::uint64_t>> per_thread(
      static_cast<std::size_t>(parallel_ ? threads_ : 1));
  const std::vector<std::uint32_t>& item = grid_.item();
  const double* gx = grid_.xs().data();
  const double* gy = grid_.ys().data();
  const double* gz = grid_.zs().data();
#pragma omp parallel num_threads(threads_) if (parallel_)
  {
    auto& mine = per_thread[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (std::int64_t sf = 0; sf < nf; ++sf) {
      const std::uint32_t f = fast_list[static_cast<std::size_t>(sf)];
      const double rf = 0.5 * d_[f], hf = half_skin_[f];
      const Eigen::Vector3d xf = x_[f];
      // One reach for the three axes, the largest: more cells than needed along the
      // others, which the distance test sorts out.
      std::int64_t k_cells = 0;
      for (int a = 0; a < 3; ++a) {
        k_cells = std::max(k_cells, grid_.cells_within(a, rf + hf + far));
      }
      grid_.for_each_near(f, k_cells, [&](std::uint32_t k) {
        const std::uint32_t j = item[k];
        // A pair of two fast particles is taken from the smaller index only.
        // None of two ghosts (decomposed runs: neither side's forces are used here).
        if (j == f || (fast[j] != 0 && j < f) || both_ghosts(f, j)) {
          return;
        }
        const double reach = rf + 0.5 * d_[j] + hf + half_skin_[j];
        const Eigen::Vector3d dx(gx[k] - xf.x(), gy[k] - xf.y(), gz[k] - xf.z());
        if (dx.squaredNorm() < reach * reach) {
          const std::uint32_t a = std::min(f, j), b = std::max(f, j);
          mine.push_back((std::uint64_t{a} << 32) | b);
        }
      });
    }
  }
  std::vector<std::uint64_t> all;
  for (const auto& v : per_thread) {
    all.insert(all.end(), v.begin(), v.end());
  }
  std::sort(all.begin(), all.end());
  extra_start.assign(n + 1, 0);
  extra_j.resize(all.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    ++extra_start[(all[k] >> 32) + 1];
    extra_j[k] = static_cast<std::uint32_t>(all[k] & 0xffffffffu);
  }
  for (std::size_t i = 0; i < n; ++i) {
    extra_start[i + 1] += extra_start[i];
  }
}

std::size_t DemSolver::search_row(std::size_t i, const std::vector<char>& fast,
                                  const std::vector<std::uint32_t>& extra_start,
                                  const std::vector<std::uint32_t>& extra_j,
                                  std::vector<std::uint32_t>& row) const {
  // Every j > i within R_i + R_j + skin of i (per-particle skins: both slow, h = skin/2),
  // then i's pairs with fast ones. The distance is that of Eigen's squaredNorm ((dx^2 +
  // dy^2) + dz^2), so the list is the same as from the positions' vectors.
  // Branch-free: every slot is written to the row buffer and kept (the count advances) only
  // when it is a pair; about half the slots fail j > i at random, which a branch would
  // mispredict.
  const bool per_particle = !fast.empty();
  const std::uint32_t* item = grid_.item().data();
  const double* gx = grid_.xs().data();
  const double* gy = grid_.ys().data();
  const double* gz = grid_.zs().data();
  const double* gr = grid_.rs().data();
  const double skin = s_.skin;
  const double ri = 0.5 * d_[i];
  const double xi = x_[i].x(), yi = x_[i].y(), zi = x_[i].z();
  // Slow particles' own half skins (h <= skin/2; per-particle skins with a floor below
  // skin/2): the pair reach R_i + R_j + (h_i + h_j), which is R_i + R_j + skin when both are
  // skin/2 (the uniform list's, bitwise).
  const double* hs = slow_skins_vary() ? half_skin_.data() : nullptr;
  const double hi = hs != nullptr ? hs[i] : 0.5 * skin;
  const auto ui = static_cast<std::uint32_t>(i);
  const bool fast_i = per_particle && fast[i] != 0;
  // Decomposed runs: no pair of two ghosts (neither side's forces are used here).
  const char* ghost = ghost_.empty() ? nullptr : ghost_.data();
  const bool ghost_i = ghost != nullptr && ghost[i] != 0;
  std::size_t count = 0;
  grid_.for_each_run(ui, 1, [&](std::uint32_t first, std::uint32_t last) {
    if (row.size() < count + (last - first)) {
      row.resize(2 * (count + (last - first)));
    }
    std::uint32_t* out = row.data() + count;
    std::size_t kept = 0;
    for (std::uint32_t k = first; k < last; ++k) {
      const std::uint32_t j = item[k];
      const double reach = hs != nullptr ? ri + gr[k] + (hi + hs[j]) : ri + gr[k] + skin;
      const double dx = gx[k] - xi, dy = gy[k] - yi, dz = gz[k] - zi;
      bool keep = (j > ui) & (dx * dx + dy * dy + dz * dz < reach * reach);
      if (per_particle) {
        keep = keep & !fast_i & (fast[j] == 0);
      }
      if (ghost_i) {
        keep = keep & (ghost[j] == 0);
      }
      out[kept] = j;
      kept += keep ? 1 : 0;
    }
    count += kept;
  });
  for (std::uint32_t k = extra_start[i]; k < extra_start[i + 1]; ++k) {
    if (row.size() <= count) {
      row.resize(2 * count + 8);
    }
    row[count++] = extra_j[k];
  }
  return count;
}

void DemSolver::list_pairs() {
  const std::size_t n = id_.size();
  std::vector<char> fast;
  std::vector<std::uint32_t> extra_start, extra_j;
  list_fast_pairs(fast, extra_start, extra_j);
  const bool rolling = has_rolling_spring(s_.law.models.rolling);
  const auto sn = static_cast<std::int64_t>(n);
  // The stored results of the old list are recomputed at the next evaluation: free them.
  out_ = {};
  pair_slot_ = {};
  // One visit per particle: each thread lists the rows of its one contiguous block of
  // particles (a static schedule) into a buffer of its own, rows sorted by j; after the
  // row counts are summed the buffers are copied into the list in block order, so the
  // layout does not depend on the thread count.
  std::vector<std::uint32_t> row_start(n + 1, 0);
  std::vector<std::uint32_t> pair_j;
  std::vector<Eigen::Vector3d> shear, roll;
  const bool carry = row_start_.size() == n + 1;
  bool too_many = false;
  const int teams = parallel_ ? threads_ : 1;
  std::vector<std::vector<std::uint32_t>> found(static_cast<std::size_t>(teams));
#pragma omp parallel num_threads(threads_) if (parallel_)
  {
    auto& mine = found[static_cast<std::size_t>(omp_get_thread_num())];
    std::vector<std::uint32_t> row(64);  // one row's candidates (visit)
    std::int64_t first = -1, last = -1;
#pragma omp for schedule(static)
    for (std::int64_t si = 0; si < sn; ++si) {
      const auto i = static_cast<std::size_t>(si);
      if (first < 0) {
        first = si;
      }
      last = si;
      const std::size_t count = search_row(i, fast, extra_start, extra_j, row);
      std::sort(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(count));
      mine.insert(mine.end(), row.begin(), row.begin() + static_cast<std::ptrdiff_t>(count));
      row_start[i + 1] = static_cast<std::uint32_t>(count);
    }
#pragma omp single
    {
      std::size_t total = 0;
      for (std::size_t i = 0; i < n; ++i) {
        total += row_start[i + 1];
        too_many = too_many || total >= std::size_t{0xffffffffu};
        row_start[i + 1] = static_cast<std::uint32_t>(total);
      }
      if (!too_many) {
        pair_j.resize(total);
        shear.assign(total, Eigen::Vector3d::Zero());
        roll.assign(rolling ? total : 0, Eigen::Vector3d::Zero());
      }
    }
    if (!too_many && first >= 0) {
      std::copy(mine.begin(), mine.end(),
                pair_j.begin() + row_start[static_cast<std::size_t>(first)]);
      // Carry the springs of pairs that were already listed (both rows sorted by j).
      for (std::int64_t si = first; carry && si <= last; ++si) {
        const auto i = static_cast<std::size_t>(si);
        std::uint32_t q = row_start_[i];
        for (std::uint32_t k = row_start[i]; k < row_start[i + 1]; ++k) {
          while (q < row_start_[i + 1] && pair_j_[q] < pair_j[k]) {
            ++q;
          }
          if (q < row_start_[i + 1] && pair_j_[q] == pair_j[k]) {
            shear[k] = pair_shear_[q];
            if (rolling) {
              roll[k] = pair_rolling_[q];
            }
          }
        }
      }
    }
  }
  if (too_many) {
    throw std::runtime_error("more than 2^32 - 1 neighbour pairs");
  }
  row_start_ = std::move(row_start);
  pair_j_ = std::move(pair_j);
  // The first particle of each pair (the pair loop runs over pairs, not rows).
  pair_i_.resize(pair_j_.size());
  for (std::size_t i = 0; i < n; ++i) {
    std::fill(pair_i_.begin() + row_start_[i], pair_i_.begin() + row_start_[i + 1],
              static_cast<std::uint32_t>(i));
  }
  pair_shear_ = std::move(shear);
  pair_rolling_ = std::move(roll);
}

std::vector<double> DemSolver::row_work() const {
  // Per row: its listed pairs plus kTouchWeight for each of them touching now.
  const std::size_t n = id_.size();
  std::vector<double> work(n);
  const auto sn = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    std::uint32_t touching = 0;
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      const std::uint32_t j = pair_j_[p];
      const double reach = 0.5 * (d_[i] + d_[j]);
      touching += (x_[i] - x_[j]).squaredNorm() < reach * reach ? 1 : 0;
    }
    work[i] = static_cast<double>(row_start_[i + 1] - row_start_[i]) +
              kTouchWeight * static_cast<double>(touching);
  }
  return work;
}

void DemSolver::assign_pair_blocks() {
  const std::size_t n = id_.size();
  // Row blocks of the threads, and which pairs go through out_ (see dem_solver.hpp).
  const std::size_t nb = parallel_ ? static_cast<std::size_t>(threads_) : 1;
  // Blocks of about equal estimated work rather than equal rows or listed pairs: the work
  // of a row is its listed pairs plus kTouchWeight for each of them touching at this build
  // (a touching pair costs the law on top of the distance test). In the coupled coater the
  // storage order runs up the vessel: with equal listed pairs the first thread got the
  // dense bed, most of the touching pairs, and about 20 % more CPU time in the pass than the
  // second (dem-node/bench/step_bench.cpp, docs/performance.md). In a settled bed, where
  // the rows' touching shares are alike, this is the split by listed pairs. Any block
  // boundaries give the same result (see dem_solver.hpp), so this changes the speed only.
  const std::vector<double> work = nb > 1 ? row_work() : std::vector<double>{};
  block_start_ = split_by_work(n, nb, [&](std::size_t i) { return work[i]; });
  std::vector<std::uint32_t> block_lo(n);  // first row of each particle's block
  for (std::size_t b = 0; b < nb; ++b) {
    for (std::uint32_t i = block_start_[b]; i < block_start_[b + 1]; ++i) {
      block_lo[i] = block_start_[b];
    }
  }
  out_start_.assign(n + 1, 0);
  std::vector<char> mixed(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      if (i < block_lo[pair_j_[p]]) {
        mixed[pair_j_[p]] = 1;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      out_start_[pair_j_[p] + 1] += mixed[pair_j_[p]];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    out_start_[i + 1] += out_start_[i];
  }
  pair_slot_.assign(pair_j_.size(), kDirect);
  {
    std::vector<std::uint32_t> fill(out_start_.begin(), out_start_.end() - 1);
    for (std::uint32_t p = 0; p < pair_j_.size(); ++p) {
      if (mixed[pair_j_[p]] != 0) {
        pair_slot_[p] = fill[pair_j_[p]]++;
      }
    }
  }
  out_.resize(out_start_[n]);
  // Every pair of a new list may hold a carried (or restored) spring: the first evaluation
  // resets those that do not touch.
  pair_live_.assign(pair_j_.size(), 1);
  gf_.assign(n, Eigen::Vector3d::Zero());
  gt_.assign(n, Eigen::Vector3d::Zero());
}

void DemSolver::list_wall_candidates() {
  const std::size_t n = id_.size();
  const auto sn = static_cast<std::int64_t>(n);
  // Wall candidates, same two passes; slots of walls that stay candidates carry over. A
  // surface of revolution lists the segments within reach (a mask, 0: not a candidate),
  // found once in the first pass and kept for the second.
  const std::size_t nw = walls_.size();
  std::vector<std::uint32_t> wall_start(n + 1, 0);
  std::vector<std::uint64_t> near(n * nw);
  std::vector<double> gap(n * nw);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Mask (0: no candidate) and gap (WallCandidate) of particle i and wall w.
  auto near_wall = [&](std::size_t i, std::size_t w, double& g) -> std::uint64_t {
    g = -kInf;
    if (wall_static_[w] == 0) {
      return geometry::RevolvedProfile::kAllSegments;
    }
    const double r = 0.5 * d_[i];
    // (Per-particle skins: the same with skin = 2 h_i; i moves less than h_i until the
    // next build.)
    const double skin = half_skin_.empty() ? s_.skin : 2.0 * half_skin_[i];
    const double reach = r + skin + wall_margin_[w];
    double closest = -kInf;
    std::uint64_t mask = 0;
    if (wall_profile_[w] != nullptr) {
      mask = wall_profile_[w]->segments_near(x_[i], reach, &closest);
    } else if (const auto c = walls_[w]->nearest(x_[i], reach)) {
      mask = 1;
      closest = c->inside_solid ? -kInf : c->distance;
    }
    g = closest - r - wall_margin_[w];
    return mask;
  };
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    std::uint32_t count = 0;
    // A ghost touches no wall here: its owner has its wall contacts.
    const std::size_t walls_of_i = !ghost_.empty() && ghost_[i] != 0 ? 0 : nw;
    for (std::size_t w = 0; w < walls_of_i; ++w) {
      near[i * nw + w] = near_wall(i, w, gap[i * nw + w]);
      count += near[i * nw + w] != 0 ? 1 : 0;
    }
    wall_start[i + 1] = count;
  }
  for (std::size_t i = 0; i < n; ++i) {
    wall_start[i + 1] += wall_start[i];
  }
  std::vector<WallCandidate> cand(wall_start[n]);
  const bool carry_walls = wall_start_.size() == n + 1;
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    std::uint32_t p = wall_start[i];
    std::uint32_t q = carry_walls ? wall_start_[i] : 0;
    const std::uint32_t q_end = carry_walls ? wall_start_[i + 1] : 0;
    for (std::size_t w = 0; w < nw; ++w) {
      if (near[i * nw + w] == 0) {
        continue;
      }
      const auto wi = static_cast<std::int32_t>(w);
      while (q < q_end && wall_cand_[q].wall < wi) {
        ++q;
      }
      if (q < q_end && wall_cand_[q].wall == wi) {
        cand[p] = wall_cand_[q];
      } else {
        cand[p] = WallCandidate{};
        cand[p].wall = wi;
      }
      cand[p].segments = near[i * nw + w];
      cand[p].gap = gap[i * nw + w];
      ++p;
    }
  }
  wall_start_ = std::move(wall_start);
  wall_cand_ = std::move(cand);
}

}  // namespace wurster::dem
