// drying-node: per-particle heat, liquid and coating state. See --help.
//
// Coupled: `drying-node --connect ENDPOINT` serves DryingAdvance -> DryingState for the
// model drying.model names (lumped_heat or film).
// Drying only: `drying-node --standalone CONFIG [--out FILE.csv] [--set key=value]...`
// integrates the pellets of the config's lattice, fixed in place, in the prescribed gas of
// cfd.prescribed (temperature, vapour fraction, velocity = slip velocity), with the spray
// cone applied to their positions, and writes a CSV of the pellet states.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "wurster/cli/cli.hpp"
#include "wurster/config/schema.hpp"
#include "wurster/drying/drying_checkpoint.hpp"
#include "wurster/drying/film_drying.hpp"
#include "wurster/drying/lumped_heat.hpp"
#include "wurster/drying/spray.hpp"
#include "wurster/geometry/vessel_config.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/node/node_runtime.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace {

namespace v1 = wurster::v1;
namespace dry = wurster::drying;

dry::FilmParameters film_parameters(const wurster::config::Config& cfg) {
  dry::FilmParameters p;
  p.solvent = dry::Solvent::by_name(cfg.get_string("drying.film.solvent"));
  p.correlation = dry::transfer_correlation_by_name(cfg.get_string("drying.film.transfer"));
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

dry::SprayModel spray_model(const wurster::config::Config& cfg) {
  return dry::SprayModel(
      wurster::geometry::spray_cone(cfg),
      cfg.get_bool("drying.spray.shielding") ? dry::Shielding::kRayCast : dry::Shielding::kNone,
      static_cast<int>(cfg.get_int("drying.spray.resolution")));
}

/// Spray rate of the config, kg/s of solution.
double spray_rate(const wurster::config::Config& cfg) {
  return cfg.get_double("drying.spray.rate") * 1e-3 / 60.0;  // g/min -> kg/s
}

class DryingNode final : public wurster::node::NodeLogic {
 public:
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_DRYING; }
  [[nodiscard]] std::vector<std::string> capabilities() const override {
    return {"model:lumped_heat", "model:film"};
  }
  v1::Ready init(const wurster::config::Config& cfg) override {
    const std::string& model = cfg.get_string("drying.model");
    if (model == "film") {
      film_ = std::make_unique<dry::FilmDrying>(film_parameters(cfg));
      spray_ = std::make_unique<dry::SprayModel>(spray_model(cfg));
      spray_rate_ = spray_rate(cfg);
      // Vapour in the gas is counted at h_v(T_r), T_r the wet bulb of the gas solver's inlet
      // air: set by the first advance with pellets (reference_temperature()).
    } else {
      wurster::drying::GasProperties gas;
      gas.conductivity = cfg.get_double("gas.conductivity");
      gas.heat_capacity = cfg.get_double("gas.heat_capacity");
      gas.viscosity = cfg.get_double("gas.viscosity");
      lumped_ = std::make_unique<dry::LumpedHeat>(gas, cfg.get_double("drying.heat_capacity"),
                                                  cfg.get_double("drying.initial_temperature"));
    }
    v1::Ready ready;
    ready.mutable_drying()->set_count(0);
    return ready;
  }
  v1::Envelope handle(const v1::Envelope& request) override {
    if (!request.has_drying_advance()) {
      throw wurster::node::NodeError("envelope.payload",
                                     "drying-node serves drying_advance only, got " +
                                         wurster::messages::payload_name(request));
    }
    const auto& a = request.drying_advance();
    const auto n = static_cast<std::size_t>(a.count());
    v1::Envelope reply;
    auto* s = reply.mutable_drying_state();
    s->set_count(a.count());
    s->mutable_id()->CopyFrom(a.id());
    s->mutable_heat_to_gas()->Resize(static_cast<int>(n), 0.0);
    s->mutable_vapour_to_gas()->Resize(static_cast<int>(n), 0.0);
    try {
      if (film_) {
        handle_film(a, n, s);
      } else {
        lumped_->advance(a.dt(), {a.id().data(), n}, {a.diameter().data(), n},
                         {a.density().data(), n}, {a.gas_temperature().data(), n},
                         {a.reynolds().data(), n}, {s->mutable_heat_to_gas()->mutable_data(), n});
        for (std::size_t i = 0; i < n; ++i) {
          s->add_temperature(lumped_->temperature(a.id(static_cast<int>(i))));
          s->add_liquid_mass(0.0);
          s->add_coating_mass(0.0);
        }
      }
    } catch (const std::invalid_argument& e) {
      throw wurster::node::NodeError("drying_advance", e.what());
    }
    return reply;
  }
  std::vector<std::string> checkpoint(const std::string& dir) override {
    const std::string file = dir + "/drying.state";
    if (film_) {
      dry::save_film_state(*film_, file);
    } else {
      dry::save_lumped_state(*lumped_, file);
    }
    return {"drying.state"};
  }
  v1::Ready restore(const std::string& dir) override {
    const std::string file = dir + "/drying.state";
    if (film_) {
      dry::load_film_state(*film_, file);
    } else {
      dry::load_lumped_state(*lumped_, file);
    }
    v1::Ready ready;
    ready.mutable_drying()->set_count(0);
    return ready;
  }

 private:
  void handle_film(const v1::DryingAdvance& a, std::size_t n, v1::DryingState* s) {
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
      const auto dep = spray_->distribute(
          spray_rate_, {a.position().data(), static_cast<std::size_t>(a.position_size())},
          {a.diameter().data(), n});
      for (std::size_t i = 0; i < n; ++i) {
        spray[i] += dep.rate[i];
      }
      overspray = dep.overspray;
    }
    s->mutable_vapour_enthalpy_to_gas()->Resize(static_cast<int>(n), 0.0);
    const double spray_enthalpy_before = film_->totals().spray_enthalpy;
    if (a.exchange_imposed()) {
      // Implicit exchange (film_drying.hpp): apply what the gas received, hand out the
      // conductances for the next step.
      std::vector<dry::ExchangeCoefficients> coef(n);
      film_->advance_imposed(a.dt(), {a.id().data(), n}, {a.diameter().data(), n},
                             {a.density().data(), n}, {a.gas_temperature().data(), n},
                             field(a.vapour_fraction(), zeros), field(a.gas_fraction(), ones),
                             {a.reynolds().data(), n}, spray, field(a.heat_exchanged(), zeros),
                             field(a.vapour_exchanged(), zeros),
                             {s->mutable_vapour_enthalpy_to_gas()->mutable_data(), n}, coef);
      const double h_ref = dry::vapour_enthalpy(film_->parameters(), reference_temperature(a));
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
      film_->advance(a.dt(), {a.id().data(), n}, {a.diameter().data(), n}, {a.density().data(), n},
                     {a.gas_temperature().data(), n}, field(a.vapour_fraction(), zeros),
                     field(a.gas_fraction(), ones), {a.reynolds().data(), n}, spray,
                     {s->mutable_heat_to_gas()->mutable_data(), n},
                     {s->mutable_vapour_to_gas()->mutable_data(), n},
                     {s->mutable_vapour_enthalpy_to_gas()->mutable_data(), n});
    }
    s->set_spray_enthalpy((film_->totals().spray_enthalpy - spray_enthalpy_before) / a.dt());
    double enthalpy = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& st = film_->state(a.id(static_cast<int>(i)));
      s->add_temperature(st.temperature);
      s->add_liquid_mass(st.solvent_mass);
      s->add_coating_mass(st.polymer_mass);
      s->add_film_thickness(dry::film_thickness(film_->parameters(), st));
      s->add_spray_received(spray[i]);
      enthalpy += dry::pellet_enthalpy(film_->parameters(), st);
    }
    s->set_pellet_enthalpy(enthalpy);
    s->set_initial_enthalpy(film_->totals().initial_enthalpy);
    s->set_overspray(overspray);
  }

  std::unique_ptr<dry::LumpedHeat> lumped_;
  std::unique_ptr<dry::FilmDrying> film_;
  std::unique_ptr<dry::SprayModel> spray_;
  double spray_rate_ = 0.0;  // kg/s of solution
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
      return vapour_reference_temperature_.value_or(dry::kReferenceTemperature);
    }
    if (!(a.inlet_temperature() > 0.0)) {
      throw wurster::node::NodeError(
          "drying_advance.inlet_temperature",
          "must be > 0 K (the gas solver's inlet air, from its Ready), got " +
              std::to_string(a.inlet_temperature()));
    }
    if (!(a.inlet_vapour_fraction() >= 0.0 && a.inlet_vapour_fraction() < 1.0)) {
      throw wurster::node::NodeError(
          "drying_advance.inlet_vapour_fraction",
          "must be in [0, 1), got " + std::to_string(a.inlet_vapour_fraction()));
    }
    const dry::GasSeen inlet{a.inlet_temperature(), a.inlet_vapour_fraction(), 1.0, 0.0};
    const double d = *std::min_element(a.diameter().begin(), a.diameter().end());
    vapour_reference_temperature_ = dry::wet_bulb_temperature(film_->parameters(), d, inlet);
    std::cerr << "[drying-node] vapour in the gas counted at h_v(" << *vapour_reference_temperature_
              << " K), the wet bulb of the inlet air\n";
    return *vapour_reference_temperature_;
  }
  std::optional<double> vapour_reference_temperature_;  // K, once set
};

