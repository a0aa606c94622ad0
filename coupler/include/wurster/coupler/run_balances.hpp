#pragma once
// The run's solvent and energy balances (balances.csv, one row per output frame): running
// totals of what the drying-node reports, so that the balances can be checked from
// outside: solvent sprayed onto pellets + initial liquid = liquid now + vapour released;
// with gas scalars, the global balances with cfd-node's GasBalance. Each row is checked
// against run.balance_tolerance (balance_check.hpp).

#include <cstdint>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/coupler/balance_check.hpp"
#include "wurster/messages/protocol.hpp"

namespace wurster::coupler {

/// Running totals of what the drying-node reported, integrated over the coupling steps.
struct DryingTotals {
  double sprayed = 0, overspray = 0, deposited = 0, vapour = 0, heat_to_gas = 0;
  double vapour_enthalpy = 0, spray_enthalpy = 0;
  double initial_liquid = -1;  ///< < 0 until computed from the first particles
};

/// What the balances need: the run's tolerance, and what drying-node reported of its model.
struct BalanceOptions {
  bool enabled = false;          ///< drying.enabled
  bool pellet_enthalpy = false;  ///< DryingReport.pellet_enthalpy: check the pellets' energy
  double initial_liquid = 0;     ///< DryingReport.initial_liquid, kg/kg
  double solids_fraction = 0;    ///< DryingReport.spray_solids_fraction
  double tolerance = 0;          ///< run.balance_tolerance
  bool strict = false;           ///< run.strict_balances
  /// `drying`: the drying-node's DryingReport (empty when drying is off).
  static BalanceOptions from(const config::Config& cfg, const v1::DryingReport& drying);
};

class RunBalances {
 public:
  /// `gas_balance`: cfd-node reports a GasBalance (the global columns are written).
  RunBalances(BalanceOptions options, bool gas_balance, std::string path);

  /// The liquid on `particles` (the run's first, with their diameters and densities) at the
  /// start, counted from the first drying step on (DryingTotals::initial_liquid).
  void set_start(const v1::ParticleState& particles);
  /// Adds a drying step of `dt` to the totals.
  void account(double dt, const v1::DryingState& drying);

  /// Writes one row and checks it; returns the messages to warn with, and sets `failure`
  /// (strict mode) when a balance does not close. Nothing without drying.
  std::vector<std::string> write(double time, std::uint64_t step, std::uint64_t frame,
                                 const v1::DryingState& drying, const v1::GasFields& gas,
                                 std::string& failure);

  /// The stream (null before the first row), for the failure check after a write.
  [[nodiscard]] const std::ofstream* stream() const { return csv_.get(); }
  /// Restart: the file cut back to `bytes` (0: removed) and reopened for appending.
  void resume(std::uint64_t bytes, std::uint64_t step);
  [[nodiscard]] DryingTotals& totals() { return totals_; }
  [[nodiscard]] const DryingTotals& totals() const { return totals_; }

 private:
  void open();
  BalanceOptions options_;
  bool gas_balance_;
  std::string path_;
  DryingTotals totals_;
  double start_liquid_ = 0;  // kg, set_start's
  std::unique_ptr<std::ofstream> csv_;
  std::optional<BalanceWatch> watch_;
};

/// A CSV output cut back to its length at a checkpoint (rows after it belong to steps that
/// will be computed again) and reopened for appending with `precision`; 0 bytes: the file
/// was created after the checkpoint and is removed (written afresh). A file shorter than
/// `bytes` is a RunFailure at `step`.
std::unique_ptr<std::ofstream> cut_csv(const std::string& path, std::uint64_t bytes,
                                       std::uint64_t step, int precision);

/// Size of a file, 0 if it does not exist.
[[nodiscard]] std::uint64_t file_bytes(const std::string& path);

}  // namespace wurster::coupler
