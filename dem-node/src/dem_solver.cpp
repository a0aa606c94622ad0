#include "wurster/dem/dem_solver.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "wurster/geometry/primitives.hpp"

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
  [[nodiscard]] std::optional<geometry::SurfaceContact> nearest(
      const Eigen::Vector3d& x, double max_distance) const override {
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

/// A vertical cylinder wall of radius R about the vertical axis through (cx, cy), particles
/// inside: the distance of a centre at horizontal radius rho is R - rho; one that sank past
/// the wall is pushed back inward, never through (like HalfSpace).
class InnerCylinder final : public geometry::Surface {
 public:
  InnerCylinder(std::string name, const Eigen::Vector3d& center, double radius)
      : cx_(center.x()), cy_(center.y()), r_(radius), name_(std::move(name)) {}
  [[nodiscard]] const std::string& name() const override { return name_; }
  [[nodiscard]] std::optional<geometry::SurfaceContact> nearest(
      const Eigen::Vector3d& x, double max_distance) const override {
    const double dx = x.x() - cx_, dy = x.y() - cy_;
    const double rho = std::sqrt(dx * dx + dy * dy);
    const double d = r_ - rho;
    if (d > max_distance || !(rho > 0.0)) {
      return std::nullopt;
    }
    geometry::SurfaceContact c;
    c.normal = Eigen::Vector3d(-dx / rho, -dy / rho, 0.0);  // from the wall inward
    c.point = Eigen::Vector3d(cx_ + dx * (r_ / rho), cy_ + dy * (r_ / rho), x.z());
    c.distance = std::max(d, 0.0);
    return c;
  }
  [[nodiscard]] bool crosses(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override {
    auto rho = [&](const Eigen::Vector3d& p) { return std::hypot(p.x() - cx_, p.y() - cy_); };
    return (rho(a) - r_) * (rho(b) - r_) <= 0.0;
  }

 private:
  double cx_, cy_, r_;
  std::string name_;
};

}  // namespace

/// The floor plane z = z0 + A sin(2 pi f t), moving with dz/dt = 2 pi f A cos(2 pi f t):
/// the solver sets t (set_time) to the time its positions are at before each force
/// evaluation, so the floor follows the solver clock exactly (also after a restore).
class OscillatingFloor final : public geometry::Surface {
 public:
  OscillatingFloor(double z0, double amplitude, double frequency)
      : z0_(z0), a_(amplitude), w_(2.0 * std::numbers::pi * frequency) {}
  [[nodiscard]] const std::string& name() const override { return name_; }
  void set_time(double t) {
    z_ = z0_ + a_ * std::sin(w_ * t);
    vz_ = a_ * w_ * std::cos(w_ * t);
  }
  [[nodiscard]] std::optional<geometry::SurfaceContact> nearest(
      const Eigen::Vector3d& x, double max_distance) const override {
    const double d = x.z() - z_;
    if (d > max_distance) {
      return std::nullopt;
    }
    geometry::SurfaceContact c;
    c.point = Eigen::Vector3d(x.x(), x.y(), z_);
    c.normal = Eigen::Vector3d::UnitZ();
    c.distance = std::max(d, 0.0);
    c.velocity = Eigen::Vector3d(0.0, 0.0, vz_);
    return c;
  }
  [[nodiscard]] bool crosses(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const override {
    return (a.z() - z_) * (b.z() - z_) <= 0.0;
  }

 private:
  double z0_, a_, w_;
  double z_ = z0_, vz_ = 0.0;
  std::string name_ = "floor";  // the same name as the fixed floor (state files match)
};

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
  return std::numbers::pi * radius * std::sqrt(density / shear) / (0.1631 * poisson_ratio + 0.8766);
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
  // docs/models/contact.md, effective properties: 1/E* = sum (1 - nu^2)/E, 1/G* = sum 2 (2 - nu)(1
  // + nu)/E; a rigid body contributes nothing.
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
  p.hertz_kn = 4.0 / 3.0 * p.e_eff;
  p.hertz_kt = 8.0 * p.g_eff;
  p.tangential_damping_ratio = law.models.normal == NormalModel::kHertz
                                   ? std::sqrt(p.hertz_kt / (2.0 * p.e_eff))
                                   : std::sqrt(p.linear_kt_ratio);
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
  if (s_.sort_interval < 0) {
    throw std::invalid_argument("sort interval must be >= 0");
  }
  threads_ = s_.threads > 0 ? s_.threads : omp_get_num_procs();
  if (!(s_.floor.amplitude >= 0.0) || (s_.floor.amplitude > 0.0 && !(s_.floor.frequency > 0.0))) {
    throw std::invalid_argument(
        "floor oscillation: amplitude must be >= 0 and, when > 0, "
        "the frequency > 0");
  }
  if (s_.cylinder.enabled && !(s_.cylinder.radius > 0.0)) {
    throw std::invalid_argument("cylinder wall: radius must be > 0");
  }
  if (s_.floor.enabled && s_.floor.amplitude > 0.0) {
    auto f =
        std::make_shared<OscillatingFloor>(s_.floor.height, s_.floor.amplitude, s_.floor.frequency);
    f->set_time(0.0);
    floor_ = f.get();
    // It moves, but only within [z0 - A, z0 + A]: a candidate test with a margin of 2 A.
    add_wall(std::move(f), true);
    wall_margin_.back() = 2.0 * s_.floor.amplitude;
  } else if (s_.floor.enabled) {
    add_wall(std::make_shared<HalfSpace>("floor", Eigen::Vector3d(0, 0, s_.floor.height),
                                         Eigen::Vector3d::UnitZ()),
             true);
  }
  if (s_.box.enabled) {
    const char* names[2][2] = {{"box_x_lower", "box_x_upper"}, {"box_y_lower", "box_y_upper"}};
    for (int a = 0; a < 2; ++a) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[a] = 1.0;
      add_wall(std::make_shared<HalfSpace>(names[a][0], s_.box.lower, n), true);
      add_wall(std::make_shared<HalfSpace>(names[a][1], s_.box.upper, -n), true);
    }
  }
  if (s_.cylinder.enabled) {
    add_wall(std::make_shared<InnerCylinder>("cylinder", s_.cylinder.center, s_.cylinder.radius),
             true);
  }
}

