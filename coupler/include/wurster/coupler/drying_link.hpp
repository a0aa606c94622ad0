#pragma once
// The drying link: the drying-node's request, built once per coupling step from the
// particles and the gas at the start of the step, and the implicit heat/vapour exchange
// (drying film model with gas scalars; exchange.hpp) between the drying-node's particles
// and cfd-node's cells.

#include <cstdint>
#include <map>
#include <span>
#include <utility>
#include <vector>

#include "wurster/coupler/exchange_step.hpp"
#include "wurster/messages/protocol.hpp"

namespace wurster::coupler {

/// The air the gas solver lets in (its Ready message), K and kg vapour / kg gas.
struct InletAir {
  double temperature = 0, vapour_fraction = 0;
};

/// The DryingAdvance of one coupling step: the particles at the start of the step, the gas
/// temperature and Reynolds number each saw (the drag evaluation's), the vapour fraction
/// interpolated like the temperature, and the gas fraction as the drag law saw it (the
/// weighted cell average of the mapping), and the gas solver's inlet air.
[[nodiscard]] v1::DryingAdvance drying_request(double dt, const v1::ParticleState& particles,
                                               const ParticleTerms& terms, const v1::GasFields& gas,
                                               const CouplingGrid& grid, const Mapped& mapping,
                                               const InletAir& inlet);

/// Implicit heat/vapour exchange: the particles and weights of the mapping sent to
/// cfd-node, their conductances from the last DryingState, and what each particle gave the
/// gas after cfd-node solved the exchange.
class HeatExchange {
 public:
  /// Conductances of the particles of this mapping (by id from `drying`; zero for a
  /// particle the drying-node has not reported yet) -> the cell coefficients for cfd-node.
  [[nodiscard]] HeatCellFields map(const CouplingGrid& grid, const ParticleView& pv,
                                   const ParticleWeights& w, const v1::DryingState& drying,
                                   std::uint64_t step);
  /// After cfd-node solved the exchange: what each particle of the last map() gave the gas
  /// (W, kg/s), keyed by id.
  [[nodiscard]] std::map<std::uint64_t, std::pair<double, double>> distribute(
      const v1::GasFields& g, std::uint64_t step) const;

 private:
  std::vector<std::uint64_t> ids_;
  ParticleWeights weights_;
  std::vector<double> ha_, ts_, g_, ys_, e_;
};

/// Puts what each particle gave the gas into the drying request (exchange_imposed).
void impose_exchange(v1::DryingAdvance& a,
                     const std::map<std::uint64_t, std::pair<double, double>>& imposed);

/// Copies the cell terms into a CfdAdvance: the drag terms, and the heat terms when given.
/// `one_way` (coupling.feedback = one_way): the gas sees no particles (eps = 1, no drag).
void fill_cfd_advance(v1::CfdAdvance& ca, const CellFields& cells, const HeatCellFields* heat,
                      bool one_way);

}  // namespace wurster::coupler
