#pragma once
// Per-step exchange kernels: gas fields -> per-particle forces, and particles -> per-cell
// coupling fields. Model A of docs/models/drag.md, conventions: F_i = K_p (u - v_i) - V_p grad p.
//
// Particle-to-grid mapping is chosen by name (coupling.mapping) from the registered methods
// (mapping_registry.hpp; each method's doc is in its entry, libs/exchange/src/mappings/).
// Weights of a particle always sum to exactly 1 (up to round-off), so solid volume and drag
// momentum are conserved by construction, near the grid boundary too. The gas fraction a
// particle sees is the same weighted average of its cells, and its drag terms go back to
// the cells with the same weights, so the two directions are consistent.

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "wurster/coupler/coupling_grid.hpp"
#include "wurster/coupler/mapping_registry.hpp"
#include "wurster/drag/drag_law.hpp"

namespace wurster::coupler {

/// Particle arrays as received from dem-node (views into the message).
struct ParticleView {
  std::span<const std::uint64_t> id;  ///< [n]
  std::span<const double> position;   ///< [3n] m
  std::span<const double> velocity;   ///< [3n] m/s
  std::span<const double> diameter;   ///< [n] m
  [[nodiscard]] std::size_t size() const { return id.size(); }
};

/// Gas fields on the coupling grid (views into the message).
struct GasView {
  std::span<const double> velocity;           ///< [3 ncell] m/s
  std::span<const double> pressure_gradient;  ///< [3 ncell] Pa/m
  std::span<const double> temperature;        ///< [ncell] K (may be empty)
  double density = 0;                         ///< kg/m3
  double viscosity = 0;                       ///< Pa s
};

/// Which particle-to-grid mapping, and its parameters.
struct MappingOptions {
  /// The method (a registry entry; never null): pcm unless mapping_options() chose another.
  const MappingMethod* method = builtin_mappings().find("pcm");
  MappingParams params;  ///< every parameter the method declares (mapping_options fills them)
  /// Gas velocity and pressure gradient at a particle: false = trilinear between cell
  /// centres; true = the particle's mapping weights (the transpose of the particle-to-grid
  /// map, which makes the exchange exactly momentum-conserving).
  bool interpolate_with_weights = false;
};

/// The options of the built-in method `name` with `params` (missing ones take their
/// defaults). An unknown name, an unknown parameter, a value out of its range or a
/// non-integer value of an integer parameter: std::invalid_argument naming it and what is
/// allowed.
[[nodiscard]] MappingOptions mapping_options(const std::string& name,
                                             const MappingParams& params = {});

/// Cell weights of every particle, in compressed rows: particle i owns entries
/// [offset[i], offset[i+1]) of cell/weight.
struct ParticleWeights {
  std::vector<std::size_t> offset;  ///< [n + 1]
  std::vector<std::size_t> cell;    ///< flat cell index
  std::vector<double> weight;       ///< share of the particle, sums to 1 per particle
};

/// Computes the weights. Throws std::runtime_error naming a particle whose centre is
/// outside the grid.
[[nodiscard]] ParticleWeights map_particles(const CouplingGrid& grid, const ParticleView& p,
                                            const MappingOptions& options);
/// The same weights written into `out`, whose storage is reused (the coupler maps ~50k
/// particles every step: no allocation and no zero-filling of fresh arrays for pcm).
void map_particles(const CouplingGrid& grid, const ParticleView& p, const MappingOptions& options,
                   ParticleWeights& out);

/// Moves every share of a particle that lies in a solid cell (`open[c] == 0`: vessel wall,
/// tube, below the distributor, as the gas solver reports it) to the open cell nearest to
/// the particle centre within two cells of the solid one (ties: the lower index), skipping
/// cells that `wall_between` (may be empty) separates from the centre while another is
/// left; merged into the particle's entry for that cell when it has one. Without this a
/// share in a solid cell is solid volume, drag, heat and vapour that the gas never books
/// (the quickstart's pellets on the distributor's edge cooled as if in 0 K gas). Weights
/// still sum to 1; rows without a solid cell are untouched (bitwise). `open` empty: no-op.
/// Throws std::runtime_error naming the particle when no open cell is that near.
void redirect_solid_shares(
    const CouplingGrid& grid, std::span<const std::uint8_t> open, const ParticleView& p,
    ParticleWeights& w,
    const std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>& wall_between = {});

/// A coupling grid coarser than the fluid grid (the reference study's "particle mesh"):
/// the fluid grid's cells grouped `factor` per direction. A particle is mapped to the coarse
/// cells with the configured mapping; each coarse share is then spread over the open fluid
/// cells of that coarse cell, so every kernel below runs on the fluid grid with weights that
/// still sum to 1 per particle (solid volume and drag momentum conserved to round-off).
/// Spreading inside a coarse cell (`weighting`):
///   uniform      - in proportion to the fluid-cell volume: every open fluid cell of a coarse
///                  cell gets the coarse cell's solid fraction and drag per volume;
///   length_scale - in proportion to volume times the hat kernel of the coupling length
///                  scale L (the coarse cell width) centred on the particle,
///                  prod_d max(0, 1 - |x_f,d - x_p,d| / L_d), so the share stays near the
///                  particle while being smoothed over the coupling length.
/// Fluid cells that are solid (`open` = 0) get nothing, and a fluid cell separated from the
/// particle centre by a wall (`wall_between`, e.g. the Wurster tube, tested only in coarse
/// cells that a wall cuts) gets nothing either. A share that would find no cell that way
/// goes to the open cells of its coarse cell regardless of walls, and failing that to the
/// particle's own fluid cell, so nothing is ever lost.
struct Coarsening {
  enum class Weighting { kUniform, kLengthScale };
  std::array<std::uint32_t, 3> factor{1, 1, 1};  ///< fluid cells per coarse cell, per direction
  Weighting weighting = Weighting::kUniform;
  std::vector<std::uint8_t> open;  ///< [fluid cells] 1 = gas, 0 = solid; empty = all gas
  /// True when a wall separates the two points (may be empty: no thin walls).
  std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)> wall_between;
  [[nodiscard]] bool active() const { return factor[0] * factor[1] * factor[2] > 1; }
};