namespace {
/// Fibonacci hashing of a particle id into a table of 2^bits slots.
inline std::size_t id_hash(std::uint64_t id, std::size_t mask) {
  return static_cast<std::size_t>((id * 0x9E3779B97F4A7C15ull) >> 20) & mask;
}
}  // namespace

std::size_t DemSolver::find_index(std::uint64_t id) const {
  if (id_table_.empty()) {
    return static_cast<std::size_t>(-1);
  }
  const std::size_t mask = id_table_.size() - 1;
  for (std::size_t h = id_hash(id, mask);; h = (h + 1) & mask) {
    const std::uint32_t k = id_table_[h];
    if (k == kEmpty) {
      return static_cast<std::size_t>(-1);
    }
    if (id_[k] == id) {
      return k;
    }
  }
}

void DemSolver::insert_index(std::uint64_t id, std::size_t index) {
  // Keep the load at most 1/2 (short probes); rehash into a table twice the size.
  if (2 * (index + 1) > id_table_.size()) {
    std::size_t cap = 16;
    while (cap < 4 * (index + 1)) {
      cap *= 2;
    }
    id_table_.assign(cap, kEmpty);
    for (std::size_t k = 0; k < index; ++k) {
      insert_index(id_[k], k);
    }
  }
  const std::size_t mask = id_table_.size() - 1;
  std::size_t h = id_hash(id, mask);
  while (id_table_[h] != kEmpty) {
    h = (h + 1) & mask;
  }
  id_table_[h] = static_cast<std::uint32_t>(index);
}

void DemSolver::add_particle(std::uint64_t id, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& velocity, double diameter, double density,
                             const Eigen::Vector3d& angular_velocity) {
  if (find_index(id) != static_cast<std::size_t>(-1)) {
    throw std::invalid_argument("duplicate particle id " + std::to_string(id));
  }
  if (id_.size() >= std::size_t{0xfffffffeu}) {
    throw std::invalid_argument("more than 2^32 - 2 particles");
  }
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  id_.push_back(id);
  insert_index(id, id_.size() - 1);
  x_.push_back(position);
  v_.push_back(velocity);
  w_.push_back(angular_velocity);
  for (auto* arr : {&fc_, &tc_, &fw_}) {
    arr->push_back(zero);
  }
  if (!f_ext_.empty()) {
    f_ext_.push_back(zero);
  }
  if (!f_ext_end_.empty()) {
    f_ext_end_.push_back(zero);
  }
  x_built_.push_back(position);
  d_.push_back(diameter);
  rho_.push_back(density);
  const double m = density * std::numbers::pi * diameter * diameter * diameter / 6.0;
  m_.push_back(m);
  // Solid sphere: I = 2/5 m R^2.
  inertia_.push_back(0.4 * m * 0.25 * diameter * diameter);
  max_diameter_ = std::max(max_diameter_, diameter);
  forces_valid_ = false;
  rebuild_needed_ = true;
}

void DemSolver::add_wall(std::shared_ptr<geometry::Surface> wall, bool is_static) {
  // An analytic surface of revolution (by its most derived type, once here) gets the
  // direct contact path; any other surface the virtual one.
  wall_profile_.push_back(dynamic_cast<const geometry::RevolvedProfile*>(wall.get()));
  walls_.push_back(std::move(wall));
  wall_static_.push_back(is_static ? 1 : 0);
  wall_margin_.push_back(0.0);
  forces_valid_ = false;
  rebuild_needed_ = true;  // the wall candidates of every particle change
}

