#pragma once
// Private helper: shortest round-trip text of a double, for error messages.

#include <array>
#include <charconv>
#include <string>

namespace wurster::drag::detail {

inline std::string format_double(double value) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), res.ptr};
}

}  // namespace wurster::drag::detail
