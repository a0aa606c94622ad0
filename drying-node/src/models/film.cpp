// drying.model film: FilmDrying (film_drying.hpp) and the spray cone (spray.hpp) behind the
// DryingModel interface, and the film kernels built from the run config (film_config.hpp).
#include <algorithm>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "wurster/drying/drying_checkpoint.hpp"
#include "wurster/drying/drying_model.hpp"
#include "wurster/drying/film_config.hpp"
#include "wurster/geometry/vessel_config.hpp"
#include "wurster/node/node_runtime.hpp"

namespace wurster::drying {

FilmParameters film_parameters(const config::Config& cfg) {
  FilmParameters p;
  p.solvent = Solvent::by_name(cfg.get_string("drying.film.solvent"));
  p.correlation = transfer_correlation_by_name(cfg.get_string("drying.film.transfer"));
  p.ranz_marshall_coefficient = cfg.get_double("drying.film.ranz_marshall.coefficient");
  p.pressure = cfg.get_double("drying.film.pressure");
  p.core_heat_capacity = cfg.get_double("drying.heat_capacity");
  p.polymer_heat_capacity = cfg.get_double("drying.film.polymer_heat_capacity");
  p.polymer_density = cfg.get_double("drying.film.polymer_density");
  p.isotherm.k = cfg.get_double("drying.film.isotherm_k");
  p.isotherm.n = cfg.get_double("drying.film.isotherm_n");
  p.isotherm.critical_activity = cfg.get_double("drying.film.critical_activity");
  p.initial_temperature = cfg.get_double("drying.initial_temperature");
  p.initial_liquid = cfg.get_double("drying.film.initial_liquid");
  p.initial_coating = cfg.get_double("drying.film.initial_coating");
  p.polymer_fraction = cfg.get_double("drying.spray.polymer_fraction");
  p.spray_temperature = cfg.get_double("drying.spray.temperature");
  return p;
}

SprayModel spray_model(const config::Config& cfg) {
  // The cone is geometry.spray_cone.* (docs/models/spray-cone.md), read as the analysis does.
  return SprayModel(geometry::spray_cone(cfg),
                    cfg.get_bool("drying.spray.shielding") ? Shielding::kRayCast : Shielding::kNone,
                    static_cast<int>(cfg.get_int("drying.spray.resolution")));
}

double spray_rate(const config::Config& cfg) {
  return cfg.get_double("drying.spray.rate") * 1e-3 / 60.0;  // g/min -> kg/s
}

/// Spray wetting, film drying and coating growth; the spray cone of drying.spray applied to
/// the pellet positions the coupler sends.
class FilmModel final : public DryingModel {
 public:
  explicit FilmModel(const config::Config& cfg)
      : film_(film_parameters(cfg)),
        spray_(spray_model(cfg)),
        spray_rate_(spray_rate(cfg)),
        coating_size_threshold_(cfg.get_double("drying.coating.size_threshold")) {}
  // Vapour in the gas is counted at h_v(T_r), T_r the wet bulb of the gas solver's inlet
  // air: set by the first advance with pellets (reference_temperature()).

  void advance(const v1::DryingAdvance& a, v1::DryingState& state) override {
    const auto n = static_cast<std::size_t>(a.count());
    v1::DryingState* s = &state;
    // Absent per-particle arrays (older coupler) mean: dry gas, dilute, no spray.
    std::vector<double> zeros(n, 0.0), ones(n, 1.0);
    auto field = [n](const google::protobuf::RepeatedField<double>& f,
                     const std::vector<double>& fallback) -> std::span<const double> {
      return f.size() == 0 && n > 0
                 ? std::span<const double>(fallback)
                 : std::span<const double>(f.data(), static_cast<std::size_t>(f.size()));
    };
    // Spray: the coupler's per-particle spray_flux plus this node's own spray cone, applied
    // to the particle positions when the coupler sends them.
    std::vector<double> spray(n, 0.0);
    if (a.spray_flux_size() != 0) {
      std::copy(a.spray_flux().begin(), a.spray_flux().end(), spray.begin());
    }
    double overspray = 0.0;
    if (spray_rate_ > 0.0 && a.position_size() != 0) {
      const auto dep = spray_.distribute(
          spray_rate_, {a.position().data(), static_cast<std::size_t>(a.position_size())},
          {a.diameter().data(), n});
      for (std::size_t i = 0; i < n; ++i) {
        spray[i] += dep.rate[i];
      }
      overspray = dep.overspray;
    }
    s->mutable_vapour_enthalpy_to_gas()->Resize(static_cast<int>(n), 0.0);
    const double spray_enthalpy_before = film_.totals().spray_enthalpy;
    if (a.exchange_imposed()) {
      // Implicit exchange (film_drying.hpp): apply what the gas received, hand out the
      // conductances for the next step.
      std::vector<ExchangeCoefficients> coef(n);
      film_.advance_imposed(a.dt(), {a.id().data(), n}, {a.diameter().data(), n},
                            {a.density().data(), n}, {a.gas_temperature().data(), n},
                            field(a.vapour_fraction(), zeros), field(a.gas_fraction(), ones),
                            {a.reynolds().data(), n}, spray, field(a.heat_exchanged(), zeros),
                            field(a.vapour_exchanged(), zeros),
                            {s->mutable_vapour_enthalpy_to_gas()->mutable_data(), n}, coef);
      const double h_ref = vapour_enthalpy(film_.parameters(), reference_temperature(a));
      s->set_vapour_reference_enthalpy(h_ref);
      for (std::size_t i = 0; i < n; ++i) {
        const int k = static_cast<int>(i);
        s->set_heat_to_gas(k, a.heat_exchanged_size() != 0 ? a.heat_exchanged(k) : 0.0);
        s->set_vapour_to_gas(k, a.vapour_exchanged_size() != 0 ? a.vapour_exchanged(k) : 0.0);
        s->add_heat_conductance(coef[i].heat_conductance);
        s->add_surface_temperature(coef[i].surface_temperature);
        s->add_mass_conductance(coef[i].mass_conductance);
        s->add_surface_vapour_fraction(coef[i].surface_vapour_fraction);
        s->add_vapour_enthalpy(coef[i].vapour_enthalpy - h_ref);
      }
    } else {
      film_.advance(a.dt(), {a.id().data(), n}, {a.diameter().data(), n}, {a.density().data(), n},
                    {a.gas_temperature().data(), n}, field(a.vapour_fraction(), zeros),
                    field(a.gas_fraction(), ones), {a.reynolds().data(), n}, spray,
                    {s->mutable_heat_to_gas()->mutable_data(), n},
                    {s->mutable_vapour_to_gas()->mutable_data(), n},
                    {s->mutable_vapour_enthalpy_to_gas()->mutable_data(), n});
    }
    s->set_spray_enthalpy((film_.totals().spray_enthalpy - spray_enthalpy_before) / a.dt());
    double enthalpy = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& st = film_.state(a.id(static_cast<int>(i)));
      s->add_temperature(st.temperature);
      s->add_liquid_mass(st.solvent_mass);
      s->add_coating_mass(st.polymer_mass);
      s->add_film_thickness(film_thickness(film_.parameters(), st));
      s->add_spray_received(spray[i]);
      enthalpy += pellet_enthalpy(film_.parameters(), st);
    }
    s->set_pellet_enthalpy(enthalpy);
    s->set_initial_enthalpy(film_.totals().initial_enthalpy);
    s->set_overspray(overspray);
  }

