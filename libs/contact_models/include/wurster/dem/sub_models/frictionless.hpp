#pragma once
// Tangential sub-model "none": frictionless contacts.

#include "wurster/dem/contact_terms.hpp"

namespace wurster::dem {

struct NoTangential {
  static constexpr TangentialModel kId{0};  ///< stored in bed files: never change
  static constexpr const char* kName = "none";
  static constexpr const char* kDoc = "Frictionless contacts";
  static constexpr bool kActive = false;  ///< no tangential force
};

}  // namespace wurster::dem
