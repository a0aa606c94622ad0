#include "wurster/drying/spray.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace wurster::drying {

namespace {

double dot(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace

SprayModel::SprayModel(geometry::SprayCone cone, Shielding shielding, int resolution)
    : cone_(std::move(cone)), shielding_(shielding), n_(resolution) {
  if (n_ < 2) throw std::invalid_argument("spray ray-casting resolution must be >= 2");
  tan_theta_ = cone_.tan_half_angle();
  if (shielding_ != Shielding::kRayCast) return;
  cell_ = 2.0 * tan_theta_ / n_;
  const auto n = static_cast<std::size_t>(n_);
  weight_.assign(n * n, 0.0);
  double total = 0.0;
  for (std::size_t iy = 0; iy < n; ++iy) {
    const double y = -tan_theta_ + (static_cast<double>(iy) + 0.5) * cell_;
    for (std::size_t ix = 0; ix < n; ++ix) {
      const double x = -tan_theta_ + (static_cast<double>(ix) + 0.5) * cell_;
      const double rho2 = x * x + y * y;
      if (rho2 > tan_theta_ * tan_theta_) continue;
      // Solid angle of a tangent-plane cell: dA cos(psi)/dist^2 = dA / (1 + rho^2)^(3/2).
      const double w = cell_ * cell_ / std::pow(1.0 + rho2, 1.5);
      weight_[iy * n + ix] = w;
      total += w;
    }
  }
  for (double& w : weight_) w /= total;
}

SprayDeposit SprayModel::distribute(double spray_rate, std::span<const double> positions,
                                    std::span<const double> diameters) const {
  const std::size_t count = diameters.size();
  if (positions.size() != 3 * count) {
    throw std::invalid_argument("spray: positions has " + std::to_string(positions.size()) +
                                " entries, expected 3 x " + std::to_string(count) +
                                " (the diameter count)");
  }
  if (!(spray_rate >= 0.0)) throw std::invalid_argument("spray rate must be >= 0");
  SprayDeposit out;
  out.rate.assign(count, 0.0);
  std::vector<std::size_t> receivers;
  std::vector<Eigen::Vector3d> local;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d q =
        cone_.local({positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]});
    if (cone_.contains_local(q)) {
      receivers.push_back(i);
      local.push_back(q);
    }
  }
  out.receivers = receivers.size();

  if (shielding_ == Shielding::kNone) {
    const double omega_c = cone_.solid_angle();
    double sum = 0.0;
    for (std::size_t k = 0; k < receivers.size(); ++k) {
      const double r = std::sqrt(dot(local[k], local[k]));
      const double share = geometry::sphere_solid_angle(0.5 * diameters[receivers[k]], r) / omega_c;
      out.rate[receivers[k]] = share;
      sum += share;
    }
    const double scale = sum > 1.0 ? 1.0 / sum : 1.0;
    out.deposited = 0.0;
    for (const std::size_t i : receivers) {
      out.rate[i] *= scale * spray_rate;
      out.deposited += out.rate[i];
    }
    out.overspray = sum > 1.0 ? 0.0 : spray_rate * (1.0 - sum);
    return out;
  }

  // Ray casting with a depth buffer over the bins.
  const auto n = static_cast<std::size_t>(n_);
  constexpr std::size_t kNobody = std::numeric_limits<std::size_t>::max();
  std::vector<double> depth(n * n, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> owner(n * n, kNobody);
  const double max_angle = 0.4999 * std::numbers::pi;
  for (std::size_t k = 0; k < receivers.size(); ++k) {
    const Eigen::Vector3d& q = local[k];
    const double radius = 0.5 * diameters[receivers[k]];
    const double dist = std::sqrt(dot(q, q));
    std::size_t x0 = 0, x1 = n - 1, y0 = 0, y1 = n - 1;
    double cos_alpha = -1.0;  // nozzle inside the pellet: every ray hits at depth 0
    if (dist > radius) {
      const double s = radius / dist;
      cos_alpha = std::sqrt(1.0 - s * s);
      const double alpha = std::asin(s);
      const double psi0 = std::atan2(std::hypot(q[0], q[1]), q[2]);
      if (psi0 + alpha < max_angle) {
        // The pellet's image lies within tan(psi0 + alpha) - tan(psi0) of its centre's image
        // (radial stretch of the gnomonic map is the largest), plus a cell of margin.
        const double reach = std::tan(psi0 + alpha) - std::tan(psi0) + cell_;
        const double cx = q[0] / q[2], cy = q[1] / q[2];
        auto index = [&](double v) {
          const double f = std::floor((v + tan_theta_) / cell_);
          return static_cast<std::size_t>(std::clamp(f, 0.0, static_cast<double>(n - 1)));
        };
        x0 = index(cx - reach);
        x1 = index(cx + reach);
        y0 = index(cy - reach);
        y1 = index(cy + reach);
      }
    }
    for (std::size_t iy = y0; iy <= y1; ++iy) {
      const double y = -tan_theta_ + (static_cast<double>(iy) + 0.5) * cell_;
      for (std::size_t ix = x0; ix <= x1; ++ix) {
        const std::size_t c = iy * n + ix;
        if (weight_[c] == 0.0) continue;
        const double x = -tan_theta_ + (static_cast<double>(ix) + 0.5) * cell_;
        const double along = (x * q[0] + y * q[1] + q[2]) / std::sqrt(1.0 + x * x + y * y);
        double d = 0.0;
        if (cos_alpha > -1.0) {
          if (along < cos_alpha * dist) continue;  // the ray misses the sphere
          d = along - std::sqrt(std::max(radius * radius - dist * dist + along * along, 0.0));
        }
        if (d < depth[c]) {
          depth[c] = d;
          owner[c] = receivers[k];
        }
      }
    }
  }
  double unowned = 0.0;
  for (std::size_t c = 0; c < n * n; ++c) {
    if (weight_[c] == 0.0) continue;
    if (owner[c] == kNobody) {
      unowned += weight_[c];
    } else {
      out.rate[owner[c]] += weight_[c] * spray_rate;
    }
  }
  for (const std::size_t i : receivers) out.deposited += out.rate[i];
  out.overspray = unowned * spray_rate;
  return out;
}

}  // namespace wurster::drying
