#pragma once
// Rolling sub-model "epsd": elastic-plastic spring-dashpot (Ai et al. 2011, Powder Technol.
// 206:269, model C, eq. 13-15, without the viscous term).

#include <Eigen/Core>
#include <cmath>

#include "wurster/dem/contact_terms.hpp"

namespace wurster::dem {

struct EpsdRolling {
  static constexpr RollingModel kId{2};  ///< stored in bed files: never change
  static constexpr const char* kName = "epsd";
  static constexpr const char* kDoc =
      "Elastic-plastic spring-dashpot (Ai et al. 2011, Powder Technol. 206:269, "
      "model C without the viscous term): k_r = 2.25 k_n (mu_r R*)^2, |M| <= mu_r R* |F_n|";
  static constexpr bool kActive = true;  ///< exerts a rolling torque
  static constexpr bool kSpring = true;  ///< spring torque M_r stored per contact

  /// Rolling torque on i (j gets minus it): M += -k_r w_t dt, k_r = 2.25 k_n (mu_r R*)^2,
  /// |M| <= mu_r R* F_el (Ai et al. 2011 eq. 13-15); advances the spring by dt.
  [[gnu::always_inline]] static inline Eigen::Vector3d torque(const ContactKinematics& c,
                                                              const MaterialPair& p, double f_el,
                                                              double k_n, double dt,
                                                              Eigen::Vector3d& rolling) {
    const Eigen::Vector3d& n = c.n;
    const double m_max = p.rolling_friction * c.r_eff * f_el;
    const Eigen::Vector3d w_t = c.w_rel - c.w_rel.dot(n) * n;
    const double k_r = 2.25 * k_n * (p.rolling_friction * c.r_eff) * (p.rolling_friction * c.r_eff);
    rolling -= rolling.dot(n) * n;
    rolling -= (k_r * dt) * w_t;
    const double mag2 = rolling.squaredNorm();
    if (mag2 > m_max * m_max) {
      rolling *= m_max / std::sqrt(mag2);
    }
    return rolling;
  }
};

}  // namespace wurster::dem
