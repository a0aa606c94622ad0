#pragma once
// Per-particle thermal state, first slice of the drying-node: each pellet is a lumped heat
// capacity exchanging heat with the gas it sees by convection,
//     m c_p dT_p/dt = h A_p (T_g - T_p),  h = Nu k / d,
// with the Ranz-Marshall (1952) correlation Nu = 2 + 0.6 Re^(1/2) Pr^(1/3) (docs/models/drying.md,
// Ranz-Marshall). Over one coupling step T_g and h are held fixed and the ODE is integrated exactly
// (an exponential), which is unconditionally stable however small the pellet. The heat given to the
// gas is exactly the enthalpy the pellets lose, so the exchange conserves energy. Liquid, spray and
// coating come with the full drying model; their state is carried (zero).

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "wurster/drying/transfer.hpp"

namespace wurster::drying {

/// Gas properties the model needs.
struct GasProperties {
  double conductivity = 0.0257;  ///< W/(m K)
  double heat_capacity = 1007;   ///< J/(kg K)
  double viscosity = 1.813e-5;   ///< Pa s
};

/// Per-particle state keyed by id.
class LumpedHeat {
 public:
  /// heat_capacity of the pellets J/(kg K), initial temperature K.
  LumpedHeat(GasProperties gas, double heat_capacity, double initial_temperature);

  /// One step for the listed particles (ids seen for the first time start at the initial
  /// temperature). Writes per-particle heat to the gas (W) into heat_to_gas.
  void advance(double dt, std::span<const std::uint64_t> ids, std::span<const double> diameter,
               std::span<const double> density, std::span<const double> gas_temperature,
               std::span<const double> reynolds, std::span<double> heat_to_gas);

  /// Temperature of a particle, K (initial temperature if never seen).
  [[nodiscard]] double temperature(std::uint64_t id) const;

 private:
  friend struct DryingStateAccess;  // checkpoint save/restore
                                    // (drying-node/src/drying_checkpoint.cpp)
  GasProperties gas_;
  double cp_;
  double t0_;
  std::unordered_map<std::uint64_t, double> temperature_;
};

}  // namespace wurster::drying