/// The coarse grid of `fine` (same box); std::invalid_argument unless every factor >= 1
/// divides the fluid cell count of its direction (the message names both).
[[nodiscard]] CouplingGrid coarsen(const CouplingGrid& fine,
                                   const std::array<std::uint32_t, 3>& factor);

/// Fluid-grid weights of every particle: the mapping on `coarse`, spread as described at
/// Coarsening. `coarse` must be coarsen(fine, c.factor).
[[nodiscard]] ParticleWeights map_particles_coarse(const CouplingGrid& fine,
                                                   const CouplingGrid& coarse,
                                                   const ParticleView& p,
                                                   const MappingOptions& options,
                                                   const Coarsening& c);

/// A fluid-grid field averaged over the open fluid cells of each coarse cell (a coarse cell
/// with none gets 0), `components` values per cell, for the trilinear interpolation of the
/// gas at the particles on the coarse grid.
void restrict_to_coarse(const CouplingGrid& fine, const CouplingGrid& coarse, const Coarsening& c,
                        std::span<const double> fine_field, int components,
                        std::vector<double>& out);

/// Cell fields built from the particles (what cfd-node needs).
struct CellFields {
  std::vector<double> gas_fraction;   ///< [ncell]
  std::vector<double> drag_implicit;  ///< [ncell] sum K_p / V_cell, kg m^-3 s^-1
  std::vector<double> drag_explicit;  ///< [3 ncell] sum K_p v_p / V_cell, N/m3
  std::size_t clamped_cells = 0;      ///< cells raised to the configured minimum
  double min_gas_fraction = 1.0;      ///< smallest value before any clamp
};

/// Gas fraction per cell from the weights. If min_gas_fraction == 0 a cell whose gas
/// fraction is <= 0 is an error (std::runtime_error naming the cell); with
/// min_gas_fraction > 0 such cells are raised to it and counted in clamped_cells. With
/// `k_p` [n] (the sequential scheme's cells after the DEM step) the same pass over the
/// weights also sets the drag terms that add_cell_terms adds (bitwise the same values);
/// without, they are zero.
void map_gas_fraction(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                      double min_gas_fraction, CellFields& out, std::span<const double> k_p = {});

/// The inputs and outputs of compute_forces, by name (designated initializers; the last five
/// have defaults).
struct ForceExchange {
  const CouplingGrid& grid;           ///< the coupling grid: weights and cell terms are on it
  const ParticleView& particles;      ///< the particles
  const ParticleWeights& weights;     ///< their mapping weights on `grid`
  const GasView& gas;                 ///< the gas on `grid`
  const drag::DragLaw& law;           ///< the drag law
  CellFields& cells;                  ///< gas_fraction read; drag terms added (cell_terms)
  std::span<double> force;            ///< out: gas-to-particle force [3n], N
  std::span<double> k_p;              ///< out: K_p [n], kg/s
  std::span<double> reynolds;         ///< out: slip Reynolds number eps rho d w / mu [n]
  std::span<double> gas_temperature;  ///< out: gas temperature at the particle [n], K
  /// Gas at the particles from their mapping weights instead of trilinear (MappingOptions).
  bool interpolate_with_weights = false;
  std::span<double> drag_force = {};          ///< out if not empty: drag part K_p (u - v) [3n], N
  const CouplingGrid* interp_grid = nullptr;  ///< coarse grid of the trilinear interpolation
  const GasView* interp_gas = nullptr;        ///< the gas restricted to `interp_grid`
  bool cell_terms = true;                     ///< false: forces only, `cells` left alone
};

/// Per-particle gas-to-particle force: writes force [3n], k_p [n], the slip Reynolds number
/// eps rho d w / mu [n] and the gas temperature at the particle [n] (if the gas has one),
/// then adds the drag terms of every particle into `cells` (drag_implicit / drag_explicit)
/// with the same weights. If `drag_force` is not empty it receives the drag part of the force,
/// K_p (u - v) [3n], without the pressure-gradient force. With `interp_grid` and `interp_gas`
/// (a coarse coupling grid and the gas restricted to it) the trilinear interpolation of the
/// gas at the particles runs on them; the weights and cell terms stay on `grid`. With
/// cell_terms false the cells' drag terms are left alone (forces only).
void compute_forces(const ForceExchange& args);

