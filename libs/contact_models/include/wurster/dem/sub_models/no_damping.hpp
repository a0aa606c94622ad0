#pragma once
// Damping sub-model "none": elastic contacts (e = 1).

#include "wurster/dem/contact_terms.hpp"

namespace wurster::dem {

struct NoDamping {
  static constexpr DampingModel kId{0};  ///< stored in bed files: never change
  static constexpr const char* kName = "none";
  static constexpr const char* kDoc = "No dissipation (elastic contacts, e = 1)";
  static constexpr bool kDamped = false;  ///< eta = 0
  using AppliesTo = void;                 ///< every normal model
};

}  // namespace wurster::dem
