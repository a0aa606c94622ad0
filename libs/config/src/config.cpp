// Config: loading YAML against a Schema, typed access, overrides and to_yaml().

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <sstream>
#include <system_error>

#include "key_tree.hpp"
#include "value_text.hpp"
#include "wurster/config/schema.hpp"

namespace wurster::config {

namespace {

using detail::join_path;

const std::string kOverrideSource = "<override>";

[[noreturn]] void fail(const std::string& source, int line, const std::string& path,
                       const std::string& problem) {
  std::string msg = source + ":" + std::to_string(line) + ": ";
  if (!path.empty()) msg += path + ": ";
  throw ConfigError(msg + problem);
}

// Where a value sits: errors about it name this source, key path and (fallback) line.
struct Site {
  const std::string& source;
  const std::string& path;
  int key_line;

  [[noreturn]] void fail_at(int line, const std::string& problem) const {
    fail(source, line, path, problem);
  }

  // yaml-cpp marks an empty value ("dt:") at the start of the next token, often the next
  // line, so a null node takes the line of its key.
  int line_of(const YAML::Node& node) const {
    if (node.IsNull() || node.Mark().is_null()) return key_line;
    return node.Mark().line + 1;
  }
};

// How a node reads in a message: "'abc'", "a list", "a map" or "no value".
std::string describe(const YAML::Node& node) {
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  if (!node.IsScalar()) return "no value";
  return "'" + node.Scalar() + "'";
}

// Quoted scalars are strings in YAML; yaml-cpp tags them "!" (plain ones get "?").
bool is_quoted(const YAML::Node& node) { return node.Tag() == "!"; }

std::optional<double> parse_double(std::string_view text) {
  std::string_view body = text;
  bool negative = false;
  if (!body.empty() && (body.front() == '+' || body.front() == '-')) {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  if (body == ".inf" || body == ".Inf" || body == ".INF") {
    const double inf = std::numeric_limits<double>::infinity();
    return negative ? -inf : inf;
  }
  // from_chars also takes "inf", "nan" and "infinity", which YAML does not; a number
  // starts with a digit or with '.' and a digit.
  const bool starts_like_number =
      !body.empty() && ((body[0] >= '0' && body[0] <= '9') ||
                        (body[0] == '.' && body.size() > 1 && body[1] >= '0' && body[1] <= '9'));
  if (!starts_like_number) return std::nullopt;
  double value = 0;
  const auto res = std::from_chars(body.data(), body.data() + body.size(), value);
  if (res.ec != std::errc{} || res.ptr != body.data() + body.size()) return std::nullopt;
  return negative ? -value : value;
}

std::optional<std::int64_t> parse_int(std::string_view text) {
  // from_chars takes a '-' but not a '+'.
  if (text.size() > 1 && text.front() == '+' && text[1] != '-') text.remove_prefix(1);
  std::int64_t value = 0;
  const auto res = std::from_chars(text.data(), text.data() + text.size(), value);
  if (res.ec != std::errc{} || res.ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

// Reads one number for a double (or vec3 component) key; `what` prefixes the problem
// ("element 1: ") for list components.
double read_double(const YAML::Node& node, const Site& site, const std::string& what) {
  const std::string expected = what + "expected a number (double), got ";
  if (!node.IsScalar()) site.fail_at(site.line_of(node), expected + describe(node));
  if (is_quoted(node)) {
    site.fail_at(site.line_of(node),
                 expected + describe(node) + " (a quoted string; " + "remove the quotes)");
  }
  const auto value = parse_double(node.Scalar());
  if (!value) site.fail_at(site.line_of(node), expected + describe(node));
  return *value;
}

std::int64_t read_int(const YAML::Node& node, const Site& site, const std::string& what) {
  const std::string expected = what + "expected an integer, got ";
  if (!node.IsScalar()) site.fail_at(site.line_of(node), expected + describe(node));
  if (is_quoted(node)) {
    site.fail_at(site.line_of(node),
                 expected + describe(node) + " (a quoted string; " + "remove the quotes)");
  }
  const auto value = parse_int(node.Scalar());
  if (!value) {
    // Tell an overflow apart from text that is no integer at all.
    const bool digits_only = parse_double(node.Scalar()).has_value() &&
                             node.Scalar().find_first_of(".eE") == std::string::npos;
    site.fail_at(site.line_of(node),
                 expected + describe(node) + (digits_only ? " (outside the 64-bit range)" : ""));
  }
  return *value;
}

template <typename T, typename ReadOne>
std::array<T, 3> read_triple(const YAML::Node& node, const Site& site, const char* noun,
                             ReadOne read_one) {
  const std::string expected = std::string("expected a list of 3 ") + noun + ", got ";
  if (!node.IsSequence()) {
    const std::string hint = node.IsScalar() ? " (write it as [x, y, z])" : "";
    site.fail_at(site.line_of(node), expected + describe(node) + hint);
  }
  if (node.size() != 3) {
    site.fail_at(site.line_of(node), expected + std::to_string(node.size()) +
                                         (node.size() == 1 ? " value" : " values"));
  }
  std::array<T, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    out[i] = read_one(node[i], site, "element " + std::to_string(i) + ": ");
  }
  return out;
}

std::string hex_byte(const std::string& s, std::size_t at) {
  static const char* digits = "0123456789abcdef";
  const auto c = static_cast<unsigned char>(s[at]);
  return {digits[c >> 4], digits[c & 15]};
}

// Converts a node to the key's type, or throws a ConfigError saying what was expected.
Value read_value(const KeySpec& spec, const YAML::Node& node, const Site& site) {
  const int line = site.line_of(node);
  switch (spec.type) {
    case KeyType::kBool: {
      // Only the two YAML 1.2 words: "yes"/"on" are too easy to write by accident.
      if (node.IsScalar() && !is_quoted(node)) {
        if (node.Scalar() == "true") return true;
        if (node.Scalar() == "false") return false;
      }
      site.fail_at(line, "expected true or false, got " + describe(node));
    }
    case KeyType::kInt:
      return read_int(node, site, "");
    case KeyType::kDouble:
      return read_double(node, site, "");
    case KeyType::kString:
      if (!node.IsScalar()) {
        const std::string hint = node.IsNull() ? " (write \"\" for an empty string)" : "";
        site.fail_at(line, "expected a string, got " + describe(node) + hint);
      }
      if (const auto at = detail::invalid_utf8_at(node.Scalar())) {
        site.fail_at(line, "the text is not valid UTF-8 (bad byte 0x" +
                               hex_byte(node.Scalar(), *at) + " at byte " + std::to_string(*at) +
                               ")");
      }
      if (spec.file_name) {
        if (const auto problem = detail::file_name_problem(node.Scalar())) {
          site.fail_at(line, "value " + describe(node) + " " + *problem +
                                 "; it must be a plain file name (one folder name: no '/', "
                                 "not empty, not '.' or '..')");
        }
      }
      return node.Scalar();
    case KeyType::kChoice: {
      if (!node.IsScalar()) {
        site.fail_at(line, "expected a model name (one of: " + detail::join_names(spec.choices) +
                               "), got " + describe(node));
      }
      const std::string& name = node.Scalar();
      if (std::find(spec.choices.begin(), spec.choices.end(), name) != spec.choices.end()) {
        return name;
      }
      std::string problem =
          "unknown model '" + name + "'; valid: " + detail::join_names(spec.choices);
      if (const auto best = detail::closest_name(name, spec.choices)) {
        problem += " (did you mean '" + *best + "'?)";
      }
      site.fail_at(line, problem);
    }
    case KeyType::kVec3:
      return read_triple<double>(node, site, "numbers", read_double);
    case KeyType::kInt3:
      return read_triple<std::int64_t>(node, site, "integers", read_int);
  }
  throw std::logic_error("config: unhandled key type");
}

// "> 0 s", "in [0, 1]": the bounds with the unit.
std::string range_phrase(const KeySpec& spec) {
  std::string bound = detail::range_text(spec);
  if (spec.min && spec.max) bound = "in " + bound;
  if (!spec.unit.empty()) bound += " " + spec.unit;
  return bound;
}

// Throws when a numeric value is outside the key's bounds; each component of a triple
// is checked on its own.
void check_range(const KeySpec& spec, const Value& value, const Site& site, int line) {
  std::vector<double> parts;
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::int64_t> || std::is_same_v<T, double>) {
          parts.push_back(static_cast<double>(x));
        } else if constexpr (std::is_same_v<T, std::array<double, 3>> ||
                             std::is_same_v<T, std::array<std::int64_t, 3>>) {
          for (const auto c : x) parts.push_back(static_cast<double>(c));
        }
      },
      value);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const double x = parts[i];
    if (!std::isfinite(x) && !spec.allow_infinite) {
      const std::string where = parts.size() > 1 ? "element " + std::to_string(i) + ": " : "";
      site.fail_at(line, where + "value " + detail::format_double(x) +
                             " is not finite; every number must be a finite value" +
                             (spec.min || spec.max ? " " + range_phrase(spec) : ""));
    }
    const bool ok = (!spec.min || (spec.min_exclusive ? x > *spec.min : x >= *spec.min)) &&
                    (!spec.max || x <= *spec.max);
    if (ok) continue;
    const std::string where = parts.size() > 1 ? "element " + std::to_string(i) + ": " : "";
    const std::string text = std::holds_alternative<std::int64_t>(value) ||
                                     std::holds_alternative<std::array<std::int64_t, 3>>(value)
                                 ? std::to_string(static_cast<std::int64_t>(x))
                                 : detail::format_double(x);
    site.fail_at(line, where + "value " + text + " is out of range: must be " + range_phrase(spec) +
                           (spec.range_reason.empty() ? "" : " (" + spec.range_reason + ")"));
  }
}

