#pragma once
// Damping sub-model "linear_viscous": constant eta = 2 zeta sqrt(m* k_n) with
// zeta = |ln e| / sqrt(ln^2 e + pi^2), the exact e of a linear spring-dashpot (Cundall &
// Strack 1979); calibrated for the clipped force by damping_for_restitution.

#include "wurster/dem/contact_terms.hpp"
#include "wurster/dem/sub_models/linear.hpp"

namespace wurster::dem {

struct LinearViscousDamping {
  static constexpr DampingModel kId{2};  ///< stored in bed files: never change
  static constexpr const char* kName = "linear_viscous";
  static constexpr const char* kDoc =
      "Constant eta = 2 |ln e| sqrt(m* k_n) / sqrt(ln^2 e + pi^2), exact e for a "
      "linear spring-dashpot; linear only";
  static constexpr bool kDamped = true;  ///< has a coefficient calibrated to e
  /// A constant eta gives a speed-independent e only with the linear spring.
  using AppliesTo = LinearNormal;
};

}  // namespace wurster::dem
