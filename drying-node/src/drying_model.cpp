// make_drying_model: the registered model of drying.model (drying_models.hpp).
#include "wurster/drying/drying_model.hpp"

namespace wurster::drying {

std::unique_ptr<DryingModel> make_drying_model(const config::Config& cfg) {
  const std::string& name = cfg.get_string("drying.model");
  std::unique_ptr<DryingModel> model;
  visit_drying_models([&](const ModelInfo& info, const auto* tag) {
    if (!model && info.name == name) {
      model = make_model(tag, cfg);
    }
  });
  if (!model) {
    throw config::ConfigError("drying.model: unknown model '" + name +
                              "'; valid: " + model_names(drying_model_infos()));
  }
  return model;
}

}  // namespace wurster::drying