// The first unmet `when` on the chain above `spec` (the root cause when conditions nest),
// or nothing when the key applies under `values`.
struct Unmet {
  const When* when;
  const std::string* actual;
};

std::optional<Unmet> unmet_condition(const Schema& schema,
                                     const std::map<std::string, Value>& values,
                                     const KeySpec& spec) {
  if (!spec.when) return std::nullopt;
  const KeySpec& gate = *schema.find(spec.when->path);
  if (auto above = unmet_condition(schema, values, gate)) return above;
  const auto& actual = std::get<std::string>(values.at(gate.path));
  if (actual != spec.when->equals) return Unmet{&*spec.when, &actual};
  return std::nullopt;
}

std::string condition_problem(const std::string& path, const Unmet& unmet) {
  return "key '" + path + "' applies only when " + unmet.when->path + " is '" + unmet.when->equals +
         "' (it is '" + *unmet.actual + "')";
}

// Walks one YAML map of the file: `prefix` is its section path ("" at the top). Values
// go into `values`; `lines` records the line of each key the file sets.
void read_section(const YAML::Node& map, const std::string& prefix, const Schema& schema,
                  const std::string& source, std::map<std::string, Value>& values,
                  std::map<std::string, int>& lines, bool skip_extends = false) {
  std::map<std::string, int> seen;  // key name -> line, to catch duplicates
  for (const auto& entry : map) {
    // Copies: Node is a handle, and the iterator's pair is a temporary.
    const YAML::Node key = entry.first;
    const YAML::Node node = entry.second;
    const int key_line = key.Mark().is_null() ? 1 : key.Mark().line + 1;
    if (!key.IsScalar()) {
      fail(source, key_line, prefix,
           "keys must be plain names, got " + describe(key) + " as a key");
    }
    const std::string& name = key.Scalar();
    if (skip_extends && prefix.empty() && name == "extends") continue;  // read by load_layers
    const std::string path = join_path(prefix, name);
    // yaml-cpp keeps both entries of a repeated key; YAML forbids it, so do we.
    if (const auto [first, fresh] = seen.emplace(name, key_line); !fresh) {
      fail(source, key_line, path,
           "duplicate key '" + name + "' (first given at line " + std::to_string(first->second) +
               ")");
    }
    // A dotted name ("dem.dt: 1") would bypass the nesting and its duplicate check.
    if (name.find('.') != std::string::npos) {
      fail(source, key_line, path, detail::unknown_key_problem(schema, prefix, name));
    }
    const Site site{source, path, key_line};
    if (const KeySpec* spec = schema.find(path)) {
      if (node.IsMap()) {
        site.fail_at(site.line_of(node),
                     std::string("expected a ") + detail::type_name(spec->type) +
                         " value, got a map; '" + path + "' is a key, not a section");
      }
      Value value = read_value(*spec, node, site);
      check_range(*spec, value, site, site.line_of(node));
      values[path] = std::move(value);
      lines[path] = key_line;
    } else if (detail::is_section(schema, path)) {
      if (node.IsMap()) {
        read_section(node, path, schema, source, values, lines);
      } else if (!node.IsNull()) {  // "dem:" with nothing under it sets nothing
        site.fail_at(site.line_of(node), "expected a section (a map of keys: " +
                                             detail::join_names(detail::child_names(schema, path)) +
                                             "), got " + (node.IsScalar() ? "the value " : "") +
                                             describe(node));
      }
    } else {
      fail(source, key_line, path, detail::unknown_key_problem(schema, prefix, name));
    }
  }
}

