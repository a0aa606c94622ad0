#pragma once
// Pressure-loss coefficients of the distributor (physics.md section 6), std only.
//
// Wire-mesh screen (Blevins 1984, round-wire screens, as tabulated in physics.md 6):
//   dp = K 1/2 rho U^2,  K = beta(Re) (1 - a^2) / a^2,  U the approach (superficial) velocity,
//   a the open-area fraction, Re = D_s U rho / (a mu) with D_s the aperture (Perry's form of
//   the Reynolds number; physics.md 6 marks the choice of length as unconfirmed), beta
//   interpolated linearly in the table and held constant outside it (valid 0.05 <= a <= 0.8).
// As a porous zone of thickness dx: momentum sink S = -(K / dx) 1/2 rho |U| U.
// Thick perforated plate (Blevins, square-edged orifices):
//   K = [0.5 (1 - a) + (1 - a^2)] / a^2 (without the friction term for l > 50 D_h).

namespace wurster::cfd {

/// beta(Re) of the round-wire screen table (physics.md 6).
[[nodiscard]] double screen_beta(double re);
/// K of a round-wire screen at approach velocity u (m/s): open-area fraction a, aperture
/// d_s (m), gas density rho and viscosity mu. Throws std::invalid_argument for a outside
/// (0, 1).
[[nodiscard]] double screen_loss_coefficient(double u, double a, double d_s, double rho, double mu);
/// K of a perforated plate of open-area fraction a (per approach velocity).
[[nodiscard]] double perforated_plate_loss_coefficient(double a);

}  // namespace wurster::cfd