/// The cell terms of particles whose K_p is already known (the sequential scheme maps the
/// particles again after the DEM step, with the K_p they felt during it): adds
/// w K_p / V_cell to drag_implicit and w K_p v / V_cell to drag_explicit. If `drag_force` is
/// not empty it receives K_p (u(x) - v), u interpolated as compute_forces does, for the
/// third-law check against these cell terms.
void add_cell_terms(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                    std::span<const double> k_p, const GasView& gas, CellFields& cells,
                    bool interpolate_with_weights, std::span<double> drag_force,
                    const CouplingGrid* interp_grid = nullptr, const GasView* interp_gas = nullptr);

/// add_cell_terms's `drag_force` alone (the cell terms left as they are).
void drag_at_particles(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                       std::span<const double> k_p, const GasView& gas,
                       bool interpolate_with_weights, std::span<double> drag_force,
                       const CouplingGrid* interp_grid = nullptr,
                       const GasView* interp_gas = nullptr);

/// Newton's third law check of one exchange: the drag the particles receive,
/// sum_i K_p,i (u(x_i) - v_i), and the momentum the gas gives up through the cell terms,
/// sum_c V_c (drag_implicit_c u_c - drag_explicit_c), N each (xyz).
struct MomentumExchange {
  std::array<double, 3> on_particles{};  ///< N
  std::array<double, 3> from_gas{};      ///< N
};
[[nodiscard]] MomentumExchange momentum_exchange(const CouplingGrid& grid, const GasView& gas,
                                                 const CellFields& cells,
                                                 std::span<const double> drag_force);

// --- Heat and vapour (drying, film model): the implicit exchange --------------------------
//
// Each particle i hands out (drying-node, film_drying.hpp) conductances held over the step:
// heat h A_i (W/K) towards its surface temperature T_s,i, vapour G_i (kg/s per unit mass
// fraction) towards Y_s,i, and the vapour's sensible enthalpy e_i (J/kg, relative to the
// gas reference). With the drag's mapping weights w_ic the cell coefficients are
//   heat_implicit_c = sum_i w_ic hA_i / V,      heat_explicit_c = sum_i w_ic hA_i T_s,i / V
//   vapour_implicit_c = sum_i w_ic G_i / V,     vapour_explicit_c = sum_i w_ic G_i Y_s,i / V
//   enthalpy_implicit_c = sum_i w_ic G_i e_i / V, enthalpy_explicit_c = sum_i w_ic G_i Y_s,i e_i /
//   V
// cfd-node solves its cells exactly with them (FvSolver::exchange) and returns the time
// means T-bar_c, Y-bar_c it used; each particle then gave the gas
//   Q_i = sum_c w_ic hA_i (T_s,i - T-bar_c),   M_i = sum_c w_ic G_i (Y_s,i - Y-bar_c)
// (W, kg/s), whose sums over the particles are the cells' V (b - a T-bar) and
// V (b_Y - a_Y Y-bar) exactly (up to round-off): the gas and the particles exchange the
// same heat and vapour. The vapour's sensible enthalpy is M_i e_i on both sides.

/// Per-particle conductances, in the order of the particles of the weights (views).
struct ParticleTransfer {
  std::span<const double> heat_conductance;         ///< [n] W/K
  std::span<const double> surface_temperature;      ///< [n] K
  std::span<const double> mass_conductance;         ///< [n] kg/s
  std::span<const double> surface_vapour_fraction;  ///< [n] kg/kg
  std::span<const double> vapour_enthalpy;          ///< [n] J/kg (may be empty: zero)
};

/// Cell coefficients of the implicit exchange (CfdAdvance.heat_* / vapour_*).
struct HeatCellFields {
  std::vector<double> heat_implicit, heat_explicit;          ///< [ncell] W m-3 K-1, W m-3
  std::vector<double> vapour_implicit, vapour_explicit;      ///< [ncell] kg m-3 s-1
  std::vector<double> enthalpy_implicit, enthalpy_explicit;  ///< [ncell] W m-3
};

/// Maps the conductances to the cells with the weights. Throws std::invalid_argument for
/// arrays of the wrong length or a negative/NaN conductance (naming the particle index).
void map_heat_exchange(const CouplingGrid& grid, const ParticleWeights& w,
                       const ParticleTransfer& t, HeatCellFields& out);

/// What each particle gave the gas over the step, from the cell means cfd-node returned:
/// heat [n] W and vapour [n] kg/s (see above).
void distribute_heat_exchange(const ParticleWeights& w, const ParticleTransfer& t,
                              std::span<const double> exchange_temperature,
                              std::span<const double> exchange_vapour_fraction,
                              std::span<double> heat, std::span<double> vapour);

}  // namespace wurster::coupler
