#pragma once
// Pressure-loss coefficients of the distributor (docs/models/distributor.md), std only.
//
// Wire-mesh screen, two correlations for K in dp = K 1/2 rho U^2 (U the approach, i.e.
// superficial, velocity; a the open-area fraction; Re = D_s U rho / (a mu) with D_s the
// aperture, the length docs/models/distributor.md discusses):
//  - "blevins": round-wire screens, Blevins (1984), Applied Fluid Dynamics Handbook, table
//    of screen loss: K = beta(Re) (1 - a^2) / a^2, beta tabulated for Re 20 .. 400
//    (1.30 .. 0.52), linear in between and constant outside (valid 0.05 <= a <= 0.8);
//  - "perry": the orifice form of Perry's Chemical Engineers' Handbook (flow through
//    screens) with a discharge coefficient C(Re), K = (1 - a^2) / (C^2 a^2), and the fit
//    C = 0.1 sqrt(Re) that the reference Wurster study's appendix used for the STREA-1
//    screen (docs/models/distributor.md); no bound on C is applied (the fit is used as it
//    was published; at the STREA-1 base's Re ~ 300 it gives C = 1.7).
// As a porous zone of thickness dx: momentum sink S = -(K / dx) 1/2 rho |U| U.
// Thick perforated plate (Blevins 1984, square-edged orifices in a thick plate):
//   K = [0.5 (1 - a) + (1 - a^2)] / a^2 (without the friction term for l > 50 D_h).
// Orifice plate by its discharge coefficient (Kunii & Levenspiel 1991, Fluidization
// Engineering, ch. 3: u_or = C_d (2 dp / rho)^(1/2), u_or = U / a):
//   K = 1 / (C_d^2 a^2).

#include <span>
#include <string>

namespace wurster::cfd {

/// beta(Re) of the round-wire screen table (Blevins 1984).
[[nodiscard]] double screen_beta(double re);
/// Discharge coefficient of the screen in Perry's form as the reference study fitted it:
/// C = 0.1 sqrt(Re) (Re >= 0).
[[nodiscard]] double screen_perry_discharge(double re);
/// Reynolds number of the screen, D_s U rho / (a mu).
[[nodiscard]] double screen_reynolds(double u, double a, double d_s, double rho, double mu);

enum class ScreenModel { kBlevins, kPerry };
/// A screen correlation by name (cfd.fv.screen.model), with its one-line doc.
struct ScreenModelInfo {
  const char* name;
  ScreenModel model;
  const char* doc;
};
/// Every screen correlation (the schema's choices of cfd.fv.screen.model; tested complete).
[[nodiscard]] std::span<const ScreenModelInfo> screen_models();
/// The correlation of that name; throws std::invalid_argument naming the choices.
[[nodiscard]] ScreenModel screen_model(const std::string& name);

/// K of a wire-mesh screen at approach velocity u (m/s): open-area fraction a, aperture d_s
/// (m), gas density rho and viscosity mu. Throws std::invalid_argument for a outside (0, 1).
/// "perry" at u = 0 is infinite (C = 0): callers multiply by U^2 (screen_pressure_loss).
[[nodiscard]] double screen_loss_coefficient(ScreenModel m, double u, double a, double d_s,
                                             double rho, double mu);
/// The Blevins correlation (screen_loss_coefficient(ScreenModel::kBlevins, ...)).
[[nodiscard]] double screen_loss_coefficient(double u, double a, double d_s, double rho, double mu);
/// dp = K 1/2 rho U |U| of the screen (Pa, sign of u; finite at u = 0 for both models).
[[nodiscard]] double screen_pressure_loss(ScreenModel m, double u, double a, double d_s, double rho,
                                          double mu);
/// dp / U of the screen (Pa s/m, >= 0), with its limit at U = 0 (0 for blevins, the viscous
/// 50 a mu (1 - a^2) / (a^2 D_s) for perry): the implicit coefficient of a porous zone.
[[nodiscard]] double screen_resistance(ScreenModel m, double u, double a, double d_s, double rho,
                                       double mu);
/// K of a perforated plate of open-area fraction a (per approach velocity).
[[nodiscard]] double perforated_plate_loss_coefficient(double a);
/// K = 1 / (C_d^2 a^2) of an orifice plate (Kunii & Levenspiel 1991, ch. 3).
[[nodiscard]] double orifice_plate_loss_coefficient(double a, double c_d);

}  // namespace wurster::cfd
