#pragma once
// The exchange step: particles and gas in; the particles' forces (and each one's drag
// coefficient, Reynolds number and gas temperature) and the cells' gas fraction and drag
// terms out. Owns the coupling grid (and the coarse one of coupling.coarsening), the drag
// law, and one cache across calls, named: the mapping of the particles after the DEM step,
// which the next step starts from (MappingCache).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/coupler/exchange.hpp"
#include "wurster/coupler/gas_walls.hpp"
#include "wurster/messages/protocol.hpp"

namespace wurster::coupler {

/// Per-particle results of the drag evaluation (every entry written).
struct ParticleTerms {
  std::vector<double> kp, reynolds, gas_temperature;  ///< [n]
  void resize(std::size_t n) {
    kp.resize(n);
    reynolds.resize(n);
    gas_temperature.resize(n);
  }
};

/// One mapping of the particles and what was computed on it.
struct Mapped {
  ParticleWeights weights;
  CellFields cells;
  /// Newton's third-law sums of this mapping, when computed (exchange.csv).
  std::optional<MomentumExchange> third_law;
  double mapping_s = 0, drag_s = 0;  ///< wall time of the mapping and the drag, s
};

/// The sequential scheme maps the particles after the DEM step; the next step starts from
/// exactly those particles, so its exchange reuses that mapping (weights, gas fraction)
/// instead of computing it again. Valid for the one step number it was kept for.
class MappingCache {
 public:
  /// Keeps `weights` and the gas fraction of `cells` for step `for_step`.
  void keep(std::uint64_t for_step, ParticleWeights weights, const CellFields& cells);
  /// The mapping kept for `step`, if it fits `particles` particles and `grid_cells` cells;
  /// the cache is empty afterwards either way.
  std::optional<Mapped> take(std::uint64_t step, std::size_t particles, std::size_t grid_cells);
  void clear() { for_step_ = -1; }

 private:
  std::int64_t for_step_ = -1;
  ParticleWeights weights_;
  CellFields cells_;  // gas fraction, clamp counts; drag terms are rebuilt
};

/// The coupling options of the config that the exchange uses.
struct ExchangeOptions {
  MappingOptions mapping;
  Coarsening coarsening;          ///< factor and weighting (open cells: from cfd-node)
  double min_gas_fraction = 0.0;  ///< coupling.min_gas_fraction
  /// Reads coupling.mapping, .divided, .gaussian, .interpolation, .coarsening,
  /// .coarse_weighting and .min_gas_fraction.
  static ExchangeOptions from_config(const config::Config& cfg);
};

/// What the gas solver reports of its grid beyond its shape (its Ready message).
struct GasGridReport {
  std::vector<std::uint8_t> open_cells;   ///< [cells] 1 = gas; empty = no solid cells
  std::vector<std::uint32_t> wall_faces;  ///< faces a wall blocks (GasFields.wall_face)
};

class ExchangeStep {
 public:
  /// `grid`: the gas grid of cfd-node's Ready; `law`: the drag law (coupling.drag).
  ExchangeStep(const v1::GridDescriptor& grid, ExchangeOptions options, GasGridReport report,
               std::unique_ptr<drag::DragLaw> law);

  [[nodiscard]] const CouplingGrid& grid() const { return *grid_; }
  [[nodiscard]] const CouplingGrid* coarse() const { return coarse_.get(); }
  [[nodiscard]] const std::vector<std::uint8_t>& open_cells() const { return open_cells_; }
  [[nodiscard]] double min_gas_fraction() const { return options_.min_gas_fraction; }

  /// Particles -> weights -> gas fraction and drag terms per cell, forces per particle
  /// into `force` [3n] and `terms`. Without cell_terms (the sequential scheme's start of a
  /// step, whose cells are mapped again after the DEM step before cfd-node sees them) only
  /// the forces are computed: no drag terms in the cells, no third-law sums. Starts from
  /// the cached mapping when one was kept for `step`.
  Mapped forces(const ParticleView& pv, const GasView& gv, std::uint64_t step,
                std::span<double> force, ParticleTerms& terms, bool cell_terms);

  /// Sequential scheme, after the DEM step: the particles mapped again where they are now,
  /// with the K_p each felt during the step (its coefficient at the start of the step: the
  /// gas then takes back exactly the coefficient the particles saw) and its new velocity.
  /// Saves the second drag-law evaluation and interpolation of every step. `reuse`: the
  /// step's first mapping, whose storage is reused. third_law_due: an output frame follows
  /// this step, and its exchange.csv row needs the third-law sums of this mapping.
  Mapped cell_terms_after(const ParticleView& pv, const GasView& gv, std::uint64_t step,
                          std::span<const double> kp, Mapped reuse, bool third_law_due);

  /// coupling.drag_time_interpolation: the gas-to-particle force at the end of the coming
  /// step, from the gas extrapolated linearly in time from the gas of the last coupling
  /// step (`prev_velocity`, `prev_gradient`) and `gv`, u(t + dt) = 2 u(t) - u(t - dt) (the
  /// same for grad p), with the particles where they are now. Empty when there is no
  /// previous gas (the first step): then the force is held.
  [[nodiscard]] std::vector<double> force_at_end(const ParticleView& pv, const GasView& gv,
                                                 std::span<const double> prev_velocity,
                                                 std::span<const double> prev_gradient,
                                                 const Mapped& now) const;

  /// Gas fraction of the particles (output before the first step).
  [[nodiscard]] std::vector<double> gas_fraction(const ParticleView& pv) const;

  /// The mapping cache (the sequential scheme keeps the mapping after the DEM step).
  MappingCache& cache() { return cache_; }

  /// Clamped-cell warnings: the largest count reported so far (kept in checkpoints).
  [[nodiscard]] std::size_t warned_clamp() const { return warned_clamp_; }
  void set_warned_clamp(std::size_t n) { warned_clamp_ = n; }

 private:
  // Fluid-grid weights of the particles into w (its storage reused where the mapping can).
  void weights_into(const ParticleView& pv, ParticleWeights& w) const;
  // The gas averaged over each coarse cell (when the interpolation runs on it), or null.
  struct CoarseGas {
    std::vector<double> velocity, gradient, temperature;
    GasView view;
  };
  [[nodiscard]] std::optional<CoarseGas> on_coarse(const GasView& gv, bool gradient,
                                                   bool temperature) const;
  void warn_clamp(const CellFields& cells, std::uint64_t step);

  std::unique_ptr<CouplingGrid> grid_;
  std::unique_ptr<CouplingGrid> coarse_;   // null when the coupling grid is the fluid grid
  std::shared_ptr<const GasWalls> walls_;  // the coarse mapping's walls (null: none)
  ExchangeOptions options_;
  std::vector<std::uint8_t> open_cells_;
  std::unique_ptr<drag::DragLaw> law_;
  MappingCache cache_;
  std::size_t warned_clamp_ = 0;
};

/// A ParticleState with properties_unchanged gets id, diameter and density from the
/// previous state of the dem-node (`previous`, always the last one it sent). They are
/// moved (swapped), not copied, out of `previous` (a 48k bed: 1.15 MB a step saved); until
/// `previous` is reassigned nothing may read its id, diameter or density. Returns whether
/// the properties were carried over (the particles are the same ones).
bool complete_state(v1::ParticleState& s, v1::ParticleState& previous, std::uint64_t step);

/// Views of a ParticleState's and a GasFields' arrays.
[[nodiscard]] ParticleView view_of(const v1::ParticleState& p);
[[nodiscard]] GasView view_of(const v1::GasFields& g);

}  // namespace wurster::coupler
