// Config keys of the drying section.
#include <cmath>
#include <string>

#include "sections.hpp"
#include "wurster/drying/drying_models.hpp"

namespace wurster::runconfig::sections {

using config::Schema;

namespace {

std::vector<std::string> names_of(const std::vector<drying::ModelInfo>& infos) {
  std::vector<std::string> names;
  names.reserve(infos.size());
  for (const auto& i : infos) {
    names.push_back(i.name);
  }
  return names;
}

// "a = doc of a; b = doc of b".
std::string choice_docs(const std::vector<drying::ModelInfo>& infos) {
  std::string out;
  for (const auto& i : infos) {
    out += (out.empty() ? "" : "; ") + i.name + " = " + i.doc;
  }
  return out;
}

// PREFIX.<name>.<param> for every parameter of every entry, active when CHOICE_KEY is <name>.
void add_param_blocks(Schema& s, const std::string& prefix, const std::string& choice_key,
                      const std::vector<drying::ModelInfo>& infos) {
  for (const auto& i : infos) {
    for (const auto& p : i.params) {
      s.add_double(prefix + "." + i.name + "." + p.name, p.default_value, p.unit, p.doc, p.min,
                   p.max)
          .when = config::When{choice_key, i.name};
    }
  }
}

}  // namespace

void add_drying(Schema& s) {
  s.add_bool("drying.enabled", false, "Start the drying-node and exchange heat with the particles");
  // The models and their parameter blocks (drying.<model>.<param>) come from the drying
  // node's registration (libs/drying_models/include/wurster/drying/drying_models.hpp).
  const auto& models = drying::drying_model_infos();
  s.add_choice("drying.model", models.front().name, names_of(models),
               "Per-particle model: " + choice_docs(models));
  add_param_blocks(s, "drying", "drying.model", models);
  s.add_double("drying.initial_temperature", 293.15, "K", "Initial pellet temperature", 0.0);
  s.add_double("drying.heat_capacity", 1250.0, "J/(kg K)",
               "Pellet specific heat capacity (MCC, order of magnitude; not confirmed)", 0.0);

  // --- film model (docs/models/drying.md) ---
  const config::When film{"drying.model", "film"};
  auto positive = [&film](config::KeySpec& k) {
    k.min_exclusive = true;
    k.when = film;
  };
  s.add_choice("drying.film.solvent", "water", {"water", "ethanol"},
               "Solvent of the sprayed solution and of the pellet film (property set of "
               "docs/models/drying.md, properties)")
      .when = film;
  const auto& correlations = drying::transfer_correlation_infos();
  s.add_choice(
       "drying.film.transfer", correlations.front().name, names_of(correlations),
       "Nusselt and Sherwood correlation (Sh: Sc in place of Pr): " + choice_docs(correlations))
      .when = film;
  add_param_blocks(s, "drying.film", "drying.film.transfer", correlations);
  positive(s.add_double("drying.film.pressure", 101325.0, "Pa",
                        "Gas pressure for air density, vapour partial pressure and diffusivity",
                        0.0));
  positive(s.add_double(
      "drying.film.isotherm_k", 11.6, "",
      "Sorption isotherm a = 1 - exp(-k X^N) of the film polymer, X kg solvent per kg polymer: "
      "k (default HPMC-like order of magnitude, X = 0.06 at 50 % RH; not fitted)",
      0.0));
  positive(s.add_double("drying.film.isotherm_n", 1.0, "", "Sorption isotherm exponent N (fit it)",
                        0.0));
  s.add_double("drying.film.critical_activity", 0.99, "",
               "Isotherm activity above which the film holds free liquid (stage 1, saturated "
               "surface); below it stage 2, falling rate",
               0.0, 1.0)
      .when = film;
  s.add_double("drying.film.initial_liquid", 0.0, "kg/kg",
               "Solvent on each pellet at the start, per kg of dry core", 0.0)
      .when = film;
  s.add_double("drying.film.initial_coating", 0.0, "kg/kg",
               "Polymer (coating) on each pellet at the start, per kg of dry core", 0.0)
      .when = film;
  s.add_double("drying.film.polymer_density", 1300.0, "kg/m3",
               "Density of the dry film polymer, for the film thickness (HPMC ~1300; not "
               "confirmed)",
               0.0)
      .when = film;
  s.add_double("drying.film.polymer_heat_capacity", 1500.0, "J/(kg K)",
               "Specific heat of the film polymer (order of magnitude; not confirmed)", 0.0)
      .when = film;

  // --- spray zone (docs/cases.md, Geometry and LAB CC drying runs and The growth model) ---
  s.add_double("drying.spray.rate", 0.0, "g/min",
               "Spray rate of solution (0: no spray); the LAB CC runs use 10-18 g/min", 0.0)
      .when = film;
  s.add_double("drying.spray.polymer_fraction", 0.06, "",
               "Polymer mass fraction of the sprayed solution (6 % HPMC or EC/HPC)", 0.0, 1.0)
      .when = film;
  s.add_double("drying.spray.temperature", 293.15, "K",
               "Temperature of the solution arriving on a pellet", 0.0)
      .when = film;
  // The cone itself is geometry.spray_cone.* (docs/models/spray-cone.md).
  s.add_bool("drying.spray.shielding", true,
             "Pellets nearer the nozzle on the same ray intercept first (angular-bin ray "
             "casting); false: each pellet gets flux x projected area")
      .when = film;
  s.add_int("drying.spray.resolution", 400, "",
            "Ray-casting bins across the cone's diameter (bins ~ resolution^2 pi/4)", 8.0, 4000.0)
      .when = film;
  s.add_double("drying.coating.size_threshold", 0.0, "m",
               "Size classes of coating.csv: 0 = one class per distinct pellet diameter; > 0 = "
               "two classes, smaller / not smaller than this diameter (docs/cases.md, LAB CC "
               "coating runs: the "
               "small/large threshold of the LAB CC mixtures lies between 2.0 and 2.5 mm)",
               0.0)
      .when = film;
}

void check_drying(const config::Config& cfg) {
  if (cfg.get_string("drying.model") != "film") return;
  const double a_c = cfg.get_double("drying.film.critical_activity");
  if (!(a_c > 0.0 && a_c < 1.0)) {
    throw config::ConfigError("drying.film.critical_activity: " + std::to_string(a_c) +
                              " must lie strictly between 0 and 1");
  }
}

}  // namespace wurster::runconfig::sections
