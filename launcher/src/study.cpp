// `wurster study STUDY.yaml`: the runs of a study file, each from the settled bed its recipe
// makes (once per distinct recipe and seed, cached in the output folder), N at a time,
// resumable (a run with its done marker is skipped, a stopped one continues with
// `wurster run --restart`, a changed definition is refused), then wurster-analyze per run
// and the comparison: comparison.csv, the summary README.md and plots (python/wurster/study.py).
// Schema and layout of the output folder: docs/studies.md.
#include "study.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "commands.hpp"
#include "run_setup.hpp"
#include "wurster/cli/cli.hpp"
#include "wurster/config/schema.hpp"
#include "wurster/launcher/launcher.hpp"
#include "wurster/runconfig/run_schema.hpp"

#ifndef WURSTER_SOURCE_DIR
#define WURSTER_SOURCE_DIR ""
#endif

namespace fs = std::filesystem;

namespace wurster::launcher {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kOk = 0, kFailure = 1, kUsage = 2, kInterrupted = 130;

volatile std::sig_atomic_t g_interrupted = 0;
void on_signal(int /*sig*/) { g_interrupted = 1; }

// A mistake in the study file (or a refusal before anything starts): the message says what
// to fix, "<file>:<line>: <key>: <problem>" where it points at the file.
class StudyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------------------
// The study file.

struct Override {
  std::string key, value;
  int line = 0;
};

struct StepSpec {
  fs::path preset;
  int line = 0;
  std::vector<Override> set;
};

struct BedSpec {
  std::string name;
  int line = 0;
  std::vector<StepSpec> steps;
};

struct RunSpec {
  std::string name, description, bed;
  int line = 0;
  fs::path preset;
  std::vector<Override> set;
  std::vector<std::int64_t> seeds;
  std::optional<double> end_time;
};

struct Study {
  fs::path file;
  std::string name, description;
  int parallel = 1;
  std::map<std::string, BedSpec> beds;
  std::vector<RunSpec> runs;
  std::vector<std::string> analysis_set;  // wurster-analyze --set KEY=VALUE
};

class Parser {
 public:
  explicit Parser(fs::path file) : file_(std::move(file)) {}

  Study parse() {
    Study s;
    s.file = file_;
    std::error_code ec;
    if (!fs::is_regular_file(file_, ec)) {
      throw StudyError(file_.string() + ": no such study file (a YAML file, docs/studies.md)");
    }
    YAML::Node root;
    try {
      root = YAML::LoadFile(file_.string());
    } catch (const YAML::Exception& e) {
      throw StudyError(file_.string() + ":" + std::to_string(e.mark.line + 1) +
                       ": not valid YAML: " + e.msg);
    }
    if (!root.IsMap()) {
      fail(1, "(top level)", "expected a map with the keys name, runs, ... (docs/studies.md)");
    }
    check_keys(root, "",
               {"name", "description", "parallel", "beds", "defaults", "analysis", "runs"});
    s.name = file_name(required(root, "name", "", 1), "name");
    if (root["description"]) s.description = string(root["description"], "description");
    if (root["parallel"]) {
      s.parallel = static_cast<int>(integer(root["parallel"], "parallel", 1, 64));
    }
    if (const auto beds = root["beds"]) {
      if (!beds.IsMap()) fail(line(beds), "beds", "expected a map: bed name -> {steps: [...]}");
      for (const auto& kv : beds) {
        BedSpec b;
        b.name = file_name(kv.first, "beds");
        const std::string where = "beds." + b.name;
        b.line = line(kv.first);
        if (!kv.second.IsMap()) fail(line(kv.first), where, "expected a map with the key steps");
        check_keys(kv.second, where, {"steps"});
        const YAML::Node steps = required(kv.second, "steps", where, b.line);
        if (!steps.IsSequence() || steps.size() == 0) {
          fail(line(steps, b.line), where + ".steps",
               "expected a non-empty list of {preset, set} (dem-node --standalone runs, in "
               "order)");
        }
        for (std::size_t i = 0; i < steps.size(); ++i) {
          const std::string sw = where + ".steps[" + std::to_string(i) + "]";
          const YAML::Node st = steps[i];
          if (!st.IsMap()) fail(line(st, b.line), sw, "expected a map {preset, set}");
          check_keys(st, sw, {"preset", "set"});
          StepSpec step;
          step.line = line(st, b.line);
          step.preset = preset(required(st, "preset", sw, step.line), sw + ".preset");
          if (st["set"]) step.set = overrides(st["set"], sw + ".set");
          b.steps.push_back(std::move(step));
        }
        if (s.beds.count(b.name) != 0) fail(b.line, where, "a second bed of this name");
        s.beds.emplace(b.name, std::move(b));
      }
    }
    RunSpec defaults;
    if (const auto d = root["defaults"]) {
      if (!d.IsMap()) fail(line(d), "defaults", "expected a map of run keys");
      defaults = run(d, "defaults", /*is_default=*/true, RunSpec{}, s);
    }
    if (const auto a = root["analysis"]) {
      if (!a.IsMap()) fail(line(a), "analysis", "expected a map with the key set");
      check_keys(a, "analysis", {"set"});
      if (a["set"]) {
        for (const auto& o : overrides(a["set"], "analysis.set")) {
          s.analysis_set.push_back(o.key + "=" + o.value);
        }
      }
    }
    const YAML::Node runs = required(root, "runs", "", 1);
    if (!runs.IsSequence() || runs.size() == 0) {
      fail(line(runs), "runs", "expected a non-empty list of runs ({name, preset, ...})");
    }
    std::set<std::string> names;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const std::string where = "runs[" + std::to_string(i) + "]";
      if (!runs[i].IsMap()) fail(line(runs[i]), where, "expected a map {name, preset, ...}");
      RunSpec r = run(runs[i], where, false, defaults, s);
      if (!names.insert(r.name).second) {
        fail(r.line, where + ".name", "'" + r.name + "' names a second run; run names are unique");
      }
      s.runs.push_back(std::move(r));
    }
    return s;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& key, const std::string& problem) const {
    throw StudyError(file_.string() + ":" + std::to_string(line) + ": " + key + ": " + problem);
  }

  static int line(const YAML::Node& n, int fallback = 1) {
    return !n || n.Mark().is_null() ? fallback : n.Mark().line + 1;
  }

  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

  static std::string describe(const YAML::Node& n) {
    if (n.IsMap()) return "a map";
    if (n.IsSequence()) return "a list";
    if (!n.IsScalar()) return "no value";
    return "'" + n.Scalar() + "'";
  }

