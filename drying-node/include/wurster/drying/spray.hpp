#pragma once
// Spray deposition in the spray zone (issue 6; docs/cases.md, Geometry and The growth model).
//
// Model. The nozzle at the cone apex emits droplets uniformly per unit solid angle into a
// solid cone of half-angle theta (a solid-cone spray), so the droplet mass flux at distance
// r is q = mdot / (Omega_c r^2), Omega_c = 2 pi (1 - cos theta): it falls with the square of
// the distance (docs/cases.md, The growth model). Droplets fly straight (no drag, no gravity over
// the 45 mm of the zone) and stick to the first pellet they meet. Receivers are the pellets whose
// centre is inside the cone (geometry::SprayCone::contains, the one spray zone of the drying
// node and the analysis: docs/models/spray-cone.md); pellets outside it neither receive nor
// shield. What meets no
// receiver is overspray (it goes on to the fountain or the tube wall, which this model does not
// follow), so sprayed = deposited + overspray exactly.
//
//  - Shielding::kNone: pellet i gets mdot omega_i / Omega_c, with omega_i = 2 pi (1 -
//    sqrt(1 - (R_i/r_i)^2)) the solid angle it subtends (= flux x projected area
//    pi R^2 / r^2 to O((R/r)^2)). If the shares add up to more than mdot (pellets that would
//    shadow each other), they are scaled down to mdot so that nothing is created.
//  - Shielding::kRayCast: angular-bin ray casting. The cone's directions are binned on the
//    tangent plane at unit distance along the axis (gnomonic projection, a square grid of
//    `resolution` cells across the cone's diameter); the bin at plane point (X, Y) carries
//    the solid angle dA/(1 + X^2 + Y^2)^(3/2), normalised so that the bins inside the cone
//    carry exactly mdot. One ray per bin, through its centre; the receiver it meets first
//    (smallest distance to the sphere's surface along the ray: a depth buffer) takes the
//    bin's mass. A pellet directly behind another thus gets only what passes beside the
//    front one. Discretisation error per pellet ~ (cell / pellet image) ~ a few % at the
//    default resolution; totals are exact.

#include <cstddef>
#include <span>
#include <vector>

#include "wurster/geometry/spray_cone.hpp"

namespace wurster::drying {

enum class Shielding { kNone, kRayCast };

/// Result of one distribution.
struct SprayDeposit {
  std::vector<double> rate;   ///< kg/s of solution reaching each particle
  double deposited = 0.0;     ///< kg/s, sum of rate
  double overspray = 0.0;     ///< kg/s reaching no particle
  std::size_t receivers = 0;  ///< particles with their centre in the cone
};

/// Distributes a spray rate over particles; keeps the bin geometry between calls.
class SprayModel {
 public:
  /// resolution: bins across the cone's diameter on the tangent plane (ray casting only).
  SprayModel(geometry::SprayCone cone, Shielding shielding, int resolution = 400);

  /// positions: 3 per particle (x, y, z), m; diameters: m. spray_rate kg/s of solution.
  [[nodiscard]] SprayDeposit distribute(double spray_rate, std::span<const double> positions,
                                        std::span<const double> diameters) const;

  [[nodiscard]] const geometry::SprayCone& cone() const { return cone_; }
  [[nodiscard]] Shielding shielding() const { return shielding_; }
  [[nodiscard]] int resolution() const { return n_; }

 private:
  geometry::SprayCone cone_;
  Shielding shielding_;
  int n_;
  double tan_theta_ = 0.0;
  double cell_ = 0.0;
  std::vector<double> weight_;  // [n*n] normalised mass fraction of each bin (0 outside)
};

}  // namespace wurster::drying
