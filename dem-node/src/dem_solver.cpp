#include "wurster/dem/dem_solver.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <optional>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace wurster::dem {

namespace {

/// A one-sided plane wall through `point` with inward unit `normal`: particles stay on the
/// side the normal points to and one that sank past the plane is pushed back, never through
/// (the floor and the side walls of a box).
class HalfSpace final : public geometry::Surface {
 public:
  HalfSpace(std::string name, const Eigen::Vector3d& point, const Eigen::Vector3d& normal)
      : p_(point), n_(normal.normalized()), name_(std::move(name)) {}
  [[nodiscard]] const std::string& name() const override { return name_; }
  [[nodiscard]] std::optional<geometry::SurfaceContact> nearest(const Eigen::Vector3d& x,
                                                                double max_distance) const override {
    const double d = (x - p_).dot(n_);
    if (d > max_distance) {
      return std::nullopt;
    }
    geometry::SurfaceContact c;
    c.point = x - d * n_;
    c.normal = n_;
    c.distance = std::max(d, 0.0);
    return c;
  }
  [[nodiscard]] bool crosses(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override {
    return (a - p_).dot(n_) * (b - p_).dot(n_) <= 0.0;
  }

 private:
  Eigen::Vector3d p_, n_;
  std::string name_;
};

}  // namespace

double tsuji_alpha(double restitution) {
  if (!(restitution > 0.0 && restitution <= 1.0)) {
    throw std::invalid_argument("restitution " + std::to_string(restitution) +
                                " is outside (0, 1]");
  }
  const double l = std::log(restitution);
  return std::sqrt(5.0) * std::abs(l) / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

double linear_damping_ratio(double restitution) {
  if (!(restitution > 0.0 && restitution <= 1.0)) {
    throw std::invalid_argument("restitution " + std::to_string(restitution) +
                                " is outside (0, 1]");
  }
  const double l = std::log(restitution);
  return std::abs(l) / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

double rayleigh_time(double radius, double density, double youngs_modulus, double poisson_ratio) {
  const double shear = youngs_modulus / (2.0 * (1.0 + poisson_ratio));
  return std::numbers::pi * radius * std::sqrt(density / shear) /
         (0.1631 * poisson_ratio + 0.8766);
}

double hertz_contact_time(double m_eff, double r_eff, double e_eff, double v) {
  return 2.86827 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2);
}

double restitution_of_damping(NormalModel normal, double c, bool clipped) {
  const bool hertz = normal == NormalModel::kHertz;
  auto acc = [&](double y, double v) {
    const double yy = std::max(y, 0.0);
    const double el = hertz ? yy * std::sqrt(yy) : yy;
    const double damp = c * (hertz ? std::sqrt(std::sqrt(yy)) : 1.0) * v;
    const double f = el + damp;
    return -(clipped ? std::max(f, 0.0) : f);
  };
  // The dimensionless contact lasts ~3.2 (hertz) or ~pi (linear); 2e-4 steps give RK4 errors
  // far below 1e-6 in e, except at the kinks (clip, y = 0) which cost O(h) locally: the
  // crossing of y = 0 is interpolated linearly.
  const double h = 2e-4;
  double y = 0.0, v = 1.0;
  for (int k = 0; k < 10'000'000; ++k) {
    const double k1y = v, k1v = acc(y, v);
    const double k2y = v + 0.5 * h * k1v, k2v = acc(y + 0.5 * h * k1y, v + 0.5 * h * k1v);
    const double k3y = v + 0.5 * h * k2v, k3v = acc(y + 0.5 * h * k2y, v + 0.5 * h * k2v);
    const double k4y = v + h * k3v, k4v = acc(y + h * k3y, v + h * k3v);
    const double yn = y + h / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (k > 0 && yn <= 0.0) {
      // Velocity at the crossing, linear in the step.
      const double frac = y / (y - yn);
      return -(v + frac * (vn - v));
    }
    if (vn >= 0.0 && yn <= 0.0) {
      return 0.0;
    }
    y = yn;
    v = vn;
    // Fully damped (no rebound): the overlap freezes with v -> 0 while y > 0.
    if (std::abs(v) < 1e-12 && acc(y, v) >= 0.0) {
      return 0.0;
    }
  }
  return 0.0;
}

double damping_for_restitution(NormalModel normal, double e) {
  if (!(e > 0.0 && e <= 1.0)) {
    throw std::invalid_argument("restitution " + std::to_string(e) + " is outside (0, 1]");
  }
  if (e == 1.0) {
    return 0.0;
  }
  // e decreases monotonically with c; bracket, then bisect.
  double lo = 0.0, hi = 1.0;
  while (restitution_of_damping(normal, hi, true) > e) {
    hi *= 2.0;
    if (hi > 1e4) {
      throw std::invalid_argument("restitution " + std::to_string(e) + " is too small to reach");
    }
  }
  for (int it = 0; it < 60 && hi - lo > 1e-9 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (restitution_of_damping(normal, mid, true) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

MaterialPair make_material_pair(const Material& a, const Material& b, const PairCoefficients& c,
                                const ContactLawSettings& law) {
  if (a.rigid && b.rigid) {
    throw std::invalid_argument("a contact between two rigid materials has no stiffness");
  }
  if (!(c.friction >= 0.0) || !(c.rolling_friction >= 0.0)) {
    throw std::invalid_argument("friction coefficients must be >= 0");
  }
  // physics.md 2.1: 1/E* = sum (1 - nu^2)/E, 1/G* = sum 2 (2 - nu)(1 + nu)/E; a rigid body
  // contributes nothing.
  auto inv_e = [](const Material& m) {
    return m.rigid ? 0.0 : (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
  };
  auto inv_g = [](const Material& m) {
    return m.rigid ? 0.0
                   : 2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus;
  };
  MaterialPair p;
  p.e_eff = 1.0 / (inv_e(a) + inv_e(b));
  p.g_eff = 1.0 / (inv_g(a) + inv_g(b));
  p.friction = c.friction;
  p.rolling_friction = c.rolling_friction;
  p.linear_kn = law.linear_stiffness;
  p.linear_kt_ratio = law.linear_tangential_ratio;
  if (!(c.restitution > 0.0 && c.restitution <= 1.0)) {
    throw std::invalid_argument("restitution " + std::to_string(c.restitution) +
                                " is outside (0, 1]");
  }
  // tsuji (hertz) and linear_viscous (linear) differ only in the normal model the
  // coefficient multiplies (contact_law.hpp); both are calibrated for the clipped force.
  p.damping_coeff = law.models.damping == DampingModel::kNone
                        ? 0.0
                        : damping_for_restitution(law.models.normal, c.restitution);
  return p;
}

DemSolver::DemSolver(DemSettings settings) : s_(std::move(settings)) {
  pp_ = make_material_pair(s_.particle, s_.particle, s_.particle_particle, s_.law);
  pw_ = make_material_pair(s_.particle, s_.wall, s_.particle_wall, s_.law);
  if (!(s_.skin >= 0.0)) {
    throw std::invalid_argument("neighbour skin must be >= 0");
  }
  threads_ = s_.threads > 0 ? s_.threads : omp_get_num_procs();
  if (s_.floor.enabled) {
    add_wall(std::make_shared<HalfSpace>("floor", Eigen::Vector3d(0, 0, s_.floor.height),
                                         Eigen::Vector3d::UnitZ()));
  }
  if (s_.box.enabled) {
    const char* names[2][2] = {{"box_x_lower", "box_x_upper"}, {"box_y_lower", "box_y_upper"}};
    for (int a = 0; a < 2; ++a) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[a] = 1.0;
      add_wall(std::make_shared<HalfSpace>(names[a][0], s_.box.lower, n));
      add_wall(std::make_shared<HalfSpace>(names[a][1], s_.box.upper, -n));
    }
  }
}

void DemSolver::add_particle(std::uint64_t id, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& velocity, double diameter, double density,
                             const Eigen::Vector3d& angular_velocity) {
  if (!index_.emplace(id, id_.size()).second) {
    throw std::invalid_argument("duplicate particle id " + std::to_string(id));
  }
  if (id_.size() >= std::size_t{0xffffffffu}) {
    throw std::invalid_argument("more than 2^32 - 1 particles");
  }
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  id_.push_back(id);
  x_.push_back(position);
  v_.push_back(velocity);
  w_.push_back(angular_velocity);
  for (auto* arr : {&a_, &alpha_, &f_ext_, &f_ext_end_, &fc_, &tc_, &fw_}) {
    arr->push_back(zero);
  }
  x_built_.push_back(position);
  d_.push_back(diameter);
  rho_.push_back(density);
  const double m = density * std::numbers::pi * diameter * diameter * diameter / 6.0;
  m_.push_back(m);
  // Solid sphere: I = 2/5 m R^2.
  inertia_.push_back(0.4 * m * 0.25 * diameter * diameter);
  max_diameter_ = std::max(max_diameter_, diameter);
  wall_slots_.resize(id_.size() * kWallSlots);
  forces_valid_ = false;
  rebuild_needed_ = true;
}

void DemSolver::add_wall(std::shared_ptr<geometry::Surface> wall) {
  walls_.push_back(std::move(wall));
  forces_valid_ = false;
}

void DemSolver::set_external_forces(std::span<const std::uint64_t> ids,
                                    std::span<const double> force,
                                    std::span<const double> force_end) {
  if (force.size() != 3 * ids.size() || (!force_end.empty() && force_end.size() != force.size())) {
    throw std::invalid_argument("force arrays do not match the id count");
  }
  std::vector<std::size_t> idx(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto it = index_.find(ids[k]);
    if (it == index_.end()) {
      throw std::invalid_argument("unknown particle id " + std::to_string(ids[k]));
    }
    idx[k] = it->second;
  }
  for (auto& f : f_ext_) {
    f.setZero();
  }
  for (auto& f : f_ext_end_) {
    f.setZero();
  }
  interpolate_ = !force_end.empty();
  for (std::size_t k = 0; k < ids.size(); ++k) {
    f_ext_[idx[k]] = Eigen::Vector3d(force[3 * k], force[3 * k + 1], force[3 * k + 2]);
    if (interpolate_) {
      f_ext_end_[idx[k]] =
          Eigen::Vector3d(force_end[3 * k], force_end[3 * k + 1], force_end[3 * k + 2]);
    }
  }
}

void DemSolver::build_neighbours() {
  const std::size_t n = id_.size();
  // Below ~1000 particles a step takes microseconds and thread start-up would dominate.
  parallel_ = threads_ > 1 && n >= 1000;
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
      nc[static_cast<std::size_t>(a)] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(k, 1e6)));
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
  const std::int64_t nx = nc[0], ny = nc[1], nz = nc[2];
  const auto ncell = static_cast<std::size_t>(nx * ny * nz);
  std::vector<std::int64_t> cell_of(n);
  auto coord = [&](std::size_t i, int a) {
    const auto c = static_cast<std::int64_t>((x_[i][a] - lo[a]) * inv[a]);
    return std::clamp<std::int64_t>(c, 0, nc[static_cast<std::size_t>(a)] - 1);
  };
  std::vector<std::size_t> cell_start(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = (coord(i, 2) * ny + coord(i, 1)) * nx + coord(i, 0);
    ++cell_start[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) {
    cell_start[c + 1] += cell_start[c];
  }
  std::vector<std::uint32_t> cell_items(n);
  {
    std::vector<std::size_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      cell_items[fill[static_cast<std::size_t>(cell_of[i])]++] = static_cast<std::uint32_t>(i);
    }
  }
  // Visits every j > i within R_i + R_j + skin of i; two passes (count, fill) keep the CSR
  // layout independent of the thread count.
  auto visit = [&](std::size_t i, auto&& emit) {
    const std::int64_t cx = cell_of[i] % nx, cy = (cell_of[i] / nx) % ny, cz = cell_of[i] / (nx * ny);
    const double ri = 0.5 * d_[i];
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, nz - 1); ++z) {
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, ny - 1); ++y) {
        for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min(cx + 1, nx - 1); ++x) {
          const auto c = static_cast<std::size_t>((z * ny + y) * nx + x);
          for (std::size_t k = cell_start[c]; k < cell_start[c + 1]; ++k) {
            const std::uint32_t j = cell_items[k];
            if (j <= i) {
              continue;
            }
            const double reach = ri + 0.5 * d_[j] + s_.skin;
            if ((x_[j] - x_[i]).squaredNorm() < reach * reach) {
              emit(j);
            }
          }
        }
      }
    }
  };
  std::vector<std::size_t> row_start(n + 1, 0);
  const auto sn = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    std::size_t count = 0;
    visit(i, [&](std::uint32_t) { ++count; });
    row_start[i + 1] = count;
  }
  for (std::size_t i = 0; i < n; ++i) {
    row_start[i + 1] += row_start[i];
  }
  std::vector<std::uint32_t> pair_j(row_start[n]);
  std::vector<ContactHistory> hist(row_start[n]);
  const std::size_t old_rows = row_start_.empty() ? 0 : row_start_.size() - 1;
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    std::size_t p = row_start[i];
    visit(i, [&](std::uint32_t j) { pair_j[p++] = j; });
    std::sort(pair_j.begin() + static_cast<std::ptrdiff_t>(row_start[i]),
              pair_j.begin() + static_cast<std::ptrdiff_t>(row_start[i + 1]));
    // Carry the history of pairs that were already listed (both rows sorted by j).
    if (i < old_rows) {
      std::size_t q = row_start_[i];
      for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k) {
        while (q < row_start_[i + 1] && pair_j_[q] < pair_j[k]) {
          ++q;
        }
        if (q < row_start_[i + 1] && pair_j_[q] == pair_j[k]) {
          hist[k] = pair_hist_[q];
        }
      }
    }
  }
  row_start_ = std::move(row_start);
  pair_j_ = std::move(pair_j);
  pair_hist_ = std::move(hist);
  pair_out_.assign(pair_j_.size(), ContactResult{});
  // Reverse index in increasing pair order, so each particle sums in a fixed order.
  rev_start_.assign(n + 1, 0);
  for (const auto j : pair_j_) {
    ++rev_start_[j + 1];
  }
  for (std::size_t i = 0; i < n; ++i) {
    rev_start_[i + 1] += rev_start_[i];
  }
  rev_pair_.resize(pair_j_.size());
  {
    std::vector<std::size_t> fill(rev_start_.begin(), rev_start_.end() - 1);
    for (std::size_t p = 0; p < pair_j_.size(); ++p) {
      rev_pair_[fill[pair_j_[p]]++] = p;
    }
  }
  x_built_ = x_;
  rebuild_needed_ = false;
  ++builds_;
}