  void check_keys(const YAML::Node& map, const std::string& where,
                  const std::vector<std::string>& allowed) const {
    for (const auto& kv : map) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(line(kv.first), join(where, k), "unknown key (allowed here: " + list + ")");
      }
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& key, const std::string& where,
                      int fallback) const {
    const YAML::Node n = map[key];
    if (!n) fail(line(map, fallback), join(where, key), "missing (required)");
    return n;
  }

  std::string string(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(line(n), key, "expected a string, got " + describe(n));
    return n.Scalar();
  }

  // A run, bed or study name: one folder name under the output folder.
  std::string file_name(const YAML::Node& n, const std::string& key) const {
    std::string v = string(n, key);  // not const: returned by move
    const bool ok =
        !v.empty() && v.size() <= 100 && v != "." && v != ".." &&
        std::all_of(v.begin(), v.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
        });
    if (!ok) {
      fail(line(n), key,
           "'" + v +
               "' is not a valid name (allowed: 1 to 100 letters, digits, '-', '_', '.'; not "
               "'.' or '..': it names a folder)");
    }
    return v;
  }

  std::int64_t integer(const YAML::Node& n, const std::string& key, std::int64_t lo,
                       std::int64_t hi) const {
    if (!n.IsScalar()) fail(line(n), key, "expected an integer, got " + describe(n));
    const std::string& t = n.Scalar();
    std::int64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc{} || r.ptr != t.data() + t.size()) {
      fail(line(n), key, "expected an integer, got '" + t + "'");
    }
    if (v < lo || v > hi) {
      fail(line(n), key,
           "value " + t + " is out of range: must be " +
               (hi == INT64_MAX ? ">= " + std::to_string(lo)
                                : std::to_string(lo) + " to " + std::to_string(hi)));
    }
    return v;
  }

  double positive(const YAML::Node& n, const std::string& key, const std::string& unit) const {
    if (!n.IsScalar()) fail(line(n), key, "expected a number, got " + describe(n));
    const std::string& t = n.Scalar();
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v)) {
      fail(line(n), key, "expected a finite number (" + unit + "), got '" + t + "'");
    }
    if (!(v > 0)) fail(line(n), key, "value " + t + " is out of range: must be > 0 " + unit);
    return v;
  }

  // A preset path, relative to the study file; it must exist.
  fs::path preset(const YAML::Node& n, const std::string& key) const {
    const std::string v = string(n, key);
    fs::path p = fs::path(v).is_absolute() ? fs::path(v) : file_.parent_path() / v;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      fail(line(n), key,
           "'" + v + "': no such config file (" + p.lexically_normal().string() +
               "; a path relative to the study file)");
    }
    return fs::absolute(p).lexically_normal();
  }

  // `set:` a map of run-config keys to values, as `--set KEY=VALUE` takes them; a list
  // value becomes "[a, b, c]".
  std::vector<Override> overrides(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) {
      fail(line(n), key,
           "expected a map KEY: VALUE (as wurster run --set KEY=VALUE), got " + describe(n));
    }
    std::vector<Override> out;
    for (const auto& kv : n) {
      Override o;
      o.key = string(kv.first, key);
      o.line = line(kv.first);
      const YAML::Node& v = kv.second;
      if (v.IsScalar()) {
        o.value = v.Scalar();
      } else if (v.IsSequence()) {
        for (const auto& e : v) {
          if (!e.IsScalar()) fail(line(e, o.line), key + "." + o.key, "a list of scalars only");
          o.value += (o.value.empty() ? "[" : ", ") + e.Scalar();
        }
        o.value += "]";
      } else {
        fail(o.line, key + "." + o.key,
             "expected a value (a scalar or a list of scalars), got " + describe(v));
      }
      out.push_back(std::move(o));
    }
    return out;
  }

  RunSpec run(const YAML::Node& n, const std::string& where, bool is_default,
              const RunSpec& defaults, const Study& s) const {
    std::vector<std::string> allowed{"preset", "set", "seeds", "end_time", "bed", "description"};
    if (!is_default) allowed.insert(allowed.begin(), "name");
    check_keys(n, where, allowed);
    RunSpec r = defaults;
    r.line = line(n);
    if (!is_default) r.name = file_name(required(n, "name", where, r.line), where + ".name");
    if (n["description"]) r.description = string(n["description"], where + ".description");
    if (n["preset"]) r.preset = preset(n["preset"], where + ".preset");
    if (n["set"]) {
      // The run's overrides come after the defaults' (so they win).
      for (auto& o : overrides(n["set"], where + ".set")) r.set.push_back(std::move(o));
    }
    if (const auto seeds = n["seeds"]) {
      r.seeds.clear();
      if (seeds.IsScalar()) {
        r.seeds.push_back(integer(seeds, where + ".seeds", 0, INT64_MAX));
      } else if (seeds.IsSequence() && seeds.size() > 0) {
        std::set<std::int64_t> seen;
        for (std::size_t i = 0; i < seeds.size(); ++i) {
          const auto v =
              integer(seeds[i], where + ".seeds[" + std::to_string(i) + "]", 0, INT64_MAX);
          if (!seen.insert(v).second) {
            fail(line(seeds[i]), where + ".seeds", "seed " + std::to_string(v) + " twice");
          }
          r.seeds.push_back(v);
        }
      } else {
        fail(
            line(seeds), where + ".seeds",
            "expected a seed or a non-empty list of seeds (integers >= 0), got " + describe(seeds));
      }
    }
    if (n["end_time"]) r.end_time = positive(n["end_time"], where + ".end_time", "s");
    if (const auto bed = n["bed"]) {
      r.bed = string(bed, where + ".bed");
      if (r.bed != "none" && s.beds.count(r.bed) == 0) {
        std::string list = "none";
        for (const auto& [name, b] : s.beds) list += ", " + name;
        fail(line(bed), where + ".bed",
             "'" + r.bed + "' is not a bed of this study (allowed: " + list + ")");
      }
      if (r.bed == "none") r.bed.clear();
    }
    if (!is_default && r.preset.empty()) {
      fail(r.line, where + ".preset", "missing (required here or in defaults)");
    }
    return r;
  }

  fs::path file_;
};

// ---------------------------------------------------------------------------------------
// What a study runs: beds (per recipe and seed) and runs (per run and seed).

struct BedInstance {
  std::string id;  // folder under beds/
  const BedSpec* spec = nullptr;
  std::optional<std::int64_t> seed;
  std::vector<std::string> step_yaml;  // resolved config of each step (its definition)
  std::vector<std::string> step_file;  // the config file dem-node reads for it
  bool needed = false;
  std::vector<std::string> users;  // run ids
};

struct RunInstance {
  std::string id;  // folder under runs/
  const RunSpec* spec = nullptr;
  std::optional<std::int64_t> seed;
  std::string bed_id;            // "" = the preset's own insertion
  std::string yaml;              // resolved config (the run's definition)
  std::string file;              // the config file wurster run reads
  std::int64_t seed_shown = -1;  // the seed in force (the bed's or the run's insertion)
  bool dem_threads_set = false;
  // kRecorded: not done in the output folder, but finished with the same definition
  // elsewhere and recorded in the records folder (--records): skipped, reported from there.
  enum class State { kFresh, kResume, kDone, kRecorded } state = State::kFresh;
  std::string note;         // why it resumes
  std::string record_note;  // why its record (--records) is not used
};

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Keys a run or bed of a study may change between its starts and still be the same run: those
// a restart accepts (run_setup.cpp) but the end time, which makes another run (or bed).
bool computes_the_same(const std::string& key) {
  return key != "run.end_time" && may_differ_on_restart(key);
}

// The keys in which two resolved configs, as text, differ (none for equal ones), but `ignore`.
std::vector<std::string> text_differing_keys(
    const std::string& a, const std::string& b,
    const std::function<bool(const std::string&)>& ignore) {
  const auto& schema = runconfig::run_schema();
  return differing_keys(config::Config::parse(a, schema, "a"),
                        config::Config::parse(b, schema, "b"), ignore);
}

