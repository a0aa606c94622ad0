#include "wurster/config/schema.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "key_tree.hpp"
#include "value_text.hpp"

namespace wurster::config {

namespace {

[[noreturn]] void schema_bug(const std::string& path, const std::string& problem) {
  throw std::logic_error("config schema: key '" + path + "': " + problem);
}

void check_path_syntax(const std::string& path) {
  if (path.empty()) schema_bug(path, "empty path");
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    const std::size_t end = dot == std::string::npos ? path.size() : dot;
    if (end == start) schema_bug(path, "empty segment in dotted path");
    if (dot == std::string::npos) return;
    start = dot + 1;
  }
}

// Every component of a numeric value, as doubles, for the range check.
std::vector<double> numeric_components(const Value& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return {static_cast<double>(*i)};
  if (const auto* d = std::get_if<double>(&v)) return {*d};
  if (const auto* a = std::get_if<std::array<double, 3>>(&v)) return {a->begin(), a->end()};
  if (const auto* a = std::get_if<std::array<std::int64_t, 3>>(&v)) {
    return {static_cast<double>((*a)[0]), static_cast<double>((*a)[1]),
            static_cast<double>((*a)[2])};
  }
  return {};
}

// Checks one spec on its own; references to other keys are checked in validate().
void check_spec(const KeySpec& spec) {
  if (!detail::holds_type(spec.default_value, spec.type)) {
    schema_bug(spec.path,
               std::string("default value does not hold a ") + detail::type_name(spec.type));
  }
  if (spec.type == KeyType::kChoice) {
    if (spec.choices.empty()) schema_bug(spec.path, "choice key without choices");
    const std::set<std::string> unique(spec.choices.begin(), spec.choices.end());
    if (unique.size() != spec.choices.size()) schema_bug(spec.path, "repeated choice");
    const auto& def = std::get<std::string>(spec.default_value);
    if (unique.count(def) == 0) schema_bug(spec.path, "default '" + def + "' is not a choice");
  } else if (!spec.choices.empty()) {
    schema_bug(spec.path, "choices given for a non-choice key");
  }
  if (!detail::is_numeric(spec.type) && (spec.min || spec.max)) {
    schema_bug(spec.path, "bounds given for a non-numeric key");
  }
  if (spec.min_exclusive && !spec.min) schema_bug(spec.path, "min_exclusive without min");
  if (spec.allow_infinite && spec.type != KeyType::kDouble && spec.type != KeyType::kVec3) {
    schema_bug(spec.path, "allow_infinite on a key that holds no double");
  }
  if (spec.file_name) {
    if (spec.type != KeyType::kString) schema_bug(spec.path, "file_name on a non-string key");
    if (detail::file_name_problem(std::get<std::string>(spec.default_value))) {
      schema_bug(spec.path, "default is not a file name");
    }
  }
  if (spec.min && spec.max && *spec.min > *spec.max) schema_bug(spec.path, "min > max");
  for (const double x : numeric_components(spec.default_value)) {
    if (std::isnan(x)) schema_bug(spec.path, "NaN default");
    if (std::isinf(x) && !spec.allow_infinite) schema_bug(spec.path, "infinite default");
    const bool below = spec.min && (spec.min_exclusive ? x <= *spec.min : x < *spec.min);
    const bool above = spec.max && x > *spec.max;
    if (below || above) schema_bug(spec.path, "default is out of its own range");
  }
}

}  // namespace

KeySpec& Schema::add(KeySpec spec) {
  check_path_syntax(spec.path);
  if (index_.count(spec.path) != 0) schema_bug(spec.path, "added twice");
  // A path is either a value or a section, never both: "a.b" and "a.b.c" cannot coexist.
  if (detail::is_section(*this, spec.path)) schema_bug(spec.path, "is already a section");
  for (std::size_t dot = spec.path.find('.'); dot != std::string::npos;
       dot = spec.path.find('.', dot + 1)) {
    const std::string above = spec.path.substr(0, dot);
    if (index_.count(above) != 0) schema_bug(spec.path, "lies below the value key '" + above + "'");
  }
  check_spec(spec);
  index_.emplace(spec.path, keys_.size());
  keys_.push_back(std::move(spec));
  return keys_.back();
}