template <NormalModel N, RollingModel R>
void DemSolver::compute_forces_impl(double dt_history) {
  const auto sn = static_cast<std::int64_t>(id_.size());
  const bool damped = s_.law.models.damping != DampingModel::kNone;
  const bool tangential = s_.law.models.tangential != TangentialModel::kNone;
  // Pass 1: each pair once, by the thread that owns its first particle.
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    const double ri = 0.5 * d_[i];
    for (std::size_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      const std::size_t j = pair_j_[p];
      const double rj = 0.5 * d_[j];
      const Eigen::Vector3d dx = x_[i] - x_[j];
      const double dist2 = dx.squaredNorm();
      const double reach = ri + rj;
      if (dist2 >= reach * reach) {
        // Not touching: the contact (if any) ended, its springs reset (physics.md 2.4 step 5).
        pair_out_[p] = ContactResult{};
        pair_hist_[p] = ContactHistory{};
        continue;
      }
      const double dist = std::sqrt(dist2);
      ContactKinematics c;
      // Coincident centres have no normal: pick +z rather than divide by zero.
      c.n = dist > 0.0 ? Eigen::Vector3d(dx / dist) : Eigen::Vector3d::UnitZ();
      c.overlap = reach - dist;
      c.v_rel = v_[i] - v_[j] - (ri * w_[i] + rj * w_[j]).cross(c.n);
      c.w_rel = w_[i] - w_[j];
      c.r_eff = ri * rj / reach;
      c.m_eff = m_[i] * m_[j] / (m_[i] + m_[j]);
      c.r_i = ri;
      c.r_j = rj;
      pair_out_[p] = evaluate_contact<N, R>(c, pp_, damped, tangential, dt_history, pair_hist_[p]);
    }
  }
  // Pass 2: each particle sums its pairs (as i, then as j, in pair order) and its walls.
  const std::size_t nw = walls_.size();
