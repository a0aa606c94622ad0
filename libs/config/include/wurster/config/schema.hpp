#pragma once
// Typed configuration schema and validated config documents.
//
// A Schema lists every key a run may set: its dotted path ("dem.floor.z"), type, unit,
// default and a one-line doc. Choice keys name models; sibling parameter blocks may be
// made conditional on a choice ("cfd.prescribed.velocity" only when cfd.backend is
// "prescribed"). Config::load parses a YAML file against the schema and throws
// ConfigError for anything not in it: unknown keys, wrong types, out-of-range values,
// unknown choice names. Every message names the key path, the line (1-based) where the
// value sits in the file, the value given and what is allowed. Every number must be finite
// (unless its key allows infinity) and every string valid UTF-8. A config file, and each
// file it extends, must be a regular file of at most kMaxConfigBytes.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace wurster::config {

/// A user error in a config: the message says what to fix.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The largest config file read (a FIFO or a device is refused before it is read).
inline constexpr std::size_t kMaxConfigBytes = 1 << 20;

/// The type of one key.
enum class KeyType { kBool, kInt, kDouble, kString, kChoice, kVec3, kInt3 };

/// A value of any key type.
using Value = std::variant<bool, std::int64_t, double, std::string, std::array<double, 3>,
                           std::array<std::int64_t, 3>>;

/// Condition under which a key may be set: the choice key `path` has value `equals`.
struct When {
  std::string path;    ///< dotted path of a choice key
  std::string equals;  ///< the choice that enables the key
};

/// Full description of one key.
struct KeySpec {
  std::string path;                  ///< dotted key path, e.g. "run.end_time"
  KeyType type = KeyType::kDouble;   ///< value type
  Value default_value;               ///< default used when the key is absent
  std::string unit;                  ///< SI unit ("" for dimensionless or none)
  std::string doc;                   ///< one-line documentation
  std::vector<std::string> choices;  ///< valid names for kChoice
  std::optional<double> min;         ///< inclusive lower bound (numeric, each component)
  std::optional<double> max;         ///< inclusive upper bound
  bool min_exclusive = false;        ///< lower bound is exclusive (e.g. "> 0")
  /// Why the range is what it is (printed in the reference). Every numeric value must be
  /// finite unless allow_infinite is set.
  std::string range_reason;
  bool allow_infinite = false;  ///< numeric: .inf / -.inf are values of this key
  /// String: the value is one file-name component (a folder under runs/): not empty, no
  /// '/', not "." or "..", no control characters, at most 255 bytes.
  bool file_name = false;
  std::optional<When> when;  ///< key allowed only when this holds
};

/// The set of keys a config may contain. Order of addition is the order printed.
class Schema {
 public:
  /// Adds a key; throws std::logic_error if the path is already present, is malformed or
  /// clashes with a section (a bug). The reference stays valid until the next add.
  KeySpec& add(KeySpec spec);
  // Convenience builders. Bounds: min/max inclusive unless min_exclusive is set on the
  // returned KeySpec.
  KeySpec& add_bool(std::string path, bool def, std::string doc);
  KeySpec& add_int(std::string path, std::int64_t def, std::string unit, std::string doc,
                   std::optional<double> min = {}, std::optional<double> max = {});
  KeySpec& add_double(std::string path, double def, std::string unit, std::string doc,
                      std::optional<double> min = {}, std::optional<double> max = {});
  KeySpec& add_string(std::string path, std::string def, std::string doc);
  KeySpec& add_choice(std::string path, std::string def, std::vector<std::string> choices,
                      std::string doc);
  KeySpec& add_vec3(std::string path, std::array<double, 3> def, std::string unit, std::string doc);
  KeySpec& add_int3(std::string path, std::array<std::int64_t, 3> def, std::string unit,
                    std::string doc, std::optional<double> min = {});

  /// Checks the schema itself (defaults of the right type and in range, `when` naming a
  /// choice key and one of its choices, no cycles); throws std::logic_error (a bug).
  /// Config::parse calls it, so specs edited through add()'s reference are checked too.
  void validate() const;

  /// Looks a key up; nullptr if absent.
  [[nodiscard]] const KeySpec* find(const std::string& path) const;
  /// All keys in order of addition.
  [[nodiscard]] const std::vector<KeySpec>& keys() const { return keys_; }

  /// Prints the reference: one entry per key with type, unit, default, range/choices,
  /// condition and doc. format "text" (aligned, for a terminal) or "markdown" (a table).
  void print_reference(std::ostream& os, const std::string& format = "text") const;

 private:
  std::vector<KeySpec> keys_;
  std::map<std::string, std::size_t> index_;
};

/// A validated config: every schema key has a value (given or default).
class Config {
 public:
  /// Parses and validates YAML text. The Config keeps a pointer to `schema`, which must
  /// outlive it. `source_name` (usually the file path) starts each
  /// error message: "<source>:<line>: <key path>: <problem>".
  static Config parse(const std::string& yaml_text, const Schema& schema,
                      const std::string& source_name = "<config>");
  /// Reads and validates a file; a missing or unreadable file is a ConfigError.
  ///
  /// A file may build on another: a top-level `extends: PATH` (relative to the file)
  /// reads PATH first (which may itself extend another), then this file's keys replace
  /// its values key by key. A key a base file set under a model (a `when` condition) that
  /// a later file switched to another model no longer applies and keeps its default.
  /// Errors name the file and line of the offending value; a cycle of files is refused,
  /// and so is a second `extends` in one file.
  static Config load_file(const std::string& path, const Schema& schema);

  /// Typed getters; the path must be in the schema with that type (else std::logic_error,
  /// a bug, not a user error).
  [[nodiscard]] bool get_bool(const std::string& path) const;
  [[nodiscard]] std::int64_t get_int(const std::string& path) const;
  [[nodiscard]] double get_double(const std::string& path) const;
  /// For kString and kChoice keys.
  [[nodiscard]] const std::string& get_string(const std::string& path) const;
  [[nodiscard]] std::array<double, 3> get_vec3(const std::string& path) const;
  [[nodiscard]] std::array<std::int64_t, 3> get_int3(const std::string& path) const;
  /// The value in force for any key, whatever its type (std::logic_error if unknown).
  [[nodiscard]] const Value& value(const std::string& path) const;
  /// True when the file set the key (false: default in force).
  [[nodiscard]] bool was_set(const std::string& path) const;

  /// Overrides one value after loading (command-line `--set key=value`); validated like a
  /// file value, errors name the key and "<override>". Conditions are checked against the
  /// values in force, so set a choice before the keys it enables. On error nothing changes.
  void set_from_string(const std::string& path, const std::string& value_text);

  /// The resolved config as YAML: every key with its value in force, nested by path,
  /// commented with units. Parsing this text with the same schema gives an equal Config.
  [[nodiscard]] std::string to_yaml() const;

 private:
  static Config parse_layers(const std::string& yaml_text, const Schema& schema,
                             const std::string& source_name, const std::filesystem::path& base_dir,
                             std::vector<std::string>& chain);
  const Schema* schema_ = nullptr;
  std::map<std::string, Value> values_;
  std::map<std::string, bool> set_;
};

}  // namespace wurster::config
