#include "wurster/dem/contact_models.hpp"

#include <stdexcept>

namespace wurster::dem {

namespace {

std::size_t slot(SubModelKind kind) { return static_cast<std::size_t>(kind); }

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) {
    s += (s.empty() ? "" : ", ") + n;
  }
  return s;
}

int lookup(SubModelKind kind, const std::string& name) {
  const auto& reg = builtin_contact_models();
  const auto info = reg.find(kind, name);
  if (!info) {
    throw std::invalid_argument(std::string(contact_model_key(kind)) + ": unknown model '" + name +
                                "'; valid: " + join(reg.names(kind)));
  }
  return info->value;
}

}  // namespace

void ContactModelRegistry::add(SubModelKind kind, SubModelInfo info) {
  if (find(kind, info.name)) {
    throw std::logic_error("contact sub-model '" + info.name + "' registered twice");
  }
  models_[slot(kind)].push_back(std::move(info));
}

const std::vector<SubModelInfo>& ContactModelRegistry::models(SubModelKind kind) const {
  return models_[slot(kind)];
}

std::vector<std::string> ContactModelRegistry::names(SubModelKind kind) const {
  std::vector<std::string> out;
  for (const auto& m : models_[slot(kind)]) {
    out.push_back(m.name);
  }
  return out;
}

std::optional<SubModelInfo> ContactModelRegistry::find(SubModelKind kind,
                                                       const std::string& name) const {
  for (const auto& m : models_[slot(kind)]) {
    if (m.name == name) {
      return m;
    }
  }
  return std::nullopt;
}

void register_builtin_contact_models(ContactModelRegistry& r) {
  using K = SubModelKind;
  r.add(K::kNormal,
        {"hertz", "Hertz F = 4/3 E* sqrt(R*) delta^3/2 (docs/models/contact.md, normal models)",
         static_cast<int>(NormalModel::kHertz)});
  r.add(K::kNormal, {"linear", "Linear spring F = k_n delta (Cundall & Strack 1979), k_n given",
                     static_cast<int>(NormalModel::kLinear)});
  r.add(K::kDamping, {"tsuji",
                      "Tsuji et al. 1992, eta = alpha(e) sqrt(m* K) delta^1/4 "
                      "(docs/models/contact.md, damping); hertz only",
                      static_cast<int>(DampingModel::kTsuji)});
  r.add(K::kDamping, {"linear_viscous",
                      "Constant eta = 2 |ln e| sqrt(m* k_n) / sqrt(ln^2 e + pi^2), exact e for a "
                      "linear spring-dashpot; linear only",
                      static_cast<int>(DampingModel::kLinearViscous)});
  r.add(K::kDamping, {"none", "No dissipation (elastic contacts, e = 1)",
                      static_cast<int>(DampingModel::kNone)});
  r.add(K::kTangential, {"history",
                         "Tangential spring with history, tangent-plane projection and Coulomb "
                         "limit (docs/models/contact.md, tangential model)",
                         static_cast<int>(TangentialModel::kHistory)});
  r.add(K::kTangential,
        {"none", "Frictionless contacts", static_cast<int>(TangentialModel::kNone)});
  r.add(K::kRolling, {"none", "No rolling resistance", static_cast<int>(RollingModel::kNone)});
  r.add(K::kRolling, {"cdt",
                      "Constant directional torque mu_r R* |F_n| (docs/models/contact.md, rolling "
                      "resistance, model A)",
                      static_cast<int>(RollingModel::kCdt)});
  r.add(K::kRolling,
        {"epsd",
         "Elastic-plastic spring-dashpot (Ai et al. 2011, Powder Technol. 206:269, "
         "model C without the viscous term): k_r = 2.25 k_n (mu_r R*)^2, |M| <= mu_r R* |F_n|",
         static_cast<int>(RollingModel::kEpsd)});
}

const ContactModelRegistry& builtin_contact_models() {
  static const ContactModelRegistry reg = [] {
    ContactModelRegistry r;
    register_builtin_contact_models(r);
    return r;
  }();
  return reg;
}

const char* contact_model_key(SubModelKind kind) {
  switch (kind) {
    case SubModelKind::kNormal:
      return "dem.contact.normal";
    case SubModelKind::kDamping:
      return "dem.contact.damping";
    case SubModelKind::kTangential:
      return "dem.contact.tangential";
    case SubModelKind::kRolling:
      return "dem.contact.rolling";
  }
  return "dem.contact";
}

ContactModels resolve_contact_models(const std::string& normal, const std::string& damping,
                                     const std::string& tangential, const std::string& rolling) {
  ContactModels m;
  m.normal = static_cast<NormalModel>(lookup(SubModelKind::kNormal, normal));
  m.damping = static_cast<DampingModel>(lookup(SubModelKind::kDamping, damping));
  m.tangential = static_cast<TangentialModel>(lookup(SubModelKind::kTangential, tangential));
  m.rolling = static_cast<RollingModel>(lookup(SubModelKind::kRolling, rolling));
  // Tsuji's delta^1/4 scaling makes e independent of impact speed only for the Hertz spring;
  // the constant-eta dashpot does that only for the linear spring.
  if (m.damping == DampingModel::kTsuji && m.normal != NormalModel::kHertz) {
    throw std::invalid_argument(
        "dem.contact.damping: 'tsuji' does not apply to dem.contact.normal '" + normal +
        "'; valid with '" + normal + "': linear_viscous, none");
  }
  if (m.damping == DampingModel::kLinearViscous && m.normal != NormalModel::kLinear) {
    throw std::invalid_argument(
        "dem.contact.damping: 'linear_viscous' does not apply to "
        "dem.contact.normal '" +
        normal + "'; valid with '" + normal + "': tsuji, none");
  }
  // Without a tangential force nothing makes a sphere roll, so a rolling torque would only
  // spin frictionless spheres down: refuse rather than produce that.
  if (m.rolling != RollingModel::kNone && m.tangential == TangentialModel::kNone) {
    throw std::invalid_argument("dem.contact.rolling: '" + rolling +
                                "' needs a tangential force but dem.contact.tangential is 'none'; "
                                "valid with tangential 'none': none (or set tangential: history)");
  }
  return m;
}

}  // namespace wurster::dem
