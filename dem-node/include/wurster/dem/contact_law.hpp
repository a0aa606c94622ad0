#pragma once
// The soft-sphere contact law, composed of the sub-models of libs/contact_models (each in
// its own header, sub_models/*.hpp; registered in contact_model_list.hpp), for one contact
// between particle i and a body j (another particle or a wall). Stateless except for the
// per-contact history the caller stores with the contact. Eigen and std only. Conventions
// of n, delta, v_rel and the force: contact_terms.hpp.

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

/// NormalTerms of a contact of overlap delta > 0 with R* and m* (normal model type N).
template <class N>
[[gnu::always_inline]] inline NormalTerms normal_terms(double overlap, double r_eff, double m_eff,
                                                       const MaterialPair& p, bool damped) {
  return N::terms(overlap, r_eff, m_eff, p, damped);
}

/// The contact force for given NormalTerms (see evaluate_contact).
template <class N, class R>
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
    const Eigen::Vector3d f_t = HistoryTangential::force(n, v_t, f_n, k_t, eta_n, p, dt, shear);
    out.force += f_t;
    // Contact point of i is -R_i n from its centre, of j is +R_j n from its: both torques
    // are -R n x F_t (j feels -F_t at the mirrored lever).
    const Eigen::Vector3d nxf = n.cross(f_t);
    out.torque_i = -c.r_i * nxf;
    out.torque_j = -c.r_j * nxf;
  }
  if constexpr (R::kActive) {
    const Eigen::Vector3d m_r = R::torque(c, p, f_el, k_n, dt, rolling);
    out.torque_i += m_r;
    out.torque_j -= m_r;
  }
  return out;
}

/// Contact force of the law with sub-model types N (normal) and R (rolling) of the type
/// lists (contact_model_list.hpp); damping and tangential are run-time flags (cheap, well-predicted
/// branches). Updates the contact's springs (`shear`, and `rolling` for epsd; others leave it
/// untouched) by one step of dt (dt = 0 re-evaluates without advancing them).
template <class N, class R>
[[gnu::always_inline]] inline ContactResult evaluate_contact(const ContactKinematics& c,
                                                             const MaterialPair& p, bool damped,
                                                             bool tangential, double dt,
                                                             Eigen::Vector3d& shear,
                                                             Eigen::Vector3d& rolling) {
  return contact_response<N, R>(c, normal_terms<N>(c.overlap, c.r_eff, c.m_eff, p, damped), p,
                                tangential, dt, shear, rolling);
}

/// The same with the springs of a ContactHistory.
template <class N, class R>
[[gnu::always_inline]] inline ContactResult evaluate_contact(const ContactKinematics& c,
                                                             const MaterialPair& p, bool damped,
                                                             bool tangential, double dt,
                                                             ContactHistory& h) {
  return evaluate_contact<N, R>(c, p, damped, tangential, dt, h.shear, h.rolling);
}

}  // namespace wurster::dem