// --- extends: one file building on another ----------------------------------------------

// The values one file sets, with the line of each.
struct Layer {
  std::string source;
  std::map<std::string, Value> values;
  std::map<std::string, int> lines;
};

// Records where each document and its root node start (for load_documents); ignores the
// content.
struct DocumentStarts final : YAML::EventHandler {
  std::vector<YAML::Mark> starts, roots;
  void root(const YAML::Mark& mark) {
    if (roots.size() < starts.size()) roots.push_back(mark);
  }
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { root(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { root(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    root(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    root(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    root(mark);
  }
  void OnMapEnd() override {}
};

// The first document of `text`, refusing a second. Not YAML::LoadAll: yaml-cpp 0.7's
// loops for ever, without reading on, on a stray flow token after a block node ("- 1\n,\n"
// gives one empty document after another at the ','; found by fuzz/fuzz_config.cpp). Here a
// document that starts where the one before it started is that token: a syntax error.
std::vector<YAML::Node> load_documents(const std::string& text, const std::string& source) {
  auto syntax_error = [&](const YAML::Mark& mark, const std::string& what) {
    const int line = mark.is_null() ? 1 : mark.line + 1;
    const std::string column =
        mark.is_null() ? "" : " (column " + std::to_string(mark.column + 1) + ")";
    fail(source, line, "", "YAML syntax error: " + what + column);
  };
  std::vector<YAML::Node> docs;
  DocumentStarts documents;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(documents)) {
      const auto n = documents.starts.size();
      if (n >= 2 && documents.starts[n - 1].pos <= documents.starts[n - 2].pos) {
        const auto at = static_cast<std::size_t>(documents.starts[n - 1].pos);
        syntax_error(documents.starts[n - 1], at < text.size()
                                                  ? std::string("unexpected '") + text[at] + "'"
                                                  : std::string("unexpected end"));
      }
    }
    if (!documents.starts.empty()) docs.push_back(YAML::Load(text));
  } catch (const YAML::Exception& e) {
    syntax_error(e.mark, e.msg);
  }
  if (documents.starts.size() > 1) {
    const YAML::Mark second = documents.roots.size() > 1 ? documents.roots[1] : documents.starts[1];
    fail(source, second.is_null() ? 1 : second.line + 1, "",
         "expected one YAML document, found " + std::to_string(documents.starts.size()));
  }
  return docs;
}

std::string read_text_file(const std::string& path, const std::string& source, int line,
                           const std::string& key) {
  auto refuse = [&](const std::string& why) {
    if (source.empty()) {
      throw ConfigError("cannot read config file '" + path + "': " + why);
    }
    fail(source, line, key, "cannot read '" + path + "': " + why);
  };
  auto cannot_read = [&](int err) {
    refuse(std::error_code(err != 0 ? err : EIO, std::generic_category()).message());
  };
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below as not a
  // regular file, as is a device (/dev/zero would be read until memory runs out).
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) cannot_read(errno);
  const std::unique_ptr<int, void (*)(int*)> closer(new int(fd), [](int* f) {
    ::close(*f);
    delete f;
  });
  struct stat st {};
  if (::fstat(fd, &st) != 0) cannot_read(errno);
  if (S_ISDIR(st.st_mode)) cannot_read(EISDIR);
  if (!S_ISREG(st.st_mode)) {
    const char* kind = S_ISFIFO(st.st_mode)   ? "a FIFO"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a plain file";
    refuse(std::string("it is ") + kind + "; a config must be a regular file");
  }
  auto too_big = [&](std::uintmax_t bytes) {
    refuse("it is " + std::to_string(bytes) + " bytes; a config file may have at most " +
           std::to_string(kMaxConfigBytes) + " bytes");
  };
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxConfigBytes) {
    too_big(static_cast<std::uintmax_t>(st.st_size));
  }
  // Read at most one byte past the limit: a file that grows while being read is refused too.
  std::string text;
  char buf[1 << 14];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) cannot_read(errno);
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > kMaxConfigBytes) too_big(text.size());
  }
  return text;
}