void DemSolver::set_external_forces(std::span<const std::uint64_t> ids,
                                    std::span<const double> force,
                                    std::span<const double> force_end) {
  if (force.size() != 3 * ids.size() || (!force_end.empty() && force_end.size() != force.size())) {
    throw std::invalid_argument("force arrays do not match the id count");
  }
  std::vector<std::size_t> idx(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    idx[k] = find_index(ids[k]);
    if (idx[k] == static_cast<std::size_t>(-1)) {
      throw std::invalid_argument("unknown particle id " + std::to_string(ids[k]));
    }
  }
  f_ext_.assign(id_.size(), Eigen::Vector3d::Zero());
  interpolate_ = !force_end.empty();
  if (interpolate_) {
    f_ext_end_.assign(id_.size(), Eigen::Vector3d::Zero());
  } else {
    f_ext_end_.clear();
    f_ext_end_.shrink_to_fit();
  }
  for (std::size_t k = 0; k < ids.size(); ++k) {
    f_ext_[idx[k]] = Eigen::Vector3d(force[3 * k], force[3 * k + 1], force[3 * k + 2]);
    if (interpolate_) {
      f_ext_end_[idx[k]] =
          Eigen::Vector3d(force_end[3 * k], force_end[3 * k + 1], force_end[3 * k + 2]);
    }
  }
}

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
  gather(d_);
  gather(rho_);
  gather(m_);
  gather(inertia_);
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
  std::vector<std::uint32_t> cell_items(n);
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      cell_items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    }
  }
  if (s_.sort_interval > 0 && builds_ % static_cast<std::uint64_t>(s_.sort_interval) == 0) {
    // Particles in cell order (stable within a cell): the cell lists become 0..n-1.
    reorder(cell_items);
    std::vector<std::uint32_t> c2(n);
    for (std::size_t k = 0; k < n; ++k) {
      c2[k] = cell_of[cell_items[k]];
      cell_items[k] = static_cast<std::uint32_t>(k);
    }
    cell_of.swap(c2);
  }
  // Visits every j > i within R_i + R_j + skin of i; two passes (count, fill) keep the CSR
  // layout independent of the thread count.
  auto visit = [&](std::size_t i, auto&& emit) {
    const std::int64_t ci = cell_of[i];
    const std::int64_t cx = ci % nx, cy = (ci / nx) % ny, cz = ci / (nx * ny);
    const double ri = 0.5 * d_[i];
    const Eigen::Vector3d xi = x_[i];
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, nz - 1); ++z) {
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, ny - 1); ++y) {
        const auto row = (z * ny + y) * nx;
        const std::size_t x0 = static_cast<std::size_t>(row + std::max<std::int64_t>(cx - 1, 0));
        const std::size_t x1 = static_cast<std::size_t>(row + std::min(cx + 1, nx - 1));
        // Cells x0..x1 of one row are contiguous in cell_items.
        for (std::uint32_t k = cell_start[x0]; k < cell_start[x1 + 1]; ++k) {
          const std::uint32_t j = cell_items[k];
          if (j <= i) {
            continue;
          }
          const double reach = ri + 0.5 * d_[j] + s_.skin;
          if ((x_[j] - xi).squaredNorm() < reach * reach) {
            emit(j);
          }
        }
      }
    }
  };
  const bool rolling = s_.law.models.rolling == RollingModel::kEpsd;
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
    std::int64_t first = -1, last = -1;