#pragma omp parallel num_threads(threads_) if (parallel_)
  {
    std::vector<geometry::SurfaceContact> hits;
    WallSlot fresh[kWallSlots];
#pragma omp for schedule(static)
    for (std::int64_t si = 0; si < sn; ++si) {
      const auto i = static_cast<std::size_t>(si);
      Eigen::Vector3d f = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();
      for (std::size_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
        f += pair_out_[p].force;
        t += pair_out_[p].torque_i;
      }
      for (std::size_t k = rev_start_[i]; k < rev_start_[i + 1]; ++k) {
        const auto& o = pair_out_[rev_pair_[k]];
        f -= o.force;
        t += o.torque_j;
      }
      Eigen::Vector3d fw = Eigen::Vector3d::Zero();
      const double ri = 0.5 * d_[i];
      WallSlot* slots = &wall_slots_[i * kWallSlots];
      std::size_t used = 0;
      for (std::size_t w = 0; w < nw; ++w) {
        hits.clear();
        walls_[w]->contacts(x_[i], ri, hits);
        for (const auto& hit : hits) {
          // Inside a solid wall (thin tube) the centre is past the surface (surface.hpp).
          const double overlap = hit.inside_solid ? ri + hit.distance : ri - hit.distance;
          if (!(overlap > 0.0)) {
            continue;
          }
          ContactHistory h;
          for (std::size_t k = 0; k < kWallSlots; ++k) {
            if (slots[k].wall == static_cast<std::int32_t>(w) && slots[k].part == hit.part) {
              h = slots[k].history;
              break;
            }
          }
          ContactKinematics c;
          c.n = hit.normal;
          c.overlap = overlap;
          c.v_rel = v_[i] - ri * w_[i].cross(c.n) - hit.velocity;
          c.w_rel = w_[i];
          c.r_eff = ri;
          c.m_eff = m_[i];
          c.r_i = ri;
          c.r_j = 0.0;
          const auto o = evaluate_contact<N, R>(c, pw_, damped, tangential, dt_history, h);
          fw += o.force;
          t += o.torque_i;
          // More than kWallSlots simultaneous wall contacts: the extra ones restart their
          // springs each step (a sphere touches at most 3 faces of a corner).
          if (used < kWallSlots) {
            fresh[used++] = WallSlot{static_cast<std::int32_t>(w), hit.part, h};
          }
        }
      }
      for (std::size_t k = 0; k < kWallSlots; ++k) {
        slots[k] = k < used ? fresh[k] : WallSlot{};
      }
      fw_[i] = fw;
      fc_[i] = f + fw;
      tc_[i] = t;
    }
  }
}

