#pragma once
// Private helpers: shortest round-trip text of a double, for error messages; the size check
// of DragLaw::evaluate_batch.

#include <array>
#include <charconv>
#include <cstddef>
#include <string>

namespace wurster::drag::detail {

inline std::string format_double(double value) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), res.ptr};
}

/// std::invalid_argument unless an evaluate_batch has one result slot per input.
void check_batch_sizes(std::size_t inputs, std::size_t outputs);

}  // namespace wurster::drag::detail