std::string join_lines(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// Loads a config: an extends-file (the preset, and a bed's dem_state.h5 for insertion)
// written in `scratch`, then the overrides. Errors name the study file's line and key.
// Nested keys of a config file, in the order given (a key given again keeps its place and
// takes the new value).
struct Tree {
  // A child: its key and its subtree. Declared here and defined below, where Tree is
  // complete: a std::pair<std::string, Tree> member type would need Tree complete already,
  // which GCC's library lets pass and clang rejects.
  struct Kid;
  std::vector<Kid> kids;
  std::string value;  // YAML text of a leaf

  void put(const std::vector<std::string>& path, const std::string& v, std::size_t i = 0);
  void emit(std::string& out, int indent) const;
};

struct Tree::Kid {
  std::string key;
  Tree tree;
};

void Tree::put(const std::vector<std::string>& path, const std::string& v, std::size_t i) {
  if (i == path.size()) {
    value = v;
    return;
  }
  for (auto& [k, t] : kids) {
    if (k == path[i]) {
      t.put(path, v, i + 1);
      return;
    }
  }
  kids.push_back(Kid{path[i], Tree{}});
  kids.back().tree.put(path, v, i + 1);
}

void Tree::emit(std::string& out, int indent) const {
  for (const auto& [k, t] : kids) {
    out += std::string(static_cast<std::size_t>(indent), ' ') + k + ":";
    if (t.kids.empty()) {
      out += " " + t.value + "\n";
    } else {
      out += "\n";
      t.emit(out, indent + 2);
    }
  }
}

// An override's text as a YAML value: a list ("[a, b]") and plain words as they are, any
// other text double-quoted.
std::string yaml_value(const std::string& v) {
  if (!v.empty() && v.front() == '[' && v.back() == ']') return v;
  const bool plain = !v.empty() && v.find(": ") == std::string::npos &&
                     v.find(" #") == std::string::npos && v.back() != ':' &&
                     std::string("\"'{}&*!|>%@`#-?,[]").find(v.front()) == std::string::npos &&
                     v.front() != ' ' && v.back() != ' ';
  const bool number_sign = !v.empty() && v.front() == '-' && v.size() > 1 &&
                           (std::isdigit(static_cast<unsigned char>(v[1])) || v[1] == '.');
  return plain || number_sign ? v : quoted(v);
}

class Resolver {
 public:
  Resolver(const Study& s, const LoadConfig& load, fs::path scratch)
      : s_(s), load_(load), scratch_(std::move(scratch)) {}

  struct Resolved {
    config::Config cfg;  // the config in force
    std::string file;    // a config file that loads to it: the preset, the bed, the overrides
  };

  Resolved resolve(const std::string& what, int line, const fs::path& preset,
                   const std::vector<Override>& set, const std::vector<Override>& extra,
                   const std::string& bed_state) {
    // The file the child reads: `extends:` the preset, then the bed and the overrides as
    // nested keys (dem-node --standalone takes no --set, and a resolved config, every key
    // set, would trip checks that look at which keys a file sets).
    Tree root;
    if (!bed_state.empty()) {
      // A base file's fill keys no longer apply once the model is bed_file (extends), which
      // a --set could not do.
      root.put({"dem", "insertion", "model"}, "bed_file");
      root.put({"dem", "insertion", "bed_file", "path"}, quoted(bed_state));
    }
    std::vector<std::string> sets;
    for (const auto* list : {&set, &extra}) {
      for (const auto& o : *list) {
        sets.push_back(o.key + "=" + o.value);
        std::vector<std::string> parts;
        std::stringstream ks(o.key);
        for (std::string p; std::getline(ks, p, '.');) parts.push_back(p);
        root.put(parts, yaml_value(o.value));
      }
    }
    Resolved r;
    r.file = "# wurster study: " + what + " (" + s_.file.string() +
             ")\nextends: " + quoted(preset.string()) + "\n";
    root.emit(r.file, 0);
    const fs::path base = scratch_ / ("base-" + std::to_string(counter_) + ".yaml");
    const fs::path full = scratch_ / ("full-" + std::to_string(counter_++) + ".yaml");
    {
      std::string text = "extends: " + quoted(preset.string()) + "\n";
      if (!bed_state.empty()) {
        text +=
            "dem: {insertion: {model: bed_file, bed_file: {path: " + quoted(bed_state) + "}}}\n";
      }
      write_atomically(base, text);
    }
    write_atomically(full, r.file);
    try {
      r.cfg = load_(base.string(), sets);
    } catch (const config::ConfigError& e) {
      std::string msg = e.what();
      const std::string ov = "<override>:1: ";
      const std::string head = s_.file.string() + ":";
      if (msg.rfind(ov, 0) == 0) {
        // "<override>:1: KEY: problem": the line of that key in the study file.
        const std::string rest = msg.substr(ov.size());
        int at = line;
        for (const auto* list : {&set, &extra}) {
          for (const auto& o : *list) {
            if (rest.rfind(o.key + ":", 0) == 0 && o.line > 0) at = o.line;
          }
        }
        throw StudyError(head + std::to_string(at) + ": " + what + ": set." + rest);
      }
      if (msg.rfind(base.string(), 0) == 0)
        msg = preset.string() + msg.substr(base.string().size());
      throw StudyError(head + std::to_string(line) + ": " + what + ": " + msg);
    }
    // The file must load to the same config (else the study would run something else than
    // it checked).
    std::vector<std::string> diffs;
    try {
      diffs = text_differing_keys(load_(full.string(), {}).to_yaml(), r.cfg.to_yaml(),
                                  [](const std::string&) { return false; });
    } catch (const config::ConfigError& e) {
      diffs.emplace_back(e.what());
    }
    if (!diffs.empty()) {
      throw StudyError(s_.file.string() + ":" + std::to_string(line) + ": " + what +
                       ": the overrides written as a config file give another config (" +
                       join_lines(diffs, ", ") + "); give them in the order a file could");
    }
    return r;
  }

 private:
  const Study& s_;
  const LoadConfig& load_;
  fs::path scratch_;
  int counter_ = 0;
};

std::string bed_state_path(const BedInstance& b) {
  return "beds/" + b.id + "/step-" + std::to_string(b.step_yaml.size()) + "/dem_state.h5";
}

// ---------------------------------------------------------------------------------------
// Children (dem-node --standalone for the beds, wurster run for the runs).

struct Job {
  std::string label;
  std::vector<std::string> argv;
  fs::path log;       // relative to the output folder
  fs::path progress;  // a log whose last "t = " line shows how far it is
  pid_t pid = -1;
  int status = -1;
  double wall = 0;
  Clock::time_point started{};
  // When set (open_attempt_file): written as the job starts ("UTC REVISION EPOCH_S"),
  // removed by the caller when it has recorded the attempt, so one left behind is an
  // attempt killed together with the study (settle_killed_attempt).
  fs::path open_record;
  std::string revision;
};

std::string utc_now();

std::string last_progress(const fs::path& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const auto size = static_cast<long long>(in.tellg());
  in.seekg(std::max(0LL, size - 8192));
  std::string line, last;
  while (std::getline(in, line)) {
    const auto p = line.find("t = ");
    if (p != std::string::npos) last = line.substr(p);
  }
  // "t = 0.12 / 0.5 s (24 %), step 120, ...": up to the second comma.
  const auto c = last.find(", step");
  if (c != std::string::npos) last = last.substr(0, c);
  const auto d = last.find(", contacts");  // dem-node --standalone
  if (d != std::string::npos) last = last.substr(0, d);
  return last;
}

std::string format_duration(double s) {
  std::ostringstream os;
  if (s < 100) {
    os << std::fixed << std::setprecision(1) << s << " s";
  } else if (s < 6000) {
    os << static_cast<int>(s / 60) << " min " << static_cast<int>(s) % 60 << " s";
  } else {
    os << std::fixed << std::setprecision(1) << s / 3600 << " h";
  }
  return os.str();
}

class Runner {
 public:
  Runner(fs::path out, std::ofstream& log, double progress_interval)
      : out_(std::move(out)), log_(log), interval_(progress_interval) {}

  void say(const std::string& line) const {
    std::cerr << "[wurster study] " << line << "\n";
    log_ << line << "\n";
    log_.flush();
  }

  // Runs the jobs, `parallel` at a time; `done(job)` is called as each ends. Returns false
  // when interrupted (no more jobs started; the running ones were told to stop).
  template <class OnDone>
  bool run(std::vector<Job>& jobs, int parallel, const std::string& what, OnDone done) {
    std::size_t next = 0, running = 0, finished = 0;
    bool forwarded = false;
    auto last_line = Clock::now();
    const auto begin = Clock::now();
    while (finished < jobs.size()) {
      if (g_interrupted != 0 && !forwarded) {
        forwarded = true;
        say("interrupted: stopping the running " + what +
            " (a run keeps its checkpoints; run the study again to continue)");
        for (const Job& j : jobs) {
          if (j.pid > 0 && j.status == -1) kill(j.pid, SIGINT);
        }
      }
      if (g_interrupted != 0 && running == 0) return false;
      while (g_interrupted == 0 && running < static_cast<std::size_t>(parallel) &&
             next < jobs.size()) {
        Job& j = jobs[next++];
        j.started = Clock::now();
        if (!j.open_record.empty()) {
          write_atomically(j.open_record, utc_now() + " " + j.revision + " " +
                                              std::to_string(std::time(nullptr)) + "\n");
        }
        j.pid = start_child(j.argv, out_ / j.log, out_, true);
        ++running;
        say("started " + j.label + " (log: " + (out_ / j.log).string() + ")");
      }
      int st = 0;
      const pid_t pid = waitpid(-1, &st, WNOHANG);
      if (pid == 0 || (pid < 0 && errno == EINTR)) {
        if (std::chrono::duration<double>(Clock::now() - last_line).count() >= interval_) {
          last_line = Clock::now();
          std::string line =
              what + ": " + std::to_string(finished) + " of " + std::to_string(jobs.size()) +
              " done, elapsed " +
              format_duration(std::chrono::duration<double>(Clock::now() - begin).count());
          for (const Job& j : jobs) {
            if (j.pid > 0 && j.status == -1) {
              const std::string p = last_progress(out_ / j.progress);
              line += "; " + j.label + (p.empty() ? " starting" : " " + p);
            }
          }
          say(line);
        }
        usleep(200000);
        continue;
      }
      if (pid < 0) break;
      for (Job& j : jobs) {
        if (j.pid == pid && j.status == -1) {
          j.status = st;
          j.wall = std::chrono::duration<double>(Clock::now() - j.started).count();
          --running;
          ++finished;
          say(j.label + " " + describe_child_exit(st) + " after " + format_duration(j.wall));
          done(j);
        }
      }
    }
    return g_interrupted == 0;
  }

 private:
  fs::path out_;
  std::ofstream& log_;
  double interval_;
};

bool ok(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

// `s` without its trailing white space (a file's last newline).
std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// `git describe --dirty` of a checkout ("unknown" outside one).
std::string revision_of(const fs::path& dir) {
  int fd[2];
  if (pipe(fd) != 0) return "unknown";
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fd[1], STDOUT_FILENO);
    close(fd[0]);
    close(fd[1]);
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, STDERR_FILENO);
    execlp("git", "git", "-C", dir.c_str(), "describe", "--always", "--dirty", "--abbrev=12",
           static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fd[1]);
  std::string text;
  char buf[256];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(n));
  close(fd[0]);
  int st = 0;
  if (pid > 0) waitpid(pid, &st, 0);
  text = trimmed(text);
  return pid > 0 && ok(st) && !text.empty() ? text : "unknown";
}