// Drying only: the pellets of dem.insertion.lattice, fixed in place, in the gas of
// cfd.prescribed (temperature, vapour_fraction; the gas velocity is the slip velocity),
// sprayed by the cone of drying.spray, with drying.model film, for run.end_time in steps of
// run.coupling_dt. Writes one CSV row per pellet every run.output_interval and prints the
// solvent and energy balances.
int standalone(const std::string& config_path, const std::string& out_path,
               const std::vector<std::string>& sets) {
  try {
    auto cfg = wurster::runconfig::load_run_config(config_path, sets);
    if (cfg.get_string("drying.model") != "film") {
      throw wurster::config::ConfigError("drying.model: standalone mode needs 'film'");
    }
    // Pellets on the insertion lattice.
    const auto count = cfg.get_int3("dem.insertion.lattice.count");
    const auto origin = cfg.get_vec3("dem.insertion.lattice.origin");
    const auto spacing = cfg.get_vec3("dem.insertion.lattice.spacing");
    const double d = cfg.get_double("dem.particle.diameter");
    const double rho_p = cfg.get_double("dem.particle.density");
    std::vector<std::uint64_t> ids;
    std::vector<double> pos;
    for (std::int64_t k = 0; k < count[2]; ++k)
      for (std::int64_t j = 0; j < count[1]; ++j)
        for (std::int64_t i = 0; i < count[0]; ++i) {
          ids.push_back(ids.size());
          pos.push_back(origin[0] + static_cast<double>(i) * spacing[0]);
          pos.push_back(origin[1] + static_cast<double>(j) * spacing[1]);
          pos.push_back(origin[2] + static_cast<double>(k) * spacing[2]);
        }
    const std::size_t n = ids.size();
    std::vector<double> diam(n, d), dens(n, rho_p);
    // Prescribed gas; pellets at rest, so the slip speed is the gas speed.
    const auto u = cfg.get_vec3("cfd.prescribed.velocity");
    const double w = cfg.get_string("cfd.prescribed.profile") == "uniform"
                         ? std::hypot(u[0], u[1], u[2])
                         : cfg.get_double("cfd.prescribed.mean_velocity");
    const double re = cfg.get_double("gas.density") * d * w / cfg.get_double("gas.viscosity");
    std::vector<double> tg(n, cfg.get_double("cfd.prescribed.temperature"));
    std::vector<double> yv(n, cfg.get_double("cfd.prescribed.vapour_fraction"));
    std::vector<double> eps(n, 1.0), rey(n, re);
    const auto spray = spray_model(cfg).distribute(spray_rate(cfg), pos, diam);
    std::cerr << "[drying-node] standalone: " << n << " pellets, " << spray.receivers
              << " in the spray cone, " << spray.deposited * 6e4 << " g/min deposited, "
              << spray.overspray * 6e4 << " g/min overspray, Re_s = " << re << "\n";

    dry::FilmDrying model(film_parameters(cfg));
    const double dt = cfg.get_double("run.coupling_dt");
    const double end = cfg.get_double("run.end_time");
    const double every = cfg.get_double("run.output_interval");
    std::ofstream csv(out_path);
    if (!csv) throw std::runtime_error("cannot write " + out_path);
    csv << "time_s,id,x_m,y_m,z_m,temperature_K,solvent_kg,coating_kg,film_thickness_m,"
           "spray_kg_s,heat_to_gas_W,vapour_to_gas_kg_s\n";
    csv.precision(10);
    std::vector<double> q(n), mv(n);
    model.ensure(ids, diam, dens);
    const auto steps = static_cast<std::int64_t>(std::llround(end / dt));
    double next_out = 0.0;
    for (std::int64_t step = 0; step <= steps; ++step) {
      const double t = static_cast<double>(step) * dt;
      if (step > 0) {
        model.advance(dt, ids, diam, dens, tg, yv, eps, rey, spray.rate, q, mv, {});
      }
      if (step == 0 || t + 0.5 * dt >= next_out || step == steps) {
        for (std::size_t i = 0; i < n; ++i) {
          const auto& st = model.state(ids[i]);
          csv << t << ',' << ids[i] << ',' << pos[3 * i] << ',' << pos[3 * i + 1] << ','
              << pos[3 * i + 2] << ',' << st.temperature << ',' << st.solvent_mass << ','
              << st.polymer_mass << ',' << dry::film_thickness(model.parameters(), st) << ','
              << spray.rate[i] << ',' << q[i] << ',' << mv[i] << '\n';
        }
        next_out = t + every;
      }
    }
    const auto& tot = model.totals();
    double solvent = 0.0, energy = 0.0;
    for (const auto& [id, st] : model.states()) {
      solvent += st.solvent_mass;
      energy += dry::pellet_enthalpy(model.parameters(), st);
    }
    const double solvent_in = tot.initial_solvent + tot.sprayed_solvent;
    const double energy_in = tot.initial_enthalpy + tot.spray_enthalpy;
    std::cerr << "[drying-node] standalone: solvent on pellets " << solvent << " kg + vapour "
              << tot.vapour << " kg = " << solvent + tot.vapour << " kg; initial + sprayed "
              << solvent_in << " kg\n"
              << "[drying-node] standalone: pellet enthalpy " << energy << " J + vapour "
              << tot.vapour_enthalpy << " J + heat to gas " << tot.heat_to_gas
              << " J = " << energy + tot.vapour_enthalpy + tot.heat_to_gas
              << " J; initial + sprayed " << energy_in << " J\n"
              << "[drying-node] standalone: wrote " << out_path << "\n";
    return 0;
  } catch (const wurster::config::ConfigError& e) {
    std::cerr << "drying-node: " << e.what() << "\n";
    return wurster::node::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "drying-node: " << e.what() << "\n";
    return wurster::node::kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // A write to a pipe or socket whose reader is gone (a peer process died; output piped into a
  // program that quit) must fail with EPIPE, which is reported, and not kill the process
  // with SIGPIPE before it can say anything.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{
      "drying-node: pellet drying and coating (drying.model). Serves a coupler "
      "(--connect, as `wurster run` starts it) or runs drying alone (--standalone: the "
      "pellets of dem.insertion.lattice fixed in the gas of cfd.prescribed, sprayed by "
      "drying.spray, drying.model film), writing one CSV row per pellet every "
      "run.output_interval and printing the solvent and energy balances.",
      "drying-node"};
  wurster::cli::init(app);
  wurster::node::NodeOptions node_options;
  node_options.channel.name = "drying-node";
  auto* connect = wurster::node::add_node_options(app, node_options);
  std::string config, out_path = "drying.csv";
  std::vector<std::string> sets;
  auto* alone = app.add_option("--standalone", config, "Run the drying of CONFIG without a coupler")
                    ->type_name("CONFIG")
                    ->excludes(connect);
  app.add_option("--out", out_path, "CSV file of --standalone")
      ->type_name("FILE")
      ->capture_default_str()
      ->needs(alone);
  wurster::cli::add_set(app, sets)->needs(alone);
  if (const auto rc = wurster::cli::parse(app, argc, argv)) return *rc;
  if (*alone) return standalone(config, out_path, sets);
  DryingNode node;
  return wurster::node::run_node(node_options, node);
}
