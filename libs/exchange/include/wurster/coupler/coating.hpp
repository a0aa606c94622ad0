#pragma once
// Coating statistics per size class (issue 6 item 7), for the run directory's coating.csv.
//
// The dry coating thickness of a pellet of core diameter d with polymer mass m_c is the
// shell of polymer volume V = m_c / rho_polymer around the core,
//   l = ((d^3 + 6 V / pi)^(1/3) - d) / 2,
// (the film_thickness the drying-node reports also counts the solvent still on the pellet).
// Per class: count, mean coating mass, mean, standard deviation (population, 1/n) and
// coefficient of variation (std/mean) of l; the growth rate of the mean thickness between
// two frames, and its ratio to the growth rate of the first (smallest) class: the
// quantity to compare with the growth model of docs/cases.md, The growth model,
// (dl/dt)_large / (dl/dt)_small.
#include <cstdint>
#include <span>
#include <vector>

namespace wurster::coupler {

/// Dry coating thickness of one pellet, m (formula above; 0 for m_c <= 0).
[[nodiscard]] double coating_thickness(double diameter, double coating_mass,
                                       double polymer_density);

/// Size classes: pellets with diameter < edges[0] are class 0, [edges[0], edges[1]) class 1,
/// and so on; empty edges: one class per distinct diameter (diameters within 1e-9 relative
/// count as equal).
struct CoatingClass {
  double diameter_min = 0.0, diameter_max = 0.0;  ///< m, of the pellets in the class
  std::size_t count = 0;
  double coating_mass_mean = 0.0;  ///< kg
  double thickness_mean = 0.0;     ///< m
  double thickness_std = 0.0;      ///< m
  double thickness_cv = 0.0;       ///< std / mean (0 when the mean is 0)
};

/// Statistics of the pellets (diameter, coating mass) by class; classes without pellets are
/// left out. Throws std::invalid_argument for arrays of different lengths.
[[nodiscard]] std::vector<CoatingClass> coating_classes(std::span<const double> diameter,
                                                        std::span<const double> coating_mass,
                                                        double polymer_density,
                                                        std::span<const double> edges);

}  // namespace wurster::coupler
