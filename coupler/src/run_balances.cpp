#include "wurster/coupler/run_balances.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "wurster/coupler/run_failure.hpp"

namespace wurster::coupler {

BalanceOptions BalanceOptions::from(const config::Config& cfg, const v1::DryingReport& drying) {
  BalanceOptions o;
  o.enabled = cfg.get_bool("drying.enabled");
  o.pellet_enthalpy = drying.pellet_enthalpy();
  o.initial_liquid = drying.initial_liquid();
  o.solids_fraction = drying.spray_solids_fraction();
  o.tolerance = cfg.get_double("run.balance_tolerance");
  o.strict = cfg.get_bool("run.strict_balances");
  return o;
}

RunBalances::RunBalances(BalanceOptions options, bool gas_balance, std::string path)
    : options_(options), gas_balance_(gas_balance), path_(std::move(path)) {}

void RunBalances::set_start(const v1::ParticleState& particles) {
  start_liquid_ = 0;
  for (int i = 0; i < particles.diameter_size(); ++i) {
    const double d = particles.diameter(i);
    start_liquid_ +=
        options_.initial_liquid * particles.density(i) * std::numbers::pi * d * d * d / 6;
  }
}

void RunBalances::account(double dt, const v1::DryingState& drying) {
  auto& t = totals_;
  if (t.initial_liquid < 0) {
    t.initial_liquid = start_liquid_;
  }
  for (int i = 0; i < drying.spray_received_size(); ++i) {
    t.deposited += drying.spray_received(i) * dt;
  }
  for (int i = 0; i < drying.vapour_to_gas_size(); ++i) {
    t.vapour += drying.vapour_to_gas(i) * dt;
    t.heat_to_gas += drying.heat_to_gas(i) * dt;
  }
  for (int i = 0; i < drying.vapour_enthalpy_to_gas_size(); ++i) {
    t.vapour_enthalpy += drying.vapour_enthalpy_to_gas(i) * dt;
  }
  t.spray_enthalpy += drying.spray_enthalpy() * dt;
  t.overspray += drying.overspray() * dt;
  t.sprayed = t.deposited + t.overspray;
}

void RunBalances::open() {
  csv_ = std::make_unique<std::ofstream>(path_);
  *csv_ << "time_s,solution_sprayed_kg,overspray_kg,solution_deposited_kg,"
           "solvent_deposited_kg,initial_liquid_kg,liquid_on_pellets_kg,"
           "coating_on_pellets_kg,vapour_released_kg,heat_to_gas_J,"
           "solvent_residual_kg";
  if (gas_balance_) {
    // Global balances with the gas (fv with scalars): the gas side from cfd-node's
    // GasBalance, as changes since the start; vapour in the gas counted at the
    // drying-node's vapour_reference_enthalpy h_r per kg. Solvent:
    //   initial liquid + solvent deposited + vapour in through the inlets
    //     = liquid on pellets + (gas vapour - initial) + vapour out through the outlets
    // Energy (J, reference 0 degC liquid / T_ref gas):
    //   pellets' initial enthalpy + spray enthalpy + inlet enthalpy
    //     = pellets' enthalpy + gas enthalpy change + outlet enthalpy
    // with inlet/outlet enthalpy = sensible + h_r x vapour.
    *csv_ << ",gas_vapour_change_kg,inlet_vapour_kg,outlet_vapour_kg,"
             "gas_exchange_vapour_kg,global_solvent_residual_kg,"
             "pellet_initial_enthalpy_J,pellet_enthalpy_J,spray_enthalpy_J,"
             "vapour_enthalpy_released_J,gas_sensible_change_J,gas_latent_change_J,"
             "inlet_enthalpy_J,outlet_enthalpy_J,gas_exchange_heat_J,"
             "vapour_reference_enthalpy_J_kg,global_energy_residual_J";
  }
  *csv_ << "\n";
  csv_->precision(17);
}

std::vector<std::string> RunBalances::write(double time, std::uint64_t step, std::uint64_t frame,
                                            const v1::DryingState& drying, const v1::GasFields& gas,
                                            std::string& failure) {
  if (!options_.enabled) {
    return {};
  }
  if (!csv_) {
    open();
  }
  auto& out = *csv_;
  const auto& t = totals_;
  double liquid = 0, coating = 0;
  for (int i = 0; i < drying.liquid_mass_size(); ++i) {
    liquid += drying.liquid_mass(i);
    coating += drying.coating_mass(i);
  }
  const double solvent_in = t.deposited * (1 - options_.solids_fraction);
  const double init = std::max(t.initial_liquid, 0.0);
  const double residual = (init + solvent_in) - (liquid + t.vapour);
  out << time << ',' << t.sprayed << ',' << t.overspray << ',' << t.deposited << ',' << solvent_in
      << ',' << init << ',' << liquid << ',' << coating << ',' << t.vapour << ',' << t.heat_to_gas
      << ',' << residual;
  // What each balance has seen pass (balance_check.hpp): the magnitudes of its terms.
  std::vector<Balance> checks;
  checks.push_back(
      {"solvent (pellets)", "kg", residual, init + solvent_in + liquid + std::abs(t.vapour)});
  const double e0 = drying.initial_enthalpy(), e1 = drying.pellet_enthalpy();
  if (options_.pellet_enthalpy) {
    // The pellets' own energy: initial + spray - heat and vapour enthalpy given = now.
    const double e_res = e0 + t.spray_enthalpy - t.heat_to_gas - t.vapour_enthalpy - e1;
    checks.push_back({"energy (pellets)", "J", e_res,
                      std::abs(e0) + std::abs(t.spray_enthalpy) + std::abs(t.heat_to_gas) +
                          std::abs(t.vapour_enthalpy) + std::abs(e1)});
  }
  if (gas_balance_) {
    const auto& g = gas.balance();
    const double hr = drying.vapour_reference_enthalpy();
    const double dvap = g.vapour_content() - g.initial_vapour_content();
    const double inlet_v = g.inlet_vapour();
    const double outlet_v = g.outlet_vapour();
    const double solvent_residual = (init + solvent_in + inlet_v) - (liquid + dvap + outlet_v);
    const double dsens = g.heat_content() - g.initial_heat_content();
    const double inlet_h = g.inlet_heat() + hr * inlet_v;
    const double outlet_h = g.outlet_heat() + hr * outlet_v;
    const double e_in = e0 + t.spray_enthalpy + inlet_h;
    const double e_now = e1 + dsens + hr * dvap + outlet_h;
    out << ',' << dvap << ',' << inlet_v << ',' << outlet_v << ',' << g.exchange_vapour() << ','
        << solvent_residual << ',' << e0 << ',' << e1 << ',' << t.spray_enthalpy << ','
        << t.vapour_enthalpy << ',' << dsens << ',' << hr * dvap << ',' << inlet_h << ','
        << outlet_h << ',' << g.exchange_heat() << ',' << hr << ',' << e_in - e_now;
    checks.push_back({"solvent (pellets + gas)", "kg", solvent_residual,
                      init + solvent_in + inlet_v + liquid + std::abs(dvap) + outlet_v +
                          std::abs(g.vapour_content())});
    checks.push_back({"energy (pellets + gas)", "J", e_in - e_now,
                      std::abs(e0) + std::abs(t.spray_enthalpy) + std::abs(inlet_h) + std::abs(e1) +
                          std::abs(dsens) + std::abs(hr * dvap) + std::abs(outlet_h) +
                          std::abs(g.heat_content()) + std::abs(g.initial_heat_content())});
  }
  out << '\n';
  out.flush();
  if (!watch_) {
    watch_.emplace(options_.tolerance);
  }
  std::vector<std::string> failing;
  auto warnings = watch_->check(checks, {frame, step, time}, &failing);
  if (!failing.empty() && options_.strict) {
    failure = failing.front() + " (run.strict_balances)";
  }
  return warnings;
}

void RunBalances::resume(std::uint64_t bytes, std::uint64_t step) {
  csv_ = cut_csv(path_, bytes, step, 17);
}

std::uint64_t file_bytes(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : static_cast<std::uint64_t>(n);
}

std::unique_ptr<std::ofstream> cut_csv(const std::string& path, std::uint64_t bytes,
                                       std::uint64_t step, int precision) {
  namespace fs = std::filesystem;
  if (bytes == 0) {
    std::error_code ec;
    fs::remove(path, ec);  // created after the checkpoint: written afresh
    return nullptr;
  }
  if (file_bytes(path) < bytes) {
    throw RunFailure{"coupler", step,
                     "cannot restart: " + path + " is shorter than at the checkpoint", kFailure};
  }
  fs::resize_file(path, bytes);
  auto out = std::make_unique<std::ofstream>(path, std::ios::app);
  out->precision(precision);
  return out;
}

}  // namespace wurster::coupler
