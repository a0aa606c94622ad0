#pragma once
// The registration of the drying models (drying.model) and of the Nusselt and Sherwood
// correlations (drying.film.transfer): name, one-line doc with the paper and equation, and
// parameter block of each. Standard library only and header-only, so that the config schema
// (libs/runconfig) offers the same names and parameter keys as drying-node without linking
// it (like libs/contact_models).
//
// A model's parameters become the config keys drying.<model>.<param> (a correlation's
// drying.film.<correlation>.<param>), with the default, unit, doc and range declared here,
// active only when that model is chosen. Adding a drying model (README, "Adding a drying
// model"): its own file drying-node/src/models/NAME.cpp (a DryingModel, drying_model.hpp,
// and its make_model), its entry in visit_drying_models() below, and its regression entry
// in drying-node/tests/drying_node_tests.cpp.

#include <memory>
#include <string>
#include <vector>

namespace wurster::config {
class Config;
}

namespace wurster::drying {

/// One model parameter (a double), declared by the model itself.
struct ModelParam {
  std::string name;          ///< key inside the model's parameter block
  double default_value = 0;  ///< default
  std::string unit;          ///< SI unit, "" if dimensionless
  std::string doc;           ///< one-line documentation
  double min = 0;            ///< inclusive lower bound
  double max = 0;            ///< inclusive upper bound
};

/// One registered model or correlation.
struct ModelInfo {
  std::string name;                ///< the config name
  std::string doc;                 ///< one line, with the paper and equation (or the doc file)
  std::vector<ModelParam> params;  ///< its parameter block
};

class DryingModel;      // drying_model.hpp
class LumpedHeatModel;  // drying-node/src/models/lumped_heat.cpp
class FilmModel;        // drying-node/src/models/film.cpp

/// Factories, one per model, chosen by the type of the (null) tag: defined in the model's
/// own file, called only by drying-node's make_drying_model (drying_model.hpp).
[[nodiscard]] std::unique_ptr<DryingModel> make_model(const LumpedHeatModel* tag,
                                                      const config::Config& cfg);
[[nodiscard]] std::unique_ptr<DryingModel> make_model(const FilmModel* tag,
                                                      const config::Config& cfg);

/// Calls visit(info, tag) for every drying model, in order (the first is the default);
/// tag is a null pointer of the model's type, for make_model. The schema looks at the info
/// only, so it never needs the types or the factories.
template <class Visit>
void visit_drying_models(Visit&& visit) {
  visit(ModelInfo{"lumped_heat",
                  "pellet temperature from convective heat transfer, no liquid: dT/dt = h A "
                  "(T_g - T) / (m c_p), h from Ranz-Marshall (1952) Nu = 2 + 0.6 Re^1/2 Pr^1/3 "
                  "(docs/models/drying.md)",
                  {}},
        static_cast<const LumpedHeatModel*>(nullptr));
  visit(ModelInfo{"film",
                  "spray wetting, two-stage film drying and coating growth, keys drying.film.*, "
                  "drying.spray.*, drying.coating.* (docs/models/drying.md)",
                  {}},
        static_cast<const FilmModel*>(nullptr));
}

/// The drying models' infos, in order (built once).
[[nodiscard]] inline const std::vector<ModelInfo>& drying_model_infos() {
  static const std::vector<ModelInfo> infos = [] {
    std::vector<ModelInfo> out;
    visit_drying_models(
        [&out](const ModelInfo& info, const auto* /*tag*/) { out.push_back(info); });
    return out;
  }();
  return infos;
}

/// The Nusselt (and, with Sc for Pr, Sherwood) correlations of the film model, in order (the
/// first is the default). The formulas are in transfer.hpp (transfer_number).
[[nodiscard]] inline const std::vector<ModelInfo>& transfer_correlation_infos() {
  static const std::vector<ModelInfo> infos = {
      {"gunn",
       "Gunn (1978), Int. J. Heat Mass Transfer 21:467: Nu = (7 - 10 eps + 5 eps^2)(1 + "
       "0.7 Re^0.2 Pr^1/3) + (1.33 - 2.4 eps + 1.2 eps^2) Re^0.7 Pr^1/3, uses the gas fraction "
       "(docs/models/drying.md, Gunn)",
       {}},
      {"ranz_marshall",
       "Ranz and Marshall (1952), Chem. Eng. Prog. 48:141-146: Nu = 2 + c Re^1/2 Pr^1/3 "
       "(docs/models/drying.md, Ranz-Marshall)",
       {{"coefficient", 0.6, "",
         "Coefficient c of Nu = 2 + c Re^1/2 Pr^1/3 (0.6 classic; CFDEM allows up to 1.8)", 0.0,
         1.8}}},
  };
  return infos;
}

/// Comma-separated names of `infos` (for messages).
[[nodiscard]] inline std::string model_names(const std::vector<ModelInfo>& infos) {
  std::string out;
  for (const auto& i : infos) {
    out += (out.empty() ? "" : ", ") + i.name;
  }
  return out;
}

}  // namespace wurster::drying