// Reads `text` (from `source`, whose relative `extends` paths start at `base_dir`) and the
// files it extends, base first, into `layers`. `chain` holds the files being read, to
// refuse a cycle.
void load_layers(const std::string& text, const std::string& source,
                 const std::filesystem::path& base_dir, const Schema& schema,
                 std::vector<std::string>& chain, std::vector<Layer>& layers) {
  const auto docs = load_documents(text, source);
  if (docs.empty() || docs[0].IsNull()) {
    layers.push_back(Layer{source, {}, {}});
    return;
  }
  const YAML::Node& root = docs[0];
  if (!root.IsMap()) {
    fail(source, root.Mark().line + 1, "",
         "the top level must be a map of sections and keys, got " + describe(root));
  }
  int extends_line = 0;
  for (const auto& entry : root) {
    const YAML::Node key = entry.first;
    if (!key.IsScalar() || key.Scalar() != "extends") continue;
    const YAML::Node value = entry.second;
    const int line = key.Mark().is_null() ? 1 : key.Mark().line + 1;
    if (extends_line != 0) {
      fail(source, line, "extends",
           "given twice (first at line " + std::to_string(extends_line) +
               "); a file extends one file (to build on two, let one extend the other)");
    }
    extends_line = line;
    if (!value.IsScalar() || value.Scalar().empty()) {
      fail(source, line, "extends",
           "expected the path of the config file this one builds on (relative to this file), "
           "got " +
               describe(value));
    }
    std::filesystem::path base = value.Scalar();
    if (base.is_relative()) base = base_dir / base;
    std::error_code ec;
    const std::filesystem::path canon = std::filesystem::weakly_canonical(base, ec);
    const std::string id = ec ? base.lexically_normal().string() : canon.string();
    if (std::find(chain.begin(), chain.end(), id) != chain.end()) {
      std::string cycle;
      for (const auto& c : chain) cycle += c + " -> ";
      fail(source, line, "extends",
           "refused: the files extend each other in a cycle (" + cycle + id + ")");
    }
    if (chain.size() >= 32) {
      fail(source, line, "extends", "more than 32 files deep; is this intended?");
    }
    const std::string base_text = read_text_file(base.string(), source, line, "extends");
    chain.push_back(id);
    load_layers(base_text, base.string(), base.parent_path(), schema, chain, layers);
    chain.pop_back();
  }
  Layer layer{source, {}, {}};
  read_section(root, "", schema, source, layer.values, layer.lines, /*skip_extends=*/true);
  layers.push_back(std::move(layer));
}