void DemSolver::compute_forces(double dt_history) {
  const auto& m = s_.law.models;
  if (m.normal == NormalModel::kHertz) {
    switch (m.rolling) {
      case RollingModel::kNone: compute_forces_impl<NormalModel::kHertz, RollingModel::kNone>(dt_history); break;
      case RollingModel::kCdt: compute_forces_impl<NormalModel::kHertz, RollingModel::kCdt>(dt_history); break;
      case RollingModel::kEpsd: compute_forces_impl<NormalModel::kHertz, RollingModel::kEpsd>(dt_history); break;
    }
  } else {
    switch (m.rolling) {
      case RollingModel::kNone: compute_forces_impl<NormalModel::kLinear, RollingModel::kNone>(dt_history); break;
      case RollingModel::kCdt: compute_forces_impl<NormalModel::kLinear, RollingModel::kCdt>(dt_history); break;
      case RollingModel::kEpsd: compute_forces_impl<NormalModel::kLinear, RollingModel::kEpsd>(dt_history); break;
    }
  }
  forces_valid_ = true;
}

void DemSolver::update_accelerations(double fraction) {
  const auto sn = static_cast<std::int64_t>(id_.size());
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    Eigen::Vector3d f = f_ext_[i] + fc_[i];
    if (interpolate_) {
      f += fraction * (f_ext_end_[i] - f_ext_[i]);
    }
    a_[i] = s_.gravity + f / m_[i];
    alpha_[i] = tc_[i] / inertia_[i];
  }
}

