#pragma once
// Damping sub-model "tsuji": eta = alpha(e) sqrt(m* K) delta^1/4 (Tsuji, Tanaka & Ishida
// 1992, Powder Technol. 71:239, eq. 11; docs/models/contact.md, damping). The coefficient
// multiplies the Hertz stiffness (HertzNormal::terms), calibrated to e by
// damping_for_restitution for the clipped force.

#include "wurster/dem/contact_terms.hpp"
#include "wurster/dem/sub_models/hertz.hpp"

namespace wurster::dem {

struct TsujiDamping {
  static constexpr DampingModel kId{1};  ///< stored in bed files: never change
  static constexpr const char* kName = "tsuji";
  static constexpr const char* kDoc =
      "Tsuji et al. 1992, eta = alpha(e) sqrt(m* K) delta^1/4 (docs/models/contact.md, "
      "damping); hertz only";
  static constexpr bool kDamped = true;  ///< has a coefficient calibrated to e
  /// Tsuji's delta^1/4 makes e independent of the impact speed only for the Hertz spring.
  using AppliesTo = HertzNormal;
};

}  // namespace wurster::dem
