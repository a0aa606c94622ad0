#include "wurster/coupler/balance_check.hpp"

#include <cmath>
#include <cstdio>

namespace wurster::coupler {

namespace {
std::string format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
}  // namespace

std::optional<std::string> balance_violation(const Balance& b, const BalanceFrame& f,
                                             double tolerance) {
  const double r = std::abs(b.residual);
  if (r <= tolerance * b.scale) return std::nullopt;  // false for NaN: reported
  std::string m = b.name + " balance does not close at frame " + std::to_string(f.frame) +
                  " (t = " + format(f.time) + " s, step " + std::to_string(f.step) +
                  "): residual " + format(b.residual) + " " + b.unit;
  if (b.scale > 0.0) {
    m += ", " + format(r / b.scale) + " of the " + format(b.scale) + " " + b.unit +
         " passed through it so far";
  }
  m += "; allowed: run.balance_tolerance = " + format(tolerance) + " of that";
  return m;
}

std::vector<std::string> BalanceWatch::check(const std::vector<Balance>& balances,
                                             const BalanceFrame& f,
                                             std::vector<std::string>* violations) {
  std::vector<std::string> out;
  for (const auto& b : balances) {
    const auto msg = balance_violation(b, f, tolerance_);
    if (!msg) continue;
    if (violations) violations->push_back(*msg);
    const double rel = b.scale > 0.0 ? std::abs(b.residual) / b.scale : HUGE_VAL;
    auto it = warned_.begin();
    while (it != warned_.end() && it->first != b.name) ++it;
    if (it == warned_.end()) {
      warned_.emplace_back(b.name, rel);
      out.push_back(*msg);
    } else if (!(rel <= 10.0 * it->second)) {
      it->second = rel;
      out.push_back(*msg);
    }
  }
  return out;
}

}  // namespace wurster::coupler
