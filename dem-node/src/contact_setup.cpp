#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "wurster/dem/dem_solver.hpp"

namespace wurster::dem {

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
  return HertzNormal::contact_time(m_eff, r_eff, e_eff, v);
}

namespace {

// restitution_of_damping for the normal model type N (its ode_elastic and ode_damping).
template <class N>
double restitution_of_law(double c, bool clipped) {
  auto acc = [&](double y, double v) {
    const double yy = std::max(y, 0.0);
    const double el = N::ode_elastic(yy);
    const double damp = c * N::ode_damping(yy) * v;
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

}  // namespace

double restitution_of_damping(NormalModel normal, double c, bool clipped) {
  double e = -1.0;
  for_each_type(NormalModels{}, [&]<class N>() {
    if (normal == N::kId) {
      e = restitution_of_law<N>(c, clipped);
    }
  });
  if (e < 0.0) {
    throw std::invalid_argument("normal contact model id " +
                                std::to_string(static_cast<int>(normal)) + " is not registered");
  }
  return e;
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
  for_each_type(NormalModels{}, [&]<class N>() {
    if (law.models.normal == N::kId) {
      p.tangential_damping_ratio = N::tangential_damping_ratio(p);
    }
  });
  if (!(c.restitution > 0.0 && c.restitution <= 1.0)) {
    throw std::invalid_argument("restitution " + std::to_string(c.restitution) +
                                " is outside (0, 1]");
  }
  // tsuji (hertz) and linear_viscous (linear) differ only in the normal model the
  // coefficient multiplies (its terms()); both are calibrated for the clipped force.
  p.damping_coeff = is_damped(law.models.damping)
                        ? damping_for_restitution(law.models.normal, c.restitution)
                        : 0.0;
  return p;
}

}  // namespace wurster::dem
