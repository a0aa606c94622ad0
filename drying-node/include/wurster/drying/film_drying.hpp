#pragma once
// Film drying model of a coated pellet (docs/models/drying.md, pellet state and equations), per
// particle keyed by id.
//
// State of a pellet: solvent mass m_s, deposited polymer (coating) mass m_c, temperature T;
// the dry core mass m_0 and diameter d come from the particle. Sprayed solution spreads at
// once as an even film (the study's assumption); the polymer stays when the solvent leaves.
//
//   evaporation  mdot = A_p k_m (M_v / R) (a p_sat(T)/T - p_v,g/T_g)   (kg/s, > 0 evaporates)
//   energy       C dT/dt = h A_p (T_g - T) - L(T) mdot,   C = m_0 c_0 + m_c c_c + m_s c_l
//   solvent      dm_s/dt = -mdot
// with A_p = pi d^2 (the DEM diameter: the film is thin), h = Nu k/d, k_m = Sh D/d; Nu and Sh
// from Gunn (docs/models/drying.md, Gunn, default) or Ranz-Marshall with Pr = c_p mu/k and
// Sc = mu/(rho D); air properties (4.6) and D (4.5) at the film temperature (T + T_g)/2 and
// the pressure P, as for the wet-bulb values of docs/models/drying.md. Dilute vapour: no
// Stefan-flow correction.
//
// Surface activity a (the stage of drying), with the moisture of the film X = m_s/m_c:
//   stage 1 (saturated surface): a = 1 when m_c = 0 (a liquid film on a bare core) or
//                                X >= X_c;
//   stage 2 (falling rate):      a = f(X) = 1 - exp(-k X^N), the sorption isotherm of the
//                                polymer (the study writes 100 f with relative humidity in
//                                percent), k and N fitted;
// X_c is where the isotherm reaches the critical activity a_c (default 0.99): the film holds
// free liquid above it. A bare core with no liquid neither evaporates nor sorbs; it takes
// dew (condensation) only where the gas is supersaturated at the pellet temperature.
//
// Energy bookkeeping. Enthalpy of a pellet E = C (T - T_ref), T_ref = 273.15 K (liquid
// solvent at 0 degC has zero enthalpy, the psychrometric convention). Vapour leaving the
// pellet carries h_v(T) = c_l (T - T_ref) + L(T), which gives the energy equation above.
// Over a step: E_new = E_old + E_spray - H_vapour - Q_gas exactly, where Q_gas (heat to the
// gas, convective) is computed as that residual, so the gas receives to round-off what the
// pellets give: heat_to_gas [W] into its sensible energy and vapour_to_gas [kg/s] carrying
// vapour_enthalpy_to_gas [W] (reference liquid at 0 degC).
//
// Integration (stiff-stable, error-controlled): per pellet and coupling step, sub-steps of
// the linearly implicit (Rosenbrock-)Euler method on (T, m_s) with the analytic Jacobian of
// mdot and of the convective term (coefficients h, k_m frozen over a sub-step), which is
// L-stable, so a pellet whose thermal or drying time is far below the step relaxes without
// oscillation. Each sub-step is taken as one step of h and two of h/2; their difference
// estimates the local error; the two-half-step result is kept when the error is within the
// tolerances, and h adapts (factor 0.9 sqrt(tol/err), limited to [0.2, 4]). A sub-step that
// would take more solvent than there is evaporates exactly what there is, with the
// temperature from the energy equation for that mass (backward Euler in the convective
// term), so a pellet can dry out within one step.

#include <cstdint>
#include <span>
#include <unordered_map>

#include "wurster/drying/properties.hpp"
#include "wurster/drying/transfer.hpp"

namespace wurster::drying {

/// Reference temperature of the enthalpies, K (liquid solvent at 0 degC).
inline constexpr double kReferenceTemperature = kZeroCelsius;

/// Sorption isotherm of the film polymer, a = f(X) = 1 - exp(-k X^N), X kg solvent per kg
/// polymer; stage 1 (a = 1) above X_c, where f(X_c) = critical_activity.
struct Isotherm {
  double k = 11.6;  ///< defaults: HPMC-like order of magnitude (X ~ 0.06 at 50 % RH), not fitted
  double n = 1.0;
  double critical_activity = 0.99;

