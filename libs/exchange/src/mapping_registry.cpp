// The mapping-method table (mapping_registry.hpp) and the built-in methods' registration.
#include "wurster/coupler/mapping_registry.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "wurster/coupler/exchange.hpp"

namespace wurster::coupler {

// Each built-in method's entry, defined in its file libs/exchange/src/mappings/<name>.cpp.
MappingMethod pcm_mapping();
MappingMethod divided_mapping();
MappingMethod gaussian_mapping();

void register_builtin_mappings(MappingRegistry& registry) {
  registry.add(pcm_mapping());
  registry.add(divided_mapping());
  registry.add(gaussian_mapping());
}

void MappingRegistry::add(MappingMethod method) {
  if (method.name.empty() || method.map_range == nullptr) {
    throw std::logic_error("mapping registry: a method needs a name and a map_range");
  }
  if (find(method.name) != nullptr) {
    throw std::logic_error("mapping registry: duplicate mapping method '" + method.name + "'");
  }
  entries_.push_back(std::move(method));
}

const MappingMethod* MappingRegistry::find(const std::string& name) const {
  for (const auto& e : entries_) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::string MappingRegistry::names() const {
  std::string out;
  for (const auto& e : entries_) out += (out.empty() ? "" : ", ") + e.name;
  return out;
}

const MappingRegistry& builtin_mappings() {
  static const MappingRegistry registry = [] {
    MappingRegistry r;
    register_builtin_mappings(r);
    return r;
  }();
  return registry;
}

MappingOptions mapping_options(const std::string& name, const MappingParams& params) {
  const MappingMethod* method = builtin_mappings().find(name);
  if (method == nullptr) {
    throw std::invalid_argument("unknown mapping '" + name +
                                "'; valid: " + builtin_mappings().names());
  }
  MappingOptions o;
  o.method = method;
  for (const auto& spec : method->params) o.params[spec.name] = spec.default_value;
  for (const auto& [key, value] : params) {
    const MappingParam* spec = nullptr;
    std::string valid;
    for (const auto& s : method->params) {
      if (s.name == key) spec = &s;
      valid += (valid.empty() ? "" : ", ") + s.name;
    }
    std::ostringstream os;
    os << "mapping '" << name << "' parameter '" << key << "' = " << value;
    if (spec == nullptr) {
      throw std::invalid_argument("mapping '" + name + "' has no parameter '" + key +
                                  "'; valid parameters: " + (valid.empty() ? "(none)" : valid));
    }
    if (!(value >= spec->min && value <= spec->max)) {  // NaN fails too
      os << " is outside its range [" << spec->min << ", " << spec->max << "]"
         << (spec->unit.empty() ? "" : " " + spec->unit);
      throw std::invalid_argument(os.str());
    }
    if (spec->integer && std::trunc(value) != value) {
      os << " must be an integer";
      throw std::invalid_argument(os.str());
    }
    o.params[key] = value;
  }
  return o;
}

}  // namespace wurster::coupler
