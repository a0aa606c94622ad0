#include "wurster/drying/film_drying.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace wurster::drying {

namespace {

constexpr double kPi = std::numbers::pi;

// What a sub-step needs at the state it starts from (coefficients frozen over it).
struct Local {
  double mdot = 0.0;      // kg/s
  double dmdot_dt = 0.0;  // d mdot / dT, kg/(s K)
  double dmdot_dm = 0.0;  // d mdot / d m_s, 1/s
  double h_area = 0.0;    // h A_p, W/K
  double latent = 0.0;    // L(T), J/kg
  double capacity = 0.0;  // C, J/K
};

double heat_capacity(const FilmParameters& p, const PelletState& s) {
  return s.core_mass * p.core_heat_capacity + s.polymer_mass * p.polymer_heat_capacity +
         s.solvent_mass * p.solvent.liquid_heat_capacity();
}

Local local(const FilmParameters& p, const PelletState& s, const GasSeen& g) {
  Local l;
  const double d = s.diameter;
  const double area = kPi * d * d;
  const Coefficients c = transfer_coefficients(p, d, s.temperature, g);
  const double beta = area * c.k_m * p.solvent.molar_mass() / kGasConstant;  // m3 kg/(s J) K
  const double t = s.temperature;
  const double psat = p.solvent.vapour_pressure(t);
  const double dpsat = p.solvent.vapour_pressure_slope(t);
  const double a = surface_activity(p, s);
  l.mdot = beta * (a * psat / t - c.vapour_pressure_gas / g.temperature);
  l.dmdot_dt = beta * a * (dpsat / t - psat / (t * t));
  const bool stage2 =
      s.polymer_mass > 0.0 && s.solvent_mass / s.polymer_mass < p.isotherm.critical_moisture();
  if (stage2) {
    // d a / d m_s = f'(X) / m_c; floor X so that N < 1 (infinite slope at 0) stays finite.
    const double x = std::max(s.solvent_mass / s.polymer_mass, 1e-12);
    l.dmdot_dm = beta * psat / t * p.isotherm.activity_slope(x) / s.polymer_mass;
  }
  if (s.polymer_mass <= 0.0 && s.solvent_mass <= 0.0 && l.mdot > 0.0) {
    // A bare dry core: nothing to evaporate, and no sorbing film.
    l.mdot = 0.0;
    l.dmdot_dt = 0.0;
  }
  l.h_area = c.h * area;
  l.latent = p.solvent.latent_heat(t);
  l.capacity = heat_capacity(p, s);
  return l;
}

// One linearly implicit Euler step of length h from s (returns the new state); the vapour
// enthalpy it releases is added to *vapour_h.
PelletState trial(const FilmParameters& p, const PelletState& s, const GasSeen& g, double h,
                  double* vapour_h) {
  const Local l = local(p, s, g);
  const double f_t = (l.h_area * (g.temperature - s.temperature) - l.latent * l.mdot) / l.capacity;
  const double f_m = -l.mdot;
  const double j_tt = (-l.h_area - l.latent * l.dmdot_dt) / l.capacity;
  const double j_tm = -l.latent * l.dmdot_dm / l.capacity;
  const double j_mt = -l.dmdot_dt;
  const double j_mm = -l.dmdot_dm;
  // (I - h J) delta = h f, 2x2 by Cramer; det >= 1 for this dissipative system (see the
  // signs: every product of the expansion is non-negative).
  const double a11 = 1.0 - h * j_tt, a12 = -h * j_tm, a21 = -h * j_mt, a22 = 1.0 - h * j_mm;
  const double det = a11 * a22 - a12 * a21;
  double d_t = h * (f_t * a22 - a12 * f_m) / det;
  double d_m = h * (a11 * f_m - a21 * f_t) / det;
  if (s.solvent_mass + d_m < 0.0) {
    // Dries out within the sub-step: exactly the solvent present leaves; temperature from
    // C dT = h hA (T_g - T - dT) - L m_s (backward Euler in convection).
    d_m = -s.solvent_mass;
    d_t = (h * l.h_area * (g.temperature - s.temperature) - l.latent * s.solvent_mass) /
          (l.capacity + h * l.h_area);
  }
  PelletState out = s;
  out.temperature = s.temperature + d_t;
  out.solvent_mass = d_m == -s.solvent_mass ? 0.0 : s.solvent_mass + d_m;
  *vapour_h += (s.solvent_mass - out.solvent_mass) *
               vapour_enthalpy(p, 0.5 * (s.temperature + out.temperature));
  return out;
}

}  // namespace