  // Implicit exchange (advance_imposed), enthalpy bookkeeping, a liquid film and a coating.
  [[nodiscard]] v1::DryingReport report() const override {
    const FilmParameters& p = film_.parameters();
    v1::DryingReport r;
    r.set_implicit_exchange(true);
    r.set_pellet_enthalpy(true);
    r.set_initial_temperature(p.initial_temperature);
    r.set_initial_liquid(p.initial_liquid);
    r.set_spray_solids_fraction(p.polymer_fraction);
    r.set_coating_density(p.polymer_density);
    if (coating_size_threshold_ > 0.0) r.add_coating_class_edge(coating_size_threshold_);
    return r;
  }
  void save_state(const std::string& file) const override { save_film_state(film_, file); }
  void load_state(const std::string& file) override { load_film_state(film_, file); }

 private:
  FilmDrying film_;
  SprayModel spray_;
  double spray_rate_ = 0.0;  // kg/s of solution
  // m, drying.coating.size_threshold: the coating is reported in classes below and above it
  // (0: one class).
  double coating_size_threshold_ = 0.0;
  // Vapour in the gas is counted at h_v(T_r) per kg (coupler balance; the fv gas has a
  // fixed mass and c_p, so the vapour adds no mass that would carry sensible heat). Its
  // error in the gas temperature is c_p,v (T_gas - T_r) per kg of vapour added; T_r = the
  // wet-bulb temperature of the inlet air (Nu = Sh = 2, docs/models/drying.md, wet bulb),
  // where wet pellets and the gas leaving them tend, makes it small where the evaporation
  // is. The inlet air comes with every advance (the gas solver's, through the coupler); with
  // Nu = Sh = 2 both conductances scale as 1/d, so the wet bulb does not depend on the
  // diameter: the smallest pellet's is used. Fixed at the first advance with pellets.
  double reference_temperature(const v1::DryingAdvance& a) {
    if (vapour_reference_temperature_ || a.count() == 0) {
      return vapour_reference_temperature_.value_or(kReferenceTemperature);
    }
    if (!(a.inlet_temperature() > 0.0)) {
      throw node::NodeError("drying_advance.inlet_temperature",
                            "must be > 0 K (the gas solver's inlet air, from its Ready), got " +
                                std::to_string(a.inlet_temperature()));
    }
    if (!(a.inlet_vapour_fraction() >= 0.0 && a.inlet_vapour_fraction() < 1.0)) {
      throw node::NodeError("drying_advance.inlet_vapour_fraction",
                            "must be in [0, 1), got " + std::to_string(a.inlet_vapour_fraction()));
    }
    const GasSeen inlet{a.inlet_temperature(), a.inlet_vapour_fraction(), 1.0, 0.0};
    const double d = *std::min_element(a.diameter().begin(), a.diameter().end());
    vapour_reference_temperature_ = wet_bulb_temperature(film_.parameters(), d, inlet);
    std::cerr << "[drying-node] vapour in the gas counted at h_v(" << *vapour_reference_temperature_
              << " K), the wet bulb of the inlet air\n";
    return *vapour_reference_temperature_;
  }
  std::optional<double> vapour_reference_temperature_;  // K, once set
};

std::unique_ptr<DryingModel> make_model(const FilmModel* /*tag*/, const config::Config& cfg) {
  return std::make_unique<FilmModel>(cfg);
}

}  // namespace wurster::drying
