// `wurster sweep`: a family of runs (presets, and/or one key over a list of values), one
// after another or N side by side, each a whole `wurster run` in its own folder, then one
// comparison report across them (`wurster-analyze compare`).
#include "sweep.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "commands.hpp"
#include "run_setup.hpp"
#include "wurster/cli/cli.hpp"
#include "wurster/config/schema.hpp"
#include "wurster/launcher/launcher.hpp"

namespace fs = std::filesystem;

namespace wurster::launcher {
namespace {

// True when `dir` holds a complete checkpoint (a checkpoints/*/MANIFEST, written last).
bool has_checkpoint(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "checkpoints", ec)) {
    if (fs::exists(e.path() / "MANIFEST", ec)) return true;
  }
  return false;
}

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_interrupted = 0;
void on_signal(int /*sig*/) { g_interrupted = 1; }

struct Member {
  std::string label;                   // folder name under the sweep's output
  std::string preset;                  // config file
  std::vector<std::string> overrides;  // the sweep's --set plus this member's --vary value
  pid_t pid = -1;
  int status = -1;
  double wall = 0;
  Clock::time_point started{};
};

std::string safe_name(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') {
      c = '_';
    }
  }
  return s;
}

std::vector<std::string> split_values(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string v; std::getline(ss, v, ',');) {
    const auto a = v.find_first_not_of(' ');
    const auto b = v.find_last_not_of(' ');
    if (a != std::string::npos) {
      out.push_back(v.substr(a, b - a + 1));
    }
  }
  return out;
}

}  // namespace

pid_t start_child(const std::vector<std::string>& argv, const fs::path& log, const fs::path& cwd,
                  bool append) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) {
      _exit(127);
    }
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) {
      std::fprintf(stderr, "cannot enter %s: %s\n", cwd.c_str(), std::strerror(errno));
      _exit(127);
    }
    std::vector<char*> args;
    args.reserve(argv.size() + 1);
    for (const auto& a : argv) {
      args.push_back(const_cast<char*>(a.c_str()));
    }
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "cannot start %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

std::string describe_child_exit(int status) {
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    if (code == kExitInterrupted) {
      return "stopped (interrupted, exit " + std::to_string(code) + ")";  // Ctrl-C: resumable
    }
    return code == 0 ? "finished" : "failed (exit " + std::to_string(code) + ")";
  }
  if (WIFSIGNALED(status)) {
    return std::string("killed by signal ") + std::to_string(WTERMSIG(status));
  }
  return "unknown";
}

namespace {

// A CSV field, quoted (with doubled quotes) when it holds a comma or a quote.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"") == std::string::npos) {
    return text;
  }
  std::string q = "\"";
  for (const char c : text) {
    q += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return q + "\"";
}

int wait_for(pid_t pid) {
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return st;
}

// The last line of `log` that starts with "wurster-analyze: " (its error), without the prefix.
std::string analysis_error(const fs::path& log) {
  std::ifstream in(log);
  const std::string prefix = "wurster-analyze: ";
  std::string last;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) {
      last = line.substr(prefix.size());
    }
  }
  return last.empty() ? "see " + log.string() : last;
}

using Say = std::function<void(const std::string&)>;

