#pragma once
// Property sets of the drying model: solvents (water, ethanol) and dry air. Every function
// is a closed-form correlation from docs/models/drying.md (which names its sources); units
// are SI (K, Pa, J/kg, m2/s) unless a name says otherwise. Ranges are those of the sources;
// outside them the correlations are extrapolated, not refused.

#include <string>
#include <string_view>

namespace wurster::drying {

inline constexpr double kGasConstant = 8.314462618;  ///< J/(mol K), CODATA 2018 (exact)
inline constexpr double kAtmosphere = 101325.0;      ///< Pa
inline constexpr double kZeroCelsius = 273.15;       ///< K
inline constexpr double kAirMolarMass =
    28.9647e-3;  ///< kg/mol (docs/models/drying.md, air properties)

/// log10 Antoine coefficients in the Pa/K form: log10(p / Pa) = a - b / (T / K + c).
struct Antoine {
  double a;
  double b;
  double c;
};

/// Antoine vapour pressure, Pa (docs/models/drying.md, Antoine).
[[nodiscard]] double antoine_pressure(const Antoine& k, double temperature);
/// d p / d T of the same form, Pa/K: p ln(10) b / (T + c)^2.
[[nodiscard]] double antoine_slope(const Antoine& k, double temperature);

// --- water -------------------------------------------------------------------------------
/// Antoine, mmHg/degC set 8.07131, 1730.63, 233.426 (1-100 degC) converted to Pa/K
/// (docs/models/drying.md, Antoine: A + 2.124903, C - 273.15): 10.19621, 1730.63, -39.724.
inline constexpr Antoine kWaterAntoine{10.19621, 1730.63, -39.724};
[[nodiscard]] double water_vapour_pressure(double temperature);
/// Latent heat of vaporisation, J/kg: L = 2.50039e6 - 2368.3 t + 0.431 t^2 - 0.01131 t^3,
/// t in degC, 0-100 degC (docs/models/drying.md, latent heat; sea-mat air-sea/vapor.m,
/// Landolt-Boernstein).
[[nodiscard]] double water_latent_heat(double temperature);
/// Diffusivity of water vapour in air, m2/s: D = 1.87e-10 T^2.072 / p[atm], 280-450 K
/// (docs/models/drying.md, diffusivity; Marrero & Mason 1972).
[[nodiscard]] double water_diffusivity_in_air(double temperature, double pressure);

// --- ethanol -----------------------------------------------------------------------------
/// Antoine, mmHg/degC set 8.20417, 1642.89, 230.300 (-57 to 80 degC) converted to Pa/K
/// (docs/models/drying.md, Antoine): 10.32907, 1642.89, -42.850.
inline constexpr Antoine kEthanolAntoine{10.32907, 1642.89, -42.850};
[[nodiscard]] double ethanol_vapour_pressure(double temperature);
/// Latent heat, J/kg: Watson scaling L = L_b ((T_c - T)/(T_c - T_b))^0.38 from
/// L_b = 38.56 kJ/mol at T_b = 351.44 K (SVNA Table B.2), T_c = 513.9 K (docs/models/drying.md,
/// latent heat).
[[nodiscard]] double ethanol_latent_heat(double temperature);
/// Diffusivity of ethanol vapour in air, m2/s: D = 0.102 cm2/s (T/273.15)^1.75 / p[atm]
/// (docs/models/drying.md, diffusivity; Perry's Table 2-371 at 0 degC, Fuller's exponent,
/// unconfirmed).
[[nodiscard]] double ethanol_diffusivity_in_air(double temperature, double pressure);

// --- dry air (docs/models/drying.md, air properties, 20-90 degC)
// ------------------------------------------------
/// Ideal gas, rho = p M / (R T), M = 28.9647 g/mol.
[[nodiscard]] double air_density(double temperature, double pressure);
/// Sutherland, mu = 1.458e-6 T^1.5 / (T + 110.4) Pa s (OpenFOAM air constants).
[[nodiscard]] double air_viscosity(double temperature);
/// k = 0.0241 (T/273.15)^1.5 (273.15 + 194) / (T + 194) W/(m K) (White's constants).
[[nodiscard]] double air_conductivity(double temperature);
/// c_p = 1007 J/(kg K), textbook value, 1006-1009 over 20-90 degC (not confirmed).
[[nodiscard]] double air_heat_capacity(double temperature);

/// A solvent: what the drying model needs to know about the liquid and its vapour.
class Solvent {
 public:
  enum class Kind { kWater, kEthanol };
  explicit Solvent(Kind kind);
  /// "water" or "ethanol"; std::invalid_argument naming the valid ones otherwise.
  static Solvent by_name(std::string_view name);

  [[nodiscard]] Kind kind() const { return kind_; }
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] double molar_mass() const { return molar_mass_; }          ///< kg/mol
  [[nodiscard]] double liquid_density() const { return liquid_density_; }  ///< kg/m3
  /// Liquid specific heat, J/(kg K), taken constant over 0-100 degC.
  [[nodiscard]] double liquid_heat_capacity() const { return liquid_cp_; }
  [[nodiscard]] double vapour_pressure(double temperature) const;               ///< Pa
  [[nodiscard]] double vapour_pressure_slope(double temperature) const;         ///< Pa/K
  [[nodiscard]] double latent_heat(double temperature) const;                   ///< J/kg
  [[nodiscard]] double diffusivity(double temperature, double pressure) const;  ///< m2/s

 private:
  Kind kind_;
  std::string name_;
  double molar_mass_;
  double liquid_density_;
  double liquid_cp_;
};

/// Partial pressure of a vapour of molar mass m_v in air from its mass fraction w in the
/// gas (kg vapour / kg gas): p_v = P x_v, x_v = (w/M_v) / (w/M_v + (1 - w)/M_air). With
/// the humidity Y = w/(1 - w) this is p_v = Y P / (M_v/M_air + Y).
[[nodiscard]] double partial_pressure(double mass_fraction, double vapour_molar_mass,
                                      double pressure);

}  // namespace wurster::drying