// The Config's schema, or a logic_error for a default-constructed Config.
const Schema& require_schema(const Schema* schema) {
  if (schema == nullptr) throw std::logic_error("config: Config used before parse()/load_file()");
  return *schema;
}

const KeySpec& require_key(const Schema* schema, const std::string& path,
                           std::initializer_list<KeyType> types) {
  const KeySpec* spec = require_schema(schema).find(path);
  if (spec == nullptr) throw std::logic_error("config: no key '" + path + "' in the schema");
  if (types.size() > 0 && std::find(types.begin(), types.end(), spec->type) == types.end()) {
    throw std::logic_error("config: key '" + path + "' is a " + detail::type_name(spec->type));
  }
  return *spec;
}

// --- to_yaml ---------------------------------------------------------------------------

// The schema as a tree in order of first appearance, so sections print nested even when
// the schema interleaves them.
struct TreeNode {
  std::string name;
  const KeySpec* spec = nullptr;  // set for a value key, null for a section
  std::vector<TreeNode> children;
};

TreeNode build_tree(const Schema& schema) {
  TreeNode root;
  for (const auto& spec : schema.keys()) {
    TreeNode* node = &root;
    std::size_t start = 0;
    for (;;) {
      const std::size_t dot = spec.path.find('.', start);
      const std::string name = spec.path.substr(start, dot - start);
      auto child = std::find_if(node->children.begin(), node->children.end(),
                                [&](const TreeNode& c) { return c.name == name; });
      if (child == node->children.end()) {
        node->children.push_back(TreeNode{name, nullptr, {}});
        child = node->children.end() - 1;
      }
      node = &*child;
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    node->spec = &spec;
  }
  return root;
}

std::string key_comment(const KeySpec& spec) {
  std::string text;
  auto append = [&](const std::string& part) {
    if (part.empty()) return;
    if (!text.empty()) text += "; ";
    text += part;
  };
  std::string doc = spec.doc;
  std::replace(doc.begin(), doc.end(), '\n', ' ');
  append((spec.unit.empty() ? "" : "[" + spec.unit + "] ") + doc);
  append(spec.type == KeyType::kChoice ? "one of: " + detail::join_names(spec.choices)
                                       : detail::range_text(spec));
  if (spec.when) append("when " + detail::when_text(*spec.when));
  return text;
}

class YamlWriter {
 public:
  YamlWriter(const Schema& schema, const std::map<std::string, Value>& values)
      : schema_(schema), values_(values) {}

  void write(std::ostream& os, const TreeNode& section, const std::string& prefix,
             std::size_t depth) const {
    const std::string indent(2 * depth, ' ');
    // Left parts first, so the comments of one section line up.
    std::vector<std::string> heads;
    std::size_t width = 0;
    for (const auto& child : section.children) {
      const std::string path = join_path(prefix, child.name);
      std::string head =
          indent + (any_active(child) ? "" : "# ") + detail::yaml_string(child.name) + ":";
      if (child.spec != nullptr) head += " " + detail::format_value(values_.at(path));
      width = std::max(width, head.size());
      heads.push_back(std::move(head));
    }
    for (std::size_t i = 0; i < section.children.size(); ++i) {
      const TreeNode& child = section.children[i];
      if (child.spec == nullptr) {
        os << heads[i] << '\n';
        write(os, child, join_path(prefix, child.name), depth + 1);
        continue;
      }
      const std::string comment = key_comment(*child.spec);
      os << heads[i];
      if (!comment.empty()) os << std::string(width - heads[i].size() + 2, ' ') << "# " << comment;
      os << '\n';
    }
  }

 private:
  // Keys whose condition fails are written commented out: they hold their defaults, and
  // setting them would be an error when the text is read back.
  bool any_active(const TreeNode& node) const {
    if (node.spec != nullptr) return !unmet_condition(schema_, values_, *node.spec);
    return std::any_of(node.children.begin(), node.children.end(),
                       [&](const TreeNode& c) { return any_active(c); });
  }

  const Schema& schema_;
  const std::map<std::string, Value>& values_;
};

}  // namespace

