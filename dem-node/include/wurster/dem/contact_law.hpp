#pragma once
// The soft-sphere contact law, composed of the sub-models of contact_models.hpp, for one
// contact between particle i and a body j (another particle or a wall). Stateless except
// for the per-contact history the caller stores with the contact. Eigen and std only.
//
// Conventions: n is the unit normal from j to i; overlap delta > 0; v_rel is the velocity
// of i's contact point minus j's, v_rel = v_i - v_j - (R_i w_i + R_j w_j) x n (the contact
// point of i is at -R_i n from its centre); the returned force acts on i (j gets -force).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "wurster/dem/contact_models.hpp"

namespace wurster::dem {

/// Elastic properties of one material.
struct Material {
  double youngs_modulus = 1e7;  ///< Pa
  double poisson_ratio = 0.3;   ///< -
  bool rigid = false;           ///< infinitely stiff (walls): drops out of E* and G*
};

/// Interaction coefficients of a pair of materials.
struct PairCoefficients {
  double restitution = 0.6;       ///< normal coefficient of restitution e in (0, 1]
  double friction = 0.3;          ///< sliding friction mu_s >= 0
  double rolling_friction = 0.0;  ///< rolling friction mu_r >= 0 (cdt, epsd)
};

/// Everything the contact law needs for one pair of materials, precomputed.
struct MaterialPair {
  double e_eff = 0.0;             ///< E*, Pa (docs/models/contact.md, effective properties)
  double g_eff = 0.0;             ///< G*, Pa (docs/models/contact.md, effective properties)
  double damping_coeff = 0.0;     ///< alpha (tsuji) or 2|ln e|/sqrt(ln^2 e + pi^2) (linear_viscous)
  double friction = 0.0;          ///< mu_s
  double rolling_friction = 0.0;  ///< mu_r
  double linear_kn = 0.0;         ///< k_n of the linear model, N/m
  double linear_kt_ratio = 0.0;   ///< k_t / k_n of the linear model
  // Derived once (make_material_pair) so the contact loop has no constant sqrt/pow:
  double hertz_kn = 0.0;  ///< 4/3 E*: Hertz k_n = hertz_kn sqrt(R* delta), Pa
  double hertz_kt = 0.0;  ///< 8 G*: Mindlin k_t = hertz_kt sqrt(R* delta), Pa
  /// sqrt(k_t / S_n), S_n the tangent normal stiffness: sqrt(4 G*/E*) (hertz, both
  /// stiffnesses scale with sqrt(R* delta)) or sqrt(k_t/k_n) (linear); gamma_t = gamma_n x this.
  double tangential_damping_ratio = 0.0;
};

/// Sub-models and the parameters of the linear spring.
struct ContactLawSettings {
  ContactModels models;                        ///< the four sub-models
  double linear_stiffness = 1e3;               ///< linear: k_n, N/m
  double linear_tangential_ratio = 2.0 / 7.0;  ///< linear: k_t / k_n
};

/// Restitution coefficient of an isolated contact of normal model `normal` with damping
/// coefficient c (alpha of Tsuji, 2 zeta of the linear dashpot), the total force clipped at
/// zero when `clipped`: integrates the dimensionless y'' = -y^p - c y^q y' (hertz: p = 3/2,
/// q = 1/4, docs/models/contact.md, damping; linear: p = 1, q = 0) with RK4 from y = 0, y' = 1 to y
/// = 0.
[[nodiscard]] double restitution_of_damping(NormalModel normal, double c, bool clipped);

/// Damping coefficient that gives restitution e (in (0, 1]) for the clipped law of
/// evaluate_contact, by bisection on restitution_of_damping (|e error| < 1e-5).
[[nodiscard]] double damping_for_restitution(NormalModel normal, double e);

/// Builds the pair of materials a and b (either may be rigid, not both) with coefficients c.
/// Throws std::invalid_argument for e outside (0, 1], negative mu or two rigid bodies.
[[nodiscard]] MaterialPair make_material_pair(const Material& a, const Material& b,
                                              const PairCoefficients& c,
                                              const ContactLawSettings& law);

/// State carried by one contact from step to step (zero when the contact is new).
struct ContactHistory {
  Eigen::Vector3d shear = Eigen::Vector3d::Zero();  ///< tangential spring xi, m
                                                    ///< (docs/models/contact.md, tangential model)
  Eigen::Vector3d rolling = Eigen::Vector3d::Zero();  ///< epsd spring torque M_r, N m
};

/// Geometry and kinematics of one contact.
struct ContactKinematics {
  Eigen::Vector3d n;      ///< unit normal from j to i
  double overlap = 0.0;   ///< delta > 0, m
  Eigen::Vector3d v_rel;  ///< contact-point velocity of i relative to j, m/s
  Eigen::Vector3d w_rel;  ///< w_i - w_j, rad/s (rolling)
  double r_eff = 0.0;     ///< R*, m
  double m_eff = 0.0;     ///< m*, kg
  double r_i = 0.0;       ///< lever arm of i (its radius), m
  double r_j = 0.0;       ///< lever arm of j (its radius; 0 for a wall), m
};

/// Force on i and torques on i and j of one contact.
struct ContactResult {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     ///< on i, N (j gets -force)
  Eigen::Vector3d torque_i = Eigen::Vector3d::Zero();  ///< on i, N m
  Eigen::Vector3d torque_j = Eigen::Vector3d::Zero();  ///< on j, N m
  double overlap = 0.0;  ///< delta of the contact (0: not touching), m
};

/// The normal stiffnesses and damping of one contact, which depend on the overlap and the
/// pair only (not on the velocities): computed apart so the particle loop can evaluate
/// them for a batch of pairs first (their square roots then overlap in the pipeline).
struct NormalTerms {
  double k_n = 0.0;    ///< secant normal stiffness F_el / delta, N/m
  double k_t = 0.0;    ///< tangential stiffness, N/m
  double f_el = 0.0;   ///< elastic normal force, N
  double eta_n = 0.0;  ///< normal damping coefficient, kg/s
};

/// NormalTerms of a contact of overlap delta > 0 with R* and m* (model N).
template <NormalModel N>
[[gnu::always_inline]] inline NormalTerms normal_terms(double overlap, double r_eff, double m_eff,
                                                       const MaterialPair& p, bool damped) {
  NormalTerms t;
  if constexpr (N == NormalModel::kHertz) {
    // docs/models/contact.md, normal models (Hertz; LIGGGHTS normal_model_hertz.h): with s =
    // sqrt(R* delta), k_n = 4/3 E* s, S_n = 2 E* s, k_t = 8 G* s, F_el = k_n delta.
    const double s = std::sqrt(r_eff * overlap);
    t.k_n = p.hertz_kn * s;
    t.k_t = p.hertz_kt * s;
    t.f_el = t.k_n * overlap;
    // Tsuji et al. 1992 (docs/models/contact.md, damping): eta = alpha sqrt(m* K) delta^1/4 = alpha
    // sqrt(m* k_n).
    if (damped) {
      t.eta_n = p.damping_coeff * std::sqrt(m_eff * t.k_n);
    }
  } else {
    // Linear spring-dashpot (Cundall & Strack 1979): F = k_n delta + eta d(delta)/dt with
    // eta = 2 zeta sqrt(m* k_n), zeta = |ln e| / sqrt(ln^2 e + pi^2) (exact e).
    t.k_n = p.linear_kn;
    t.k_t = p.linear_kt_ratio * t.k_n;
    t.f_el = t.k_n * overlap;
    if (damped) {
      t.eta_n = p.damping_coeff * std::sqrt(m_eff * t.k_n);
    }
  }
  return t;
}

/// The contact force for given NormalTerms (see evaluate_contact).
template <NormalModel N, RollingModel R>
[[gnu::always_inline]] inline ContactResult contact_response(const ContactKinematics& c,
                                                             const NormalTerms& terms,
                                                             const MaterialPair& p, bool tangential,
                                                             double dt, Eigen::Vector3d& shear,
                                                             Eigen::Vector3d& rolling) {
  ContactResult out;
  const Eigen::Vector3d& n = c.n;
  const double f_el = terms.f_el;
  const double k_n = terms.k_n;
  const double k_t = terms.k_t;
  const double eta_n = terms.eta_n;
  const double vn = c.v_rel.dot(n);  // < 0 while approaching
  const Eigen::Vector3d v_t = c.v_rel - vn * n;
  // Damping opposes the overlap rate d(delta)/dt = -vn. A tensile total force is clipped to
  // zero (LIGGGHTS limitForce): touching spheres cannot pull, and the Coulomb limit then sees
  // the same normal impulse that sets e (Chung & Ooi tests 6 and 8 need that). The damping
  // coefficient is calibrated for the clipped law (damping_for_restitution), so e is exact.
  const double f_n = std::max(f_el - eta_n * vn, 0.0);
  out.overlap = c.overlap;
  out.force = f_n * n;
  if (tangential) {
    // docs/models/contact.md, tangential model steps 1-4 (LIGGGHTS tangential_model_history.h),
    // except that the Coulomb test uses the trial force with its damping term (as LAMMPS
    // gran/*/history): testing the spring alone lets -gamma_t v_t exceed mu |F_n| early in a
    // contact, where the Tsuji normal damping dominates F_n, which overshoots Chung & Ooi test 6 by
    // 12 %.
    shear += v_t * dt;
    shear -= shear.dot(n) * n;
    const double limit = p.friction * f_n;  // f_n >= 0
    // Tangential damping of LIGGGHTS, gamma_t = gamma_n sqrt(S_t / S_n) (docs/models/contact.md,
    // damping).
    const double gamma_t = eta_n * p.tangential_damping_ratio;
    Eigen::Vector3d f_t = -k_t * shear - gamma_t * v_t;
    const double trial2 = f_t.squaredNorm();
    if (trial2 > limit * limit) {
      // Sliding: Coulomb force along the trial force; the spring keeps the matching
      // displacement xi = -F_t / k_t (docs/models/contact.md, tangential model step 4), no damping.
      f_t *= limit / std::sqrt(trial2);
      shear = f_t * (-1.0 / k_t);
    }
    out.force += f_t;
    // Contact point of i is -R_i n from its centre, of j is +R_j n from its: both torques
    // are -R n x F_t (j feels -F_t at the mirrored lever).
    const Eigen::Vector3d nxf = n.cross(f_t);
    out.torque_i = -c.r_i * nxf;
    out.torque_j = -c.r_j * nxf;
  }
  if constexpr (R != RollingModel::kNone) {
    const double m_max = p.rolling_friction * c.r_eff * f_el;
    const Eigen::Vector3d w_t = c.w_rel - c.w_rel.dot(n) * n;
    Eigen::Vector3d m_r = Eigen::Vector3d::Zero();
    if constexpr (R == RollingModel::kCdt) {
      // docs/models/contact.md, rolling resistance (LIGGGHTS rolling_model_cdt.h): M = -mu_r R*
      // F_el w/|w|, tangential w.
      const double w2 = w_t.squaredNorm();
      // Below 1e-12 rad/s the direction is round-off: no torque rather than a random one.
      if (w2 > 1e-24) {
        m_r = (-m_max / std::sqrt(w2)) * w_t;
      }
    } else {
      // Ai et al. 2011 eq. 13-15: M += -k_r w_t dt, k_r = 2.25 k_n (mu_r R*)^2, |M| <= M_max.
      const double k_r =
          2.25 * k_n * (p.rolling_friction * c.r_eff) * (p.rolling_friction * c.r_eff);
      rolling -= rolling.dot(n) * n;
      rolling -= (k_r * dt) * w_t;
      const double mag2 = rolling.squaredNorm();
      if (mag2 > m_max * m_max) {
        rolling *= m_max / std::sqrt(mag2);
      }
      m_r = rolling;
    }
    out.torque_i += m_r;
    out.torque_j -= m_r;
  }
  return out;
}

/// Contact force of the law with sub-models N (normal) and R (rolling); damping and
/// tangential are run-time flags (cheap, well-predicted branches). Updates the contact's
/// springs (`shear`, and `rolling` for epsd; others leave it untouched) by one step of dt
/// (dt = 0 re-evaluates without advancing them).
template <NormalModel N, RollingModel R>
[[gnu::always_inline]] inline ContactResult evaluate_contact(const ContactKinematics& c,
                                                             const MaterialPair& p, bool damped,
                                                             bool tangential, double dt,
                                                             Eigen::Vector3d& shear,
                                                             Eigen::Vector3d& rolling) {
  return contact_response<N, R>(c, normal_terms<N>(c.overlap, c.r_eff, c.m_eff, p, damped), p,
                                tangential, dt, shear, rolling);
}

/// The same with the springs of a ContactHistory.
template <NormalModel N, RollingModel R>
[[gnu::always_inline]] inline ContactResult evaluate_contact(const ContactKinematics& c,
                                                             const MaterialPair& p, bool damped,
                                                             bool tangential, double dt,
                                                             ContactHistory& h) {
  return evaluate_contact<N, R>(c, p, damped, tangential, dt, h.shear, h.rolling);
}

}  // namespace wurster::dem
