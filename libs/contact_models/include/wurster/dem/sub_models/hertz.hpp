#pragma once
// Normal sub-model "hertz": Hertz elastic force with Mindlin's tangential stiffness and the
// Tsuji damping form (docs/models/contact.md, normal models and damping).

#include <cmath>

#include "wurster/dem/contact_terms.hpp"

namespace wurster::dem {

struct HertzNormal {
  static constexpr NormalModel kId{0};  ///< stored in bed files: never change
  static constexpr const char* kName = "hertz";
  static constexpr const char* kDoc =
      "Hertz F = 4/3 E* sqrt(R*) delta^3/2 (docs/models/contact.md, normal models)";

  /// NormalTerms of a contact of overlap delta > 0 with R* and m*.
  [[gnu::always_inline]] static inline NormalTerms terms(double overlap, double r_eff, double m_eff,
                                                         const MaterialPair& p, bool damped) {
    NormalTerms t;
    // docs/models/contact.md, normal models (Hertz; LIGGGHTS normal_model_hertz.h): with s =
    // sqrt(R* delta), k_n = 4/3 E* s, S_n = 2 E* s, k_t = 8 G* s, F_el = k_n delta.
    const double s = std::sqrt(r_eff * overlap);
    t.k_n = p.hertz_kn * s;
    t.k_t = p.hertz_kt * s;
    t.f_el = t.k_n * overlap;
    // Tsuji et al. 1992 (docs/models/contact.md, damping): eta = alpha sqrt(m* K) delta^1/4 =
    // alpha sqrt(m* k_n).
    if (damped) {
      t.eta_n = p.damping_coeff * std::sqrt(m_eff * t.k_n);
    }
    return t;
  }

  /// The dimensionless law y'' = -elastic(y) - c damping(y) y' of restitution_of_damping:
  /// p = 3/2, q = 1/4 (docs/models/contact.md, damping), y >= 0.
  static double ode_elastic(double y) { return y * std::sqrt(y); }
  static double ode_damping(double y) { return std::sqrt(std::sqrt(y)); }

  /// sqrt(k_t / S_n) = sqrt(8 G* / (2 E*)): both stiffnesses scale with sqrt(R* delta).
  static double tangential_damping_ratio(const MaterialPair& p) {
    return std::sqrt(p.hertz_kt / (2.0 * p.e_eff));
  }

  /// Elastic head-on contact time at impact speed v (docs/models/contact.md, elastic head-on
  /// impact): t = 2.86827 (m*^2 / (R* E*^2 v))^1/5.
  static double contact_time(double m_eff, double r_eff, double e_eff, double v) {
    return 2.86827 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2);
  }

  /// Shortest contact of a particle of mass m and radius r: with an identical partner
  /// (pp) and, if there are walls (pw not null), with a wall.
  static double shortest_contact_time(double m, double r, const MaterialPair& pp,
                                      const MaterialPair* pw, double v) {
    double t = contact_time(0.5 * m, 0.5 * r, pp.e_eff, v);
    if (pw != nullptr) {
      const double tw = contact_time(m, r, pw->e_eff, v);
      t = tw < t ? tw : t;
    }
    return t;
  }
};

}  // namespace wurster::dem