Config Config::parse(const std::string& yaml_text, const Schema& schema,
                     const std::string& source_name) {
  std::vector<std::string> chain;
  return parse_layers(yaml_text, schema, source_name, std::filesystem::current_path(), chain);
}

Config Config::parse_layers(const std::string& yaml_text, const Schema& schema,
                            const std::string& source_name, const std::filesystem::path& base_dir,
                            std::vector<std::string>& chain) {
  schema.validate();
  std::vector<Layer> layers;
  load_layers(yaml_text, source_name, base_dir, schema, chain, layers);

  Config config;
  config.schema_ = &schema;
  for (const auto& spec : schema.keys()) {
    config.values_[spec.path] = spec.default_value;
    config.set_[spec.path] = false;
  }
  // Merged key by key, base first: a later file's value replaces an earlier one's.
  struct Origin {
    std::size_t layer;
    int line;
  };
  std::map<std::string, Origin> origin;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    for (const auto& [path, value] : layers[l].values) {
      config.values_[path] = value;
      origin[path] = Origin{l, layers[l].lines.at(path)};
    }
  }
  // Conditions are checked once every value is in, so a choice may come after the keys
  // it enables. A key a base file set whose model a later file changed no longer applies
  // and falls back to its default; any other unmet condition is an error, the first one
  // (by file, then line) reported, as a reader would meet it.
  for (bool dropped = true; dropped;) {
    dropped = false;
    for (auto it = origin.begin(); it != origin.end();) {
      const auto unmet = unmet_condition(schema, config.values_, *schema.find(it->first));
      const auto gate = unmet ? origin.find(unmet->when->path) : origin.end();
      if (unmet && gate != origin.end() && gate->second.layer > it->second.layer) {
        config.values_[it->first] = schema.find(it->first)->default_value;
        it = origin.erase(it);
        dropped = true;
      } else {
        ++it;
      }
    }
  }
  const std::pair<const std::string, Origin>* worst = nullptr;
  std::optional<Unmet> worst_unmet;
  for (const auto& entry : origin) {
    const auto unmet = unmet_condition(schema, config.values_, *schema.find(entry.first));
    if (unmet &&
        (worst == nullptr || entry.second.layer < worst->second.layer ||
         (entry.second.layer == worst->second.layer && entry.second.line < worst->second.line))) {
      worst = &entry;
      worst_unmet = unmet;
    }
  }
  if (worst != nullptr) {
    fail(layers[worst->second.layer].source, worst->second.line, worst->first,
         condition_problem(worst->first, *worst_unmet));
  }
  for (const auto& entry : origin) config.set_[entry.first] = true;
  return config;
}

