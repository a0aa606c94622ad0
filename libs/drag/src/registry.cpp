// Name-to-factory registry with parameter checking.
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "format.hpp"
#include "wurster/drag/drag_law.hpp"

namespace wurster::drag {

namespace {

std::string param_names(const DragRegistry::Entry& entry) {
  if (entry.params.empty()) {
    return "(none)";
  }
  std::string out;
  for (const auto& p : entry.params) {
    if (!out.empty()) {
      out += ", ";
    }
    out += p.name;
  }
  return out;
}

}  // namespace

void detail::check_batch_sizes(std::size_t inputs, std::size_t outputs) {
  if (inputs != outputs) {
    throw std::invalid_argument("drag evaluate_batch: " + std::to_string(inputs) +
                                " inputs but room for " + std::to_string(outputs) + " results");
  }
}

void DragLaw::evaluate_batch(std::span<const DragInput> in, std::span<DragResult> out) const {
  detail::check_batch_sizes(in.size(), out.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    out[i] = evaluate(in[i]);
  }
}

void DragRegistry::add(Entry entry) {
  if (entry.name.empty() || entry.factory == nullptr) {
    throw std::logic_error("drag registry: entry needs a name and a factory");
  }
  if (find(entry.name) != nullptr) {
    throw std::logic_error("drag registry: duplicate drag law '" + entry.name + "'");
  }
  entries_.push_back(std::move(entry));
}

const DragRegistry::Entry* DragRegistry::find(const std::string& name) const {
  for (const auto& e : entries_) {
    if (e.name == name) {
      return &e;
    }
  }
  return nullptr;
}

std::string DragRegistry::names() const {
  std::string out;
  for (const auto& e : entries_) {
    if (!out.empty()) {
      out += ", ";
    }
    out += e.name;
  }
  return out;
}

std::unique_ptr<DragLaw> DragRegistry::create(const std::string& name, const Params& params) const {
  const Entry* entry = find(name);
  if (entry == nullptr) {
    throw std::invalid_argument("unknown drag law '" + name + "'; valid names: " + names());
  }
  Params full;
  for (const auto& spec : entry->params) {
    full[spec.name] = spec.default_value;
  }
  for (const auto& [key, value] : params) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : entry->params) {
      if (s.name == key) {
        spec = &s;
      }
    }
    if (spec == nullptr) {
      throw std::invalid_argument("drag law '" + name + "' has no parameter '" + key +
                                  "'; valid parameters: " + param_names(*entry));
    }
    if (!(value >= spec->min && value <= spec->max)) {  // NaN fails too
      throw std::invalid_argument(
          "drag law '" + name + "' parameter '" + key + "' = " + detail::format_double(value) +
          " is outside its range [" + detail::format_double(spec->min) + ", " +
          detail::format_double(spec->max) + "]" + (spec->unit.empty() ? "" : " " + spec->unit));
    }
    full[key] = value;
  }
  return entry->factory(full);
}

}  // namespace wurster::drag
