#pragma once
// Per-step exchange kernels: gas fields -> per-particle forces, and particles -> per-cell
// coupling fields. Model A of physics.md 1.0: F_i = K_p (u - v_i) - V_p grad p.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "wurster/coupler/coupling_grid.hpp"
#include "wurster/drag/drag_law.hpp"

namespace wurster::coupler {

/// Particle arrays as received from dem-node (views into the message).
struct ParticleView {
  std::span<const std::uint64_t> id;  ///< [n]
  std::span<const double> position;   ///< [3n] m
  std::span<const double> velocity;   ///< [3n] m/s
  std::span<const double> diameter;   ///< [n] m
  std::size_t size() const { return id.size(); }
};

/// Gas fields on the coupling grid (views into the message).
struct GasView {
  std::span<const double> velocity;           ///< [3 ncell] m/s
  std::span<const double> pressure_gradient;  ///< [3 ncell] Pa/m
  std::span<const double> temperature;        ///< [ncell] K
  double density = 0;                         ///< kg/m3
  double viscosity = 0;                       ///< Pa s
};

/// Cell fields built from the particles (what cfd-node needs).
struct CellFields {
  std::vector<double> gas_fraction;   ///< [ncell]
  std::vector<double> drag_implicit;  ///< [ncell] sum K_p / V_cell, kg m^-3 s^-1
  std::vector<double> drag_explicit;  ///< [3 ncell] sum K_p v_p / V_cell, N/m3
  std::size_t clamped_cells = 0;      ///< cells raised to the configured minimum
  double min_gas_fraction = 1.0;      ///< smallest value before any clamp
};

/// Solid volume fraction per cell by particle-centre mapping (PCM): each particle's whole
/// volume goes to the cell holding its centre. Throws std::runtime_error naming a particle
/// outside the grid, or (if min_gas_fraction == 0) a cell whose gas fraction is <= 0.
/// With min_gas_fraction > 0 such cells are raised to it and counted in clamped_cells.
void map_gas_fraction(const CouplingGrid& grid, const ParticleView& p, double min_gas_fraction,
                      CellFields& out);

/// Per-particle gas-to-particle force and its drag coefficient. Uses the gas fraction of
/// the particle's cell (PCM, consistent with map_gas_fraction). Writes force [3n] and
/// k_p [n]; then accumulates drag_implicit / drag_explicit into `cells` by PCM.
void compute_forces(const CouplingGrid& grid, const ParticleView& p, const GasView& gas,
                    const drag::DragLaw& law, CellFields& cells, std::span<double> force,
                    std::span<double> k_p, std::span<double> reynolds,
                    std::span<double> gas_temperature);

}  // namespace wurster::coupler