// Runs wurster-analyze compare over the finished members. When the analysis refuses an input
// (exit 2: a run too short for the bed surface to be found, say), each member is analysed on
// its own to find which ones it can use, those are compared, and the others are listed in
// `not_compared` with the analysis's reason. Returns 1 when the analysis itself failed (exit
// 1, a signal), else 0: a comparison that the data do not allow is a result, not a failure.
int compare_members(const SweepOptions& o, const fs::path& out, const std::vector<std::string>& ok,
                    std::map<std::string, std::string>& not_compared, const Say& say) {
  if (ok.size() < 2) {
    say(ok.empty() ? std::string("no run finished: nothing to compare")
                   : "one run finished: nothing to compare it with");
    return 0;
  }
  const fs::path analyze = fs::path(o.self_exe).parent_path() / "wurster-analyze";
  auto compare = [&](const std::vector<std::string>& labels) {
    std::vector<std::string> argv{analyze.string(), "compare", "--out", (out / "compare").string()};
    argv.insert(argv.end(), o.analyze_args.begin(), o.analyze_args.end());
    for (const auto& label : labels) {
      argv.push_back(label + "=" + (out / label).string());
    }
    return wait_for(start_child(argv, out / "compare.log"));
  };
  int st = compare(ok);
  if (WIFEXITED(st) && WEXITSTATUS(st) == 0) {
    say("comparison report: " + (out / "compare" / "index.html").string());
    return 0;
  }
  if (!(WIFEXITED(st) && WEXITSTATUS(st) == 2)) {
    say("comparison failed: " + describe_child_exit(st) +
        " (log: " + (out / "compare.log").string() + ")");
    return 1;
  }
  say("the analysis refused an input (" + analysis_error(out / "compare.log") +
      "); analysing each run on its own");
  std::vector<std::string> usable;
  for (const auto& label : ok) {
    std::vector<std::string> argv{analyze.string(), "analyze", (out / label).string(), "--out",
                                  (out / "analysis" / label).string()};
    argv.insert(argv.end(), o.analyze_args.begin(), o.analyze_args.end());
    const fs::path log = out / "analysis" / (label + ".log");
    fs::create_directories(log.parent_path());
    st = wait_for(start_child(argv, log));
    if (WIFEXITED(st) && WEXITSTATUS(st) == 0) {
      usable.push_back(label);
    } else if (WIFEXITED(st) && WEXITSTATUS(st) == 2) {
      not_compared[label] = analysis_error(log);
      say("not compared: " + label + ": " + not_compared[label]);
    } else {
      say("analysis of " + label + " failed: " + describe_child_exit(st) +
          " (log: " + log.string() + ")");
      return 1;
    }
  }
  if (not_compared.size() == ok.size()) {
    say("no run could be analysed, so there is no comparison report; where the bed surface "
        "is not found (runs too short for a bed to form), give its height: "
        "--analyze-arg=--set --analyze-arg=geometry.bed_surface_mm=H");
    return 0;
  }
  if (usable.size() < 2) {
    say("only " + usable.front() + " could be analysed: its report is " +
        (out / "analysis" / usable.front() / "index.html").string() +
        "; nothing to compare it with");
    return 0;
  }
  st = compare(usable);
  if (!(WIFEXITED(st) && WEXITSTATUS(st) == 0)) {
    say("comparison failed: " + describe_child_exit(st) +
        " (log: " + (out / "compare.log").string() + ")");
    return 1;
  }
  say("comparison report of the " + std::to_string(usable.size()) +
      " runs the analysis could use: " + (out / "compare" / "index.html").string());
  return 0;
}

}  // namespace

