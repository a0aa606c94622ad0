#pragma once
// Normal sub-model "linear": linear spring-dashpot (Cundall & Strack 1979, Geotechnique
// 29:47) with a given stiffness k_n (dem.contact.linear.stiffness) and k_t = ratio k_n.

#include <cmath>
#include <numbers>

#include "wurster/dem/contact_terms.hpp"

namespace wurster::dem {

struct LinearNormal {
  static constexpr NormalModel kId{1};  ///< stored in bed files: never change
  static constexpr const char* kName = "linear";
  static constexpr const char* kDoc =
      "Linear spring F = k_n delta (Cundall & Strack 1979), k_n given";

  /// NormalTerms of a contact of overlap delta > 0 with m*.
  [[gnu::always_inline]] static inline NormalTerms terms(double overlap, double /*r_eff*/,
                                                         double m_eff, const MaterialPair& p,
                                                         bool damped) {
    NormalTerms t;
    // F = k_n delta + eta d(delta)/dt with eta = 2 zeta sqrt(m* k_n), zeta = |ln e| /
    // sqrt(ln^2 e + pi^2) (exact e).
    t.k_n = p.linear_kn;
    t.k_t = p.linear_kt_ratio * t.k_n;
    t.f_el = t.k_n * overlap;
    if (damped) {
      t.eta_n = p.damping_coeff * std::sqrt(m_eff * t.k_n);
    }
    return t;
  }

  /// The dimensionless law of restitution_of_damping: p = 1, q = 0 (damped oscillator).
  static double ode_elastic(double y) { return y; }
  static double ode_damping(double /*y*/) { return 1.0; }

  /// sqrt(k_t / k_n): both stiffnesses are constant.
  static double tangential_damping_ratio(const MaterialPair& p) {
    return std::sqrt(p.linear_kt_ratio);
  }

  /// Undamped linear oscillator t_c = pi sqrt(m*/k_n), with m* = m when there are walls (pw
  /// not null), m/2 otherwise.
  static double shortest_contact_time(double m, double /*r*/, const MaterialPair& pp,
                                      const MaterialPair* pw, double /*v*/) {
    const double m_eff = pw == nullptr ? 0.5 * m : m;
    return std::numbers::pi * std::sqrt(m_eff / pp.linear_kn);
  }
};

}  // namespace wurster::dem