#pragma omp for schedule(static)
    for (std::int64_t si = 0; si < sn; ++si) {
      const auto i = static_cast<std::size_t>(si);
      if (first < 0) {
        first = si;
      }
      last = si;
      const std::size_t begin = mine.size();
      visit(i, [&](std::uint32_t j) { mine.push_back(j); });
      std::sort(mine.begin() + static_cast<std::ptrdiff_t>(begin), mine.end());
      row_start[i + 1] = static_cast<std::uint32_t>(mine.size() - begin);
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
  // Row blocks of the threads, and which pairs go through out_ (see dem_solver.hpp).
  const std::size_t nb = parallel_ ? static_cast<std::size_t>(threads_) : 1;
  // Blocks of about equal numbers of listed pairs rather than of rows: in a bed the rows
  // differ (the floor layer is dense, the surface sparse) and the slowest block sets the
  // step. Per-thread CPU times of the pair pass on the settled 48k cylinder bed were equal
  // within 1 % this way (touching and apart pairs cost about the same: the loads of j's
  // state dominate); 7 % apart with equal rows. Any block boundaries give the same result
  // (see dem_solver.hpp), so this changes the speed only.
  block_start_ = split_by_work(
      n, nb, [&](std::size_t i) { return static_cast<double>(row_start_[i + 1] - row_start_[i]); });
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
  gf_.assign(n, Eigen::Vector3d::Zero());
  gt_.assign(n, Eigen::Vector3d::Zero());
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
    const double reach = r + s_.skin + wall_margin_[w];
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
    for (std::size_t w = 0; w < nw; ++w) {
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
  // Particle-pass ranges: equal numbers of particles (this pass is bound by the particle
  // arrays; a floor or cylinder wall candidate added no measurable time per particle).
  part_start_.assign(nb + 1, 0);
  for (std::size_t b = 0; b <= nb; ++b) {
    part_start_[b] = static_cast<std::uint32_t>(n * b / nb);
  }
  x_built_ = x_;
  rebuild_needed_ = false;
  ++builds_;
}

namespace {

/// A barrier for the threads of one OpenMP team that spins for a short while before it
/// sleeps. OpenMP's own barrier under OMP_WAIT_POLICY=passive (which the launcher sets, so
/// that spinning threads do not starve other processes on a loaded machine) sleeps at
/// once: measured on the 2-core VM with 2 threads and nothing else running, ~5 us per
/// empty barrier (a futex wake-up each time) against ~0.3 us for this one, and a step has
/// two. A thread that arrives early polls for up to kSpinNs (longer than the usual
/// imbalance of a step), then waits on the futex (std::atomic::wait), so a thread whose
/// partner was preempted wastes at most kSpinNs per barrier.
class SpinBarrier {
 public:
  void reset(int threads) {
    n_ = static_cast<unsigned>(threads);
    arrived_.store(0, std::memory_order_relaxed);
  }
  void wait() {
    if (n_ <= 1) {
      return;
    }
    const unsigned phase = phase_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) {
      // The last one in: reset the count before the others can leave and arrive again.
      arrived_.store(0, std::memory_order_relaxed);
      phase_.store(phase + 1, std::memory_order_release);
      phase_.notify_all();
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (unsigned k = 1;; ++k) {
      if (phase_.load(std::memory_order_acquire) != phase) {
        return;
      }
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
      if ((k & 127u) == 0 &&
          std::chrono::steady_clock::now() - t0 > std::chrono::nanoseconds(kSpinNs)) {
        break;
      }
    }
    for (unsigned p = phase; p == phase; p = phase_.load(std::memory_order_acquire)) {
      phase_.wait(phase, std::memory_order_acquire);
    }
  }

 private:
  static constexpr long kSpinNs = 100'000;
  unsigned n_ = 1;
  alignas(64) std::atomic<unsigned> arrived_{0};
  alignas(64) std::atomic<unsigned> phase_{0};
};

}  // namespace

template <NormalModel N, RollingModel R>
void DemSolver::pair_pass(std::size_t blk, double dt_history, std::size_t& contacts) {
  const bool damped = s_.law.models.damping != DampingModel::kNone;
  const bool tangential = s_.law.models.tangential != TangentialModel::kNone;
  const bool epsd = R == RollingModel::kEpsd;
  // Each pair once, by the thread that owns the block of its first particle; i sums its
  // own row at once, what j gets goes to j's accumulator or to out_.
  Eigen::Vector3d no_rolling = Eigen::Vector3d::Zero();
  // Batch arrays of the pair loop (one row's pairs, kBatch at a time).
  constexpr std::uint32_t kBatch = 16;
  alignas(16) double bx[kBatch], by[kBatch], bz[kBatch], bd2[kBatch], breach[kBatch], brj[kBatch],
      breff[kBatch], bmeff[kBatch], bdist[kBatch], binv[kBatch], bov[kBatch], bkn[kBatch],
      bkt[kBatch], bfel[kBatch], beta[kBatch], bri[kBatch];
  std::uint32_t bp[kBatch], bi[kBatch], bj[kBatch];
  std::uint32_t apart[kBatch];
  // The block's rows are consecutive in the pair list: it is swept in batches of kBatch
  // pairs across row ends (loops of a fixed length, no branch per row), in phases.
  // A1: the distances; the touching pairs are packed into the batch arrays in order.
  // A2: their square roots and normal terms, without branches (vectorised, and the
  // roots of different pairs overlap in the pipeline). B: the velocity-dependent rest of
  // the law. Each pair's operations are those of evaluate_contact, and what i gets is
  // added to fc_[i] (zeroed first) in pair order, the sum a loop over i's row gives:
  // the result is bitwise that of one loop over the pairs.
  for (std::uint32_t i = block_start_[blk]; i < block_start_[blk + 1]; ++i) {
    fc_[i].setZero();
    tc_[i].setZero();
  }
  const std::uint32_t pend = row_start_[block_start_[blk + 1]];
  for (std::uint32_t p0 = row_start_[block_start_[blk]]; p0 < pend; p0 += kBatch) {
    const std::uint32_t p1 = std::min<std::uint32_t>(p0 + kBatch, pend);
    std::uint32_t n_touch = 0, n_apart = 0;
    for (std::uint32_t p = p0; p < p1; ++p) {
      const std::uint32_t i = pair_i_[p], j = pair_j_[p];
      const double ri = 0.5 * d_[i], rj = 0.5 * d_[j];
      const Eigen::Vector3d dx = x_[i] - x_[j];
      const double dist2 = dx.squaredNorm();
      const double reach = ri + rj;
      const bool touching = dist2 < reach * reach;
      const std::uint32_t k = n_touch;
      bx[k] = dx.x();
      by[k] = dx.y();
      bz[k] = dx.z();
      bd2[k] = dist2;
      breach[k] = reach;
      bri[k] = ri;
      brj[k] = rj;
      // Equal partners (monodisperse beds): R* = R/2 and m* = m/2 without a division.
      breff[k] = ri == rj ? 0.5 * ri : ri * rj / reach;
      const double mi = m_[i], mj = m_[j];
      bmeff[k] = mi == mj ? 0.5 * mi : mi * mj / (mi + mj);
      bp[k] = p;
      bi[k] = i;
      bj[k] = j;
      apart[n_apart] = p;
      n_touch += touching ? 1 : 0;
      n_apart += touching ? 0 : 1;
    }
    for (std::uint32_t k = 0; k < n_apart; ++k) {
      // Not touching: the contact (if any) ended, its springs reset (docs/models/contact.md,
      // tangential model step 5); it adds nothing (a stored zero for a mixed j, an exact no-op).
      const std::uint32_t p = apart[k];
      pair_shear_[p].setZero();
      if (epsd) {
        pair_rolling_[p].setZero();
      }
      const std::uint32_t slot = pair_slot_[p];
      if (slot != kDirect) {
        out_[slot] = PairOut{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      }
    }
    for (std::uint32_t k = 0; k < n_touch; ++k) {
      const double dist = std::sqrt(bd2[k]);
      bdist[k] = dist;
      binv[k] = 1.0 / dist;
      // A touching pair by the squared test has reach - dist >= 0 but for round-off.
      bov[k] = std::max(breach[k] - dist, 0.0);
    }
    for (std::uint32_t k = 0; k < n_touch; ++k) {
      const NormalTerms nt = normal_terms<N>(bov[k], breff[k], bmeff[k], pp_, damped);
      bkn[k] = nt.k_n;
      bkt[k] = nt.k_t;
      bfel[k] = nt.f_el;
      beta[k] = nt.eta_n;
    }
    for (std::uint32_t k = 0; k < n_touch; ++k) {
      const std::uint32_t p = bp[k], i = bi[k], j = bj[k];
      const double ri = bri[k], rj = brj[k];
      ContactKinematics c;
      // Coincident centres have no normal: pick +z rather than divide by zero.
      c.n = bdist[k] > 0.0 ? Eigen::Vector3d(Eigen::Vector3d(bx[k], by[k], bz[k]) * binv[k])
                           : Eigen::Vector3d::UnitZ();
      c.overlap = bov[k];
      contacts += c.overlap > 0.0 ? 1 : 0;
      c.v_rel = v_[i] - v_[j] - (ri * w_[i] + rj * w_[j]).cross(c.n);
      c.w_rel = w_[i] - w_[j];
      c.r_eff = breff[k];
      c.m_eff = bmeff[k];
      c.r_i = ri;
      c.r_j = rj;
      const NormalTerms terms{bkn[k], bkt[k], bfel[k], beta[k]};
      const ContactResult o =
          contact_response<N, R>(c, terms, pp_, tangential, dt_history, pair_shear_[p],
                                 epsd ? pair_rolling_[p] : no_rolling);
      fc_[i] += o.force;
      tc_[i] += o.torque_i;
      const std::uint32_t slot = pair_slot_[p];
      if (slot == kDirect) {
        gf_[j] -= o.force;
        gt_[j] += o.torque_j;
      } else {
        out_[slot] = PairOut{o.force, o.torque_j};
      }
    }
  }
}

// Inlined: called once per particle and step from two sweeps.
[[gnu::always_inline]] inline void DemSolver::pair_sums(std::uint32_t i, Eigen::Vector3d& f,
                                                        Eigen::Vector3d& t) {
  Eigen::Vector3d gf = gf_[i], gt = gt_[i];
  if (out_start_[i + 1] > out_start_[i]) {
    for (std::uint32_t k = out_start_[i]; k < out_start_[i + 1]; ++k) {
      gf -= out_[k].force;
      gt += out_[k].torque_j;
    }
  }
  gf_[i].setZero();
  gt_[i].setZero();
  f = fc_[i] + gf;
  t = tc_[i] + gt;
}

template <NormalModel N, RollingModel R>
void DemSolver::wall_pass(std::uint32_t begin, std::uint32_t end, double dt_history,
                          std::vector<geometry::SurfaceContact>& hits) {
  const bool damped = s_.law.models.damping != DampingModel::kNone;
  const bool tangential = s_.law.models.tangential != TangentialModel::kNone;
  // Each particle with wall candidates adds what it gets as j (in pair order) and then its
  // walls; fc_, tc_ and fw_ then hold its totals (integrate_pass skips its sums).
  for (std::uint32_t i = begin; i < end; ++i) {
    if (wall_start_[i + 1] == wall_start_[i]) {
      continue;
    }
    Eigen::Vector3d f, t;
    pair_sums(i, f, t);
    Eigen::Vector3d fw = Eigen::Vector3d::Zero();
    const double ri = 0.5 * d_[i];
    // How far i moved since the build (for the gap test of each candidate).
    const double moved2 = (x_[i] - x_built_[i]).squaredNorm();
    for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q) {
      WallCandidate& cand = wall_cand_[q];
      hits.clear();
      // Farther than R at the build by more than i has moved since: no contact (the query
      // would return none). kGapTol covers the rounding of the distances (a few ulps of
      // coordinates below 1e3 m, < 1e-12 m).
      constexpr double kGapTol = 1e-9;
      const double clear = cand.gap - kGapTol;
      const bool apart = clear > 0.0 && moved2 < clear * clear;
      const auto w = static_cast<std::size_t>(cand.wall);
      if (apart) {
        // hits stays empty
      } else if (wall_profile_[w] != nullptr) {
        wall_profile_[w]->contacts_of(x_[i], ri, cand.segments, hits);
      } else {
        walls_[w]->contacts(x_[i], ri, hits);
      }
      if (hits.empty()) {
        // Not touching (most candidates): only springs in use are reset.
        for (auto& slot : cand.slot) {
          if (slot.used) {
            slot = WallSlot{};
          }
        }
        continue;
      }
      WallSlot fresh[kWallSlots];
      std::size_t used = 0;
      for (const auto& hit : hits) {
        // Inside a solid wall (thin tube) the centre is past the surface (surface.hpp).
        const double overlap = hit.inside_solid ? ri + hit.distance : ri - hit.distance;
        if (!(overlap > 0.0)) {
          continue;
        }
        ContactHistory h;
        for (std::size_t k = 0; k < kWallSlots; ++k) {
          if (cand.slot[k].used && cand.slot[k].part == hit.part) {
            h = cand.slot[k].history;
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
        // More than kWallSlots simultaneous contacts with one wall: the extra ones restart
        // their springs each step (a sphere touches at most 3 faces of a corner).
        if (used < kWallSlots) {
          fresh[used++] = WallSlot{hit.part, true, h};
        }
      }
      for (std::size_t k = 0; k < kWallSlots; ++k) {
        cand.slot[k] = k < used ? fresh[k] : WallSlot{};
      }
    }
    fw_[i] = fw;
    fc_[i] = f + fw;
    tc_[i] = t;
  }
}

void DemSolver::integrate_pass(std::uint32_t begin, std::uint32_t end, double kick, bool drift,
                               double fraction, int& moved) {
  const bool external = !f_ext_.empty();
  const double half_skin2 = 0.25 * s_.skin * s_.skin;
  // The particles without walls add what they get as j; then, when asked, the closing
  // half kick of this step and the opening half kick and drift of the next (velocity
  // Verlet), so the particles are swept once per step.
  for (std::uint32_t i = begin; i < end; ++i) {
    if (wall_start_[i + 1] == wall_start_[i]) {
      Eigen::Vector3d f, t;
      pair_sums(i, f, t);
      const Eigen::Vector3d fw = Eigen::Vector3d::Zero();
      fw_[i] = fw;
      fc_[i] = f + fw;  // as with walls (+0 turns a -0 component into +0)
      tc_[i] = t;
    }
    if (kick > 0.0) {
      Eigen::Vector3d fi = fc_[i];
      if (external) {
        fi = f_ext_[i] + fc_[i];
        if (interpolate_) {
          fi += fraction * (f_ext_end_[i] - f_ext_[i]);
        }
      }
      // One division each for 1/m and 1/I, then products (a vector divided by a scalar
      // is a division per component).
      const Eigen::Vector3d a = s_.gravity + fi * (1.0 / m_[i]);
      const Eigen::Vector3d alpha = tc_[i] * (1.0 / inertia_[i]);
      v_[i] += kick * a;
      w_[i] += kick * alpha;
      if (drift) {
        v_[i] += kick * a;
        w_[i] += kick * alpha;
        x_[i] += (2.0 * kick) * v_[i];
        if ((x_[i] - x_built_[i]).squaredNorm() > half_skin2) {
          moved = 1;
        }
      }
    }
  }
}

void DemSolver::advance_walls(double dt) {
  for (auto& wall : walls_) {
    wall->advance(dt);
  }
  if (floor_ != nullptr) {
    floor_->set_time(time_ + dt);  // the positions of the next evaluation are at time_ + dt
  }
}

template <NormalModel N, RollingModel R>
std::uint32_t DemSolver::steps_impl(double dt, std::uint32_t k, std::uint32_t substeps,
                                    bool evaluate_only) {
  // One parallel region for all the steps until the next list build: per step a barrier
  // between the pair pass and the particle pass, and one after it, instead of a region
  // (fork and join) per step. Step s: forces at the current positions, the closing half
  // kick, and unless s is the last, the opening half kick and drift of step s + 1.
  const double dt_history = evaluate_only ? 0.0 : dt;
  const double kick = evaluate_only ? 0.0 : 0.5 * dt;
  const std::size_t nb = block_start_.size() - 1;
  struct alignas(64) Tally {
    std::size_t contacts = 0;
    int moved = 0;
  };
  std::vector<Tally> tally(static_cast<std::size_t>(std::max(threads_, 1)));
  SpinBarrier barrier;
  std::uint32_t next = k;
#pragma omp parallel num_threads(threads_) if (parallel_)
  {
#pragma omp single
    barrier.reset(omp_get_num_threads());
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
    const auto nth = static_cast<std::size_t>(omp_get_num_threads());
    std::vector<geometry::SurfaceContact> hits;
    // Phase clock of the first thread: one reading per phase and step.
    using Clock = std::chrono::steady_clock;
    const bool timer = tid == 0;
    Clock::time_point c0, c1, c2;
    double t_pairs = 0.0, t_walls = 0.0, t_integrate = 0.0;
    if (timer) {
      c0 = Clock::now();
    }
    for (std::uint32_t s = k;; ++s) {
      const bool last = evaluate_only || s + 1 == substeps;
      std::size_t contacts = 0;
      int moved = 0;
      for (std::size_t blk = tid; blk < nb; blk += nth) {
        pair_pass<N, R>(blk, dt_history, contacts);
      }
      barrier.wait();
      if (timer) {
        c1 = Clock::now();
        t_pairs += std::chrono::duration<double>(c1 - c0).count();
      }
      const double fraction = evaluate_only ? 0.0 : static_cast<double>(s + 1) / substeps;
      // The particle range in chunks small enough to stay in cache between the two
      // sweeps (a chunk is ~1,000 particles x ~300 B); the first thread reads the clock
      // between them (two readings per chunk, ~0.2 % of a step).
      constexpr std::uint32_t kChunk = 1024;
      for (std::size_t part = tid; part < nb; part += nth) {
        for (std::uint32_t b = part_start_[part]; b < part_start_[part + 1]; b += kChunk) {
          const std::uint32_t e = std::min(b + kChunk, part_start_[part + 1]);
          wall_pass<N, R>(b, e, dt_history, hits);
          if (timer) {
            c2 = Clock::now();
            t_walls += std::chrono::duration<double>(c2 - c1).count();
          }
          integrate_pass(b, e, kick, !last, fraction, moved);
          if (timer) {
            c1 = Clock::now();
            t_integrate += std::chrono::duration<double>(c1 - c2).count();
          }
        }
      }
      tally[tid] = Tally{contacts, moved};
      barrier.wait();
      if (timer) {
        // The wait at the barrier counts to the integration.
        const Clock::time_point c3 = Clock::now();
        t_integrate += std::chrono::duration<double>(c3 - c1).count();
        c0 = c3;
      }
      // Every thread reads the same tallies, so all leave at the same step.
      bool any_moved = false;
      for (std::size_t t = 0; t < nth; ++t) {
        any_moved = any_moved || tally[t].moved != 0;
      }
      if (tid == 0) {
        std::size_t total = 0;
        for (std::size_t t = 0; t < nth; ++t) {
          total += tally[t].contacts;
        }
        contacts_ = total;
        moved_ = any_moved;
        if (!evaluate_only) {
          time_ += dt;
          if (!last) {
            // The walls of step s + 1 (read by the particle pass, after the next barrier).
            advance_walls(dt);
          }
        }
        next = s + 1;
      }
      if (last || any_moved) {
        break;
      }
    }
    if (timer) {
      phase_[kPairs] += t_pairs;
      phase_[kWalls] += t_walls;
      phase_[kIntegrate] += t_integrate;
    }
  }
  return next;
}

std::uint32_t DemSolver::steps(double dt, std::uint32_t k, std::uint32_t substeps,
                               bool evaluate_only) {
  const auto& m = s_.law.models;
  std::uint32_t next = k;
  if (m.normal == NormalModel::kHertz) {
    switch (m.rolling) {
      case RollingModel::kNone:
        next = steps_impl<NormalModel::kHertz, RollingModel::kNone>(dt, k, substeps, evaluate_only);
        break;
      case RollingModel::kCdt:
        next = steps_impl<NormalModel::kHertz, RollingModel::kCdt>(dt, k, substeps, evaluate_only);
        break;
      case RollingModel::kEpsd:
        next = steps_impl<NormalModel::kHertz, RollingModel::kEpsd>(dt, k, substeps, evaluate_only);
        break;
    }
  } else {
    switch (m.rolling) {
      case RollingModel::kNone:
        next =
            steps_impl<NormalModel::kLinear, RollingModel::kNone>(dt, k, substeps, evaluate_only);
        break;
      case RollingModel::kCdt:
        next = steps_impl<NormalModel::kLinear, RollingModel::kCdt>(dt, k, substeps, evaluate_only);
        break;
      case RollingModel::kEpsd:
        next =
            steps_impl<NormalModel::kLinear, RollingModel::kEpsd>(dt, k, substeps, evaluate_only);
        break;
    }
  }
  forces_valid_ = true;
  return next;
}

void DemSolver::advance(double dt, std::uint32_t substeps) {
  if (substeps == 0) {
    return;
  }
  const auto clock0 = std::chrono::steady_clock::now();
  auto timed_build = [&] {
    const auto b0 = std::chrono::steady_clock::now();
    build_neighbours();
    phase_[kNeighbor] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count();
  };
  if (floor_ != nullptr) {
    floor_->set_time(time_);
  }
  if (!forces_valid_ || rebuild_needed_) {
    if (rebuild_needed_) {
      timed_build();
    }
    // Forces of the current state without advancing the springs (no time has passed).
    steps(0.0, 0, 1, true);
  }
  const auto sn = static_cast<std::int64_t>(id_.size());
  const double half_skin2 = 0.25 * s_.skin * s_.skin;
  const double h = 0.5 * dt;
  const bool external = !f_ext_.empty();
  // Velocity Verlet: half kick, drift; damping and the tangential springs then see the
  // half-step velocities. The opening half kick and drift of the first step are done here,
  // those of later steps together with the closing half kick of the step before.
  int moved = 0;
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_) reduction(max \
                                                                                         : moved)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    Eigen::Vector3d fi = fc_[i];
    if (external) {
      fi = f_ext_[i] + fc_[i];  // fraction 0: the interpolated force starts at f_ext
    }
    v_[i] += h * (s_.gravity + fi * (1.0 / m_[i]));  // as in integrate_pass
    w_[i] += h * (tc_[i] * (1.0 / inertia_[i]));
    x_[i] += dt * v_[i];
    if ((x_[i] - x_built_[i]).squaredNorm() > half_skin2) {
      moved = 1;
    }
  }
  moved_ = moved != 0;
  advance_walls(dt);
  for (std::uint32_t k = 0; k < substeps;) {
    if (moved_) {
      timed_build();
    }
    k = steps(dt, k, substeps, false);
  }
  phase_[kAdvance] +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
}

std::vector<std::pair<std::string, double>> DemSolver::phase_seconds() const {
  // Only what advance() does counts (not the build of a restore): the phases add up to it.
  const double named = phase_[kNeighbor] + phase_[kPairs] + phase_[kWalls] + phase_[kIntegrate];
  return {{"neighbor", phase_[kNeighbor]},
          {"pairs", phase_[kPairs]},
          {"walls", phase_[kWalls]},
          {"integrate", phase_[kIntegrate]},
          {"other", std::max(phase_[kAdvance] - named, 0.0)}};
}

DemState DemSolver::state() const {
  DemState st;
  const std::size_t n = id_.size();
  st.time = time_;
  st.id = id_;
  st.position = x_;
  st.velocity = v_;
  st.angular_velocity = w_;
  st.diameter = d_;
  st.density = rho_;
  // Forces of the last evaluation; zeros when none was made yet (restore then recomputes).
  st.force = fc_;
  st.torque = tc_;
  st.wall_force = fw_;
  if (!forces_valid_) {
    st.force.clear();
    st.torque.clear();
    st.wall_force.clear();
  }
  if (row_start_.size() == n + 1) {
    st.position_at_build = x_built_;
  }
  st.builds = builds_;
  const bool rolling = !pair_rolling_.empty();
  if (row_start_.size() == n + 1) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
        const Eigen::Vector3d r = rolling ? pair_rolling_[p] : Eigen::Vector3d::Zero();
        if (pair_shear_[p] != Eigen::Vector3d::Zero() || r != Eigen::Vector3d::Zero()) {
          st.pairs.push_back(PairSpring{id_[i], id_[pair_j_[p]], pair_shear_[p], r});
        }
      }
    }
  }
  if (wall_start_.size() == n + 1) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q) {
        for (const auto& slot : wall_cand_[q].slot) {
          if (slot.used) {
            st.walls.push_back(WallSpring{id_[i], wall_cand_[q].wall, slot.part, slot.history.shear,
                                          slot.history.rolling});
          }
        }
      }
    }
  }
  for (const auto& w : walls_) {
    st.wall_names.push_back(w->name());
  }
  st.particle = s_.particle;
  st.wall = s_.wall;
  st.particle_particle = s_.particle_particle;
  st.particle_wall = s_.particle_wall;
  st.models = s_.law.models;
  return st;
}