int sweep(const SweepOptions& o, const LoadConfig& load) {
  if (o.presets.empty()) {
    std::cerr << "wurster sweep: needs at least one PRESET (see wurster --help)\n";
    return 2;
  }
  if (o.output_dir.empty()) {
    std::cerr << "wurster sweep: --output DIR is required\n";
    return 2;
  }
  if (o.parallel < 1) {
    std::cerr << "wurster sweep: --parallel must be >= 1\n";
    return 2;
  }
  // The members: every preset, times every value of the --vary key (if any).
  std::string vary_key;
  std::vector<std::string> values{""};
  if (!o.vary.empty()) {
    const auto eq = o.vary.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "wurster sweep: --vary " << o.vary << ": expected KEY=V1,V2,...\n";
      return 2;
    }
    vary_key = o.vary.substr(0, eq);
    values = split_values(o.vary.substr(eq + 1));
    if (values.empty()) {
      std::cerr << "wurster sweep: --vary " << o.vary << ": no values\n";
      return 2;
    }
  }
  std::vector<Member> members;
  std::map<std::string, int> seen;
  for (const auto& preset : o.presets) {
    for (const auto& v : values) {
      Member m;
      m.preset = preset;
      m.overrides = o.overrides;
      if (!vary_key.empty()) {
        m.overrides.push_back(vary_key + "=" + v);
      }
      // Every member must be a valid run before anything starts (errors name the
      // preset, the key and the value).
      config::Config cfg = load(preset, m.overrides);
      // N members side by side share the cores: each DEM gets its share unless the preset
      // or --set says otherwise (results do not depend on dem.threads).
      if (o.parallel > 1 && !cfg.was_set("dem.threads")) {
        const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
        m.overrides.push_back("dem.threads=" + std::to_string(std::max(1L, cores / o.parallel)));
      }
      std::string label = cfg.get_string("run.name");
      if (!vary_key.empty()) {
        label += "-" + vary_key.substr(vary_key.rfind('.') + 1) + "-" + v;
      }
      label = safe_name(label);
      if (seen[label]++ > 0) {
        label += "-" + std::to_string(seen[label]);
      }
      m.label = label;
      members.push_back(std::move(m));
    }
  }
  const fs::path out = o.output_dir;
  fs::create_directories(out);
  std::ofstream log(out / "sweep.log", std::ios::app);
  auto say = [&](const std::string& line) {
    std::cerr << "[wurster sweep] " << line << "\n";
    log << line << "\n";
    log.flush();
  };
  say("sweep of " + std::to_string(members.size()) + " runs, " + std::to_string(o.parallel) +
      " at a time, in " + out.string());

  // Ctrl-C reaches every member's launcher too (same process group): each stops its run
  // cleanly; the sweep starts no more members, waits for them and exits 130. A SIGTERM
  // sent to the sweep alone is passed on as SIGINT.
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  bool forwarded = false;
  std::size_t next = 0, running = 0, done = 0;
  while (done < members.size()) {
    if (g_interrupted != 0 && !forwarded) {
      forwarded = true;
      say("interrupted: stopping the running members (they keep their checkpoints; continue "
          "with --restart)");
      for (const Member& m : members) {
        if (m.pid > 0 && m.status == -1) {
          kill(m.pid, SIGINT);
        }
      }
    }
    if (g_interrupted != 0 && running == 0) {
      break;
    }
    while (g_interrupted == 0 && running < static_cast<std::size_t>(o.parallel) &&
           next < members.size()) {
      Member& m = members[next++];
      const fs::path dir = out / m.label;
      std::vector<std::string> argv{o.self_exe, "run",        m.preset,
                                    "--output", dir.string(), "--no-progress"};
      // --restart continues members that have a checkpoint (from their latest one) and
      // starts the others afresh, also one stopped before its first checkpoint.
      argv.push_back(o.restart && has_checkpoint(dir) ? "--restart" : "--overwrite");
      for (const auto& kv : m.overrides) {
        argv.insert(argv.end(), {"--set", kv});
      }
      m.started = Clock::now();
      m.pid = start_child(argv, out / (m.label + ".log"));
      ++running;
      say("started " + m.label + " (" + m.preset +
          (m.overrides.empty() ? ""
                               : ", " +
                                     [&] {
                                       std::string s;
                                       for (const auto& kv : m.overrides)
                                         s += (s.empty() ? "" : " ") + kv;
                                       return s;
                                     }()) +
          ")");
    }
    int st = 0;
    const pid_t pid = waitpid(-1, &st, 0);
    if (pid < 0) {
      if (errno == EINTR) {
        continue;
      }
      break;
    }
    for (Member& m : members) {
      if (m.pid == pid) {
        m.status = st;
        m.wall = std::chrono::duration<double>(Clock::now() - m.started).count();
        --running;
        ++done;
        std::ostringstream os;
        os << m.label << " " << describe_child_exit(st) << " after " << std::fixed
           << std::setprecision(1) << m.wall << " s (log: " << (out / (m.label + ".log")).string()
           << ")";
        say(os.str());
      }
    }
  }
  std::vector<std::string> ok;
  for (const Member& m : members) {
    if (WIFEXITED(m.status) && WEXITSTATUS(m.status) == 0) {
      ok.push_back(m.label);
    }
  }
  // The comparison, of what can be compared: per member, "" (compared), or why not.
  std::map<std::string, std::string> not_compared;
  const int rc = ok.size() == members.size() ? 0 : 1;
  int compare_rc = 0;
  if (g_interrupted == 0 && o.compare) {
    compare_rc = compare_members(o, out, ok, not_compared, say);
  }
  // Summary table.
  std::ofstream csv(out / "sweep.csv");
  csv << "label,preset,overrides,outcome,wall_s,run_dir,compared\n";
  for (const Member& m : members) {
    std::string ov;
    for (const auto& kv : m.overrides) ov += (ov.empty() ? "" : " ") + kv;
    const bool finished = std::find(ok.begin(), ok.end(), m.label) != ok.end();
    std::string compared;
    if (g_interrupted == 0 && o.compare) {
      const auto why = not_compared.find(m.label);
      compared = !finished                   ? "no: the run did not finish"
                 : why != not_compared.end() ? "no: " + why->second
                                             : "yes";
    }
    csv << m.label << "," << m.preset << "," << csv_field(ov) << ","
        << (m.pid < 0 ? std::string("not started") : describe_child_exit(m.status)) << "," << m.wall
        << "," << (out / m.label).string() << "," << csv_field(compared) << "\n";
  }
  csv.close();
  if (g_interrupted != 0) {
    say("sweep interrupted after " + std::to_string(ok.size()) + " of " +
        std::to_string(members.size()) + " runs; table: " + (out / "sweep.csv").string());
    return 130;
  }
  say("table: " + (out / "sweep.csv").string());
  // A comparison that could not be made for lack of data is said above and in the table; the
  // sweep fails only for runs that failed or an analysis that broke (exit 1).
  return rc != 0 ? rc : compare_rc;
}