Config Config::load_file(const std::string& path, const Schema& schema) {
  const std::string text = read_text_file(path, "", 0, "");
  std::error_code ec;
  const std::filesystem::path canon = std::filesystem::weakly_canonical(path, ec);
  std::vector<std::string> chain{ec ? path : canon.string()};
  return parse_layers(text, schema, path, std::filesystem::path(path).parent_path(), chain);
}

bool Config::get_bool(const std::string& path) const {
  require_key(schema_, path, {KeyType::kBool});
  return std::get<bool>(values_.at(path));
}

std::int64_t Config::get_int(const std::string& path) const {
  require_key(schema_, path, {KeyType::kInt});
  return std::get<std::int64_t>(values_.at(path));
}

double Config::get_double(const std::string& path) const {
  require_key(schema_, path, {KeyType::kDouble});
  return std::get<double>(values_.at(path));
}

const std::string& Config::get_string(const std::string& path) const {
  require_key(schema_, path, {KeyType::kString, KeyType::kChoice});
  return std::get<std::string>(values_.at(path));
}

std::array<double, 3> Config::get_vec3(const std::string& path) const {
  require_key(schema_, path, {KeyType::kVec3});
  return std::get<std::array<double, 3>>(values_.at(path));
}

std::array<std::int64_t, 3> Config::get_int3(const std::string& path) const {
  require_key(schema_, path, {KeyType::kInt3});
  return std::get<std::array<std::int64_t, 3>>(values_.at(path));
}