// The git revision in cli::version() ("0.1.0 (git 4e2f838)"), "unknown" without one.
std::string build_revision() {
  const std::string v = cli::version();
  const auto a = v.find("(git ");
  const auto b = a == std::string::npos ? a : v.find(')', a);
  return b == std::string::npos ? std::string("unknown") : v.substr(a + 5, b - a - 5);
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// A run's records beside its folder: runs/<id>.yaml (its definition: the resolved config;
// runs/<id>.config.yaml is the file wurster run reads: the preset, the bed, the overrides),
// runs/<id>.attempts (one line per start: UTC, revision, wall s, outcome), runs/<id>.done
// (written last, after the run ended well).
fs::path definition_file(const fs::path& out, const std::string& id) {
  return out / "runs" / (id + ".yaml");
}
fs::path attempts_file(const fs::path& out, const std::string& id) {
  return out / "runs" / (id + ".attempts");
}
fs::path done_file(const fs::path& out, const std::string& id) {
  return out / "runs" / (id + ".done");
}
fs::path open_attempt_file(const fs::path& out, const std::string& id) {
  return out / "runs" / (id + ".attempt-open");
}

// One line of runs/<id>.attempts (read_attempts reads them): UTC, revision, wall s, outcome.
void append_attempt(const fs::path& out, const std::string& id, const std::string& when,
                    const std::string& revision, double wall, const std::string& outcome) {
  std::ofstream(attempts_file(out, id), std::ios::app)
      << when << " " << revision << " " << wall << " " << outcome << "\n";
}

// An attempt the study could not record because it was killed with it (SIGKILL, a reboot,
// the end of a session): its open record is still there. It is recorded now as `killed`,
// its wall time from its start to the last write to the run's logs (they get a progress
// line every few seconds), so the table's wall time counts it.
void settle_killed_attempt(const fs::path& out, const std::string& id) {
  const fs::path open = open_attempt_file(out, id);
  std::ifstream in(open);
  std::string when, rev;
  long long epoch = 0;
  if (!(in >> when >> rev >> epoch)) return;
  in.close();
  long long last = epoch;
  for (const fs::path& log : {out / "runs" / (id + ".log"), out / "runs" / id / "run.log"}) {
    struct stat sb {};
    if (::stat(log.c_str(), &sb) == 0) last = std::max<long long>(last, sb.st_mtime);
  }
  append_attempt(out, id, when, rev, static_cast<double>(last - epoch), "killed");
  std::error_code ec;
  fs::remove(open, ec);
}

struct Attempts {
  double wall = 0;
  std::vector<std::string> revisions;
};

Attempts read_attempts(const fs::path& file) {
  Attempts a;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string when, rev, wall;
    if (ls >> when >> rev >> wall) {
      a.wall += std::atof(wall.c_str());
      if (std::find(a.revisions.begin(), a.revisions.end(), rev) == a.revisions.end()) {
        a.revisions.push_back(rev);
      }
    }
  }
  return a;
}

// ---------------------------------------------------------------------------------------
// Records (--records DIR): what a finished run leaves for a fresh clone on another machine
// (docs/studies.md, "Records"). DIR/<run>/ holds the run's definition (runs/<run>.yaml as
// definition.yaml), its attempts and done marker, its analysis summary (summary.csv,
// growth.csv when the analysis wrote one, analyzer-version) and the simulated time it
// reached (simulated_s): about 50 kB to commit, where the run's output (GB) stays on the
// machine that made it.

// Why the record in `rec` cannot stand for a run of definition `yaml`; empty when it can,
// "none" when there is no record folder.
std::string record_mismatch(const fs::path& rec, const std::string& yaml) {
  std::error_code ec;
  if (!fs::is_directory(rec, ec)) return "none";
  for (const char* f : {"definition.yaml", "attempts", "done", "summary.csv", "simulated_s"}) {
    if (!fs::is_regular_file(rec / f, ec)) return std::string("it has no ") + f;
  }
  try {
    const auto& schema = runconfig::run_schema();
    const fs::path def = rec / "definition.yaml";
    const auto diffs =
        differing_keys(config::Config::parse(read_text(def), schema, def.string()),
                       config::Config::parse(yaml, schema, "the run"), computes_the_same);
    if (!diffs.empty()) {
      return "it was made with another definition; it differs in: " + join_lines(diffs, ", ");
    }
  } catch (const config::ConfigError& e) {
    return std::string("this build cannot read its definition: ") + e.what();
  }
  return "";
}

// The record of a finished and analysed run, written into a new folder beside the old one
// and renamed over it: a record is whole or absent. Throws fs::filesystem_error.
void write_record(const fs::path& records, const fs::path& out, const std::string& id,
                  const fs::path& ana, const std::string& simulated) {
  const std::string tag = std::to_string(getpid());
  const fs::path dest = records / id;
  const fs::path tmp = records / ("." + id + ".new-" + tag);
  const fs::path old = records / ("." + id + ".old-" + tag);
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  fs::copy_file(definition_file(out, id), tmp / "definition.yaml");
  fs::copy_file(attempts_file(out, id), tmp / "attempts");
  fs::copy_file(done_file(out, id), tmp / "done");
  for (const char* f : {"summary.csv", "growth.csv", "analyzer-version"}) {
    if (fs::exists(ana / f)) fs::copy_file(ana / f, tmp / f);
  }
  write_atomically(tmp / "simulated_s", simulated + "\n");
  if (fs::exists(dest)) fs::rename(dest, old);
  fs::rename(tmp, dest);
  fs::remove_all(old, ec);
}

// ---------------------------------------------------------------------------------------
// The report.

