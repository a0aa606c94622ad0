#include "wurster/dem/contact_models.hpp"

#include <stdexcept>
#include <type_traits>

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

namespace {

template <class List>
void add_all(ContactModelRegistry& r, SubModelKind kind, List list) {
  for_each_type(list, [&]<class M>() {
    r.add(kind, {M::kName, M::kDoc, static_cast<int>(M::kId)});
  });
}

/// Whether any model of the list has that id and satisfies pred.
template <class List, class Id, class Pred>
bool any_of_id(List list, Id id, Pred pred) {
  bool found = false;
  for_each_type(list, [&]<class M>() {
    if (M::kId == id && pred.template operator()<M>()) {
      found = true;
    }
  });
  return found;
}

/// Whether damping model D applies to the normal model of id `normal`.
template <class D>
bool damping_applies(NormalModel normal) {
  if constexpr (std::is_void_v<typename D::AppliesTo>) {
    return true;
  } else {
    return D::AppliesTo::kId == normal;
  }
}

template <class List>
std::string names_where(List list, auto pred) {
  std::vector<std::string> names;
  for_each_type(list, [&]<class M>() {
    if (pred.template operator()<M>()) {
      names.emplace_back(M::kName);
    }
  });
  return join(names);
}

}  // namespace

void register_builtin_contact_models(ContactModelRegistry& r) {
  add_all(r, SubModelKind::kNormal, NormalModels{});
  add_all(r, SubModelKind::kDamping, DampingModels{});
  add_all(r, SubModelKind::kTangential, TangentialModels{});
  add_all(r, SubModelKind::kRolling, RollingModels{});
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
  // Each damping model names the normal model it applies to (AppliesTo; void: all), e.g.
  // Tsuji's delta^1/4 scaling makes e independent of impact speed only for the Hertz
  // spring, the constant-eta dashpot only for the linear spring.
  const NormalModel nm = m.normal;
  if (!any_of_id(DampingModels{}, m.damping, [&]<class D>() { return damping_applies<D>(nm); })) {
    throw std::invalid_argument(
        "dem.contact.damping: '" + damping + "' does not apply to dem.contact.normal '" + normal +
        "'; valid with '" + normal +
        "': " + names_where(DampingModels{}, [&]<class D>() { return damping_applies<D>(nm); }));
  }
  // Without a tangential force nothing makes a sphere roll, so a rolling torque would only
  // spin frictionless spheres down: refuse rather than produce that.
  if (is_active_rolling(m.rolling) && !is_tangential(m.tangential)) {
    throw std::invalid_argument(
        "dem.contact.rolling: '" + rolling + "' needs a tangential force but " +
        "dem.contact.tangential is '" + tangential + "'; valid with tangential '" + tangential +
        "': " + names_where(RollingModels{}, []<class R>() { return !R::kActive; }) +
        " (or set tangential: " +
        names_where(TangentialModels{}, []<class T>() { return T::kActive; }) + ")");
  }
  return m;
}

bool is_damped(DampingModel damping) {
  return any_of_id(DampingModels{}, damping, []<class D>() { return D::kDamped; });
}

bool is_tangential(TangentialModel tangential) {
  return any_of_id(TangentialModels{}, tangential, []<class T>() { return T::kActive; });
}

bool has_rolling_spring(RollingModel rolling) {
  return any_of_id(RollingModels{}, rolling, []<class R>() { return R::kSpring; });
}

bool is_active_rolling(RollingModel rolling) {
  return any_of_id(RollingModels{}, rolling, []<class R>() { return R::kActive; });
}

bool are_registered(const ContactModels& m) {
  auto known = []<class M>() { return true; };
  return any_of_id(NormalModels{}, m.normal, known) &&
         any_of_id(DampingModels{}, m.damping, known) &&
         any_of_id(TangentialModels{}, m.tangential, known) &&
         any_of_id(RollingModels{}, m.rolling, known);
}

}  // namespace wurster::dem