double Isotherm::critical_moisture() const { return equilibrium_moisture(critical_activity); }

double Isotherm::activity(double moisture) const {
  // f = 1 - exp(-k X^N) (docs/models/drying.md, stage 2).
  return moisture <= 0.0 ? 0.0 : -std::expm1(-k * std::pow(moisture, n));
}

double Isotherm::activity_slope(double moisture) const {
  if (moisture <= 0.0) return n < 1.0 ? HUGE_VAL : (n == 1.0 ? k : 0.0);
  const double xn = std::pow(moisture, n);
  return k * n * xn / moisture * std::exp(-k * xn);
}

double Isotherm::equilibrium_moisture(double a) const {
  if (a <= 0.0) return 0.0;
  if (a >= 1.0) return HUGE_VAL;
  return std::pow(-std::log1p(-a) / k, 1.0 / n);
}

Coefficients transfer_coefficients(const FilmParameters& p, double diameter, double temperature,
                                   const GasSeen& g) {
  const double tf =
      0.5 * (temperature + g.temperature);  // film temperature (docs/models/drying.md, wet bulb)
  const double rho = air_density(tf, p.pressure);
  const double mu = air_viscosity(tf);
  const double k = air_conductivity(tf);
  const double cp = air_heat_capacity(tf);
  const double diff = p.solvent.diffusivity(tf, p.pressure);
  Coefficients c;
  c.nusselt = transfer_number(p.correlation, g.gas_fraction, g.reynolds, cp * mu / k,
                              p.ranz_marshall_coefficient);
  c.sherwood = transfer_number(p.correlation, g.gas_fraction, g.reynolds, mu / (rho * diff),
                               p.ranz_marshall_coefficient);
  c.h = c.nusselt * k / diameter;
  c.k_m = c.sherwood * diff / diameter;
  c.vapour_pressure_gas = partial_pressure(g.vapour_fraction, p.solvent.molar_mass(), p.pressure);
  return c;
}

double surface_activity(const FilmParameters& p, const PelletState& s) {
  if (s.polymer_mass <= 0.0) return 1.0;
  const double x = s.solvent_mass / s.polymer_mass;
  return x >= p.isotherm.critical_moisture() ? 1.0 : p.isotherm.activity(x);
}

double evaporation_rate(const FilmParameters& p, const PelletState& s, const GasSeen& g) {
  return local(p, s, g).mdot;
}

double pellet_enthalpy(const FilmParameters& p, const PelletState& s) {
  return heat_capacity(p, s) * (s.temperature - kReferenceTemperature);
}

double vapour_enthalpy(const FilmParameters& p, double temperature) {
  return p.solvent.liquid_heat_capacity() * (temperature - kReferenceTemperature) +
         p.solvent.latent_heat(temperature);
}

double film_thickness(const FilmParameters& p, const PelletState& s) {
  const double v = s.solvent_mass / p.solvent.liquid_density() + s.polymer_mass / p.polymer_density;
  const double d = s.diameter;
  if (!(v > 0.0) || !(d > 0.0)) return 0.0;
  // (d/2) ((1 + x)^(1/3) - 1), x = 6 V/(pi d^3), without cancellation for thin films.
  return 0.5 * d * std::expm1(std::log1p(6.0 * v / (kPi * d * d * d)) / 3.0);
}

