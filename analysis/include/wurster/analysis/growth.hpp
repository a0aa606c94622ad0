#pragma once
// Coating-growth model of docs/cases.md, The growth model.
//
//   dm/dt = K(r_e) mdot (t_s / t_c) (pi d^2 / 4) / r_e^2,  K = K0 / r_e
//   dl/dt = (dm/dt) / (rho_film pi d^2) = [K0 mdot / (4 rho_film)] (t_s / t_c) / r_e^3
//
// d cancels: the film grows at a rate set by the fraction of time in the spray and the
// entrance distance only. The bracket is the same for every size class, so the ratio of
// rates between classes needs no K0, mdot or rho_film:
//   model ("class means", as the spec writes it): (mean t_s / mean t_c) / mean(r_e)^3
//   pass-weighted (the same law applied pass by pass): sum_passes(t_pass / r_e^3) /
//                  sum_cycles(t_c), which differs from the first when r_e varies.
// Measured: when the run has per-particle coating mass m(t), the film-thickness rate of a
// particle is (m_last - m_first) / ((t_last - t_first) rho_film pi d^2); rho_film cancels
// in the ratio too, so the mass per area and time is reported.

#include <string>
#include <vector>

namespace wurster::analysis {

/// Inputs and outputs of the model for one size class.
struct ClassGrowth {
  std::string name;                 ///< size class
  double diameter = 0.0;            ///< mean diameter, m
  double spray_time = 0.0;          ///< mean spray time per cycle t_s, s
  double cycle_time = 0.0;          ///< mean cycle time t_c, s
  double entrance_distance = 0.0;   ///< mean entrance distance r_e, m
  double rate_model = 0.0;          ///< (t_s/t_c)/r_e^3, 1/m^3 (times the common bracket)
  double rate_pass_weighted = 0.0;  ///< sum(t_pass/r_e^3)/sum(t_c), 1/m^3
  double measured_flux = 0.0;       ///< coating mass per area and time, kg/(m^2 s)
  bool has_measured = false;        ///< coating mass was available
};

/// The model for all classes, with ratios to the first (smallest) class.
struct GrowthResult {
  std::vector<ClassGrowth> classes;         ///< ascending size
  std::vector<double> ratio_model;          ///< rate_model / that of class 0
  std::vector<double> ratio_pass_weighted;  ///< rate_pass_weighted / that of class 0
  std::vector<double> ratio_measured;       ///< measured_flux / that of class 0 (NaN: none)
};

/// Model rate (t_s/t_c)/r_e^3 for class means; NaN if an input is not positive.
double growth_rate_model(double spray_time, double cycle_time, double entrance_distance);

/// Fills the ratio vectors of `result` from its classes.
void compute_ratios(GrowthResult& result);

}  // namespace wurster::analysis
