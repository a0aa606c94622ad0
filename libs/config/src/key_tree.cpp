#include "key_tree.hpp"

#include <algorithm>
#include <numeric>

#include "value_text.hpp"

namespace wurster::config::detail {

std::string join_path(const std::string& prefix, const std::string& name) {
  return prefix.empty() ? name : prefix + "." + name;
}

std::vector<std::string> child_names(const Schema& schema, const std::string& prefix) {
  const std::string lead = prefix.empty() ? "" : prefix + ".";
  std::vector<std::string> names;
  for (const auto& key : schema.keys()) {
    if (key.path.compare(0, lead.size(), lead) != 0 || key.path.size() == lead.size()) continue;
    const std::string rest = key.path.substr(lead.size());
    std::string name = rest.substr(0, rest.find('.'));
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      names.push_back(std::move(name));
    }
  }
  return names;
}

bool is_section(const Schema& schema, const std::string& path) {
  if (path.empty()) return true;
  const std::string lead = path + ".";
  return std::any_of(schema.keys().begin(), schema.keys().end(), [&](const KeySpec& key) {
    return key.path.compare(0, lead.size(), lead) == 0;
  });
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Three rows of the dynamic-programming table: the swap rule looks two rows back.
  std::vector<std::size_t> before(b.size() + 1);
  std::vector<std::size_t> prev(b.size() + 1);
  std::vector<std::size_t> cur(b.size() + 1);
  std::iota(prev.begin(), prev.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        cur[j] = std::min(cur[j], before[j - 2] + 1);
      }
    }
    std::swap(before, prev);
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<std::string> closest_name(const std::string& name,
                                        const std::vector<std::string>& names) {
  std::optional<std::string> best;
  std::size_t best_distance = 3;
  for (const auto& candidate : names) {
    const std::size_t d = edit_distance(name, candidate);
    // A distance equal to the longer length means nothing matched ("x" against "z").
    if (d < best_distance && d < std::max(name.size(), candidate.size())) {
      best = candidate;
      best_distance = d;
    }
  }
  return best;
}

std::string unknown_key_problem(const Schema& schema, const std::string& prefix,
                                const std::string& name) {
  const std::string full = join_path(prefix, name);
  std::string problem = "unknown key '" + full + "'";
  if (name.find('.') != std::string::npos &&
      (schema.find(full) != nullptr || is_section(schema, full))) {
    // A flat dotted key ("dem.dt: 1") names a real path: say how to nest it.
    std::string nested;
    std::string closing;
    std::size_t start = 0;
    for (std::size_t dot = name.find('.'); dot != std::string::npos;
         start = dot + 1, dot = name.find('.', start)) {
      nested += name.substr(start, dot - start) + ": {";
      closing += "}";
    }
    nested += name.substr(start) + ": ..." + closing;
    return problem + "; keys nest by path: write it as " + nested;
  }
  if (const KeySpec* key = schema.find(prefix); key != nullptr) {
    return problem + "; '" + prefix + "' is a " + type_name(key->type) + " value, not a section";
  }
  const auto names = child_names(schema, prefix);
  if (const auto best = closest_name(name, names)) {
    return problem + "; did you mean '" + join_path(prefix, *best) + "'?";
  }
  if (names.empty()) return problem + "; the schema has no keys";
  return problem + "; valid " +
         (prefix.empty() ? "top-level keys" : "keys under '" + prefix + "'") + ": " +
         join_names(names);
}

}  // namespace wurster::config::detail