double deposit_solution(const FilmParameters& p, PelletState& s, double solution) {
  if (!(solution > 0.0)) return 0.0;
  const double e_old = pellet_enthalpy(p, s);
  const double polymer = solution * p.polymer_fraction;
  const double solvent = solution - polymer;
  const double e_in =
      (solvent * p.solvent.liquid_heat_capacity() + polymer * p.polymer_heat_capacity) *
      (p.spray_temperature - kReferenceTemperature);
  s.solvent_mass += solvent;
  s.polymer_mass += polymer;
  s.temperature = kReferenceTemperature + (e_old + e_in) / heat_capacity(p, s);
  return e_in;
}

PelletExchange advance_pellet(const FilmParameters& p, PelletState& s, const GasSeen& g,
                              double dt) {
  PelletExchange ex;
  if (!(dt > 0.0)) return ex;
  const double e_start = pellet_enthalpy(p, s);
  const double m_start = s.solvent_mass;
  double vapour_h = 0.0;
  double h = s.substep > 0.0 ? std::min(s.substep, dt) : dt;
  double t = 0.0;
  while (dt - t > 1e-12 * dt) {
    const double step = std::min(h, dt - t);
    double vh_full = 0.0, vh_half = 0.0;
    const PelletState full = trial(p, s, g, step, &vh_full);
    const PelletState half1 = trial(p, s, g, 0.5 * step, &vh_half);
    const PelletState half2 = trial(p, half1, g, 0.5 * step, &vh_half);
    const double err_t = std::abs(half2.temperature - full.temperature) / p.temperature_tolerance;
    const double tol_m = p.mass_tolerance * std::max(s.solvent_mass, half2.solvent_mass) +
                         p.mass_floor * s.core_mass;
    const double err_m =
        tol_m > 0.0 ? std::abs(half2.solvent_mass - full.solvent_mass) / tol_m : 0.0;
    const double err = std::max(err_t, err_m);
    ++ex.substeps;
    const bool capped = ex.substeps >= p.max_substeps;
    const double factor = err > 0.0 ? std::clamp(0.9 / std::sqrt(err), 0.2, 4.0) : 4.0;
    if (err <= 1.0 || capped) {
      if (capped) ex.capped = true;
      s = half2;
      vapour_h += vh_half;
      t += step;
      // A step cut short by the end of the interval does not limit the next one.
      h = step < h ? h : step * factor;
      if (capped) break;
    } else {
      h = step * factor;
    }
  }
  s.substep = h;
  const double e_end = pellet_enthalpy(p, s);
  ex.vapour_to_gas = (m_start - s.solvent_mass) / dt;
  ex.vapour_enthalpy_to_gas = vapour_h / dt;
  ex.heat_to_gas = (e_start - e_end - vapour_h) / dt;
  return ex;
}

