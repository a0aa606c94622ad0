#pragma once
// Rolling sub-model "cdt": constant directional torque (docs/models/contact.md, rolling
// resistance, model A of Ai et al. 2011, Powder Technol. 206:269; LIGGGHTS
// rolling_model_cdt.h).

#include <Eigen/Core>
#include <cmath>

#include "wurster/dem/contact_terms.hpp"

namespace wurster::dem {

struct CdtRolling {
  static constexpr RollingModel kId{1};  ///< stored in bed files: never change
  static constexpr const char* kName = "cdt";
  static constexpr const char* kDoc =
      "Constant directional torque mu_r R* |F_n| (docs/models/contact.md, rolling "
      "resistance, model A)";
  static constexpr bool kActive = true;   ///< exerts a rolling torque
  static constexpr bool kSpring = false;  ///< no spring stored per contact

  /// Rolling torque on i (j gets minus it) of a contact with elastic normal force f_el:
  /// M = -mu_r R* F_el w/|w|, w the tangential part of w_i - w_j.
  [[gnu::always_inline]] static inline Eigen::Vector3d torque(const ContactKinematics& c,
                                                              const MaterialPair& p, double f_el,
                                                              double /*k_n*/, double /*dt*/,
                                                              Eigen::Vector3d& /*spring*/) {
    const Eigen::Vector3d& n = c.n;
    const double m_max = p.rolling_friction * c.r_eff * f_el;
    const Eigen::Vector3d w_t = c.w_rel - c.w_rel.dot(n) * n;
    Eigen::Vector3d m_r = Eigen::Vector3d::Zero();
    const double w2 = w_t.squaredNorm();
    // Below 1e-12 rad/s the direction is round-off: no torque rather than a random one.
    if (w2 > 1e-24) {
      m_r = (-m_max / std::sqrt(w2)) * w_t;
    }
    return m_r;
  }
};

}  // namespace wurster::dem
