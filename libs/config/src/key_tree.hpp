#pragma once
// Queries on the tree that dotted key paths form: which names sit under a section,
// whether a path is a section, and the spelling suggestions for unknown names.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "wurster/config/schema.hpp"

namespace wurster::config::detail {

/// `prefix.name`, or `name` at the top level (empty prefix).
std::string join_path(const std::string& prefix, const std::string& name);

/// The names one level below `prefix` ("" for the top), in order of first appearance.
std::vector<std::string> child_names(const Schema& schema, const std::string& prefix);

/// True when some key lies below `path`, i.e. it is a section; true for "" (the top).
bool is_section(const Schema& schema, const std::string& path);

/// Optimal string alignment distance: edits, with swapping two neighbours as one edit.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The name in `names` closest to `name` within 2 edits (first wins a tie); none when no
/// name is that close or the only match would rewrite every character.
std::optional<std::string> closest_name(const std::string& name,
                                        const std::vector<std::string>& names);

/// The message for an unknown `name` under `prefix`: "unknown key 'p.name'" with a
/// suggestion or the valid keys at that level.
std::string unknown_key_problem(const Schema& schema, const std::string& prefix,
                                const std::string& name);

}  // namespace wurster::config::detail