ExchangeCoefficients exchange_coefficients(const FilmParameters& p, const PelletState& s,
                                           const GasSeen& g, double dt) {
  ExchangeCoefficients e;
  const double d = s.diameter;
  const double area = kPi * d * d;
  const Coefficients c = transfer_coefficients(p, d, s.temperature, g);
  e.heat_conductance = c.h * area;
  e.surface_temperature = s.temperature;
  e.vapour_enthalpy = vapour_enthalpy(p, s.temperature);
  // rho_v(Y) = p_v(Y) M_v / (R T_g) and its slope at Y_0 (partial_pressure's mole fraction
  // x = (Y/M_v) / (Y/M_v + (1-Y)/M_air), dx/dY = 1/(M_v M_air (Y/M_v + (1-Y)/M_air)^2)).
  const double mv = p.solvent.molar_mass();
  const double y0 = std::clamp(g.vapour_fraction, 0.0, 1.0);
  const double nsum = y0 / mv + (1.0 - y0) / kAirMolarMass;
  const double drho_dy =
      p.pressure / (mv * kAirMolarMass * nsum * nsum) * mv / (kGasConstant * g.temperature);
  const double rho_v0 = c.vapour_pressure_gas * mv / (kGasConstant * g.temperature);
  const double t = s.temperature;
  const double psat = p.solvent.vapour_pressure(t);
  const double rho_vs = surface_activity(p, s) * psat * mv / (kGasConstant * t);
  // Held >= 0 so that the gas, relaxing towards a mean of the Y_s, stays >= 0 (a dry
  // sorbing film has a = 0 and Y_s = -rho_v0/rho' + Y_0 <= 0; 0 instead changes its uptake
  // G (Y_s - Y_0) by the curvature of rho_v(Y), ~ Y_0 (M_air/M_v - 1) relative).
  e.surface_vapour_fraction = std::max(y0 + (rho_vs - rho_v0) / drho_dy, 0.0);
  double g_eff = area * c.k_m * drho_dy;
  const bool stage2 =
      s.polymer_mass > 0.0 && s.solvent_mass / s.polymer_mass < p.isotherm.critical_moisture();
  if (stage2) {
    const double x = std::max(s.solvent_mass / s.polymer_mass, 1e-12);
    const double slope = psat * mv / (kGasConstant * t) * p.isotherm.activity_slope(x) /
                         s.polymer_mass / drho_dy;  // dY_s/dm_s, 1/kg
    g_eff /= 1.0 + g_eff * dt * slope;
  }
  if (e.surface_vapour_fraction > 0.0) {
    g_eff = std::min(g_eff, s.solvent_mass / (e.surface_vapour_fraction * dt));
  }
  e.mass_conductance = g_eff;
  return e;
}