void DemSolver::advance(double dt, std::uint32_t substeps) {
  if (!forces_valid_ || rebuild_needed_) {
    if (rebuild_needed_) {
      build_neighbours();
    }
    // Forces of the current state without advancing the springs (no time has passed).
    compute_forces(0.0);
  }
  update_accelerations(0.0);
  const auto sn = static_cast<std::int64_t>(id_.size());
  const double half_skin2 = 0.25 * s_.skin * s_.skin;
  for (std::uint32_t k = 0; k < substeps; ++k) {
    // Velocity Verlet: half kick, drift; damping and the tangential springs then see the
    // half-step velocities.
    int moved = 0;
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_) reduction(max : moved)
    for (std::int64_t si = 0; si < sn; ++si) {
      const auto i = static_cast<std::size_t>(si);
      v_[i] += 0.5 * dt * a_[i];
      w_[i] += 0.5 * dt * alpha_[i];
      x_[i] += dt * v_[i];
      if ((x_[i] - x_built_[i]).squaredNorm() > half_skin2) {
        moved = 1;
      }
    }
    for (auto& wall : walls_) {
      wall->advance(dt);
    }
    if (moved != 0) {
      build_neighbours();
    }
    compute_forces(dt);
    update_accelerations(static_cast<double>(k + 1) / substeps);
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
    for (std::int64_t si = 0; si < sn; ++si) {
      const auto i = static_cast<std::size_t>(si);
      v_[i] += 0.5 * dt * a_[i];
      w_[i] += 0.5 * dt * alpha_[i];
    }
    time_ += dt;
  }
}