  /// X_c = (-ln(1 - a_c)/k)^(1/N).
  [[nodiscard]] double critical_moisture() const;
  /// f(X) (no stage-1 switch).
  [[nodiscard]] double activity(double moisture) const;
  /// df/dX.
  [[nodiscard]] double activity_slope(double moisture) const;
  /// X at which f(X) = a (the equilibrium moisture in gas of relative saturation a < 1).
  [[nodiscard]] double equilibrium_moisture(double activity) const;
};

struct FilmParameters {
  Solvent solvent{Solvent::Kind::kWater};
  TransferCorrelation correlation = TransferCorrelation::kGunn;
  double ranz_marshall_coefficient = 0.6;
  double pressure = kAtmosphere;          ///< Pa
  double core_heat_capacity = 1250.0;     ///< J/(kg K) of the dry core (MCC)
  double polymer_heat_capacity = 1500.0;  ///< J/(kg K)
  double polymer_density = 1300.0;        ///< kg/m3 (film thickness only)
  Isotherm isotherm;
  double initial_temperature = 293.15;  ///< K
  double initial_liquid = 0.0;          ///< kg solvent per kg of dry core
  double initial_coating = 0.0;         ///< kg polymer per kg of dry core
  double polymer_fraction = 0.06;       ///< polymer mass fraction of the sprayed solution
  double spray_temperature = 293.15;    ///< K of the solution arriving on a pellet
  /// Sub-step error control: |dT| error per sub-step, K (0.1 mK: far below the 0.2 K
  /// wet-bulb check and the mK the gas side resolves).
  double temperature_tolerance = 1e-4;
  /// Solvent error per sub-step, relative to the solvent mass (1e-4: a hundredth of the 1 %
  /// the stage-1 rate check allows) ...
  double mass_tolerance = 1e-4;
  /// ... plus this fraction of the core mass as an absolute floor (a film 1e-10 of the core
  /// is far below a single droplet: 1e-15 kg for a 1.75 mm pellet).
  double mass_floor = 1e-10;
  /// Most sub-steps per pellet and step; beyond it the last one is accepted and counted.
  int max_substeps = 100000;
};

/// One pellet.
struct PelletState {
  double temperature = 293.15;  ///< K
  double solvent_mass = 0.0;    ///< kg
  double polymer_mass = 0.0;    ///< kg (the coating)
  double core_mass = 0.0;       ///< kg of the dry core (from diameter and density)
  double diameter = 0.0;        ///< m of the core
  double substep = 0.0;         ///< last accepted sub-step, s (0: none yet)
  /// h_v(T_s) of the exchange coefficients last handed out (implicit exchange), J/kg: the
  /// enthalpy the vapour of the next imposed exchange carries off the pellet.
  double exchange_vapour_enthalpy = 0.0;
};

/// What one pellet did over a step (rates are step averages).
struct PelletExchange {
  double heat_to_gas = 0.0;             ///< W, convective heat into the gas
  double vapour_to_gas = 0.0;           ///< kg/s, evaporation (negative: condensation)
  double vapour_enthalpy_to_gas = 0.0;  ///< W, enthalpy the vapour carries (ref. liquid 0 degC)
  double spray_enthalpy = 0.0;          ///< J brought by the sprayed solution
  int substeps = 0;
  bool capped = false;  ///< max_substeps reached
};

/// Gas a pellet sees during a step (held fixed over it).
struct GasSeen {
  double temperature = 293.15;   ///< K
  double vapour_fraction = 0.0;  ///< kg vapour per kg gas
  double gas_fraction = 1.0;
  double reynolds = 0.0;  ///< Re_s = eps rho d w / mu
};

/// Transfer coefficients of a pellet at temperature T in gas `g` (properties at the film
/// temperature): exposed so that tests and studies use exactly the model's own numbers.
struct Coefficients {
  double h = 0.0;    ///< W/(m2 K)
  double k_m = 0.0;  ///< m/s
  double nusselt = 0.0;
  double sherwood = 0.0;
  double vapour_pressure_gas = 0.0;  ///< Pa, p_v of the gas
};
[[nodiscard]] Coefficients transfer_coefficients(const FilmParameters& p, double diameter,
                                                 double temperature, const GasSeen& g);

/// Surface activity of a pellet (stage 1: 1; stage 2: f(X)); see the file comment.
[[nodiscard]] double surface_activity(const FilmParameters& p, const PelletState& s);

/// Evaporation rate mdot, kg/s, at the pellet's state (no limit by the solvent present).
[[nodiscard]] double evaporation_rate(const FilmParameters& p, const PelletState& s,
                                      const GasSeen& g);

/// Enthalpy of a pellet, J (reference T_ref).
[[nodiscard]] double pellet_enthalpy(const FilmParameters& p, const PelletState& s);

/// Specific enthalpy of the vapour released at T, J/kg: c_l (T - T_ref) + L(T).
[[nodiscard]] double vapour_enthalpy(const FilmParameters& p, double temperature);

/// Film thickness, m: the shell of solvent and polymer volume around the core,
/// ((d^3 + 6 V/pi)^(1/3) - d)/2.
[[nodiscard]] double film_thickness(const FilmParameters& p, const PelletState& s);

/// Deposits `solution` kg of sprayed solution (polymer fraction from p) at the spray
/// temperature, mixing enthalpies; returns the enthalpy brought, J.
double deposit_solution(const FilmParameters& p, PelletState& s, double solution);

/// Advances one pellet over dt in gas g (no spray): the error-controlled implicit
/// integration of the file comment.
PelletExchange advance_pellet(const FilmParameters& p, PelletState& s, const GasSeen& g, double dt);

// --- Implicit exchange with a gas that is solved elsewhere (coupled to cfd-node fv) -------
//
// The gas is the stiff side of the exchange (thermal relaxation eps rho c_p V / sum h A
// ~ 1 ms in a dense wet bed, shorter than the 2 ms coupling step); the pellets are slow
// (C / h A ~ seconds). So each step the pellet hands out linear conductances at its state,
// held over the step,
//   heat into the gas    Q_i = h A (T_s - T_g)                      (W)
//   vapour into the gas  M_i = G (Y_s - Y_g)                        (kg/s)
// the gas solves its cells with them exactly (cfd-node fv: exponential relaxation), and the
// pellet then applies exactly what the gas received (apply_imposed_exchange):
//   m_s' = m_s - M_i dt,   E' = E - (Q_i + M_i h_v(T_s)) dt,   T' = T_ref + E'/C(m_s', m_c)
// so heat and solvent are conserved to round-off between gas and pellets.
// G and Y_s reproduce this model's mdot (file comment) at the gas state the pellet saw,
// Y_0, by linearising the vapour density of the gas in its mass fraction:
//   rho_v(Y) = p_v(Y) M_v / (R T_g),   rho' = d rho_v / dY at Y_0 (partial_pressure),
//   G = A_p k_m rho',   Y_s = Y_0 + (a p_sat(T) M_v / (R T) - rho_v(Y_0)) / rho'.
// Pellet-side stability: in stage 2 the surface activity falls as the film dries; the
// moisture is treated backward-Euler (linearised): with s = dY_s/dm_s >= 0,
//   G_eff = G / (1 + G dt s)
// and, because the gas Y stays >= 0 (bounded transport), M_i dt <= G_eff Y_s dt, so capping
// G_eff <= m_s / (Y_s dt) (Y_s > 0) means no pellet gives more solvent than it holds. (A bare
// core without liquid therefore gets G = 0: no dew on dry bare cores in this mode.) The
// pellet's own T and m_s are explicit over the step (error ~ dt / (C/hA) ~ 1e-3).

/// Conductances a pellet hands out for the next step (see above).
struct ExchangeCoefficients {
  double heat_conductance = 0.0;         ///< h A_p, W/K
  double surface_temperature = 0.0;      ///< T_s = T of the pellet, K
  double mass_conductance = 0.0;         ///< G_eff, kg/s per unit mass fraction
  double surface_vapour_fraction = 0.0;  ///< Y_s, kg/kg
  double vapour_enthalpy = 0.0;          ///< h_v(T_s), J/kg (reference liquid at 0 degC)
};
[[nodiscard]] ExchangeCoefficients exchange_coefficients(const FilmParameters& p,
                                                         const PelletState& s, const GasSeen& g,
                                                         double dt);

/// Wet-bulb temperature of a saturated pellet of diameter d in gas g, K: the root of the
/// model's own balance h (T_g - T) = L(T) mdot(T) (docs/models/drying.md, wet bulb), by bisection.
[[nodiscard]] double wet_bulb_temperature(const FilmParameters& p, double diameter,
                                          const GasSeen& g);

/// Applies an imposed exchange over dt: heat W and vapour kg/s into the gas, the vapour
/// carrying s.exchange_vapour_enthalpy; returns the solvent that round-off would have taken
/// below zero (kg, clamped, >= 0; counted in the totals).
double apply_imposed_exchange(const FilmParameters& p, PelletState& s, double heat, double vapour,
                              double dt);

/// Running totals over all pellets and steps (J, kg), for balances.
struct FilmTotals {
  double sprayed_solvent = 0.0;
  double sprayed_polymer = 0.0;
  double spray_enthalpy = 0.0;
  double vapour = 0.0;
  double vapour_enthalpy = 0.0;
  double heat_to_gas = 0.0;
  double initial_solvent = 0.0;  ///< solvent of pellets when first seen
  double initial_polymer = 0.0;
  double initial_enthalpy = 0.0;
  std::uint64_t capped_steps = 0;
  double clamped_solvent = 0.0;  ///< kg of solvent round-off took below zero (imposed mode)
};

/// The per-particle model behind drying-node's "film" choice.
class FilmDrying {
 public:
  explicit FilmDrying(FilmParameters p);