Command add_sweep_command(CLI::App& wurster) {
  auto* sub = wurster.add_subcommand(
      "sweep",
      "Run a family (each PRESET, times each value of the --vary key), N at a time, into "
      "DIR/<run.name>[-key-value]; then DIR/sweep.csv and the comparison report DIR/compare "
      "(wurster-analyze compare)");
  auto o = std::make_shared<SweepOptions>();
  sub->add_option("PRESET", o->presets, "Run config files, one run each (times the --vary values)")
      ->required();
  sub->add_option("--output", o->output_dir, "Folder of the family: one run directory per member")
      ->type_name("DIR")
      ->required();
  sub->add_option("--parallel", o->parallel, "Runs side by side")
      ->type_name("N")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cli::add_set(*sub, o->overrides);
  sub->add_option("--vary", o->vary, "One run per value of KEY")->type_name("KEY=V1,V2,...");
  sub->add_flag("--restart", o->restart,
                "Continue members from their checkpoints (and start those never started)");
  sub->add_flag_callback(
      "--no-compare", [o] { o->compare = false; }, "Do not run the comparison");
  sub->add_option("--analyze-arg", o->analyze_args,
                  "Extra argument of wurster-analyze compare (repeatable; write "
                  "--analyze-arg=--set for one that starts with -)")
      ->type_name("ARG")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  return {sub, [o] {
            std::error_code ec;
            const auto exe = fs::read_symlink("/proc/self/exe", ec);
            o->self_exe = ((ec ? fs::path(".") : exe.parent_path()) / "wurster").string();
            return sweep(*o, [](const std::string& path, const std::vector<std::string>& sets) {
              try {
                return load_with_overrides(path, sets);
              } catch (const config::ConfigError& e) {
                throw config::ConfigError(path + ": " + e.what());
              }
            });
          }};
}

}  // namespace wurster::launcher