KeySpec& Schema::add_bool(std::string path, bool def, std::string doc) {
  KeySpec spec;
  spec.path = std::move(path);
  spec.type = KeyType::kBool;
  spec.default_value = def;
  spec.doc = std::move(doc);
  return add(std::move(spec));
}

KeySpec& Schema::add_int(std::string path, std::int64_t def, std::string unit, std::string doc,
                         std::optional<double> min, std::optional<double> max) {
  KeySpec spec;
  spec.path = std::move(path);
  spec.type = KeyType::kInt;
  spec.default_value = def;
  spec.unit = std::move(unit);
  spec.doc = std::move(doc);
  spec.min = min;
  spec.max = max;
  return add(std::move(spec));
}

KeySpec& Schema::add_double(std::string path, double def, std::string unit, std::string doc,
                            std::optional<double> min, std::optional<double> max) {
  KeySpec spec;
  spec.path = std::move(path);
  spec.type = KeyType::kDouble;
  spec.default_value = def;
  spec.unit = std::move(unit);
  spec.doc = std::move(doc);
  spec.min = min;
  spec.max = max;
  return add(std::move(spec));
}

KeySpec& Schema::add_string(std::string path, std::string def, std::string doc) {
  KeySpec spec;
  spec.path = std::move(path);
  spec.type = KeyType::kString;
  spec.default_value = std::move(def);
  spec.doc = std::move(doc);
  return add(std::move(spec));
}

KeySpec& Schema::add_choice(std::string path, std::string def, std::vector<std::string> choices,
                            std::string doc) {
  KeySpec spec;
  spec.path = std::move(path);
  spec.type = KeyType::kChoice;
  spec.default_value = std::move(def);
  spec.choices = std::move(choices);
  spec.doc = std::move(doc);
  return add(std::move(spec));
}

KeySpec& Schema::add_vec3(std::string path, std::array<double, 3> def, std::string unit,
                          std::string doc) {
  KeySpec spec;
  spec.path = std::move(path);
  spec.type = KeyType::kVec3;
  spec.default_value = def;
  spec.unit = std::move(unit);
  spec.doc = std::move(doc);
  return add(std::move(spec));
}

KeySpec& Schema::add_int3(std::string path, std::array<std::int64_t, 3> def, std::string unit,
                          std::string doc, std::optional<double> min) {
  KeySpec spec;
  spec.path = std::move(path);
  spec.type = KeyType::kInt3;
  spec.default_value = def;
  spec.unit = std::move(unit);
  spec.doc = std::move(doc);
  spec.min = min;
  return add(std::move(spec));
}

const KeySpec* Schema::find(const std::string& path) const {
  const auto it = index_.find(path);
  return it == index_.end() ? nullptr : &keys_[it->second];
}

void Schema::validate() const {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    const KeySpec& spec = keys_[i];
    // add() hands out a mutable reference; a renamed path would desynchronise index_.
    const auto it = index_.find(spec.path);
    if (it == index_.end() || it->second != i) schema_bug(spec.path, "path changed after add()");
    check_spec(spec);
    if (!spec.when) continue;
    const KeySpec* gate = find(spec.when->path);
    if (gate == nullptr || gate->type != KeyType::kChoice) {
      schema_bug(spec.path, "'when' names '" + spec.when->path + "', which is not a choice key");
    }
    if (std::find(gate->choices.begin(), gate->choices.end(), spec.when->equals) ==
        gate->choices.end()) {
      schema_bug(spec.path, "'when' value '" + spec.when->equals + "' is not a choice of '" +
                                gate->path + "'");
    }
    // Following `when` links must end; a chain longer than the key count is a cycle.
    const KeySpec* link = &spec;
    for (std::size_t steps = 0; link->when; ++steps) {
      if (steps > keys_.size()) schema_bug(spec.path, "'when' conditions form a cycle");
      link = find(link->when->path);
      if (link == nullptr) break;  // reported when that key's own turn comes
    }
  }
}

}  // namespace wurster::config