  /// One coupling step for the listed particles. spray_flux: kg/s of solution reaching each
  /// particle (deposited at the start of the step). Ids seen for the first time start from
  /// the initial state of the parameters. Outputs per particle (step averages): heat_to_gas
  /// W, vapour_to_gas kg/s, vapour_enthalpy_to_gas W (may be empty to skip).
  void advance(double dt, std::span<const std::uint64_t> ids, std::span<const double> diameter,
               std::span<const double> density, std::span<const double> gas_temperature,
               std::span<const double> vapour_fraction, std::span<const double> gas_fraction,
               std::span<const double> reynolds, std::span<const double> spray_flux,
               std::span<double> heat_to_gas, std::span<double> vapour_to_gas,
               std::span<double> vapour_enthalpy_to_gas);

  /// One coupling step with the exchange imposed by the gas solver (see above): per
  /// particle, applies heat_exchanged W and vapour_exchanged kg/s (what the gas received
  /// from the coefficients this model handed out last step), then deposits spray_flux, then
  /// computes the coefficients for the next step in the gas seen. Outputs per particle
  /// (may be empty): the vapour enthalpy carried off, W, and the new coefficients.
  void advance_imposed(double dt, std::span<const std::uint64_t> ids,
                       std::span<const double> diameter, std::span<const double> density,
                       std::span<const double> gas_temperature,
                       std::span<const double> vapour_fraction,
                       std::span<const double> gas_fraction, std::span<const double> reynolds,
                       std::span<const double> spray_flux, std::span<const double> heat_exchanged,
                       std::span<const double> vapour_exchanged,
                       std::span<double> vapour_enthalpy_to_gas,
                       std::span<ExchangeCoefficients> coefficients);

  /// Creates the state of particles not seen yet (initial state of the parameters), without
  /// advancing anything.
  void ensure(std::span<const std::uint64_t> ids, std::span<const double> diameter,
              std::span<const double> density);

  /// State of a particle (std::out_of_range if never seen).
  [[nodiscard]] const PelletState& state(std::uint64_t id) const;
  [[nodiscard]] bool has(std::uint64_t id) const { return states_.contains(id); }
  [[nodiscard]] const std::unordered_map<std::uint64_t, PelletState>& states() const {
    return states_;
  }
  [[nodiscard]] const FilmTotals& totals() const { return totals_; }
  [[nodiscard]] const FilmParameters& parameters() const { return p_; }

 private:
  friend struct DryingStateAccess;  // checkpoint save/restore
                                    // (drying-node/src/drying_checkpoint.cpp)
  PelletState& pellet(std::uint64_t id, double diameter, double density);

  FilmParameters p_;
  std::unordered_map<std::uint64_t, PelletState> states_;
  FilmTotals totals_;
};

}  // namespace wurster::drying