double wet_bulb_temperature(const FilmParameters& p, double diameter, const GasSeen& g) {
  PelletState s;
  s.diameter = diameter;
  s.solvent_mass = 1.0;  // stage 1 (no polymer: a = 1)
  auto residual = [&](double t) {
    s.temperature = t;
    const Coefficients c = transfer_coefficients(p, diameter, t, g);
    return c.h * (g.temperature - t) -
           p.solvent.latent_heat(t) * evaporation_rate(p, s, g) / (kPi * diameter * diameter);
  };
  double lo = 150.0, hi = g.temperature;
  // residual > 0 below the wet bulb (convection wins), <= 0 at the gas temperature.
  if (!(residual(lo) > 0.0) || !(residual(hi) <= 0.0)) {
    throw std::invalid_argument("wet bulb: no root between 150 K and the gas temperature " +
                                std::to_string(g.temperature) + " K");
  }
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double apply_imposed_exchange(const FilmParameters& p, PelletState& s, double heat, double vapour,
                              double dt) {
  const double e_old = pellet_enthalpy(p, s);
  const double taken = vapour * dt;
  double clamped = 0.0;
  s.solvent_mass -= taken;
  if (s.solvent_mass < 0.0) {
    clamped = -s.solvent_mass;
    s.solvent_mass = 0.0;
  }
  const double e_new = e_old - (heat + vapour * s.exchange_vapour_enthalpy) * dt;
  s.temperature = kReferenceTemperature + e_new / heat_capacity(p, s);
  return clamped;
}

FilmDrying::FilmDrying(FilmParameters p) : p_(std::move(p)) {
  if (!(p_.isotherm.k > 0.0) || !(p_.isotherm.n > 0.0) || !(p_.isotherm.critical_activity > 0.0) ||
      !(p_.isotherm.critical_activity < 1.0)) {
    throw std::invalid_argument("film drying: isotherm k, N must be > 0 and 0 < a_c < 1");
  }
  if (!(p_.temperature_tolerance > 0.0) || !(p_.mass_tolerance > 0.0)) {
    throw std::invalid_argument("film drying: tolerances must be > 0");
  }
}

const PelletState& FilmDrying::state(std::uint64_t id) const {
  const auto it = states_.find(id);
  if (it == states_.end()) {
    throw std::out_of_range("film drying: particle " + std::to_string(id) + " never seen");
  }
  return it->second;
}

PelletState& FilmDrying::pellet(std::uint64_t id, double diameter, double density) {
  if (!(diameter > 0.0) || !(density > 0.0)) {
    throw std::invalid_argument("particle " + std::to_string(id) + ": diameter " +
                                std::to_string(diameter) + " m and density " +
                                std::to_string(density) + " kg/m3 must be > 0");
  }
  auto [it, fresh] = states_.try_emplace(id);
  PelletState& s = it->second;
  if (!fresh && s.diameter == diameter) return s;
  const double core = density * kPi * diameter * diameter * diameter / 6.0;
  if (fresh) {
    s.temperature = p_.initial_temperature;
    s.solvent_mass = p_.initial_liquid * core;
    s.polymer_mass = p_.initial_coating * core;
    s.diameter = diameter;
    s.core_mass = core;
    totals_.initial_solvent += s.solvent_mass;
    totals_.initial_polymer += s.polymer_mass;
    totals_.initial_enthalpy += pellet_enthalpy(p_, s);
  } else {
    // A changed core (not expected from DEM) keeps its temperature; book the enthalpy change.
    const double e_before = pellet_enthalpy(p_, s);
    s.diameter = diameter;
    s.core_mass = core;
    totals_.initial_enthalpy += pellet_enthalpy(p_, s) - e_before;
  }
  return s;
}

void FilmDrying::ensure(std::span<const std::uint64_t> ids, std::span<const double> diameter,
                        std::span<const double> density) {
  if (diameter.size() != ids.size() || density.size() != ids.size()) {
    throw std::invalid_argument("drying arrays differ in length from the id count");
  }
  for (std::size_t i = 0; i < ids.size(); ++i) pellet(ids[i], diameter[i], density[i]);
}

namespace {

// A per-pellet array must have one entry per id (or none, when optional).
void check_array_length(std::size_t size, std::size_t n, const char* name, bool optional) {
  if (size != n && !(optional && size == 0)) {
    throw std::invalid_argument(std::string("drying array '") + name + "' has " +
                                std::to_string(size) + " entries, expected " + std::to_string(n) +
                                " (the id count)");
  }
}

// Deposits `solution` kg of spray on the pellet and books it (mass and enthalpy) in the totals.
void spray_onto(const FilmParameters& p, PelletState& s, double solution, FilmTotals& t) {
  const double e = deposit_solution(p, s, solution);
  t.sprayed_polymer += solution * p.polymer_fraction;
  t.sprayed_solvent += solution - solution * p.polymer_fraction;
  t.spray_enthalpy += e;
}

}  // namespace

void FilmDrying::advance(double dt, std::span<const std::uint64_t> ids,
                         std::span<const double> diameter, std::span<const double> density,
                         std::span<const double> gas_temperature,
                         std::span<const double> vapour_fraction,
                         std::span<const double> gas_fraction, std::span<const double> reynolds,
                         std::span<const double> spray_flux, std::span<double> heat_to_gas,
                         std::span<double> vapour_to_gas,
                         std::span<double> vapour_enthalpy_to_gas) {
  const std::size_t n = ids.size();
  auto check = [n](std::size_t size, const char* name, bool optional) {
    check_array_length(size, n, name, optional);
  };
  check(diameter.size(), "diameter", false);
  check(density.size(), "density", false);
  check(gas_temperature.size(), "gas_temperature", false);
  check(vapour_fraction.size(), "vapour_fraction", false);
  check(gas_fraction.size(), "gas_fraction", false);
  check(reynolds.size(), "reynolds", false);
  check(spray_flux.size(), "spray_flux", true);
  check(heat_to_gas.size(), "heat_to_gas", true);
  check(vapour_to_gas.size(), "vapour_to_gas", true);
  check(vapour_enthalpy_to_gas.size(), "vapour_enthalpy_to_gas", true);
  if (!(dt > 0.0)) throw std::invalid_argument("drying step dt must be > 0");

  for (std::size_t i = 0; i < n; ++i) {
    PelletState& s = pellet(ids[i], diameter[i], density[i]);
    if (!spray_flux.empty() && spray_flux[i] > 0.0) {
      spray_onto(p_, s, spray_flux[i] * dt, totals_);
    }
    const GasSeen g{gas_temperature[i], vapour_fraction[i], gas_fraction[i], reynolds[i]};
    const PelletExchange ex = advance_pellet(p_, s, g, dt);
    totals_.vapour += ex.vapour_to_gas * dt;
    totals_.vapour_enthalpy += ex.vapour_enthalpy_to_gas * dt;
    totals_.heat_to_gas += ex.heat_to_gas * dt;
    if (ex.capped) ++totals_.capped_steps;
    if (!heat_to_gas.empty()) heat_to_gas[i] = ex.heat_to_gas;
    if (!vapour_to_gas.empty()) vapour_to_gas[i] = ex.vapour_to_gas;
    if (!vapour_enthalpy_to_gas.empty()) vapour_enthalpy_to_gas[i] = ex.vapour_enthalpy_to_gas;
  }
}

void FilmDrying::advance_imposed(
    double dt, std::span<const std::uint64_t> ids, std::span<const double> diameter,
    std::span<const double> density, std::span<const double> gas_temperature,
    std::span<const double> vapour_fraction, std::span<const double> gas_fraction,
    std::span<const double> reynolds, std::span<const double> spray_flux,
    std::span<const double> heat_exchanged, std::span<const double> vapour_exchanged,
    std::span<double> vapour_enthalpy_to_gas, std::span<ExchangeCoefficients> coefficients) {
  const std::size_t n = ids.size();
  auto check = [n](std::size_t size, const char* name, bool optional) {
    check_array_length(size, n, name, optional);
  };
  check(diameter.size(), "diameter", false);
  check(density.size(), "density", false);
  check(gas_temperature.size(), "gas_temperature", false);
  check(vapour_fraction.size(), "vapour_fraction", false);
  check(gas_fraction.size(), "gas_fraction", false);
  check(reynolds.size(), "reynolds", false);
  check(spray_flux.size(), "spray_flux", true);
  check(heat_exchanged.size(), "heat_exchanged", false);
  check(vapour_exchanged.size(), "vapour_exchanged", false);
  check(vapour_enthalpy_to_gas.size(), "vapour_enthalpy_to_gas", true);
  check(coefficients.size(), "coefficients", true);
  if (!(dt > 0.0)) throw std::invalid_argument("drying step dt must be > 0");
  for (std::size_t i = 0; i < n; ++i) {
    PelletState& s = pellet(ids[i], diameter[i], density[i]);
    const double hv = vapour_exchanged[i] * s.exchange_vapour_enthalpy;
    totals_.clamped_solvent +=
        apply_imposed_exchange(p_, s, heat_exchanged[i], vapour_exchanged[i], dt);
    totals_.vapour += vapour_exchanged[i] * dt;
    totals_.vapour_enthalpy += hv * dt;
    totals_.heat_to_gas += heat_exchanged[i] * dt;
    if (!vapour_enthalpy_to_gas.empty()) vapour_enthalpy_to_gas[i] = hv;
    if (!spray_flux.empty() && spray_flux[i] > 0.0) {
      spray_onto(p_, s, spray_flux[i] * dt, totals_);
    }
    const GasSeen g{gas_temperature[i], vapour_fraction[i], gas_fraction[i], reynolds[i]};
    const ExchangeCoefficients e = exchange_coefficients(p_, s, g, dt);
    s.exchange_vapour_enthalpy = e.vapour_enthalpy;
    if (!coefficients.empty()) coefficients[i] = e;
  }
}

}  // namespace wurster::drying