using Row = std::map<std::string, std::string>;

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool q = false;
  for (char c : line) {
    if (c == '"') {
      q = !q;
    } else if (c == ',' && !q) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<Row> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<Row> rows;
  if (!std::getline(in, line)) return rows;
  const auto head = split_csv(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = split_csv(line);
    Row r;
    for (std::size_t i = 0; i < head.size() && i < f.size(); ++i) r[head[i]] = f[i];
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string scaled(const std::string& v, double scale) {
  if (v.empty() || v == "nan" || scale == 1.0) return v == "nan" ? "" : v;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", std::atof(v.c_str()) * scale);
  return buf;
}

// One quantity of the table: a summary.csv quantity, its column, scale and whether its
// interval is shown.
struct Column {
  std::string quantity, column;
  double scale = 1.0;
  bool interval = true;
  std::string field = "mean";  // "mean" or "rsd"
};

const std::vector<Column>& columns() {
  static const std::vector<Column> c{
      {"cycle_time", "cycle_time_s"},
      {"cycle_time_km", "cycle_time_km_s"},
      {"cycle_time_km_open", "cycle_time_km_open"},
      {"cycle_time_little", "cycle_time_little_s"},
      {"cycle_time", "ctd_rsd", 1.0, true, "rsd"},
      {"residence_horizontal_transport", "residence_horizontal_transport_s"},
      {"residence_tube", "residence_tube_s"},
      {"residence_fountain", "residence_fountain_s"},
      {"residence_downbed", "residence_downbed_s"},
      {"residence_horizontal_transport_little", "residence_horizontal_transport_little_s"},
      {"residence_tube_little", "residence_tube_little_s"},
      {"residence_fountain_little", "residence_fountain_little_s"},
      {"residence_downbed_little", "residence_downbed_little_s"},
      {"tube_fraction", "tube_fraction"},
      {"recirculations_per_cycle", "recirculations_per_cycle"},
      {"spray_residence", "spray_residence_s"},
      {"entrance_distance", "entrance_distance_mm", 1e3},
  };
  return c;
}

struct RunReport {
  std::string id, status, revision;
  bool recorded = false;  // reported from its record (--records)
  std::string seed;
  double wall = 0;
  std::string simulated;  // s reached
  bool analysed = false;
  std::string analysis_error;
};

// The simulated time a run reached: the last "t = X" of its run.log.
std::string simulated_time(const fs::path& run_dir) {
  const std::string p = last_progress(run_dir / "run.log");
  if (p.size() < 5) return "";
  std::istringstream in(p.substr(4));
  double t = 0;
  if (!(in >> t)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", t);
  return buf;
}

const Row* find_row(const std::vector<Row>& rows, const std::string& cls, const std::string& q) {
  const Row* any = nullptr;
  for (const auto& r : rows) {
    if (r.at("class") == cls && r.count("quantity") && r.at("quantity") == q) {
      if (r.count("set") && r.at("set") == "all") return &r;
      if (any == nullptr) any = &r;
    }
  }
  return any;
}

std::string get(const Row* r, const std::string& k) {
  if (r == nullptr) return "";
  const auto it = r->find(k);
  return it == r->end() || it->second == "nan" ? "" : it->second;
}

std::string fmt(const std::string& v, int digits = 3) {
  if (v.empty()) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, std::atof(v.c_str()));
  return buf;
}

}  // namespace

namespace {

struct Options {
  std::string file, output;
  std::string records;  // --records DIR: finished runs kept across machines (docs/studies.md)
  int parallel = 0;     // 0: the study file's
  bool check = false, report = false, plots = true;
  double progress_interval = 60;
};

// The Python interpreter that can draw the plots: $WURSTER_PYTHON, python3 on PATH or
// Debian's /usr/bin/python3, the first that imports matplotlib and the wurster package.
// PYTHONPATH gets the package's folder: an installed prefix's, or this source tree's.
struct Python {
  std::string exe, path;
};

std::optional<Python> find_python(const std::string& bin_dir) {
  std::vector<std::string> paths;
  std::error_code ec;
  const fs::path lib = fs::path(bin_dir) / ".." / "lib";
  if (fs::is_directory(lib, ec)) {
    for (const auto& e : fs::directory_iterator(lib, ec)) {
      for (const char* sub : {"dist-packages", "site-packages"}) {
        if (fs::exists(e.path() / sub / "wurster" / "study.py", ec)) {
          paths.push_back((e.path() / sub).string());
        }
      }
    }
  }
  const fs::path src = fs::path(WURSTER_SOURCE_DIR) / "python";
  if (!std::string(WURSTER_SOURCE_DIR).empty() && fs::exists(src / "wurster" / "study.py", ec)) {
    paths.push_back(src.string());
  }
  std::string pp = join_lines(paths, ":");
  if (const char* e = std::getenv("PYTHONPATH"); e != nullptr && *e != '\0') {
    pp += (pp.empty() ? "" : ":") + std::string(e);
  }
  std::vector<std::string> candidates;
  if (const char* w = std::getenv("WURSTER_PYTHON"); w != nullptr && *w != '\0') {
    candidates.emplace_back(w);
  }
  candidates.emplace_back("python3");
  candidates.emplace_back("/usr/bin/python3");
  for (const auto& c : candidates) {
    const pid_t pid = fork();
    if (pid == 0) {
      setenv("PYTHONPATH", pp.c_str(), 1);
      const int devnull = ::open("/dev/null", O_WRONLY);
      if (devnull >= 0) {
        dup2(devnull, STDOUT_FILENO);
        dup2(devnull, STDERR_FILENO);
      }
      execlp(c.c_str(), c.c_str(), "-c", "import matplotlib, numpy, wurster.study",
             static_cast<char*>(nullptr));
      _exit(127);
    }
    int st = 0;
    if (pid > 0 && waitpid(pid, &st, 0) == pid && ok(st)) return Python{c, pp};
  }
  return std::nullopt;
}

}  // namespace

// The command after parsing (add_study_command).
int run_study(const Options& o, const std::string& bin_dir, const LoadConfig& load) {
  Study s;
  const fs::path scratch = fs::temp_directory_path() /
                           ("wurster-study-" + std::to_string(getpid()) + "-" +
                            std::to_string(Clock::now().time_since_epoch().count() % 1000000));
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{scratch};
  std::vector<BedInstance> beds;
  std::vector<RunInstance> runs;
  fs::path out, records;
  try {
    s = Parser(o.file).parse();
    if (o.parallel > 0) s.parallel = o.parallel;
    out = o.output.empty() ? fs::path("runs") / s.name : fs::path(o.output);
    out = fs::absolute(out).lexically_normal();
    fs::create_directories(scratch);
    Resolver resolver(s, load, scratch);
    std::map<std::string, std::size_t> bed_index;
    // Every bed instance a run needs and every run: resolved (checked as wurster check does)
    // before anything starts.
    for (std::size_t i = 0; i < s.runs.size(); ++i) {
      const RunSpec& r = s.runs[i];
      const std::string where = "runs[" + std::to_string(i) + "] '" + r.name + "'";
      std::vector<std::optional<std::int64_t>> seeds;
      for (auto v : r.seeds) seeds.emplace_back(v);
      if (seeds.empty()) seeds.emplace_back(std::nullopt);
      for (const auto& seed : seeds) {
        RunInstance ri;
        ri.spec = &r;
        ri.seed = seed;
        ri.id = r.name + (r.seeds.size() > 1 ? "-seed-" + std::to_string(*seed) : "");
        std::string state;
        if (!r.bed.empty()) {
          const BedSpec& b = s.beds.at(r.bed);
          const std::string bid = b.name + (seed ? "-seed-" + std::to_string(*seed) : "");
          if (bed_index.count(bid) == 0) {
            BedInstance bi;
            bi.id = bid;
            bi.spec = &b;
            bi.seed = seed;
            for (std::size_t k = 0; k < b.steps.size(); ++k) {
              const StepSpec& st = b.steps[k];
              std::vector<Override> extra;
              if (k == 0 && seed) extra.push_back({"dem.insertion.seed", std::to_string(*seed), 0});
              const std::string prev =
                  k == 0 ? "" : "beds/" + bid + "/step-" + std::to_string(k) + "/dem_state.h5";
              const auto res =
                  resolver.resolve("beds." + b.name + ".steps[" + std::to_string(k) + "]", st.line,
                                   st.preset, st.set, extra, prev);
              const config::Config& cfg = res.cfg;
              bi.step_file.push_back(res.file);
              if (!cfg.get_bool("dem.write_state")) {
                throw StudyError(s.file.string() + ":" + std::to_string(st.line) + ": beds." +
                                 b.name + ".steps[" + std::to_string(k) +
                                 "]: dem.write_state is false; a bed step must write its "
                                 "dem_state.h5 (set dem.write_state: true)");
              }
              bi.step_yaml.push_back(cfg.to_yaml());
              if (k == 0) ri.seed_shown = cfg.get_int("dem.insertion.seed");
            }
            bed_index[bid] = beds.size();
            beds.push_back(std::move(bi));
          } else {
            const auto cfg0 = config::Config::parse(beds[bed_index[bid]].step_yaml[0],
                                                    runconfig::run_schema(), "bed");
            ri.seed_shown = cfg0.get_int("dem.insertion.seed");
          }
          ri.bed_id = bid;
          beds[bed_index[bid]].users.push_back(ri.id);
          state = bed_state_path(beds[bed_index[bid]]);
        }
        std::vector<Override> extra;
        if (r.end_time) {
          char buf[40];
          std::snprintf(buf, sizeof buf, "%.17g", *r.end_time);
          extra.push_back({"run.end_time", buf, 0});
        }
        if (seed && r.bed.empty())
          extra.push_back({"dem.insertion.seed", std::to_string(*seed), 0});
        const auto res = resolver.resolve(where, r.line, r.preset, r.set, extra, state);
        const config::Config& cfg = res.cfg;
        ri.file = res.file;
        if (r.bed.empty()) {
          ri.seed_shown = cfg.get_string("dem.insertion.model") == "fill"
                              ? cfg.get_int("dem.insertion.seed")
                              : -1;
        }
        ri.dem_threads_set = cfg.was_set("dem.threads");
        ri.yaml = cfg.to_yaml();
        for (const auto& other : runs) {
          if (other.id == ri.id) {
            throw StudyError(s.file.string() + ":" + std::to_string(r.line) + ": " + where +
                             ": its folder name '" + ri.id + "' is that of another run");
          }
        }
        runs.push_back(std::move(ri));
      }
    }
    // Against what the output folder holds: a changed run or bed is refused.
    std::vector<std::string> refused;
    for (auto& ri : runs) {
      const fs::path def = definition_file(out, ri.id);
      if (!fs::exists(def)) continue;
      const std::string before = read_text(def);
      const auto diffs = text_differing_keys(before, ri.yaml, may_differ_on_restart);
      if (!diffs.empty()) {
        refused.push_back(
            "run '" + ri.id + "' (" + (out / "runs" / ri.id).string() +
            ") was made with another definition; it differs in: " + join_lines(diffs, ", "));
        continue;
      }
      const bool end_changed = !text_differing_keys(before, ri.yaml, computes_the_same).empty();
      if (fs::exists(done_file(out, ri.id)) && !end_changed) {
        ri.state = RunInstance::State::kDone;
      } else if (fs::exists(out / "runs" / ri.id / "config.resolved.yaml")) {
        ri.state = RunInstance::State::kResume;
        ri.note = end_changed ? "run.end_time changed: continues to the new end time"
                              : "continues from its latest checkpoint";
      }
    }
    for (const auto& b : beds) {
      const fs::path dir = out / "beds" / b.id;
      for (std::size_t k = 0; k < b.step_yaml.size(); ++k) {
        const fs::path f = dir / ("step-" + std::to_string(k + 1) + ".resolved.yaml");
        if (!fs::exists(f)) continue;
        const auto diffs = text_differing_keys(read_text(f), b.step_yaml[k], computes_the_same);
        if (!diffs.empty()) {
          refused.push_back(
              "bed '" + b.id + "' (" + dir.string() + ") step " + std::to_string(k + 1) +
              " was made from another recipe; it differs in: " + join_lines(diffs, ", "));
        }
      }
    }
    if (!refused.empty()) {
      throw StudyError("study '" + s.name + "' (" + o.file + ") does not match what " +
                       out.string() + " holds:\n  " + join_lines(refused, "\n  ") +
                       "\nnothing was started: undo the change, give another --output DIR, or "
                       "remove those folders (and their runs/<run>.* records) to make them again");
    }
    // A run not done here but recorded, with the same definition, by a study elsewhere.
    if (!o.records.empty()) {
      records = fs::absolute(o.records).lexically_normal();
      for (auto& ri : runs) {
        if (ri.state == RunInstance::State::kDone) continue;
        const std::string why = record_mismatch(records / ri.id, ri.yaml);
        if (why.empty()) {
          ri.state = RunInstance::State::kRecorded;
        } else if (why != "none") {
          ri.record_note = "its record " + (records / ri.id).string() + " is not used (" + why +
                           "); the run is made here and its record replaced when it has finished";
        }
      }
    }
  } catch (const StudyError& e) {
    std::cerr << "wurster study: " << e.what() << "\n";
    return kUsage;
  } catch (const config::ConfigError& e) {
    std::cerr << "wurster study: " << e.what() << "\n";
    return kUsage;
  }

  if (o.check) {
    std::cout << "wurster study: " << o.file << " is valid: " << runs.size() << " run(s), "
              << beds.size() << " bed(s); output " << out.string() << "\n";
    for (const auto& r : runs) {
      std::cout << "  run " << r.id << (r.bed_id.empty() ? "" : " (bed " + r.bed_id + ")")
                << (r.state == RunInstance::State::kRecorded
                        ? ": recorded in " + (records / r.id).string() + ", not run again"
                        : std::string())
                << "\n";
      if (!r.record_note.empty()) std::cout << "    " << r.record_note << "\n";
    }
    return kOk;
  }

  fs::create_directories(out / "runs");
  fs::create_directories(out / "beds");
  std::ofstream log(out / "study.log", std::ios::app);
  Runner runner(out, log, o.progress_interval);
  // One study process per output folder (the kernel drops the lock with the process).
  const int lock_fd = ::open((out / ".study-lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (!o.report && (lock_fd < 0 || flock(lock_fd, LOCK_EX | LOCK_NB) != 0)) {
    std::cerr << "wurster study: another wurster study is running in " << out.string()
              << " (it holds " << (out / ".study-lock").string() << ")\n";
    return kUsage;
  }
  // The code revision: the one this build was made from (cli::version(), fixed at build
  // time: what the binaries run, whatever the source tree holds now; "-dirty": built with
  // uncommitted changes), else that of the checkout holding the study file.
  std::string revision = build_revision();
  if (revision == "unknown") revision = revision_of(s.file.parent_path());
  int rc = kOk;

  if (!o.report) {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    std::size_t n_done = 0, n_recorded = 0;
    for (const auto& r : runs) {
      n_done += r.state == RunInstance::State::kDone ? 1 : 0;
      n_recorded += r.state == RunInstance::State::kRecorded ? 1 : 0;
    }
    runner.say("study " + s.name + " (" + o.file + "): " + std::to_string(runs.size()) +
               " run(s), " + std::to_string(n_done + n_recorded) + " already done" +
               (records.empty() ? std::string()
                                : " (" + std::to_string(n_recorded) + " recorded in " +
                                      records.string() + ")") +
               ", " + std::to_string(s.parallel) + " at a time, in " + out.string() +
               " (revision " + revision + ")");
    // Beds first: those a run still to do needs, one at a time (each uses every core).
    std::set<std::string> bad_beds;
    for (auto& b : beds) {
      for (const auto& r : runs) {
        if (r.bed_id == b.id && r.state != RunInstance::State::kDone &&
            r.state != RunInstance::State::kRecorded) {
          b.needed = true;
        }
      }
      const fs::path dir = out / "beds" / b.id;
      if (!b.needed || fs::exists(dir / "DONE")) continue;
      fs::create_directories(dir);
      bool bed_ok = true;
      for (std::size_t k = 0; k < b.step_yaml.size() && bed_ok; ++k) {
        const std::string step = "step-" + std::to_string(k + 1);
        if (fs::exists(dir / (step + ".done")) && fs::exists(dir / step / "dem_state.h5")) {
          continue;
        }
        std::error_code ec;
        fs::remove_all(dir / step, ec);
        write_atomically(dir / (step + ".resolved.yaml"), b.step_yaml[k]);
        write_atomically(dir / (step + ".yaml"), b.step_file[k]);
        Job j;
        j.label = "bed " + b.id + " " + step + " of " + std::to_string(b.step_yaml.size());
        j.argv = {(fs::path(bin_dir) / "dem-node").string(), "--standalone",
                  (dir / (step + ".yaml")).string(), "--output", "beds/" + b.id + "/" + step};
        j.log = fs::path("beds") / b.id / (step + ".log");
        j.progress = j.log;
        std::vector<Job> jobs{j};
        if (!runner.run(jobs, 1, "bed", [](const Job&) {})) {
          return kInterrupted;
        }
        if (!ok(jobs[0].status)) {
          runner.say("error: bed " + b.id + " " + step +
                     " failed; the runs on it are not "
                     "started (log: " +
                     (out / j.log).string() + ")");
          bed_ok = false;
          break;
        }
        write_atomically(dir / (step + ".done"), "finished " + utc_now() + "\n");
      }
      if (bed_ok) {
        write_atomically(dir / "DONE", "finished " + utc_now() + "\n");
      } else {
        bad_beds.insert(b.id);
        rc = kFailure;
      }
    }
    // The runs.
    std::vector<Job> jobs;
    std::vector<RunInstance*> of_job;
    const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
    for (auto& r : runs) {
      if (r.state == RunInstance::State::kDone) {
        runner.say(r.id + ": done (" + done_file(out, r.id).string() + "), skipped");
        continue;
      }
      if (r.state == RunInstance::State::kRecorded) {
        runner.say(r.id + ": recorded in " + (records / r.id).string() +
                   " (finished with the same definition), skipped");
        continue;
      }
      if (!r.record_note.empty()) runner.say(r.id + ": " + r.record_note);
      if (bad_beds.count(r.bed_id) != 0) continue;
      if (r.state == RunInstance::State::kFresh && fs::exists(out / "runs" / r.id)) {
        // A folder without a resolved config: wurster run was stopped before it wrote one.
        std::error_code ec;
        if (!fs::is_empty(out / "runs" / r.id, ec)) fs::remove_all(out / "runs" / r.id, ec);
      }
      settle_killed_attempt(out, r.id);
      write_atomically(definition_file(out, r.id), r.yaml);
      const fs::path input = out / "runs" / (r.id + ".config.yaml");
      write_atomically(input, r.file);
      Job j;
      j.label = r.id;
      j.argv = {(fs::path(bin_dir) / "wurster").string(),
                "run",
                input.string(),
                "--output",
                "runs/" + r.id,
                "--no-progress"};
      if (r.state == RunInstance::State::kResume) {
        // A finished run continued to a new end time is not done until it gets there.
        std::error_code ec;
        fs::remove(done_file(out, r.id), ec);
        j.argv.emplace_back("--restart");
        runner.say(r.id + ": " + r.note);
      }
      // N runs side by side share the cores (results do not depend on dem.threads).
      if (s.parallel > 1 && !r.dem_threads_set) {
        j.argv.insert(j.argv.end(),
                      {"--set", "dem.threads=" + std::to_string(std::max(1L, cores / s.parallel))});
      }
      j.log = fs::path("runs") / (r.id + ".log");
      j.progress = fs::path("runs") / r.id / "run.log";
      j.open_record = open_attempt_file(out, r.id);
      j.revision = revision;
      jobs.push_back(std::move(j));
      of_job.push_back(&r);
    }
    const bool complete = runner.run(jobs, s.parallel, "runs", [&](const Job& j) {
      RunInstance* r = nullptr;
      for (std::size_t i = 0; i < jobs.size(); ++i) {
        if (&jobs[i] == &j) r = of_job[i];
      }
      append_attempt(out, r->id, utc_now(), revision, j.wall,
                     ok(j.status) ? "finished" : "stopped");
      std::error_code ec;
      fs::remove(open_attempt_file(out, r->id), ec);
      if (ok(j.status)) {
        const Attempts a = read_attempts(attempts_file(out, r->id));
        std::ostringstream os;
        os << "# wurster study: run " << r->id
           << " finished (written last)\nfinished: " << utc_now() << "\nwall_s: " << a.wall
           << "\nrevision: " << join_lines(a.revisions, "+") << "\n";
        write_atomically(done_file(out, r->id), os.str());
        r->state = RunInstance::State::kDone;
      } else if (g_interrupted != 0) {
        runner.say(r->id + " stopped; run the study again to continue it");
      } else {
        rc = kFailure;
        runner.say("error: run " + r->id + " " + describe_child_exit(j.status) +
                   "; run the study again to continue it (log: " + (out / j.log).string() + ")");
      }
    });
    if (!complete) {
      runner.say("study interrupted; run it again to continue (finished runs are skipped)");
      return kInterrupted;
    }
  }

  // The report: wurster-analyze per run, then the table, the summary and the plots.
  std::vector<RunReport> reports;
  std::vector<Row> table;
  std::vector<std::string> header{"run",         "seed",   "class",    "status",
                                  "simulated_s", "wall_s", "revision", "cycles"};
  for (const auto& c : columns()) {
    header.push_back(c.column);
    if (c.interval) {
      const auto unit = c.column.rfind('_');
      const bool has_unit = c.column.ends_with("_s") || c.column.ends_with("_mm");
      const std::string stem = has_unit ? c.column.substr(0, unit) : c.column;
      const std::string u = has_unit ? c.column.substr(unit) : "";
      header.push_back(stem + "_lo" + u);
      header.push_back(stem + "_hi" + u);
    }
  }
  for (const char* g :
       {"growth_ratio_model", "growth_ratio_pass_weighted", "growth_ratio_measured"}) {
    header.emplace_back(g);
  }
  fs::create_directories(out / "analysis");
  for (const auto& r : runs) {
    RunReport rep;
    rep.id = r.id;
    rep.seed = r.seed_shown >= 0 ? std::to_string(r.seed_shown) : "";
    const fs::path run_dir = out / "runs" / r.id;
    const bool done = fs::exists(done_file(out, r.id)) && r.state == RunInstance::State::kDone;
    rep.recorded = r.state == RunInstance::State::kRecorded;
    const bool has_output = !rep.recorded && fs::exists(run_dir / "particles.h5");
    rep.status = done || rep.recorded ? "done" : has_output ? "partial" : "not run";
    const fs::path rec = records / r.id;
    const Attempts a = read_attempts(rep.recorded ? rec / "attempts" : attempts_file(out, r.id));
    rep.wall = a.wall;
    rep.revision = join_lines(a.revisions, "+");
    rep.simulated = rep.recorded ? trimmed(read_text(rec / "simulated_s"))
                    : has_output ? simulated_time(run_dir)
                                 : "";
    const fs::path ana = out / "analysis" / r.id;
    std::vector<Row> summary, growth;
    if (rep.recorded) {
      // Its analysis as the study that ran it made it (the output is not here to analyse again).
      summary = read_csv(rec / "summary.csv");
      growth = read_csv(rec / "growth.csv");
      rep.analysed = !summary.empty();
    } else if (has_output) {
      std::error_code ec;
      // Reused only when made from this output by this build's analysis: a study resumed or
      // reported by a newer build analyses its runs again.
      const fs::path stamp = ana / "analyzer-version";
      const bool fresh = fs::exists(ana / "summary.csv") &&
                         fs::last_write_time(ana / "summary.csv", ec) >=
                             fs::last_write_time(run_dir / "particles.h5", ec) &&
                         fs::exists(stamp) && read_text(stamp) == cli::version() + "\n";
      if (!fresh) {
        std::vector<std::string> argv{(fs::path(bin_dir) / "wurster-analyze").string(),
                                      "analyze",
                                      run_dir.string(),
                                      "--out",
                                      ana.string(),
                                      "--label",
                                      r.id};
        for (const auto& kv : s.analysis_set) argv.insert(argv.end(), {"--set", kv});
        runner.say("analysing " + r.id);
        const pid_t pid = start_child(argv, out / "analysis" / (r.id + ".log"));
        int st = 0;
        waitpid(pid, &st, 0);
        if (!ok(st)) {
          rep.analysis_error = "wurster-analyze " + describe_child_exit(st) +
                               " (log: " + (out / "analysis" / (r.id + ".log")).string() + ")";
          runner.say("error: analysis of " + r.id + ": " + rep.analysis_error);
          rc = kFailure;
        } else {
          write_atomically(stamp, cli::version() + "\n");
        }
      }
      summary = read_csv(ana / "summary.csv");
      growth = read_csv(ana / "growth.csv");
      rep.analysed = !summary.empty() && rep.analysis_error.empty();
      if (done && rep.analysed && !records.empty()) {
        try {
          write_record(records, out, r.id, ana, rep.simulated);
          runner.say(r.id + ": recorded in " + (records / r.id).string());
        } catch (const fs::filesystem_error& e) {
          runner.say("error: the record of " + r.id + " was not written: " + e.what());
          rc = kFailure;
        }
      }
    }
    // One row per size class ("all" first) that the analysis reports.
    std::vector<std::string> classes;
    for (const auto& row : summary) {
      if (std::find(classes.begin(), classes.end(), row.at("class")) == classes.end()) {
        classes.push_back(row.at("class"));
      }
    }
    if (classes.empty()) classes.emplace_back("all");
    for (const auto& cls : classes) {
      Row row;
      row["run"] = r.id;
      row["seed"] = rep.seed;
      row["class"] = cls;
      row["status"] = rep.status;
      row["simulated_s"] = rep.simulated;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.1f", rep.wall);
      row["wall_s"] = rep.wall > 0 ? buf : "";
      row["revision"] = rep.revision;
      row["cycles"] = get(find_row(summary, cls, "cycle_time"), "n");
      std::size_t h = 8;
      for (const auto& c : columns()) {
        const Row* q = find_row(summary, cls, c.quantity);
        row[header[h++]] = scaled(get(q, c.field), c.scale);
        if (c.interval) {
          row[header[h++]] = scaled(get(q, c.field + "_ci_lo"), c.scale);
          row[header[h++]] = scaled(get(q, c.field + "_ci_hi"), c.scale);
        }
      }
      const Row* g = nullptr;
      for (const auto& gr : growth) {
        if (gr.at("class") == cls) g = &gr;
      }
      row["growth_ratio_model"] = get(g, "ratio_model");
      row["growth_ratio_pass_weighted"] = get(g, "ratio_pass_weighted");
      row["growth_ratio_measured"] = get(g, "ratio_measured");
      table.push_back(std::move(row));
    }
    reports.push_back(rep);
  }
  {
    std::ostringstream csv;
    csv << join_lines(header, ",") << "\n";
    for (const auto& row : table) {
      std::string line;
      for (std::size_t i = 0; i < header.size(); ++i) {
        line += (i ? "," : "") + csv_field(row.count(header[i]) ? row.at(header[i]) : "");
      }
      csv << line << "\n";
    }
    write_atomically(out / "comparison.csv", csv.str());
  }
  // Plots (matplotlib, python/wurster/study.py).
  std::vector<std::string> plots;
  std::string plot_note;
  if (o.plots) {
    const auto py = find_python(bin_dir);
    if (!py) {
      plot_note =
          "no plots: no Python with matplotlib and the wurster package was found "
          "($WURSTER_PYTHON, python3, /usr/bin/python3; python/README.md)";
      runner.say(plot_note);
    } else {
      const std::string pp = "PYTHONPATH=" + py->path;
      std::vector<std::string> argv{"/usr/bin/env",  pp,           py->exe,   "-m",
                                    "wurster.study", out.string(), "--title", "study " + s.name};
      const pid_t pid = start_child(argv, out / "plots.log");
      int st = 0;
      waitpid(pid, &st, 0);
      if (!ok(st)) {
        plot_note = "the plots failed: " + describe_child_exit(st) +
                    " (log: " + (out / "plots.log").string() + ")";
        runner.say("error: " + plot_note);
        rc = kFailure;
      }
    }
    std::error_code ec;
    if (fs::is_directory(out / "plots", ec)) {
      for (const auto& e : fs::directory_iterator(out / "plots", ec)) {
        if (e.path().extension() == ".png") plots.push_back(e.path().filename().string());
      }
      std::sort(plots.begin(), plots.end());
    }
  }
  // The markdown summary.
  {
    std::ostringstream md;
    md << "# Study " << s.name << "\n\n";
    if (!s.description.empty()) md << s.description << "\n\n";
    md << "Study file `" << o.file << "`; report written " << utc_now()
       << " by `wurster study`. Table: `comparison.csv` (every column, intervals: bootstrap "
          "95 % of wurster-analyze unless its parameters say otherwise). Times in s, "
          "entrance distance in mm; an empty cell: the analysis did not report it (too few "
          "cycles, or an estimator this build lacks).\n\n";
    md << "## Runs\n\n| run | status | seed | simulated (s) | wall | revision |\n"
          "|---|---|---|---|---|---|\n";
    for (const auto& r : reports) {
      md << "| " << r.id << " | " << r.status
         << (r.analysis_error.empty() ? "" : " (analysis failed)")
         << (r.recorded ? " (from its record)" : "") << " | " << r.seed << " | " << r.simulated
         << " | " << (r.wall > 0 ? format_duration(r.wall) : "") << " | " << r.revision << " |\n";
    }
    auto iv = [](const Row& row, const std::string& col) {
      const auto u = col.rfind('_');
      const bool has_unit = col.ends_with("_s") || col.ends_with("_mm");
      const std::string stem = has_unit ? col.substr(0, u) : col;
      const std::string unit = has_unit ? col.substr(u) : "";
      const std::string m = row.count(col) ? row.at(col) : "";
      if (m.empty()) return std::string();
      std::string t = fmt(m);
      const std::string lo = row.count(stem + "_lo" + unit) ? row.at(stem + "_lo" + unit) : "";
      const std::string hi = row.count(stem + "_hi" + unit) ? row.at(stem + "_hi" + unit) : "";
      if (!lo.empty() && !hi.empty()) t += " [" + fmt(lo) + ", " + fmt(hi) + "]";
      return t;
    };
    md << "\n## Cycle\n\n| run | class | cycles | cycle time, closed | Kaplan-Meier | "
          "KM: longer than the longest seen | Little | CTD RSD | tube share | "
          "recirculations / cycle |\n|---|---|---|---|---|---|---|---|---|---|\n";
    bool restricted = false;
    for (const auto& row : table) {
      // A share of cycles longer than the longest observation: the Kaplan-Meier mean is then
      // restricted to it, a lower bound (docs/models/analysis.md, Kaplan-Meier).
      const std::string open = row.count("cycle_time_km_open") ? row.at("cycle_time_km_open") : "";
      const bool lower = !open.empty() && std::strtod(open.c_str(), nullptr) > 0.0;
      restricted = restricted || lower;
      md << "| " << row.at("run") << " | " << row.at("class") << " | " << row.at("cycles") << " | "
         << iv(row, "cycle_time_s") << " | " << iv(row, "cycle_time_km_s") << (lower ? " *" : "")
         << " | " << iv(row, "cycle_time_km_open") << " | " << iv(row, "cycle_time_little_s")
         << " | " << iv(row, "ctd_rsd") << " | " << iv(row, "tube_fraction") << " | "
         << fmt(row.at("recirculations_per_cycle")) << " |\n";
    }
    if (restricted) {
      md << "\n\\* Restricted mean: the Kaplan-Meier estimate says that a share of the cycles "
            "(the column beside it) lasts longer than the longest cycle seen, so its mean is "
            "taken up to that one and is a lower bound of the mean cycle time; Little's law "
            "has no such bound.\n";
    }
    md << "\n## Residence per visit (s)\n\n| run | class | horizontal transport | tube | "
          "fountain | downbed | spray zone per pass | entrance distance (mm) |\n"
          "|---|---|---|---|---|---|---|---|\n";
    for (const auto& row : table) {
      md << "| " << row.at("run") << " | " << row.at("class") << " | "
         << iv(row, "residence_horizontal_transport_s") << " | " << iv(row, "residence_tube_s")
         << " | " << iv(row, "residence_fountain_s") << " | " << iv(row, "residence_downbed_s")
         << " | " << iv(row, "spray_residence_s") << " | " << iv(row, "entrance_distance_mm")
         << " |\n";
    }
    bool little = false, growth = false;
    for (const auto& row : table) {
      little = little || !row.at("residence_tube_little_s").empty();
      growth = growth || !row.at("growth_ratio_model").empty();
    }
    if (little) {
      md << "\n## Residence from the flows (Little's law, s)\n\n| run | class | horizontal "
            "transport | tube | fountain | downbed |\n|---|---|---|---|---|---|\n";
      for (const auto& row : table) {
        md << "| " << row.at("run") << " | " << row.at("class") << " | "
           << iv(row, "residence_horizontal_transport_little_s") << " | "
           << iv(row, "residence_tube_little_s") << " | " << iv(row, "residence_fountain_little_s")
           << " | " << iv(row, "residence_downbed_little_s") << " |\n";
      }
    }
    if (growth) {
      md << "\n## Coating growth, ratio to the first size class\n\n| run | class | growth model "
            "| pass-weighted | measured (deposited coating) |\n|---|---|---|---|---|\n";
      for (const auto& row : table) {
        md << "| " << row.at("run") << " | " << row.at("class") << " | "
           << fmt(row.at("growth_ratio_model")) << " | "
           << fmt(row.at("growth_ratio_pass_weighted")) << " | "
           << fmt(row.at("growth_ratio_measured")) << " |\n";
      }
    }
    md << "\n## Plots\n\n";
    for (const auto& p : plots) md << "![" << p << "](plots/" << p << ")\n\n";
    if (!plot_note.empty()) md << plot_note << "\n";
    write_atomically(out / "README.md", md.str());
  }
  runner.say("comparison: " + (out / "comparison.csv").string() + ", summary " +
             (out / "README.md").string() +
             (plots.empty() ? std::string() : ", plots in " + (out / "plots").string()));
  if (!o.report) {
    for (const auto& r : reports) {
      if (r.status != "done") rc = kFailure;
    }
  }
  return rc;
}

Command add_study_command(CLI::App& wurster) {
  auto* sub = wurster.add_subcommand(
      "study",
      "Run every run of a study file (docs/studies.md) into DIR (default runs/<name>), each "
      "from its settled bed (made once per recipe and seed in DIR/beds), N at a time; a "
      "finished run is skipped, a stopped one continues from its checkpoint, a changed run "
      "is refused. Then wurster-analyze per run and the comparison: DIR/comparison.csv, its "
      "summary README.md, DIR/plots/*.png");
  auto o = std::make_shared<Options>();
  sub->add_option("STUDY", o->file, "The study file (YAML)")->type_name("STUDY.yaml")->required();
  sub->add_option("--output", o->output, "Folder of the study (default runs/<name>)")
      ->type_name("DIR");
  sub->add_option("--parallel", o->parallel, "Runs side by side (default: the study file's)")
      ->type_name("N")
      ->check(CLI::Range(1, 64));
  sub->add_option("--progress-interval", o->progress_interval, "Seconds between progress lines")
      ->type_name("S")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  auto* check = sub->add_flag("--check", o->check,
                              "Validate the study file and every run's config; start nothing");
  sub->add_flag("--report", o->report,
                "Only the analysis and the comparison of what DIR holds (finished and partial "
                "runs)")
      ->excludes(check);
  sub->add_option("--records", o->records,
                  "Folder of run records to commit (docs/studies.md, \"Records\"): a run recorded "
                  "there with the same definition is not run again and is reported from its "
                  "record; every run that finishes here is recorded there")
      ->type_name("DIR");
  sub->add_flag_callback(
      "--no-plots", [o] { o->plots = false; }, "Leave out the plots");
  return {sub, [o] {
            std::error_code ec;
            const auto exe = fs::read_symlink("/proc/self/exe", ec);
            return run_study(*o, (ec ? fs::path(".") : exe.parent_path()).string(),
                             [](const std::string& path, const std::vector<std::string>& sets) {
                               // (without the DEM time-step check: a run's bed file is made
                               // by an earlier step; `wurster run` and dem-node check it)
                               return load_with_overrides(path, sets, nullptr, false);
                             });
          }};
}

}  // namespace wurster::launcher
