#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "solver_parts.hpp"
#include "wurster/dem/dem_solver.hpp"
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

void DemSolver::add_settings_walls() {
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

template <class N, class R>
void DemSolver::wall_pass(std::uint32_t begin, std::uint32_t end, double dt_history,
                          std::vector<geometry::SurfaceContact>& hits) {
  const bool damped = is_damped(s_.law.models.damping);
  const bool tangential = is_tangential(s_.law.models.tangential);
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

void DemSolver::advance_walls(double dt) {
  for (auto& wall : walls_) {
    wall->advance(dt);
  }
  if (floor_ != nullptr) {
    floor_->set_time(time_ + dt);  // the positions of the next evaluation are at time_ + dt
  }
}

// wall_pass for every (normal, rolling) pair of the type lists (contact_model_list.hpp),
// which DemSolver::steps (integrator.cpp) dispatches to: taking the addresses instantiates
// them here, in this emitted function.
std::size_t DemSolver::instantiate_wall_passes(std::vector<WallPassFn>& out) {
  for_each_normal_rolling([&]<class N, class R>() { out.push_back(&DemSolver::wall_pass<N, R>); });
  return out.size();
}

}  // namespace wurster::dem
