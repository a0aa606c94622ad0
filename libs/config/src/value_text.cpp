#include "value_text.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <variant>

namespace wurster::config::detail {

namespace {

// Characters a plain scalar may hold anywhere without changing how YAML reads it.
bool is_plain_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.' || c == '/' || c == '+';
}

// Words some YAML readers take for null or a boolean (YAML 1.1 included), compared in
// lower case; quoting them keeps to_yaml() output a string for any reader.
bool is_special_word(const std::string& s) {
  std::string lower;
  for (const char c : s) lower += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  for (const char* w : {"null", "true", "false", "yes", "no", "on", "off", "y", "n"}) {
    if (lower == w) return true;
  }
  return false;
}

// A plain scalar must start with a letter, '_' or '/' so no reader sees a number,
// a list item ('-') or a special form ('.inf', '~').
bool is_plain_start(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == '/';
}

template <typename T>
std::string format_triple(const std::array<T, 3>& a) {
  std::string out = "[";
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (i > 0) out += ", ";
    if constexpr (std::is_same_v<T, double>) {
      out += format_double(a[i]);
    } else {
      out += std::to_string(a[i]);
    }
  }
  return out + "]";
}

}  // namespace

std::string format_double(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  // Fewest significant digits (15 to 17) that read back exactly. Starting at 15 keeps
  // whole numbers like 100000 in fixed notation, which the shortest form would not.
  char buf[64];
  for (int precision = 15;; ++precision) {
    const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision);
    double back = 0;
    std::from_chars(buf, res.ptr, back);
    if (back == v || precision == std::numeric_limits<double>::max_digits10) {
      return std::string(buf, res.ptr);
    }
  }
}

std::string yaml_string(const std::string& s) {
  bool plain = !s.empty() && is_plain_start(s.front()) && !is_special_word(s);
  for (const char c : s) plain = plain && is_plain_char(c);
  if (plain) return s;
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char hex[8];
          std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned>(c));
          out += hex;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string format_value(const Value& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) {
          return x ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          return std::to_string(x);
        } else if constexpr (std::is_same_v<T, double>) {
          return format_double(x);
        } else if constexpr (std::is_same_v<T, std::string>) {
          return yaml_string(x);
        } else {
          return format_triple(x);
        }
      },
      v);
}

const char* type_name(KeyType type) {
  switch (type) {
    case KeyType::kBool:
      return "bool";
    case KeyType::kInt:
      return "int";
    case KeyType::kDouble:
      return "double";
    case KeyType::kString:
      return "string";
    case KeyType::kChoice:
      return "choice";
    case KeyType::kVec3:
      return "vec3";
    case KeyType::kInt3:
      return "int3";
  }
  return "?";
}

bool holds_type(const Value& v, KeyType type) {
  switch (type) {
    case KeyType::kBool:
      return std::holds_alternative<bool>(v);
    case KeyType::kInt:
      return std::holds_alternative<std::int64_t>(v);
    case KeyType::kDouble:
      return std::holds_alternative<double>(v);
    case KeyType::kString:
    case KeyType::kChoice:
      return std::holds_alternative<std::string>(v);
    case KeyType::kVec3:
      return std::holds_alternative<std::array<double, 3>>(v);
    case KeyType::kInt3:
      return std::holds_alternative<std::array<std::int64_t, 3>>(v);
  }
  return false;
}

bool is_numeric(KeyType type) {
  return type == KeyType::kInt || type == KeyType::kDouble || type == KeyType::kVec3 ||
         type == KeyType::kInt3;
}

std::string range_text(const KeySpec& spec) {
  if (spec.min && spec.max) {
    return (spec.min_exclusive ? "(" : "[") + format_double(*spec.min) + ", " +
           format_double(*spec.max) + "]";
  }
  if (spec.min) return (spec.min_exclusive ? "> " : ">= ") + format_double(*spec.min);
  if (spec.max) return "<= " + format_double(*spec.max);
  return "";
}

std::string when_text(const When& when) { return when.path + " = " + when.equals; }

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

std::optional<std::size_t> invalid_utf8_at(const std::string& s) {
  // RFC 3629 section 4 (the UTF8-octets grammar): the lead byte fixes the length and the
  // range of the second byte, which excludes overlong forms, surrogates and > U+10FFFF.
  const auto* b = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = b[i];
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (i + len > n || b[i + 1] < lo || b[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k) {
      if (b[i + k] < 0x80 || b[i + k] > 0xBF) return i;
    }
    i += len;
  }
  return std::nullopt;
}

std::optional<std::string> file_name_problem(const std::string& s) {
  if (s.empty()) return "is empty";
  if (s == "." || s == "..") return "is '" + s + "', which names a folder, not a new one";
  if (s.find('/') != std::string::npos) return "contains '/'";
  for (const char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "contains a control character";
  }
  // NAME_MAX of Linux file systems.
  if (s.size() > 255) return "is " + std::to_string(s.size()) + " bytes long (at most 255)";
  return std::nullopt;
}

}  // namespace wurster::config::detail
