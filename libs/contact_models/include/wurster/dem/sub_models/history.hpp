#pragma once
// Tangential sub-model "history": tangential spring with history, projected on the tangent
// plane and limited by Coulomb (docs/models/contact.md, tangential model; LIGGGHTS
// tangential_model_history.h).

#include <Eigen/Core>
#include <cmath>

#include "wurster/dem/contact_terms.hpp"

namespace wurster::dem {

struct HistoryTangential {
  static constexpr TangentialModel kId{1};  ///< stored in bed files: never change
  static constexpr const char* kName = "history";
  static constexpr const char* kDoc =
      "Tangential spring with history, tangent-plane projection and Coulomb "
      "limit (docs/models/contact.md, tangential model)";
  static constexpr bool kActive = true;  ///< exerts a tangential force

  /// Tangential force on i of a contact with normal n, tangential velocity v_t, normal force
  /// f_n >= 0, stiffness k_t and normal damping eta_n; advances the spring `shear` by dt.
  [[gnu::always_inline]] static inline Eigen::Vector3d force(const Eigen::Vector3d& n,
                                                             const Eigen::Vector3d& v_t, double f_n,
                                                             double k_t, double eta_n,
                                                             const MaterialPair& p, double dt,
                                                             Eigen::Vector3d& shear) {
    // docs/models/contact.md, tangential model steps 1-4, except that the Coulomb test uses
    // the trial force with its damping term (as LAMMPS gran/*/history): testing the spring
    // alone lets -gamma_t v_t exceed mu |F_n| early in a contact, where the Tsuji normal
    // damping dominates F_n, which overshoots Chung & Ooi test 6 by 12 %.
    shear += v_t * dt;
    shear -= shear.dot(n) * n;
    const double limit = p.friction * f_n;  // f_n >= 0
    // Tangential damping of LIGGGHTS, gamma_t = gamma_n sqrt(S_t / S_n)
    // (docs/models/contact.md, damping).
    const double gamma_t = eta_n * p.tangential_damping_ratio;
    Eigen::Vector3d f_t = -k_t * shear - gamma_t * v_t;
    const double trial2 = f_t.squaredNorm();
    if (trial2 > limit * limit) {
      // Sliding: Coulomb force along the trial force; the spring keeps the matching
      // displacement xi = -F_t / k_t (docs/models/contact.md, tangential model step 4), no
      // damping.
      f_t *= limit / std::sqrt(trial2);
      shear = f_t * (-1.0 / k_t);
    }
    return f_t;
  }
};

}  // namespace wurster::dem