void DemSolver::restore(const DemState& st) {
  const std::size_t n = st.id.size();
  auto check = [&](std::size_t size, std::size_t want, const char* what) {
    if (size != want) {
      throw std::invalid_argument(std::string("DEM state: ") + what + " has " +
                                  std::to_string(size) + " entries, expected " +
                                  std::to_string(want));
    }
  };
  check(st.position.size(), n, "position");
  check(st.velocity.size(), n, "velocity");
  check(st.angular_velocity.size(), n, "angular_velocity");
  check(st.diameter.size(), n, "diameter");
  check(st.density.size(), n, "density");
  const bool forces = !st.force.empty();
  if (forces) {
    check(st.force.size(), n, "force");
    check(st.torque.size(), n, "torque");
    check(st.wall_force.size(), n, "wall_force");
  }
  if (!st.walls.empty() || !st.wall_names.empty()) {
    std::vector<std::string> names;
    for (const auto& w : walls_) {
      names.push_back(w->name());
    }
    if (names != st.wall_names) {
      auto join = [](const std::vector<std::string>& v) {
        std::string s;
        for (const auto& x : v) {
          s += (s.empty() ? "" : ", ") + x;
        }
        return "[" + s + "]";
      };
      throw std::invalid_argument("DEM state: its walls " + join(st.wall_names) +
                                  " are not this solver's walls " + join(names) +
                                  " (the wall contact springs would attach to other walls)");
    }
  }
  const bool at_build = !st.position_at_build.empty();
  if (at_build) {
    check(st.position_at_build.size(), n, "position_at_build");
  }
  // Whatever the solver held is replaced (a solver built from a config has its inserted
  // particles already).
  for (auto* v : {&x_, &v_, &w_, &fc_, &tc_, &fw_, &f_ext_, &f_ext_end_, &x_built_, &gf_, &gt_,
                  &pair_shear_, &pair_rolling_}) {
    v->clear();
  }
  for (auto* v : {&d_, &rho_, &m_, &inertia_}) {
    v->clear();
  }
  for (auto* v : {&id_table_, &row_start_, &pair_i_, &pair_j_, &pair_slot_, &out_start_,
                  &block_start_, &part_start_, &wall_start_}) {
    v->clear();
  }
  id_.clear();
  out_.clear();
  wall_cand_.clear();
  interpolate_ = false;
  max_diameter_ = 0.0;
  contacts_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    add_particle(st.id[i], st.position[i], st.velocity[i], st.diameter[i], st.density[i],
                 st.angular_velocity[i]);
  }
  time_ = st.time;
  if (floor_ != nullptr) {
    floor_->set_time(time_);
  }
  // The list as the saved solver built it (from the positions at its last build, so the
  // next rebuild comes at the same step), in the state's order (no reordering now: the
  // forces below are indexed by it); then the springs of every listed contact.
  if (at_build) {
    x_ = st.position_at_build;
  }
  const int sort = s_.sort_interval;
  s_.sort_interval = 0;
  build_neighbours();
  s_.sort_interval = sort;
  if (at_build) {
    x_ = st.position;
    x_built_ = st.position_at_build;
  }
  builds_ = at_build ? st.builds : st.builds + 1;
  const bool rolling = !pair_rolling_.empty();
  for (const auto& ps : st.pairs) {
    const std::size_t a = find_index(ps.id_a), b = find_index(ps.id_b);
    if (a == static_cast<std::size_t>(-1) || b == static_cast<std::size_t>(-1)) {
      throw std::invalid_argument(
          "DEM state: a contact names unknown particle id " +
          std::to_string(a == static_cast<std::size_t>(-1) ? ps.id_a : ps.id_b));
    }
    const std::size_t i = std::min(a, b), j = std::max(a, b);
    const double sign = a < b ? 1.0 : -1.0;
    const auto first = pair_j_.begin() + row_start_[i], last = pair_j_.begin() + row_start_[i + 1];
    const auto it = std::lower_bound(first, last, static_cast<std::uint32_t>(j));
    if (it == last || *it != j) {
      // Farther apart than R_i + R_j + skin: not in contact, nothing to carry.
      continue;
    }
    const auto p = static_cast<std::size_t>(it - pair_j_.begin());
    pair_shear_[p] = sign * ps.shear;
    if (rolling) {
      pair_rolling_[p] = sign * ps.rolling;
    }
  }
  for (const auto& ws : st.walls) {
    const std::size_t i = find_index(ws.id);
    if (i == static_cast<std::size_t>(-1)) {
      throw std::invalid_argument("DEM state: a wall contact names unknown particle id " +
                                  std::to_string(ws.id));
    }
    for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q) {
      WallCandidate& c = wall_cand_[q];
      if (c.wall != ws.wall) {
        continue;
      }
      for (auto& slot : c.slot) {
        if (!slot.used) {
          slot = WallSlot{ws.part, true, ContactHistory{ws.shear, ws.rolling}};
          break;
        }
      }
    }
  }
  if (forces) {
    fc_ = st.force;
    tc_ = st.torque;
    fw_ = st.wall_force;
    forces_valid_ = true;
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
        // Particle-particle with an identical partner (docs/models/contact.md, elastic head-on
        // impact) and particle-wall.
        c.hertz =
            std::min(c.hertz, hertz_contact_time(0.5 * m_[i], 0.5 * r, pp_.e_eff, impact_speed));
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
  os << "DEM step " << dt << " s is " << dt / c.rayleigh << " of the Rayleigh time " << c.rayleigh
     << " s";
  if (contacts) {
    os << " and resolves the shortest contact (" << c.hertz << " s at " << impact_speed
       << " m/s) with " << steps << " steps";
  }
  // docs/models/contact.md, time step: common practice is 0.1-0.2 of the Rayleigh time and 20-50
  // steps per contact; beyond half the Rayleigh time or under 5 steps per contact the overlap
  // overshoots by a large fraction and energy is not conserved.
  c.refuse = dt > 0.5 * c.rayleigh || (contacts && steps < 5.0);
  c.warn = dt > 0.2 * c.rayleigh || (contacts && steps < 20.0);
  os << (c.refuse ? " (limits: <= 0.5 Rayleigh time, >= 5 steps per contact)"
         : c.warn ? " (recommended: <= 0.2 Rayleigh time, >= 20 steps per contact)"
                  : "");
  c.message = os.str();
  return c;
}

Eigen::Vector3d DemSolver::wall_force(std::size_t i) const { return fw_[i]; }

}  // namespace wurster::dem
