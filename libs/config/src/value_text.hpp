#pragma once
// Text forms of values and key properties. The loader's messages, to_yaml() and the
// reference printer all use these, so a value or a range reads the same everywhere.

#include <optional>
#include <string>

#include "wurster/config/schema.hpp"

namespace wurster::config::detail {

/// Shortest decimal text that reads back as exactly `v`; ".inf", "-.inf", ".nan" otherwise.
std::string format_double(double v);

/// `s` as a YAML scalar: plain when that reads back as the same string, else double-quoted.
std::string yaml_string(const std::string& s);

/// A value as YAML flow text: what to_yaml() writes and the reference shows as default.
std::string format_value(const Value& v);

/// Short type name: "bool", "int", "double", "string", "choice", "vec3" or "int3".
const char* type_name(KeyType type);

/// True when the stored alternative of `v` is the one `type` uses.
bool holds_type(const Value& v, KeyType type);

/// True when the range fields (min/max) apply to `type`.
bool is_numeric(KeyType type);

/// The bounds without unit: "> 0", ">= 1", "<= 5", "[0, 1]", "(0, 1]"; "" if unbounded.
std::string range_text(const KeySpec& spec);

/// The condition as "cfd.backend = prescribed".
std::string when_text(const When& when);

/// Where `s` stops being valid UTF-8 (shortest forms, no surrogates, <= U+10FFFF): the
/// byte offset of the first bad sequence; nothing when it is valid.
std::optional<std::size_t> invalid_utf8_at(const std::string& s);

/// What keeps `s` from being one file-name component (empty, '/', "." or "..", a control
/// character, over 255 bytes); nothing when it is one.
std::optional<std::string> file_name_problem(const std::string& s);

/// The names separated by ", ".
std::string join_names(const std::vector<std::string>& names);

}  // namespace wurster::config::detail
