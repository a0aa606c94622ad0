#pragma once
// The run-time balance checks (issue 15 item 2): every output frame of a run with drying,
// the coupler compares each balance's residual (what came in minus what is there now) with
// what has passed through it so far. std only.
//
// Why a relative tolerance on the throughput: the gas-pellet exchange is conservative by
// construction (the particles' amounts sum to the cells' amounts, docs/models/balances.md),
// so a residual is round-off of the running sums unless a term is lost. Summing N terms of
// one sign in double precision loses at most about N x 1.1e-16 of the total; a run of 1e6
// coupling steps with ~1e5 pellets summed per step stays below ~1e-10 of its throughput
// in the usual case (errors of random sign grow like sqrt(N)). The default 1e-6 leaves
// four orders of margin for that and for the cancellation in contents (the gas heat content
// is a sum over cells of values relative to a reference), and is four orders below the
// quickstart's pellet-energy bug (a residual of 0.1-0.3 of the throughput).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace wurster::coupler {

/// One balance at one frame.
struct Balance {
  std::string name;     ///< e.g. "energy (pellets + gas)"
  std::string unit;     ///< "kg" or "J"
  double residual = 0;  ///< in - now
  double scale = 0;     ///< throughput so far: the sum of the magnitudes of its terms
};

/// Where a run stands, for the message.
struct BalanceFrame {
  std::uint64_t frame = 0;
  std::uint64_t step = 0;
  double time = 0;  ///< s
};

/// The message for a balance whose |residual| exceeds tolerance x scale (names the balance,
/// the frame, the residual, its share of the throughput and the tolerance), or nullopt when
/// it holds. A NaN residual or scale never holds.
[[nodiscard]] std::optional<std::string> balance_violation(const Balance& b, const BalanceFrame& f,
                                                           double tolerance);

/// Tracks warnings so that a run's log gets one line per balance when it first fails and
/// again only when its relative residual has grown tenfold since the last warning.
class BalanceWatch {
 public:
  explicit BalanceWatch(double tolerance) : tolerance_(tolerance) {}
  /// The messages to log for this frame (empty when every balance holds or was already
  /// reported at this size). `violations` receives every failing balance's message.
  std::vector<std::string> check(const std::vector<Balance>& balances, const BalanceFrame& f,
                                 std::vector<std::string>* violations = nullptr);
  [[nodiscard]] double tolerance() const { return tolerance_; }

 private:
  double tolerance_;
  std::vector<std::pair<std::string, double>> warned_;  // balance -> relative residual warned
};

}  // namespace wurster::coupler