const Value& Config::value(const std::string& path) const {
  require_key(schema_, path, {});
  return values_.at(path);
}

bool Config::was_set(const std::string& path) const {
  require_key(schema_, path, {});
  return set_.at(path);
}

void Config::set_from_string(const std::string& path, const std::string& value_text) {
  const Schema& schema = require_schema(schema_);
  const KeySpec* spec = schema.find(path);
  if (spec == nullptr) {
    if (!path.empty() && detail::is_section(schema, path)) {
      fail(kOverrideSource, 1, path,
           "'" + path + "' is a section, not a key; its keys: " +
               detail::join_names(detail::child_names(schema, path)));
    }
    // Name the first segment that leaves the schema, as the file loader would.
    std::string prefix;
    std::size_t start = 0;
    for (;;) {
      const std::size_t dot = path.find('.', start);
      const std::string name = path.substr(start, dot - start);
      const std::string here = join_path(prefix, name);
      if (schema.find(here) != nullptr) {  // a value key with more path below it
        const std::string below = path.substr(dot + 1, path.find('.', dot + 1) - dot - 1);
        fail(kOverrideSource, 1, join_path(here, below),
             detail::unknown_key_problem(schema, here, below));
      }
      if (dot == std::string::npos || !detail::is_section(schema, here)) {
        fail(kOverrideSource, 1, here, detail::unknown_key_problem(schema, prefix, name));
      }
      prefix = here;
      start = dot + 1;
    }
  }

  YAML::Node node;
  try {
    node = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    fail(kOverrideSource, 1, path, "YAML syntax error in '" + value_text + "': " + e.msg);
  }
  const Site site{kOverrideSource, path, 1};
  if (node.IsMap()) {
    site.fail_at(1,
                 std::string("expected a ") + detail::type_name(spec->type) + " value, got a map");
  }
  Value value = read_value(*spec, node, site);
  check_range(*spec, value, site, 1);

  // Validate on a copy so a rejected override leaves the Config as it was.
  std::map<std::string, Value> staged = values_;
  staged[path] = value;
  if (const auto unmet = unmet_condition(schema, staged, *spec)) {
    fail(kOverrideSource, 1, path, condition_problem(path, *unmet));
  }
  if (spec->type == KeyType::kChoice) {
    for (const auto& other : schema.keys()) {
      if (!set_.at(other.path) || other.path == path) continue;
      if (const auto unmet = unmet_condition(schema, staged, other)) {
        fail(kOverrideSource, 1, path,
             "setting it to '" + std::get<std::string>(value) + "' would leave key '" + other.path +
                 "' set, but " + condition_problem(other.path, *unmet));
      }
    }
  }
  values_[path] = std::move(value);
  set_[path] = true;
}

std::string Config::to_yaml() const {
  const Schema& schema = require_schema(schema_);
  std::ostringstream os;
  os << "# Resolved configuration: every key with the value in force.\n"
     << "# Keys commented out do not apply under the choices made; they show defaults.\n";
  YamlWriter(schema, values_).write(os, build_tree(schema), "", 0);
  return os.str();
}

}  // namespace wurster::config
