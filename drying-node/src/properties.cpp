#include "wurster/drying/properties.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace wurster::drying {

double antoine_pressure(const Antoine& k, double temperature) {
  // docs/models/drying.md, Antoine: log10(p/Pa) = A - B/(T/K + C).
  return std::pow(10.0, k.a - k.b / (temperature + k.c));
}

double antoine_slope(const Antoine& k, double temperature) {
  const double s = temperature + k.c;
  return antoine_pressure(k, temperature) * std::numbers::ln10 * k.b / (s * s);
}

double water_vapour_pressure(double temperature) {
  return antoine_pressure(kWaterAntoine, temperature);
}

double water_latent_heat(double temperature) {
  // docs/models/drying.md, latent heat (sea-mat vapor.m): polynomial in t = T - 273.15 degC, 0-100
  // degC.
  const double t = temperature - kZeroCelsius;
  return 2.50039e6 + t * (-2368.3 + t * (0.431 - 0.01131 * t));
}

double water_diffusivity_in_air(double temperature, double pressure) {
  // docs/models/drying.md, diffusivity, Marrero & Mason (1972): D = 1.87e-10 T^2.072 / p[atm] m2/s.
  return 1.87e-10 * std::pow(temperature, 2.072) / (pressure / kAtmosphere);
}

double ethanol_vapour_pressure(double temperature) {
  return antoine_pressure(kEthanolAntoine, temperature);
}

double ethanol_latent_heat(double temperature) {
  // docs/models/drying.md, latent heat: Watson scaling from the normal boiling point (SVNA Table
  // B.2).
  constexpr double kMolar = 46.06844e-3;             // kg/mol
  constexpr double kBoilingHeat = 38.56e3 / kMolar;  // J/kg at T_b (837.0 kJ/kg)
  constexpr double kBoiling = 351.44;                // K
  constexpr double kCritical = 513.9;                // K
  const double ratio = (kCritical - temperature) / (kCritical - kBoiling);
  return kBoilingHeat * std::pow(ratio > 0.0 ? ratio : 0.0, 0.38);
}

double ethanol_diffusivity_in_air(double temperature, double pressure) {
  // docs/models/drying.md, diffusivity: 0.102 cm2/s at 0 degC and 1 atm (Perry's), T^1.75 (Fuller).
  return 0.102e-4 * std::pow(temperature / kZeroCelsius, 1.75) / (pressure / kAtmosphere);
}

double air_density(double temperature, double pressure) {
  return pressure * kAirMolarMass / (kGasConstant * temperature);
}

double air_viscosity(double temperature) {
  return 1.458e-6 * temperature * std::sqrt(temperature) / (temperature + 110.4);
}

double air_conductivity(double temperature) {
  const double r = temperature / kZeroCelsius;
  return 0.0241 * r * std::sqrt(r) * (kZeroCelsius + 194.0) / (temperature + 194.0);
}

double air_heat_capacity(double /*temperature*/) { return 1007.0; }

Solvent::Solvent(Kind kind) : kind_(kind) {
  switch (kind) {
    case Kind::kWater:
      // M: IUPAC atomic weights. rho and c_p of the liquid at 20-25 degC, textbook values
      // (not from a correlation; 998 kg/m3, 4182 J/(kg K)); they only enter the film thickness and
      // the pellet's heat capacity.
      name_ = "water";
      molar_mass_ = 18.01528e-3;
      liquid_density_ = 998.0;
      liquid_cp_ = 4182.0;
      break;
    case Kind::kEthanol:
      // Textbook liquid values at 20-25 degC (789 kg/m3, 2440 J/(kg K)), not confirmed.
      name_ = "ethanol";
      molar_mass_ = 46.06844e-3;
      liquid_density_ = 789.0;
      liquid_cp_ = 2440.0;
      break;
  }
}

Solvent Solvent::by_name(std::string_view name) {
  if (name == "water") return Solvent(Kind::kWater);
  if (name == "ethanol") return Solvent(Kind::kEthanol);
  throw std::invalid_argument("unknown solvent '" + std::string(name) + "'; valid: water, ethanol");
}

double Solvent::vapour_pressure(double temperature) const {
  return kind_ == Kind::kWater ? water_vapour_pressure(temperature)
                               : ethanol_vapour_pressure(temperature);
}

double Solvent::vapour_pressure_slope(double temperature) const {
  return antoine_slope(kind_ == Kind::kWater ? kWaterAntoine : kEthanolAntoine, temperature);
}

double Solvent::latent_heat(double temperature) const {
  return kind_ == Kind::kWater ? water_latent_heat(temperature) : ethanol_latent_heat(temperature);
}

double Solvent::diffusivity(double temperature, double pressure) const {
  return kind_ == Kind::kWater ? water_diffusivity_in_air(temperature, pressure)
                               : ethanol_diffusivity_in_air(temperature, pressure);
}

double partial_pressure(double mass_fraction, double vapour_molar_mass, double pressure) {
  const double nv = mass_fraction / vapour_molar_mass;
  const double na = (1.0 - mass_fraction) / kAirMolarMass;
  return nv + na > 0.0 ? pressure * nv / (nv + na) : 0.0;
}

}  // namespace wurster::drying
