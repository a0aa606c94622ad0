// Tests of wurster_config: schema building, YAML loading and its error messages,
// overrides, to_yaml() round trips and the reference printer.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "wurster/config/schema.hpp"

namespace wurster::config {
namespace {

// A schema shaped like a real run: nested sections, every key type, bounds with and
// without units, choices and conditional blocks.
Schema make_schema() {
  Schema s;
  s.add_double("run.end_time", 1.0, "s", "Simulated time to reach", 0.0).min_exclusive = true;
  s.add_string("run.name", "wurster", "Name used for output files");
  s.add_bool("run.restart", false, "Resume from the last checkpoint");
  s.add_double("dem.dt", 1e-5, "s", "DEM time step", 0.0).min_exclusive = true;
  s.add_double("dem.floor.z", 0.0, "m", "Height of the floor plane");
  s.add_double("dem.floor.restitution", 0.5, "", "Normal restitution coefficient", 0.0, 1.0);
  s.add_vec3("dem.gravity", {0.0, 0.0, -9.81}, "m/s^2", "Gravitational acceleration");
  s.add_int("dem.particles", 1000, "", "Number of particles", 1.0);
  s.add_choice("cfd.backend", "fv", {"fv", "prescribed"}, "Fluid solver");
  s.add_vec3("cfd.prescribed.velocity", {0.0, 0.0, 0.0}, "m/s", "Imposed fluid velocity").when =
      When{"cfd.backend", "prescribed"};
  s.add_int3("cfd.fv.cells", {10, 10, 40}, "", "Cells along x, y and z", 1.0).when =
      When{"cfd.backend", "fv"};
  s.add_choice("cfd.drag.model", "schiller_naumann", {"schiller_naumann", "gidaspow"},
               "Drag correlation");
  return s;
}

// The message of the ConfigError that parsing `text` throws ("" if none is thrown).
std::string parse_error(const std::string& text, const Schema& schema,
                        const std::string& source = "run.yaml") {
  try {
    (void)Config::parse(text, schema, source);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string override_error(Config& config, const std::string& path, const std::string& text) {
  try {
    config.set_from_string(path, text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_CONTAINS(haystack, needle)                                                          \
  do {                                                                                             \
    const std::string& h_ = (haystack);                                                            \
    EXPECT_NE(h_.find(needle), std::string::npos) << "missing: " << (needle) << "\n   in: " << h_; \
  } while (false)

class ConfigTest : public ::testing::Test {
 protected:
  Schema schema_ = make_schema();
};

// --- defaults and valid files -----------------------------------------------------------

TEST_F(ConfigTest, EmptyTextGivesDefaults) {
  for (const char* text : {"", "# only a comment\n", "---\n"}) {
    const Config c = Config::parse(text, schema_);
    EXPECT_DOUBLE_EQ(c.get_double("run.end_time"), 1.0);
    EXPECT_EQ(c.get_string("run.name"), "wurster");
    EXPECT_FALSE(c.get_bool("run.restart"));
    EXPECT_DOUBLE_EQ(c.get_double("dem.dt"), 1e-5);
    EXPECT_EQ(c.get_vec3("dem.gravity"), (std::array<double, 3>{0.0, 0.0, -9.81}));
    EXPECT_EQ(c.get_int("dem.particles"), 1000);
    EXPECT_EQ(c.get_string("cfd.backend"), "fv");
    EXPECT_EQ(c.get_int3("cfd.fv.cells"), (std::array<std::int64_t, 3>{10, 10, 40}));
    for (const auto& key : schema_.keys()) EXPECT_FALSE(c.was_set(key.path)) << key.path;
  }
}

TEST_F(ConfigTest, ReadsEveryType) {
  const Config c = Config::parse(R"(
run:
  end_time: 2.5
  name: "batch 7"
  restart: true
dem:
  dt: 2e-6
  floor: {z: -0.25, restitution: 1}
  gravity: [0, -9.81, 0]
  particles: +250
cfd:
  backend: prescribed
  prescribed:
    velocity: [0.5, 0, 1e-3]
  drag:
    model: gidaspow
)",
                                 schema_);
  EXPECT_DOUBLE_EQ(c.get_double("run.end_time"), 2.5);
  EXPECT_EQ(c.get_string("run.name"), "batch 7");
  EXPECT_TRUE(c.get_bool("run.restart"));
  EXPECT_DOUBLE_EQ(c.get_double("dem.dt"), 2e-6);
  EXPECT_DOUBLE_EQ(c.get_double("dem.floor.z"), -0.25);
  EXPECT_DOUBLE_EQ(c.get_double("dem.floor.restitution"), 1.0);
  EXPECT_EQ(c.get_vec3("dem.gravity"), (std::array<double, 3>{0.0, -9.81, 0.0}));
  EXPECT_EQ(c.get_int("dem.particles"), 250);
  EXPECT_EQ(c.get_string("cfd.backend"), "prescribed");
  EXPECT_EQ(c.get_vec3("cfd.prescribed.velocity"), (std::array<double, 3>{0.5, 0.0, 1e-3}));
  EXPECT_EQ(c.get_string("cfd.drag.model"), "gidaspow");
  EXPECT_TRUE(c.was_set("dem.floor.z"));
  EXPECT_FALSE(c.was_set("cfd.fv.cells"));
  EXPECT_EQ(std::get<double>(c.value("dem.dt")), 2e-6);
}

TEST_F(ConfigTest, IntegerAcceptedForDouble) {
  const Config c = Config::parse("run:\n  end_time: 1\n", schema_);
  EXPECT_EQ(c.get_double("run.end_time"), 1.0);
}

// Infinity is a value only where a key says so (allow_infinite); everywhere else a number
// must be finite, in a vector's every element too.
Schema infinite_end_time() {
  Schema s = make_schema();
  Schema t;
  for (KeySpec k : s.keys()) {
    if (k.path == "run.end_time") k.allow_infinite = true;
    t.add(std::move(k));
  }
  return t;
}

TEST_F(ConfigTest, InfinityAcceptedAsYamlSpelling) {
  const Schema schema = infinite_end_time();
  const Config c = Config::parse("run:\n  end_time: .inf\n", schema);
  EXPECT_TRUE(std::isinf(c.get_double("run.end_time")));
  EXPECT_CONTAINS(parse_error("run:\n  end_time: inf\n", schema),
                  "expected a number (double), got 'inf'");
}

TEST_F(ConfigTest, InfinityRefusedUnlessTheKeyAllowsIt) {
  EXPECT_CONTAINS(parse_error("run:\n  end_time: .inf\n", schema_),
                  "run.yaml:2: run.end_time: value .inf is not finite; every number must be a "
                  "finite value > 0 s");
  EXPECT_CONTAINS(parse_error("dem:\n  floor: {z: -.inf}\n", schema_),
                  "run.yaml:2: dem.floor.z: value -.inf is not finite");
  EXPECT_CONTAINS(parse_error("dem:\n  gravity: [0, .inf, 0]\n", schema_),
                  "dem.gravity: element 1: value .inf is not finite");
  Config c = Config::parse("", schema_);
  EXPECT_CONTAINS(override_error(c, "dem.floor.z", ".inf"),
                  "<override>:1: dem.floor.z: value .inf");
  // A number beyond the double range is no number either.
  EXPECT_CONTAINS(parse_error("dem:\n  floor: {z: 1e999}\n", schema_),
                  "expected a number (double), got '1e999'");
}

TEST_F(ConfigTest, RangeReasonInTheMessageAndTheReference) {
  Schema s;
  s.add_double("a.b", 1.0, "m", "A length", 0.0, 10.0).range_reason = "the vessel is smaller";
  EXPECT_CONTAINS(parse_error("a: {b: 20}\n", s),
                  "value 20 is out of range: must be in [0, 10] m (the vessel is smaller)");
  std::ostringstream os;
  s.print_reference(os);
  EXPECT_CONTAINS(os.str(), "A length (range: the vessel is smaller)");
}

TEST_F(ConfigTest, StringsMustBeUtf8) {
  // yaml-cpp passes raw bytes of a plain scalar through.
  EXPECT_CONTAINS(parse_error("run:\n  name: ab\xc3\n", schema_),
                  "run.yaml:2: run.name: the text is not valid UTF-8 (bad byte 0xc3 at byte 2)");
  EXPECT_CONTAINS(parse_error("run:\n  name: \xc0\xaf\n", schema_),
                  "not valid UTF-8");  // overlong '/'
  EXPECT_CONTAINS(parse_error("run:\n  name: \xed\xa0\x80\n", schema_),
                  "not valid UTF-8");  // surrogate
  EXPECT_EQ(
      Config::parse("run:\n  name: gr\xc3\xbcn-\xe2\x82\xac\n", schema_).get_string("run.name"),
      "gr\xc3\xbcn-\xe2\x82\xac");
}

TEST_F(ConfigTest, FileNameKeys) {
  Schema s;
  s.add_string("run.name", "x", "Folder name").file_name = true;
  for (const char* bad : {"\"\"", "\"..\"", ".", "a/b", "../up", "/abs", "\"a\\nb\""}) {
    EXPECT_CONTAINS(parse_error(std::string("run:\n  name: ") + bad + "\n", s),
                    "run.yaml:2: run.name: value '");
    EXPECT_CONTAINS(parse_error(std::string("run:\n  name: ") + bad + "\n", s),
                    "it must be a plain file name");
  }
  EXPECT_CONTAINS(parse_error("run: {name: \"\"}\n", s), "value '' is empty");
  EXPECT_CONTAINS(parse_error("run: {name: a/b}\n", s), "value 'a/b' contains '/'");
  EXPECT_CONTAINS(parse_error("run: {name: " + std::string(256, 'a') + "}\n", s), "256 bytes long");
  EXPECT_EQ(Config::parse("run: {name: ..a.b-c_1}\n", s).get_string("run.name"), "..a.b-c_1");
  Config c = Config::parse("", s);
  EXPECT_CONTAINS(override_error(c, "run.name", "../x"), "<override>:1: run.name: value '../x'");
  EXPECT_THROW(
      {
        Schema t;
        t.add_string("a.b", "x/y", "bad default").file_name = true;
        t.validate();
      },
      std::logic_error);
}

TEST_F(ConfigTest, NanIsNotANumber) {
  EXPECT_CONTAINS(parse_error("dem:\n  floor:\n    z: .nan\n", schema_),
                  "run.yaml:3: dem.floor.z: expected a number (double), got '.nan'");
}

TEST_F(ConfigTest, EmptySectionSetsNothing) {
  const Config c = Config::parse("dem:\ncfd:\n  drag:\n", schema_);
  EXPECT_FALSE(c.was_set("dem.dt"));
}

TEST_F(ConfigTest, StringKeyTakesAnyScalarText) {
  const Config c = Config::parse("run:\n  name: 42\n", schema_);
  EXPECT_EQ(c.get_string("run.name"), "42");
  EXPECT_EQ(Config::parse("run:\n  name: \"\"\n", schema_).get_string("run.name"), "");
}

// --- unknown keys -------------------------------------------------------------------------

TEST_F(ConfigTest, UnknownKeySuggestsCloseSibling) {
  const std::string msg = parse_error("dem:\n  dt: 1e-5\n  flor:\n    z: 1\n", schema_);
  EXPECT_CONTAINS(msg, "run.yaml:3: dem.flor: ");
  EXPECT_CONTAINS(msg, "unknown key 'dem.flor'");
  EXPECT_CONTAINS(msg, "did you mean 'dem.floor'?");
}

TEST_F(ConfigTest, UnknownKeySuggestsForSwappedLetters) {
  EXPECT_CONTAINS(parse_error("dme:\n  dt: 1\n", schema_), "did you mean 'dem'?");
  EXPECT_CONTAINS(parse_error("dem:\n  floor:\n    restitutoin: 1\n", schema_),
                  "did you mean 'dem.floor.restitution'?");
}

TEST_F(ConfigTest, UnknownKeyListsValidKeysWhenNothingIsClose) {
  const std::string msg = parse_error("dem:\n  timestep: 1\n", schema_);
  EXPECT_CONTAINS(msg, "run.yaml:2: dem.timestep: unknown key 'dem.timestep'");
  EXPECT_CONTAINS(msg, "valid keys under 'dem': dt, floor, gravity, particles");
  EXPECT_EQ(msg.find("did you mean"), std::string::npos);
}

TEST_F(ConfigTest, UnknownTopLevelKey) {
  const std::string msg = parse_error("\n\nsolver: 3\n", schema_);
  EXPECT_CONTAINS(msg, "run.yaml:3: solver: unknown key 'solver'");
  EXPECT_CONTAINS(msg, "valid top-level keys: run, dem, cfd");
}

TEST_F(ConfigTest, FlatDottedKeyGetsNestingHint) {
  const std::string msg = parse_error("dem.floor.z: 1\n", schema_);
  EXPECT_CONTAINS(msg, "run.yaml:1: dem.floor.z: unknown key 'dem.floor.z'");
  EXPECT_CONTAINS(msg, "write it as dem: {floor: {z: ...}}");
  EXPECT_CONTAINS(parse_error("dem:\n  floor.z: 1\n", schema_), "write it as floor: {z: ...}");
  EXPECT_CONTAINS(parse_error("dem.flor: 1\n", schema_), "unknown key 'dem.flor'");
}

TEST_F(ConfigTest, KeyBelowAValueKey) {
  EXPECT_CONTAINS(parse_error("dem:\n  dt:\n    x: 1\n", schema_), "got a map");
}

// --- wrong types ----------------------------------------------------------------------

TEST_F(ConfigTest, WrongTypeMessages) {
  EXPECT_CONTAINS(parse_error("dem:\n  dt: abc\n", schema_),
                  "run.yaml:2: dem.dt: expected a number (double), got 'abc'");
  EXPECT_CONTAINS(parse_error("dem:\n  particles: 1.5\n", schema_),
                  "run.yaml:2: dem.particles: expected an integer, got '1.5'");
  EXPECT_CONTAINS(parse_error("dem:\n  particles: 1e3\n", schema_),
                  "expected an integer, got '1e3'");
  EXPECT_CONTAINS(parse_error("dem:\n  particles: 99999999999999999999\n", schema_),
                  "outside the 64-bit range");
  EXPECT_CONTAINS(parse_error("run:\n  restart: yes\n", schema_),
                  "run.yaml:2: run.restart: expected true or false, got 'yes'");
  EXPECT_CONTAINS(parse_error("run:\n  restart: 1\n", schema_), "expected true or false");
  EXPECT_CONTAINS(parse_error("run:\n  restart: True\n", schema_), "expected true or false");
  EXPECT_CONTAINS(parse_error("run:\n  name: [a, b]\n", schema_), "expected a string, got a list");
}

TEST_F(ConfigTest, QuotedNumberIsAString) {
  const std::string msg = parse_error("dem:\n  dt: \"1e-5\"\n", schema_);
  EXPECT_CONTAINS(msg, "expected a number (double), got '1e-5'");
  EXPECT_CONTAINS(msg, "remove the quotes");
  EXPECT_CONTAINS(parse_error("run:\n  restart: \"true\"\n", schema_), "expected true or false");
}

TEST_F(ConfigTest, MissingValueNamesTheKeyLine) {
  // yaml-cpp marks an empty value on the next line; the error must point at the key.
  const std::string msg = parse_error("dem:\n  dt:\n  particles: 3\n", schema_);
  EXPECT_CONTAINS(msg, "run.yaml:2: dem.dt: expected a number (double), got no value");
  EXPECT_CONTAINS(parse_error("run:\n  name:\n", schema_), "expected a string, got no value");
}

TEST_F(ConfigTest, Vec3Messages) {
  EXPECT_CONTAINS(parse_error("dem:\n  gravity: [0, -9.81]\n", schema_),
                  "run.yaml:2: dem.gravity: expected a list of 3 numbers, got 2 values");
  EXPECT_CONTAINS(parse_error("dem:\n  gravity: [1]\n", schema_),
                  "expected a list of 3 numbers, got 1 value");
  EXPECT_CONTAINS(parse_error("dem:\n  gravity: 9.81\n", schema_),
                  "expected a list of 3 numbers, got '9.81' (write it as [x, y, z])");
  EXPECT_CONTAINS(parse_error("dem:\n  gravity: [0, abc, 0]\n", schema_),
                  "dem.gravity: element 1: expected a number (double), got 'abc'");
  EXPECT_CONTAINS(parse_error("dem:\n  gravity: [0, [1], 0]\n", schema_),
                  "element 1: expected a number (double), got a list");
  EXPECT_CONTAINS(parse_error("dem:\n  gravity: {x: 1}\n", schema_), "got a map");
}

TEST_F(ConfigTest, Vec3ElementErrorUsesElementLine) {
  const std::string msg = parse_error("dem:\n  gravity:\n    - 0\n    - 0\n    - down\n", schema_);
  EXPECT_CONTAINS(msg,
                  "run.yaml:5: dem.gravity: element 2: expected a number (double), got 'down'");
}

TEST_F(ConfigTest, Int3Messages) {
  EXPECT_CONTAINS(parse_error("cfd:\n  fv:\n    cells: [1, 2]\n", schema_),
                  "run.yaml:3: cfd.fv.cells: expected a list of 3 integers, got 2 values");
  EXPECT_CONTAINS(parse_error("cfd:\n  fv:\n    cells: [1, 2.5, 3]\n", schema_),
                  "element 1: expected an integer, got '2.5'");
}

// --- ranges ---------------------------------------------------------------------------

TEST_F(ConfigTest, RangeMessages) {
  EXPECT_CONTAINS(parse_error("dem:\n  dt: 0\n", schema_),
                  "run.yaml:2: dem.dt: value 0 is out of range: must be > 0 s");
  EXPECT_CONTAINS(
      parse_error("dem:\n  floor:\n    restitution: 1.5\n", schema_),
      "run.yaml:3: dem.floor.restitution: value 1.5 is out of range: must be in [0, 1]");
  EXPECT_CONTAINS(parse_error("dem:\n  floor:\n    restitution: -0.1\n", schema_),
                  "must be in [0, 1]");
  EXPECT_CONTAINS(parse_error("dem:\n  particles: 0\n", schema_),
                  "dem.particles: value 0 is out of range: must be >= 1");
  EXPECT_CONTAINS(parse_error("cfd:\n  fv:\n    cells: [4, 0, 4]\n", schema_),
                  "element 1: value 0 is out of range: must be >= 1");
}

TEST_F(ConfigTest, BoundsAreInclusiveUnlessExclusive) {
  EXPECT_NO_THROW((void)Config::parse("dem:\n  floor:\n    restitution: 0\n", schema_));
  EXPECT_NO_THROW((void)Config::parse("dem:\n  particles: 1\n", schema_));
  EXPECT_NO_THROW((void)Config::parse("dem:\n  dt: 1e-300\n", schema_));
}

TEST(ConfigRange, MaxOnlyAndExclusiveTwoSided) {
  Schema s;
  s.add_double("a", 0.0, "Pa", "Upper bound only", {}, 10.0);
  s.add_double("b", 0.5, "", "Open at the bottom", 0.0, 1.0).min_exclusive = true;
  EXPECT_CONTAINS(parse_error("a: 11\n", s), "value 11 is out of range: must be <= 10 Pa");
  EXPECT_CONTAINS(parse_error("b: 0\n", s), "must be in (0, 1]");
}

// --- choices and conditions -----------------------------------------------------------

TEST_F(ConfigTest, UnknownChoice) {
  const std::string msg = parse_error("cfd:\n  drag:\n    model: gidaspw\n", schema_);
  EXPECT_CONTAINS(msg, "run.yaml:3: cfd.drag.model: ");
  EXPECT_CONTAINS(msg, "unknown model 'gidaspw'; valid: schiller_naumann, gidaspow");
  EXPECT_CONTAINS(msg, "did you mean 'gidaspow'?");
  EXPECT_CONTAINS(parse_error("cfd:\n  backend: [fv]\n", schema_), "one of: fv, prescribed");
}

TEST_F(ConfigTest, ConditionalKeyWhenConditionFalse) {
  const std::string msg =
      parse_error("cfd:\n  backend: fv\n  prescribed:\n    velocity: [1, 0, 0]\n", schema_);
  EXPECT_CONTAINS(msg, "run.yaml:4: cfd.prescribed.velocity: ");
  EXPECT_CONTAINS(msg,
                  "key 'cfd.prescribed.velocity' applies only when cfd.backend is "
                  "'prescribed' (it is 'fv')");
}

TEST_F(ConfigTest, ConditionalKeyAgainstDefaultChoice) {
  EXPECT_CONTAINS(parse_error("cfd:\n  prescribed:\n    velocity: [1, 0, 0]\n", schema_),
                  "applies only when cfd.backend is 'prescribed' (it is 'fv')");
}

TEST_F(ConfigTest, ConditionMayComeAfterTheKey) {
  const Config c = Config::parse(
      "cfd:\n  prescribed:\n    velocity: [1, 0, 0]\n  backend: prescribed\n", schema_);
  EXPECT_EQ(c.get_vec3("cfd.prescribed.velocity")[0], 1.0);
  EXPECT_CONTAINS(
      parse_error("cfd:\n  fv:\n    cells: [2, 2, 2]\n  backend: prescribed\n", schema_),
      "run.yaml:3: cfd.fv.cells: key 'cfd.fv.cells' applies only when "
      "cfd.backend is 'fv' (it is 'prescribed')");
}

TEST(ConfigConditions, NestedConditionsReportTheRootCause) {
  Schema s;
  s.add_choice("mode", "off", {"off", "on"}, "Master switch");
  s.add_choice("sub.kind", "a", {"a", "b"}, "Kind").when = When{"mode", "on"};
  s.add_double("sub.b.x", 1.0, "", "Only for kind b").when = When{"sub.kind", "b"};
  EXPECT_NO_THROW((void)Config::parse("mode: on\nsub: {kind: b, b: {x: 2}}\n", s));
  EXPECT_CONTAINS(parse_error("sub: {b: {x: 2}}\nmode: on\n", s),
                  "applies only when sub.kind is 'b' (it is 'a')");
  // The earliest offending line is reported.
  EXPECT_CONTAINS(parse_error("sub:\n  kind: b\n  b: {x: 2}\n", s),
                  "run.yaml:2: sub.kind: key 'sub.kind' applies only when mode is 'on'");
}

// --- structure errors -----------------------------------------------------------------

TEST_F(ConfigTest, YamlSyntaxError) {
  const std::string msg = parse_error("dem:\n  dt: 1\n  gravity: [0, 0\nrun: {}\n", schema_);
  EXPECT_CONTAINS(msg, "run.yaml:");
  EXPECT_CONTAINS(msg, "YAML syntax error: ");
  EXPECT_CONTAINS(msg, "end of sequence flow not found");
  EXPECT_CONTAINS(parse_error("run:\n  name: a\n  restart: b: c\n", schema_),
                  "run.yaml:3: YAML syntax error: illegal map value");
}

// yaml-cpp 0.7's YAML::LoadAll never returns on a stray ',' after a block node (an empty
// document after another, at the ','): found by fuzz/fuzz_config.cpp, seed
// fuzz/corpus/config/crash-stray-flow-entry.yaml. The parse must end in a syntax error.
TEST_F(ConfigTest, StrayFlowEntryIsASyntaxErrorNotAHang) {
  EXPECT_CONTAINS(parse_error("- 1\n,\n", schema_),
                  "run.yaml:2: YAML syntax error: unexpected ',' (column 1)");
  // The fuzzer's input itself.
  EXPECT_CONTAINS(parse_error(std::string("- 1z\n,\0 2\n", 10), schema_),
                  "run.yaml:2: YAML syntax error: unexpected ','");
}

TEST_F(ConfigTest, ValueWhereSectionExpected) {
  EXPECT_CONTAINS(parse_error("run: {}\ndem: 3\n", schema_),
                  "run.yaml:2: dem: expected a section (a map of keys: dt, floor, gravity, "
                  "particles), got the value '3'");
  EXPECT_CONTAINS(parse_error("dem:\n  floor: [1, 2]\n", schema_),
                  "dem.floor: expected a section (a map of keys: z, restitution), got a list");
}

TEST_F(ConfigTest, MapWhereValueExpected) {
  EXPECT_CONTAINS(parse_error("dem:\n  dt:\n    value: 1\n", schema_),
                  "run.yaml:3: dem.dt: expected a double value, got a map; 'dem.dt' is a key, "
                  "not a section");
}

TEST_F(ConfigTest, TopLevelMustBeAMap) {
  EXPECT_CONTAINS(parse_error("- a\n- b\n", schema_),
                  "run.yaml:1: the top level must be a map of sections and keys, got a list");
  EXPECT_CONTAINS(parse_error("hello\n", schema_), "got 'hello'");
}

TEST_F(ConfigTest, DuplicateKeys) {
  EXPECT_CONTAINS(parse_error("dem:\n  dt: 1\n  particles: 2\n  dt: 3\n", schema_),
                  "run.yaml:4: dem.dt: duplicate key 'dt' (first given at line 2)");
  EXPECT_CONTAINS(parse_error("dem: {dt: 1}\ndem: {particles: 2}\n", schema_),
                  "run.yaml:2: dem: duplicate key 'dem' (first given at line 1)");
}

TEST_F(ConfigTest, NonScalarKey) {
  EXPECT_CONTAINS(parse_error("? [a, b]\n: 1\n", schema_), "keys must be plain names");
}

TEST_F(ConfigTest, MultipleDocuments) {
  EXPECT_CONTAINS(parse_error("dem: {dt: 1}\n---\nrun: {}\n", schema_),
                  "run.yaml:3: expected one YAML document, found 2");
}

// --- files ------------------------------------------------------------------------------

class ConfigFileTest : public ConfigTest {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("wurster_config_test_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  std::filesystem::path dir_;
};

TEST_F(ConfigFileTest, LoadsFile) {
  const std::string path = write("run.yaml", "dem:\n  particles: 7\n");
  EXPECT_EQ(Config::load_file(path, schema_).get_int("dem.particles"), 7);
}

TEST_F(ConfigFileTest, ErrorsNameTheFile) {
  const std::string path = write("bad.yaml", "dem:\n  particles: many\n");
  try {
    (void)Config::load_file(path, schema_);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":2: dem.particles: ", 0), 0U) << e.what();
  }
}

TEST_F(ConfigFileTest, MissingFile) {
  const std::string path = (dir_ / "absent.yaml").string();
  try {
    (void)Config::load_file(path, schema_);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot read config file '" + path + "': No such file or directory");
  }
}

TEST_F(ConfigFileTest, DirectoryIsNotAFile) {
  try {
    (void)Config::load_file(dir_.string(), schema_);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "cannot read config file '" + dir_.string() + "': ");
    EXPECT_CONTAINS(e.what(), "directory");
  }
}

// --- extends ----------------------------------------------------------------------------

std::string load_error(const std::string& path, const Schema& schema) {
  try {
    (void)Config::load_file(path, schema);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST_F(ConfigFileTest, ExtendsMergesKeyByKey) {
  std::filesystem::create_directories(dir_ / "presets");
  write("base.yaml",
        "run:\n  name: base\n  end_time: 2\ndem:\n  particles: 7\n  floor: {z: 0.5}\n");
  const std::string child =
      write("presets/child.yaml",
            "extends: ../base.yaml\nrun: {name: child}\ndem:\n  floor: {restitution: 0.9}\n");
  const Config c = Config::load_file(child, schema_);
  EXPECT_EQ(c.get_string("run.name"), "child");  // overridden
  EXPECT_EQ(c.get_double("run.end_time"), 2.0);  // inherited
  EXPECT_EQ(c.get_int("dem.particles"), 7);      // inherited
  EXPECT_EQ(c.get_double("dem.floor.z"), 0.5);   // sibling of an overridden key kept
  EXPECT_EQ(c.get_double("dem.floor.restitution"), 0.9);
  EXPECT_TRUE(c.was_set("dem.particles"));
  EXPECT_FALSE(c.was_set("dem.dt"));
}

TEST_F(ConfigFileTest, ExtendsChains) {
  write("a.yaml", "dem: {particles: 1}\nrun: {end_time: 3}\n");
  write("b.yaml", "extends: a.yaml\ndem: {particles: 2}\n");
  const std::string c = write("c.yaml", "extends: b.yaml\nrun: {name: c}\n");
  const Config cfg = Config::load_file(c, schema_);
  EXPECT_EQ(cfg.get_int("dem.particles"), 2);
  EXPECT_EQ(cfg.get_double("run.end_time"), 3.0);
}

TEST_F(ConfigFileTest, ExtendsErrorNamesTheFileAndLineOfTheBadValue) {
  const std::string base = write("base.yaml", "run:\n  name: x\ndem:\n  particles: many\n");
  const std::string child = write("child.yaml", "extends: base.yaml\nrun: {end_time: 1}\n");
  const std::string msg = load_error(child, schema_);
  EXPECT_EQ(msg.rfind(base + ":4: dem.particles: expected an integer", 0), 0U) << msg;
  const std::string child2 = write("child2.yaml", "extends: base2.yaml\n\ndem: {particles: 0}\n");
  write("base2.yaml", "run: {name: y}\n");
  EXPECT_CONTAINS(load_error(child2, schema_),
                  child2 + ":3: dem.particles: value 0 is out of range");
}

TEST_F(ConfigFileTest, ExtendsRefusesCycles) {
  write("a.yaml", "extends: b.yaml\n");
  write("b.yaml", "extends: c.yaml\n");
  const std::string c = write("c.yaml", "extends: a.yaml\n");
  const std::string msg = load_error(c, schema_);
  EXPECT_CONTAINS(msg, "extends: refused: the files extend each other in a cycle");
  EXPECT_CONTAINS(msg, ":1: extends");
  const std::string self = write("self.yaml", "extends: self.yaml\n");
  EXPECT_CONTAINS(load_error(self, schema_), "cycle");
}

TEST_F(ConfigFileTest, ExtendsMissingOrBadBase) {
  const std::string child = write("child.yaml", "run: {name: z}\nextends: nowhere.yaml\n");
  EXPECT_CONTAINS(load_error(child, schema_),
                  child + ":2: extends: cannot read '" + (dir_ / "nowhere.yaml").string());
  const std::string list = write("list.yaml", "extends: [a.yaml]\n");
  EXPECT_CONTAINS(load_error(list, schema_), list + ":1: extends: expected the path");
}

TEST_F(ConfigFileTest, ExtendsGivenTwiceIsRefused) {
  write("a.yaml", "dem: {particles: 1}\n");
  write("b.yaml", "dem: {particles: 2}\n");
  const std::string c = write("c.yaml", "extends: a.yaml\nrun: {name: c}\nextends: b.yaml\n");
  EXPECT_CONTAINS(load_error(c, schema_),
                  c + ":3: extends: given twice (first at line 1); a file extends one file");
}

TEST_F(ConfigFileTest, OnlyRegularFilesUnderTheSizeLimit) {
  // A FIFO with no writer: opening it must not wait (the test would hang), and it is refused.
  const std::string fifo = (dir_ / "fifo.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string child = write("child.yaml", "extends: fifo.yaml\n");
  EXPECT_CONTAINS(load_error(child, schema_),
                  child + ":1: extends: cannot read '" + fifo +
                      "': it is a FIFO; a config must be a regular file");
  EXPECT_CONTAINS(load_error(fifo, schema_),
                  "cannot read config file '" + fifo + "': it is a FIFO");
  // A device that never ends: refused before a byte is read.
  const std::string zero = write("zero.yaml", "extends: /dev/zero\n");
  EXPECT_CONTAINS(load_error(zero, schema_), "cannot read '/dev/zero': it is a character device");
  // One byte over the limit (a comment, so the text would otherwise parse).
  const std::string big = write("big.yaml", "#" + std::string(kMaxConfigBytes, 'x') + "\n");
  const std::string big_child = write("big_child.yaml", "extends: big.yaml\n");
  EXPECT_CONTAINS(load_error(big_child, schema_),
                  "': it is " + std::to_string(kMaxConfigBytes + 2) +
                      " bytes; a config file may have at most " + std::to_string(kMaxConfigBytes));
  const std::string fits = write("fits.yaml", "#" + std::string(kMaxConfigBytes - 2, 'x') + "\n");
  EXPECT_NO_THROW((void)Config::load_file(fits, schema_));
}

TEST_F(ConfigFileTest, ExtendsModelSwitchDropsTheBaseModelKeys) {
  write("base.yaml", "cfd:\n  backend: fv\n  fv: {cells: [2, 2, 2]}\n");
  const std::string child = write("child.yaml", "extends: base.yaml\ncfd: {backend: prescribed}\n");
  const Config c = Config::load_file(child, schema_);
  EXPECT_EQ(c.get_string("cfd.backend"), "prescribed");
  EXPECT_FALSE(c.was_set("cfd.fv.cells"));
  // A key the same file sets under a model it does not choose is still an error.
  const std::string bad = write(
      "bad.yaml", "extends: base.yaml\ncfd:\n  backend: prescribed\n  fv: {cells: [3, 3, 3]}\n");
  EXPECT_CONTAINS(load_error(bad, schema_),
                  bad + ":4: cfd.fv.cells: key 'cfd.fv.cells' applies only when");
}

// --- to_yaml ----------------------------------------------------------------------------

void expect_same_values(const Config& a, const Config& b, const Schema& schema) {
  for (const auto& key : schema.keys()) {
    const Value& va = a.value(key.path);
    const Value& vb = b.value(key.path);
    if (const auto* d = std::get_if<double>(&va)) {
      // Bitwise equality, so -0.0 and the last bit of a double survive.
      const double e = std::get<double>(vb);
      EXPECT_EQ(std::signbit(*d), std::signbit(e)) << key.path;
      EXPECT_TRUE(*d == e || (std::isnan(*d) && std::isnan(e)))
          << key.path << ": " << *d << " vs " << e;
    } else {
      EXPECT_EQ(va, vb) << key.path;
    }
  }
}

TEST_F(ConfigTest, ToYamlRoundTripsDefaults) {
  const Config c = Config::parse("", schema_);
  const std::string text = c.to_yaml();
  expect_same_values(c, Config::parse(text, schema_), schema_);
}

TEST_F(ConfigTest, ToYamlIsNestedAndCommented) {
  const std::string text = Config::parse("", schema_).to_yaml();
  EXPECT_CONTAINS(text, "\ndem:\n  dt: 1e-05");
  EXPECT_CONTAINS(text, "# [s] DEM time step; > 0");
  EXPECT_CONTAINS(text, "  floor:\n    z: 0");
  EXPECT_CONTAINS(text, "gravity: [0, 0, -9.81]");
  EXPECT_CONTAINS(text, "backend: fv");
  EXPECT_CONTAINS(text, "one of: fv, prescribed");
  // The prescribed block does not apply with backend fv: shown, but commented out.
  EXPECT_CONTAINS(text, "  # prescribed:\n    # velocity: [0, 0, 0]");
  EXPECT_CONTAINS(text, "when cfd.backend = prescribed");
  EXPECT_CONTAINS(text, "    cells: [10, 10, 40]");
}

TEST_F(ConfigTest, ToYamlRoundTripsAwkwardValues) {
  Config c = Config::parse("cfd: {backend: prescribed}\n", schema_);
  c.set_from_string("run.end_time", "0.30000000000000004");
  c.set_from_string("dem.dt", "4.9406564584124654e-324");  // smallest subnormal
  c.set_from_string("dem.floor.z", "-0.0");
  c.set_from_string("dem.gravity", "[1e300, -1.7976931348623157e308, 0.1]");
  c.set_from_string("cfd.prescribed.velocity", "[0.3333333333333333, 123456789.125, 100000]");
  c.set_from_string("dem.particles", "9223372036854775807");
  c.set_from_string("run.restart", "true");
  const std::string text = c.to_yaml();
  const Config back = Config::parse(text, schema_);
  expect_same_values(c, back, schema_);
  EXPECT_CONTAINS(text, "velocity: [0.3333333333333333, 123456789.125, 100000]");
}

TEST_F(ConfigTest, ToYamlRoundTripsAwkwardStrings) {
  for (const std::string& name : std::vector<std::string>{
           "",          "true",     "null",   "~",        "123",         "-x",
           ".inf",      "a: b",     "# hash", "quote\"d", "back\\slash", "line\nbreak",
           "tab\there", " padded ", "[list]", "{map}",    "yes",         "run/out_01.h5",
           "ünïcode",   "ctl\x01x"}) {
    // Write the string double-quoted so any text is possible, then round-trip it.
    std::string quoted = "\"";
    for (const char ch : name) {
      if (ch == '"' || ch == '\\') quoted += '\\';
      if (ch == '\n') {
        quoted += "\\n";
      } else if (ch == '\t') {
        quoted += "\\t";
      } else if (ch == '\x01') {
        quoted += "\\x01";
      } else {
        quoted += ch;
      }
    }
    quoted += "\"";
    const Config from_file = Config::parse("run:\n  name: " + quoted + "\n", schema_);
    ASSERT_EQ(from_file.get_string("run.name"), name);
    const Config back = Config::parse(from_file.to_yaml(), schema_);
    EXPECT_EQ(back.get_string("run.name"), name) << from_file.to_yaml();
  }
}

TEST_F(ConfigTest, ToYamlRoundTripsRandomDoubles) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  Config c = Config::parse("", schema_);
  for (int i = 0; i < 200; ++i) {
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    std::ostringstream os;
    os.precision(17);
    os << x;
    c.set_from_string("dem.floor.z", os.str());
    ASSERT_EQ(c.get_double("dem.floor.z"), x);
    const Config back = Config::parse(c.to_yaml(), schema_);
    ASSERT_EQ(back.get_double("dem.floor.z"), x) << c.to_yaml();
  }
}

TEST_F(ConfigTest, ToYamlOfInfinity) {
  const Schema schema = infinite_end_time();
  const Config c = Config::parse("run: {end_time: .inf}\n", schema);
  EXPECT_CONTAINS(c.to_yaml(), "end_time: .inf");
  EXPECT_TRUE(std::isinf(Config::parse(c.to_yaml(), schema).get_double("run.end_time")));
}

// --- overrides --------------------------------------------------------------------------

TEST_F(ConfigTest, OverrideSetsValues) {
  Config c = Config::parse("dem:\n  dt: 1e-5\n", schema_);
  c.set_from_string("dem.dt", "2e-6");
  c.set_from_string("dem.gravity", "[0, 0, -1.62]");
  c.set_from_string("cfd.drag.model", "gidaspow");
  c.set_from_string("run.name", "my run");
  c.set_from_string("run.restart", "true");
  EXPECT_EQ(c.get_double("dem.dt"), 2e-6);
  EXPECT_EQ(c.get_vec3("dem.gravity")[2], -1.62);
  EXPECT_EQ(c.get_string("cfd.drag.model"), "gidaspow");
  EXPECT_EQ(c.get_string("run.name"), "my run");
  EXPECT_TRUE(c.get_bool("run.restart"));
  EXPECT_TRUE(c.was_set("run.restart"));
}

TEST_F(ConfigTest, OverrideErrors) {
  Config c = Config::parse("", schema_);
  EXPECT_CONTAINS(override_error(c, "dem.dt", "fast"),
                  "<override>:1: dem.dt: expected a number (double), got 'fast'");
  EXPECT_CONTAINS(override_error(c, "dem.dt", "-1"),
                  "<override>:1: dem.dt: value -1 is out of range: must be > 0 s");
  EXPECT_CONTAINS(override_error(c, "dem.dt", ""), "got no value");
  EXPECT_CONTAINS(override_error(c, "dem.dt", "[1, 2"), "<override>:1: dem.dt: YAML syntax error");
  EXPECT_CONTAINS(override_error(c, "dem.dt", "{a: 1}"), "got a map");
  EXPECT_CONTAINS(override_error(c, "dem.gravity", "1, 2, 3"), "write it as [x, y, z]");
  EXPECT_CONTAINS(override_error(c, "cfd.drag.model", "ergun"),
                  "unknown model 'ergun'; valid: schiller_naumann, gidaspow");
  EXPECT_EQ(c.get_double("dem.dt"), 1e-5);  // nothing changed
  EXPECT_FALSE(c.was_set("dem.dt"));
}

TEST_F(ConfigTest, OverrideUnknownPath) {
  Config c = Config::parse("", schema_);
  EXPECT_CONTAINS(override_error(c, "dem.flor.z", "1"),
                  "<override>:1: dem.flor: unknown key 'dem.flor'; did you mean 'dem.floor'?");
  EXPECT_CONTAINS(override_error(c, "dem.timestep", "1"),
                  "valid keys under 'dem': dt, floor, gravity, particles");
  EXPECT_CONTAINS(override_error(c, "dem.floor", "1"),
                  "'dem.floor' is a section, not a key; its keys: z, restitution");
  EXPECT_CONTAINS(override_error(c, "dem.dt.x", "1"), "'dem.dt' is a double value, not a section");
  EXPECT_CONTAINS(override_error(c, "", "1"), "unknown key ''");
}

TEST_F(ConfigTest, OverrideRespectsConditions) {
  Config c = Config::parse("", schema_);
  EXPECT_CONTAINS(override_error(c, "cfd.prescribed.velocity", "[1, 0, 0]"),
                  "<override>:1: cfd.prescribed.velocity: key 'cfd.prescribed.velocity' applies "
                  "only when cfd.backend is 'prescribed' (it is 'fv')");
  c.set_from_string("cfd.backend", "prescribed");
  c.set_from_string("cfd.prescribed.velocity", "[1, 0, 0]");
  EXPECT_EQ(c.get_vec3("cfd.prescribed.velocity")[0], 1.0);
  // Switching back would strand the velocity just set.
  const std::string msg = override_error(c, "cfd.backend", "fv");
  EXPECT_CONTAINS(msg,
                  "<override>:1: cfd.backend: setting it to 'fv' would leave key "
                  "'cfd.prescribed.velocity' set");
  EXPECT_CONTAINS(msg, "applies only when cfd.backend is 'prescribed' (it is 'fv')");
  EXPECT_EQ(c.get_string("cfd.backend"), "prescribed");
}

TEST_F(ConfigTest, OverrideThenToYamlRoundTrips) {
  Config c = Config::parse("cfd: {backend: prescribed}\n", schema_);
  c.set_from_string("cfd.prescribed.velocity", "[0.1, 0.2, 0.3]");
  const Config back = Config::parse(c.to_yaml(), schema_);
  expect_same_values(c, back, schema_);
  EXPECT_CONTAINS(c.to_yaml(), "  # fv:\n    # cells: [10, 10, 40]");
}

// --- getters and schema bugs ------------------------------------------------------------

TEST_F(ConfigTest, GetterMisuseIsALogicError) {
  const Config c = Config::parse("", schema_);
  EXPECT_THROW((void)c.get_int("dem.dt"), std::logic_error);
  EXPECT_THROW((void)c.get_double("dem.nope"), std::logic_error);
  EXPECT_THROW((void)c.get_bool("dem.floor"), std::logic_error);
  EXPECT_THROW((void)c.was_set("nope"), std::logic_error);
  EXPECT_NO_THROW((void)c.get_string("cfd.backend"));  // choices read as strings
  const Config empty;
  EXPECT_THROW((void)empty.get_double("dem.dt"), std::logic_error);
  EXPECT_THROW((void)empty.to_yaml(), std::logic_error);
}

TEST(SchemaTest, FindAndOrder) {
  const Schema s = make_schema();
  ASSERT_NE(s.find("dem.floor.z"), nullptr);
  EXPECT_EQ(s.find("dem.floor.z")->unit, "m");
  EXPECT_EQ(s.find("dem.floor"), nullptr);
  EXPECT_EQ(s.keys().front().path, "run.end_time");
  EXPECT_EQ(s.keys().back().path, "cfd.drag.model");
  EXPECT_NO_THROW(s.validate());
}

TEST(SchemaTest, BugsAreLogicErrors) {
  Schema s;
  s.add_double("a.b", 1.0, "", "doc");
  EXPECT_THROW(s.add_double("a.b", 1.0, "", "doc"), std::logic_error);    // twice
  EXPECT_THROW(s.add_double("a", 1.0, "", "doc"), std::logic_error);      // is a section
  EXPECT_THROW(s.add_double("a.b.c", 1.0, "", "doc"), std::logic_error);  // below a value
  EXPECT_THROW(s.add_double("a..c", 1.0, "", "doc"), std::logic_error);   // empty segment
  EXPECT_THROW(s.add_double("", 1.0, "", "doc"), std::logic_error);
  EXPECT_THROW(s.add_double("x", -1.0, "", "doc", 0.0), std::logic_error);  // default < min
  EXPECT_THROW(s.add_choice("m", "c", {"a", "b"}, "doc"), std::logic_error);
  EXPECT_THROW(s.add_choice("m", "a", {}, "doc"), std::logic_error);
  KeySpec wrong;
  wrong.path = "w";
  wrong.type = KeyType::kInt;
  wrong.default_value = 1.5;  // a double for an int key
  EXPECT_THROW(s.add(wrong), std::logic_error);
}

TEST(SchemaTest, BadConditionsFoundByValidate) {
  Schema s;
  s.add_double("x", 1.0, "", "doc").when = When{"y", "a"};
  EXPECT_THROW(s.validate(), std::logic_error);  // no key y
  EXPECT_THROW((void)Config::parse("", s), std::logic_error);

  Schema t;
  t.add_choice("c", "a", {"a", "b"}, "doc");
  t.add_double("x", 1.0, "", "doc").when = When{"c", "z"};
  EXPECT_THROW(t.validate(), std::logic_error);  // z is no choice of c

  Schema u;
  u.add_choice("p", "a", {"a"}, "doc").when = When{"q", "a"};
  u.add_choice("q", "a", {"a"}, "doc").when = When{"p", "a"};
  EXPECT_THROW(u.validate(), std::logic_error);  // cycle

  Schema v;
  v.add_double("x", 0.0, "", "doc", 0.0).min_exclusive = true;  // default no longer > 0
  EXPECT_THROW(v.validate(), std::logic_error);
}

// --- reference ------------------------------------------------------------------------

TEST(ReferenceTest, TextListsEverything) {
  std::ostringstream os;
  make_schema().print_reference(os, "text");
  const std::string text = os.str();
  EXPECT_CONTAINS(text, "KEY");
  EXPECT_CONTAINS(text, "dem.dt");
  EXPECT_CONTAINS(text, "double");
  EXPECT_CONTAINS(text, "1e-05");
  EXPECT_CONTAINS(text, "> 0");
  EXPECT_CONTAINS(text, "DEM time step");
  EXPECT_CONTAINS(text, "[0, 1]");
  EXPECT_CONTAINS(text, "m/s^2");
  EXPECT_CONTAINS(text, "one of: schiller_naumann, gidaspow");
  EXPECT_CONTAINS(text, "when cfd.backend = prescribed");
  EXPECT_CONTAINS(text, "string  -      wurster ");
  EXPECT_CONTAINS(text, "[10, 10, 40]");
  // Columns line up: the type column starts at the same offset on every key line.
  std::istringstream lines(text);
  std::string line;
  std::size_t column = std::string::npos;
  while (std::getline(lines, line)) {
    if (line.rfind("    ", 0) == 0) continue;  // condition and doc lines
    const std::size_t end_of_path = line.find(' ');
    const std::size_t type_at = line.find_first_not_of(' ', end_of_path);
    if (column == std::string::npos) column = type_at;
    EXPECT_EQ(type_at, column) << line;
  }
}

TEST(ReferenceTest, MarkdownTable) {
  std::ostringstream os;
  make_schema().print_reference(os, "markdown");
  const std::string text = os.str();
  EXPECT_EQ(text.rfind("| Key | Type | Unit | Default | Allowed | Condition | Description |\n"
                       "|---|---|---|---|---|---|---|\n",
                       0),
            0U);
  EXPECT_CONTAINS(text, "| `dem.dt` | double | s | `1e-05` | > 0 |  | DEM time step |");
  EXPECT_CONTAINS(text, "when cfd.backend = prescribed");
  const std::size_t rows = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  EXPECT_EQ(rows, make_schema().keys().size() + 2);
}

TEST(ReferenceTest, MarkdownEscapesPipes) {
  Schema s;
  s.add_string("a", "x|y", "one | two");
  std::ostringstream os;
  s.print_reference(os, "markdown");
  EXPECT_CONTAINS(os.str(), "one \\| two");
}

TEST(ReferenceTest, UnknownFormat) {
  std::ostringstream os;
  EXPECT_THROW(make_schema().print_reference(os, "html"), std::invalid_argument);
}

}  // namespace
}  // namespace wurster::config
