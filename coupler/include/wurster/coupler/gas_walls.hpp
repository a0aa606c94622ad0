#pragma once
// What the coupler needs to know of the gas solver beyond its Ready message: whether it
// transports heat and vapour (the implicit exchange and the global balances), and the
// walls inside the gas box for the coarse mapping (coupling.coarsening).

#include "wurster/config/schema.hpp"
#include "wurster/coupler/exchange_step.hpp"
#include "wurster/messages/protocol.hpp"

namespace wurster::coupler {

struct GasCapabilities {
  bool scalars = false;  ///< heat and vapour transported (cfd-node reports a GasBalance)
};

[[nodiscard]] GasCapabilities gas_capabilities(const config::Config& cfg);

/// The walls of the gas box on `grid` (the open fluid cells and the wall test between two
/// points), for the coarse mapping; empty when the gas box has none.
[[nodiscard]] GasGridReport gas_walls(const config::Config& cfg, const v1::GridDescriptor& grid);

}  // namespace wurster::coupler
