#pragma once
// Rolling sub-model "none": no rolling resistance torque.

#include "wurster/dem/contact_terms.hpp"

namespace wurster::dem {

struct NoRolling {
  static constexpr RollingModel kId{0};  ///< stored in bed files: never change
  static constexpr const char* kName = "none";
  static constexpr const char* kDoc = "No rolling resistance";
  static constexpr bool kActive = false;  ///< no torque (and no torque() to call)
  static constexpr bool kSpring = false;  ///< no spring stored per contact
};

}  // namespace wurster::dem