double DemSolver::recommended_dt() const {
  double t = 1e300;
  for (std::size_t i = 0; i < id_.size(); ++i) {
    t = std::min(t, 0.2 * rayleigh_time(0.5 * d_[i], rho_[i], s_.particle.youngs_modulus,
                                        s_.particle.poisson_ratio));
  }
  return t;
}

TimeStepCheck DemSolver::check_time_step(double dt, double impact_speed) const {
  TimeStepCheck c;
  c.dt = dt;
  c.impact_speed = impact_speed;
  c.rayleigh = recommended_dt() / 0.2;
  c.hertz = 1e300;
  // Contacts are possible only with two particles or one particle and a wall.
  const bool contacts = id_.size() > 1 || (!id_.empty() && !walls_.empty());
  if (contacts) {
    for (std::size_t i = 0; i < id_.size(); ++i) {
      const double r = 0.5 * d_[i];
      if (s_.law.models.normal == NormalModel::kHertz) {
        // Particle-particle with an identical partner (physics.md 2.6) and particle-wall.
        c.hertz = std::min(c.hertz, hertz_contact_time(0.5 * m_[i], 0.5 * r, pp_.e_eff, impact_speed));
        if (!walls_.empty()) {
          c.hertz = std::min(c.hertz, hertz_contact_time(m_[i], r, pw_.e_eff, impact_speed));
        }
      } else {
        // Undamped linear oscillator: t_c = pi sqrt(m*/k_n), shortest for the wall (m* = m).
        const double m_eff = walls_.empty() ? 0.5 * m_[i] : m_[i];
        c.hertz = std::min(c.hertz, std::numbers::pi * std::sqrt(m_eff / s_.law.linear_stiffness));
      }
    }
  }
  const double steps = c.hertz / dt;
  std::ostringstream os;
  os << "DEM step " << dt << " s is " << dt / c.rayleigh << " of the Rayleigh time "
     << c.rayleigh << " s";
  if (contacts) {
    os << " and resolves the shortest contact (" << c.hertz << " s at " << impact_speed
       << " m/s) with " << steps << " steps";
  }
  // physics.md 2.7: common practice is 0.1-0.2 of the Rayleigh time and 20-50 steps per
  // contact; beyond half the Rayleigh time or under 5 steps per contact the overlap
  // overshoots by a large fraction and energy is not conserved.
  c.refuse = dt > 0.5 * c.rayleigh || (contacts && steps < 5.0);
  c.warn = dt > 0.2 * c.rayleigh || (contacts && steps < 20.0);
  os << (c.refuse ? " (limits: <= 0.5 Rayleigh time, >= 5 steps per contact)"
                  : c.warn ? " (recommended: <= 0.2 Rayleigh time, >= 20 steps per contact)" : "");
  c.message = os.str();
  return c;
}

Eigen::Vector3d DemSolver::wall_force(std::size_t i) const { return fw_[i]; }

std::size_t DemSolver::particle_contacts() const {
  std::size_t n = 0;
  for (const auto& o : pair_out_) {
    if (o.overlap > 0.0) {
      ++n;
    }
  }
  return n;
}

}  // namespace wurster::dem
