#include "wurster/launcher/launcher.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "role_commands.hpp"
#include "run_setup.hpp"
#include "sweep.hpp"
#include "wurster/cli/cli.hpp"
#include "wurster/config/schema.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/io/recovery.hpp"
#include "wurster/io/run_dir.hpp"
#include "wurster/node/checkpoint.hpp"
#include "wurster/runconfig/run_schema.hpp"
#include "wurster/transport/keys.hpp"

namespace fs = std::filesystem;

namespace wurster::launcher {
namespace {

// The ipc sockets of runs whose launcher was killed (SIGKILL, the OOM killer: nothing runs
// to remove them) pile up in /tmp. A start removes those named wurster-PID-N.sock whose
// PID is no running process and that are older than a minute (a run's nodes connect within
// seconds of the bind, so even a PID of another namespace sharing /tmp is safe). Returns
// how many it removed.
int remove_stale_sockets(const fs::path& dir) {
  int removed = 0;
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    unsigned long pid = 0, n = 0;
    int used = 0;
    if (std::sscanf(name.c_str(), "wurster-%lu-%lu.sock%n", &pid, &n, &used) != 2 ||
        used != static_cast<int>(name.size()) || pid == 0) {
      continue;
    }
    std::error_code e2;
    if (!entry.is_socket(e2) || now - entry.last_write_time(e2) < std::chrono::minutes(1)) {
      continue;
    }
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) {
      continue;  // alive (or not ours to judge)
    }
    if (fs::remove(entry.path(), e2)) {
      ++removed;
    }
  }
  return removed;
}

using Clock = std::chrono::steady_clock;

// How long processes get to stop after being told to, before SIGKILL. Heartbeat loss (2 s by
// default) plus this grace keeps every stop under the 5 s the run promises.
constexpr double kGraceS = 2.0;
// How long the nodes get to act on the coupler's Shutdown on their own after an interrupted
// run's coupler has exited; the 5 s promise holds with this plus kGraceS.
constexpr double kShutdownWaitS = 1.5;

std::atomic<int> g_signals{0};
void on_signal(int /*sig*/) { g_signals.fetch_add(1); }

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  int status = 0;  // waitpid status once exited
  fs::path log;
};

std::string describe_exit(int status) {
  std::ostringstream os;
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    os << "was killed by signal " << sig << " (" << sigabbrev_np(sig) << ")";
  } else if (WIFEXITED(status)) {
    os << "exited with code " << WEXITSTATUS(status);
  } else {
    os << "ended with status " << status;
  }
  return os.str();
}

bool exited_ok(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

std::string tail_of(const fs::path& file, std::size_t lines) {
  std::ifstream in(file);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) {
    all.push_back(l);
  }
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) {
    out += "    " + all[i] + "\n";
  }
  return out;
}

// Starts one process in its own process group (so the terminal's Ctrl-C reaches only the
// launcher, which then stops the run in order), dying with the launcher (PDEATHSIG).
pid_t spawn(const std::vector<std::string>& argv, const fs::path& log,
            const std::vector<int>& keep) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) {
      _exit(127);  // the launcher died between fork and prctl
    }
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) {
      dup2(devnull, STDIN_FILENO);
      close(devnull);
    }
    // Close everything except stdio, the status pipe and the key descriptor.
    for (int f = 3; f < 1024; ++f) {
      if (std::find(keep.begin(), keep.end(), f) == keep.end()) {
        close(f);
      }
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    // OpenMP threads that spin at barriers starve each other when the cores are shared
    // (measured: 2 threads at 0.2-0.7 M particle-steps/s spinning, 6.1 M passive, on 2
    // busy cores). libgomp reads this at load time, so it is set here for the children;
    // a user's own setting wins.
    setenv("OMP_WAIT_POLICY", "passive", 0);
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
  setpgid(pid, pid);
  return pid;
}

std::string format_duration(double s) {
  std::ostringstream os;
  if (s < 0 || !std::isfinite(s)) {
    return "?";
  }
  if (s < 100) {
    os << std::fixed << std::setprecision(1) << s << " s";
  } else if (s < 6000) {
    os << static_cast<int>(s / 60) << " min " << static_cast<int>(s) % 60 << " s";
  } else {
    os << std::fixed << std::setprecision(1) << s / 3600 << " h";
  }
  return os.str();
}

// Key=value fields of a status line.
std::map<std::string, std::string> fields_of(const std::string& line) {
  std::map<std::string, std::string> f;
  std::istringstream in(line);
  std::string word;
  in >> word;
  f["kind"] = word;
  const auto msg = line.find(" message=");
  const std::string head = msg == std::string::npos ? line : line.substr(0, msg);
  std::istringstream hs(head);
  hs >> word;
  while (hs >> word) {
    const auto eq = word.find('=');
    if (eq != std::string::npos) {
      f[word.substr(0, eq)] = word.substr(eq + 1);
    }
  }
  if (msg != std::string::npos) {
    f["message"] = line.substr(msg + 9);
  }
  return f;
}

class Run {
 public:
  Run(const RunOptions& o, config::Config cfg, fs::path dir, std::string run_id,
      std::string restart_from = {})
      : o_(o),
        cfg_(std::move(cfg)),
        dir_(std::move(dir)),
        run_id_(std::move(run_id)),
        log_(dir_ / "run.log", std::ios::app),
        restart_from_(std::move(restart_from)) {}

  void say(const std::string& line) {
    clear_progress();
    std::cerr << "[wurster] " << line << "\n";
    log_ << line << "\n";
    log_.flush();
  }

  int execute() {
    const fs::path logs = dir_ / "logs";
    const fs::path resolved = dir_ / "config.resolved.yaml";  // written by prepare_run_dir
    std::string endpoint = cfg_.get_string("run.endpoint");
    std::string connect = endpoint;
    if (endpoint == "auto") {
      if (const int stale = remove_stale_sockets("/tmp"); stale > 0) {
        say("removed " + std::to_string(stale) + " socket(s) in /tmp left by killed runs");
      }
      std::random_device rd;
      endpoint = "ipc:///tmp/wurster-" + std::to_string(getpid()) + "-" +
                 std::to_string(rd() % 100000) + ".sock";
      connect = endpoint;
      ipc_path_ = endpoint.substr(6);
    } else if (endpoint.rfind("tcp://*:", 0) == 0 || endpoint.rfind("tcp://0.0.0.0:", 0) == 0) {
      connect = "tcp://127.0.0.1:" + endpoint.substr(endpoint.rfind(':') + 1);
    }
    // Over tcp every process gets a CURVE key made for this run alone, on a descriptor it
    // inherits (never written to disk): the coupler accepts only these keys, each for its
    // role. run.insecure_tcp: true goes without.
    if (transport::is_tcp(endpoint) && !cfg_.get_bool("run.insecure_tcp")) {
      std::vector<v1::Role> roles;
      for (const std::string& name : enabled_nodes(cfg_)) {
        roles.push_back(node_role(name));
      }
      keys_ = transport::generate_run_keys(roles);
    }
    int pipe_fd[2];
    if (pipe(pipe_fd) != 0) {
      throw std::runtime_error("cannot create status pipe");
    }
    fcntl(pipe_fd[0], F_SETFD, FD_CLOEXEC);
    const std::string bin = o_.bin_dir;
    std::vector<std::string> coupler_args =
        coupler_command({bin, resolved.string(), endpoint, dir_.string(), run_id_, restart_from_});
    coupler_args.insert(coupler_args.end(), {"--status-fd", std::to_string(pipe_fd[1])});
    start("coupler", coupler_args, logs, pipe_fd[1], v1::ROLE_COUPLER);
    close(pipe_fd[1]);
    status_fd_ = pipe_fd[0];
    for (const std::string& name : enabled_nodes(cfg_)) {
      const v1::Role role = node_role(name);
      // The DEM and the gas over ranks: dem-node and cfd-node under mpirun (load_checked
      // checked mpirun and the hostfile before anything started).
      const std::vector<std::string> mpirun =
          node_ranks(cfg_, name) > 1
              ? mpirun_prefix(cfg_, name == "dem-node" ? "dem.ranks" : "cfd.ranks")
              : std::vector<std::string>{};
      if (mpirun.empty()) {
        start(name, node_command(cfg_, bin, name, connect), logs, -1, role);
        continue;
      }
      std::string own_connect = connect;
      if (!cfg_.get_string("run.hostfile").empty() && connect.rfind("tcp://127.0.0.1:", 0) == 0) {
        // Ranks on other hosts reach the coupler by this host's name, not by loopback.
        char host[256] = {};
        gethostname(host, sizeof host - 1);
        own_connect = "tcp://" + std::string(host) + connect.substr(connect.rfind(':'));
      }
      std::vector<std::string> a = mpirun;
      const auto own = node_command(cfg_, bin, name, own_connect);
      a.insert(a.end(), own.begin(), own.end());
      start(name, a, logs, -1, role, true);
    }
    std::string names;
    for (const auto& c : children_) {
      names += (names.empty() ? "" : ", ") + c.name + " (pid " + std::to_string(c.pid) + ")";
    }
    say("run directory " + dir_.string() + "; started " + names);
    const int rc = monitor();
    if (!ipc_path_.empty()) {
      fs::remove(ipc_path_);
    }
    for (const auto& f : key_files_) {
      fs::remove(f);
    }
    return rc;
  }

 private:
  // Starts a process; with run keys, its key file's text goes on a descriptor it inherits
  // (--key-fd), closed here once it is started.
  // `ranks`: argv is mpirun's, whose ranks do not inherit descriptors: the key goes into a
  // file of mode 0600 in the run directory (as `wurster keys` writes them for hosts),
  // removed when the run ends.
  void start(const std::string& name, std::vector<std::string> argv, const fs::path& logs,
             int keep_fd, v1::Role role, bool ranks = false) {
    Child c;
    c.name = name;
    c.log = logs / (name + ".log");
    std::vector<int> keep{keep_fd};
    int key = -1;
    if (keys_ && ranks) {
      const fs::path file = dir_ / (name + ".key");
      fs::remove(file);
      transport::write_key_file(file.string(), transport::key_file_text(*keys_, role));
      key_files_.push_back(file);
      argv.insert(argv.end(), {"--key", file.string()});
    } else if (keys_) {
      key = transport::key_fd(transport::key_file_text(*keys_, role));
      argv.insert(argv.end(), {"--key-fd", std::to_string(key)});
      keep.push_back(key);
    }
    c.pid = spawn(argv, c.log, keep);
    if (key >= 0) {
      close(key);
    }
    c.running = true;
    children_.push_back(c);
  }

  // Reaps every exited child; returns the one to blame among those that ended since the
  // last call, if any. When several ended at once (a node crashed and the coupler stopped
  // because of it), the one killed by a signal comes first, then a node, then the coupler.
  Child* reap() {
    Child* best = nullptr;
    auto rank = [](const Child& c) {
      return WIFSIGNALED(c.status) ? 0 : (c.name != "coupler" ? 1 : 2);
    };
    for (auto& c : children_) {
      if (!c.running) {
        continue;
      }
      int st = 0;
      const pid_t r = waitpid(c.pid, &st, WNOHANG);
      if (r == c.pid) {
        c.running = false;
        c.status = st;
        if (best == nullptr || rank(c) < rank(*best)) {
          best = &c;
        }
      }
    }
    return best;
  }

  bool any_running() const {
    for (const auto& c : children_) {
      if (c.running) {
        return true;
      }
    }
    return false;
  }

  void signal_all(int sig) {
    for (const auto& c : children_) {
      if (c.running) {
        kill(c.pid, sig);
        if (sig == SIGTERM) {
          kill(c.pid, SIGCONT);  // a stopped (hung) process only sees SIGTERM once resumed
        }
      }
    }
  }

  // Waits up to `seconds` for every child to exit on its own.
  void wait_all(double seconds) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(seconds));
    while (any_running() && Clock::now() < deadline) {
      read_status(20);
      while (reap() != nullptr) {
      }
    }
  }

  // Waits up to `seconds` for every child to exit, then SIGKILLs the rest.
  void stop_all(double seconds, bool term_first) {
    if (term_first) {
      signal_all(SIGTERM);
    }
    wait_all(seconds);
    for (auto& c : children_) {
      if (c.running) {
        say(c.name + " did not stop within " + format_duration(seconds) + "; killing it");
        kill(c.pid, SIGKILL);
        int st = 0;
        waitpid(c.pid, &st, 0);
        c.running = false;
        c.status = st;
      }
    }
  }

  void read_status(int timeout_ms) {
    if (status_fd_ < 0) {
      poll(nullptr, 0, timeout_ms);
      return;
    }
    pollfd p{status_fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) {
      return;
    }
    char buf[4096];
    const ssize_t n = read(status_fd_, buf, sizeof(buf));
    if (n <= 0) {
      close(status_fd_);
      status_fd_ = -1;
      return;
    }
    pending_.append(buf, static_cast<std::size_t>(n));
    for (auto nl = pending_.find('\n'); nl != std::string::npos; nl = pending_.find('\n')) {
      handle_status(pending_.substr(0, nl));
      pending_.erase(0, nl + 1);
    }
  }

  void handle_status(const std::string& line) {
    auto f = fields_of(line);
    if (f["kind"] == "progress") {
      step_ = std::stoull(f["step"]);
      time_ = std::stod(f["time"]);
      end_ = std::stod(f["end"]);
      if (!seen_progress_) {
        // The first step of this process (0, or the checkpoint's on a restart): rates and
        // the ETA count from here.
        seen_progress_ = true;
        first_step_ = step_;
        first_time_ = time_;
        started_ = Clock::now();
      }
      show_progress(false);
    } else if (f["kind"] == "checkpoint") {
      log_ << "checkpoint after step " << f["step"] << " in " << f["dir"] << "\n";
      log_.flush();
    } else if (f["kind"] == "restarted") {
      say("restarted from the checkpoint of step " + f["step"]);
    } else if (f["kind"] == "failed") {
      failure_ = f["process"] + " failed at step " + f["step"] + ": " + f["message"];
      failed_process_ = f["process"];
    } else if (f["kind"] == "warning") {
      say("warning: " + f["message"]);
    } else if (f["kind"] == "done") {
      done_ = true;
    }
  }

  void show_progress(bool force) {
    const bool tty = o_.progress == 1 || (o_.progress == -1 && isatty(STDERR_FILENO) != 0);
    const auto now = Clock::now();
    const double wall = std::chrono::duration<double>(now - started_).count();
    const double since = std::chrono::duration<double>(now - last_progress_).count();
    if (!force && since < (tty ? 0.25 : 5.0)) {
      return;
    }
    last_progress_ = now;
    const double rate = wall > 0 ? static_cast<double>(step_ - first_step_) / wall : 0.0;
    const double eta = time_ > first_time_ ? wall * (end_ - time_) / (time_ - first_time_) : -1;
    std::ostringstream os;
    os << "t = " << std::setprecision(4) << std::fixed << time_ << " / " << end_ << " s ("
       << std::setprecision(0) << (end_ > 0 ? 100.0 * time_ / end_ : 0) << " %), step " << step_
       << ", wall " << format_duration(wall) << ", " << std::setprecision(1) << rate
       << " steps/s, ETA " << format_duration(eta);
    if (tty) {
      std::cerr << "\r\033[K[wurster] " << os.str() << std::flush;
      progress_shown_ = true;
    } else {
      std::cerr << "[wurster] " << os.str() << "\n";
    }
    log_ << os.str() << "\n";
    log_.flush();
  }

  void clear_progress() {
    if (progress_shown_) {
      std::cerr << "\r\033[K";
      progress_shown_ = false;
    }
  }

  // A coupler killed while its HDF5 files were open leaves their "open for write" mark set,
  // as does one whose close failed (a full disk); every process has stopped when this runs,
  // so clear the marks and any reader (ParaView, h5py) opens what was flushed before.
  void recover_output() {
    // (Not io::repair_run_dir: this launcher still holds the run's lock, and a file that
    // cannot be recovered must not keep the others from it.)
    std::vector<std::string> marked;
    try {
      marked = io::marked_run_files(dir_);
    } catch (const std::exception& e) {
      say(std::string("could not recover the output: ") + e.what());
    }
    for (const auto& h5 : marked) {
      try {
        io::clear_write_flags(h5);
        io::rebuild_reader_index(h5);
        say("cleared the write mark the stopped coupler left on " + h5 +
            " and wrote its reader index; every frame flushed before the failure is readable");
      } catch (const std::exception& e) {
        say("could not recover " + h5 + ": " + e.what());
      }
    }
  }

  std::string last_step_text() const {
    std::ostringstream os;
    os << "last completed coupling step " << step_ << " (t = " << time_ << " s)";
    return os.str();
  }

  int monitor() {
    started_ = Clock::now();
    bool interrupted = false;
    while (true) {
      read_status(50);
      if (g_signals.load() > 0 && !interrupted) {
        interrupted = true;
        say("interrupt received: asking the coupler to stop cleanly (press Ctrl-C again to "
            "kill all processes)");
        for (const auto& c : children_) {
          if (c.name == "coupler" && c.running) {
            kill(c.pid, SIGINT);
          }
        }
        interrupt_at_ = Clock::now();
      }
      if (interrupted &&
          (g_signals.load() > 1 || Clock::now() - interrupt_at_ > std::chrono::seconds(10))) {
        say("stopping all processes now");
        signal_all(SIGKILL);
        stop_all(1.0, false);
        return kExitInterrupted;
      }
      Child* ended = reap();
      if (ended == nullptr) {
        if (!any_running()) {
          break;
        }
        continue;
      }
      if (ended->name == "coupler" && exited_ok(ended->status)) {
        // Normal end: nodes received Shutdown and exit on their own.
        stop_all(5.0, false);
        break;
      }
      if (ended->name != "coupler" && exited_ok(ended->status)) {
        // A node that finished cleanly is only fine if the coupler ended the run (it sends
        // Shutdown just before it exits itself).
        const auto deadline = Clock::now() + std::chrono::seconds(2);
        while (!done_ && !interrupted && status_fd_ >= 0 && Clock::now() < deadline) {
          read_status(20);
        }
        if (done_ || interrupted) {
          continue;
        }
      }
      if (ended->name == "coupler" && interrupted) {
        if (WIFEXITED(ended->status) &&
            (WEXITSTATUS(ended->status) == 0 || WEXITSTATUS(ended->status) == kExitInterrupted)) {
          // The coupler sent Shutdown before it exited: let the nodes read it and close
          // their output themselves before anyone is signalled (a SIGTERM that arrives
          // first would make a node report an interruption instead of a clean stop).
          wait_all(kShutdownWaitS);
        }
        stop_all(kGraceS, true);
        say("run interrupted at " + last_step_text() + "; output files are closed and readable");
        return kExitInterrupted;
      }
      // Anything else is a failure: name the process, stop the others.
      // A node that exited on its own (not by a signal) usually did so because the coupler
      // told it the run had failed elsewhere: wait briefly for the coupler's verdict, which
      // names the process that really failed.
      const auto verdict_deadline = Clock::now() + std::chrono::seconds(1);
      while (failure_.empty() && status_fd_ >= 0 && !WIFSIGNALED(ended->status) &&
             Clock::now() < verdict_deadline) {
        read_status(20);
      }
      read_status(0);
      std::string why =
          ended->name + " (pid " + std::to_string(ended->pid) + ") " + describe_exit(ended->status);
      if (!failure_.empty() && (ended->name == "coupler" || !WIFSIGNALED(ended->status))) {
        why = failure_ + "; " + ended->name + " " + describe_exit(ended->status);
      }
      say("error: " + why + "; " + last_step_text() + "; stopping the other processes");
      const auto t0 = Clock::now();
      stop_all(kGraceS, true);
      say("all processes stopped " +
          format_duration(std::chrono::duration<double>(Clock::now() - t0).count()) +
          " after the failure was seen");
      recover_output();
      const Child* culprit = ended;
      if (!failed_process_.empty()) {
        for (const auto& c : children_) {
          if (c.name == failed_process_) {
            culprit = &c;
          }
        }
      }
      const std::string tail = tail_of(culprit->log, 8);
      if (!tail.empty()) {
        say("last lines of " + culprit->log.string() + ":\n" + tail);
      }
      return kExitFailure;
    }
    // Everyone has exited: success only if all exited 0.
    clear_progress();
    if (interrupted) {
      // The coupler and the nodes may all have ended within one poll of each other.
      say("run interrupted at " + last_step_text() + "; output files are closed and readable");
      return kExitInterrupted;
    }
    bool ok = true;
    for (const auto& c : children_) {
      if (!exited_ok(c.status)) {
        ok = false;
        say("error: " + c.name + " " + describe_exit(c.status) + " at the end of the run");
      }
    }
    if (ok && done_) {
      show_progress(true);
      clear_progress();
      say("finished: " + last_step_text() + " in " +
          format_duration(std::chrono::duration<double>(Clock::now() - started_).count()) +
          "; output in " + dir_.string());
      return kExitOk;
    }
    if (ok) {
      say("error: processes exited without the coupler reporting the end of the run");
    }
    return kExitFailure;
  }

  const RunOptions& o_;
  config::Config cfg_;
  fs::path dir_;
  std::string run_id_;
  std::ofstream log_;
  std::vector<Child> children_;
  int status_fd_ = -1;
  std::string pending_;
  std::string ipc_path_;
  std::vector<fs::path> key_files_;         // key files of ranked nodes (removed at the end)
  std::optional<transport::RunKeys> keys_;  // over tcp: the run's keys
  std::uint64_t step_ = 0;
  double time_ = 0, end_ = 0;
  bool done_ = false;
  bool progress_shown_ = false;
  std::string restart_from_;
  bool seen_progress_ = false;
  std::uint64_t first_step_ = 0;
  double first_time_ = 0;
  std::string failure_, failed_process_;
  Clock::time_point started_ = Clock::now(), last_progress_{}, interrupt_at_{};
};

// load_with_overrides; `this_host` false leaves out the checks against this host.
config::Config load_checked(const std::string& path, const std::vector<std::string>& overrides,
                            std::vector<std::string>* warnings, bool time_step, bool this_host) {
  auto cfg = runconfig::load_run_config(path, overrides);
  if (this_host) {
    runconfig::check_memory(cfg);
    for (const char* key : {"dem.ranks", "cfd.ranks"}) {
      if (cfg.get_int(key) > 1) {
        (void)mpirun_prefix(cfg, key);  // mpirun and run.hostfile, before anything starts
      }
    }
  }
  const std::string bed = cfg.get_string("dem.insertion.model") == "bed_file"
                              ? cfg.get_string("dem.insertion.bed_file.path")
                              : std::string();
  if (time_step && !bed.empty() && !fs::exists(bed)) {
    // A bed another run makes (a settle preset's): its particles are not known yet. The run
    // (dem-node) refuses a missing file, and checks the step once it exists.
    time_step = false;
    if (warnings != nullptr) {
      warnings->push_back("the DEM time step is not checked: dem.insertion.bed_file.path " + bed +
                          " does not exist yet (the run needs it)");
    }
  }
  // What the DEM engine of dem.backend refuses (the LIGGGHTS backend's missing models).
  dem::check_backend(cfg);
  if (time_step) {
    // The DEM step against the Rayleigh time and the contact duration, as dem-node checks it
    // at step 0 (the same function: it builds the solver's walls and particles as the run
    // does, a fraction of a second for 48k pellets).
    const auto step = dem::check_time_step(cfg);
    if (warnings != nullptr && !step.warning.empty()) {
      warnings->push_back(step.warning);
    }
  }
  return cfg;
}

}  // namespace

config::Config load_with_overrides(const std::string& path,
                                   const std::vector<std::string>& overrides,
                                   std::vector<std::string>* warnings, bool time_step) {
  return load_checked(path, overrides, warnings, time_step, true);
}

config::Config load_for_cluster(const std::string& path, const std::vector<std::string>& overrides,
                                std::vector<std::string>* warnings) {
  return load_checked(path, overrides, warnings, true, false);
}

int run(const RunOptions& options) {
  std::vector<std::string> warnings;
  config::Config cfg = load_with_overrides(options.config_path, options.overrides, &warnings);
  for (const auto& w : warnings) {
    std::cerr << "[wurster] warning: " << w << "\n";
  }
  const fs::path dir = options.output_dir.empty() ? fs::path("runs") / cfg.get_string("run.name")
                                                  : fs::path(options.output_dir);
  const std::string run_id = cfg.get_string("run.name") + "-" + std::to_string(getpid());
  PreparedRun prepared;
  if (const int rc =
          prepare_run_dir(cfg, dir, options.restart, options.overwrite, run_id, prepared);
      rc != kExitOk) {
    return rc;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  Run r(options, std::move(cfg), dir, run_id, prepared.restart_from);
  return r.execute();
}

Command add_run_command(CLI::App& wurster) {
  auto* sub = wurster.add_subcommand(
      "run",
      "Start the coupler and the nodes the config enables, show progress, write the run "
      "directory (default runs/<run.name>)");
  auto o = std::make_shared<RunOptions>();
  sub->add_option("CONFIG", o->config_path, "The run config file")->required();
  sub->add_option("--output", o->output_dir, "Run directory (default runs/<run.name>)")
      ->type_name("DIR");
  auto* overwrite = sub->add_flag("--overwrite", o->overwrite,
                                  "Replace an existing run directory (only one wurster run made)");
  sub->add_flag("--restart", o->restart,
                "Continue the stopped run in the run directory from its latest complete "
                "checkpoint (run.checkpoint_interval); from the start when it has none")
      ->excludes(overwrite);
  cli::add_set(*sub, o->overrides);
  auto* progress = sub->add_flag_callback(
      "--progress", [o] { o->progress = 1; },
      "Show a progress line (default: when stderr is a terminal)");
  sub->add_flag_callback(
         "--no-progress", [o] { o->progress = 0; }, "Print progress as log lines, every 5 s")
      ->excludes(progress);
  return {sub, [o] {
            o->bin_dir = self_dir();
            return run(*o);
          }};
}

Command add_check_command(CLI::App& wurster) {
  struct Options {
    std::string config;
    std::vector<std::string> sets;
  };
  auto* sub = wurster.add_subcommand(
      "check",
      "Make every check a run makes before it starts (schema and ranges, cross-key checks, "
      "memory estimate, DEM time step against the Rayleigh time and the contact duration) "
      "and print the config resolved (every key)");
  auto o = std::make_shared<Options>();
  sub->add_option("CONFIG", o->config, "The run config file")->required();
  cli::add_set(*sub, o->sets);
  return {sub, [o] {
            std::vector<std::string> warnings;
            const auto cfg = load_with_overrides(o->config, o->sets, &warnings);
            std::cout << cfg.to_yaml();
            std::cerr << "wurster: " << runconfig::estimate_memory(cfg).text() << "\n";
            for (const auto& w : warnings) {
              std::cerr << "wurster: warning: " << w << "\n";
            }
            std::cerr << "wurster: " << o->config << " is valid\n";
            return kExitOk;
          }};
}

Command add_repair_command(CLI::App& wurster) {
  auto* sub = wurster.add_subcommand(
      "repair",
      "Clear the write marks a killed run (launcher included) left on the .h5 files of "
      "RUN_DIR, so any HDF5 reader opens them (wurster run --restart does it too)");
  auto dir = std::make_shared<std::string>();
  sub->add_option("RUN_DIR", *dir, "The run directory")->required();
  return {sub, [dir] { return repair_command(*dir); }};
}

Command add_config_reference_command(CLI::App& wurster) {
  auto* sub = wurster.add_subcommand(
      "config-reference", "Print every config key with type, unit, default, range and doc");
  auto format = std::make_shared<std::string>("text");
  sub->add_option("--format", *format, "Output format")
      ->check(CLI::IsMember({"text", "markdown"}))
      ->capture_default_str();
  return {sub, [format] {
            runconfig::run_schema().print_reference(std::cout, *format);
            return kExitOk;
          }};
}

Command add_keys_command(CLI::App& wurster) {
  auto* sub = wurster.add_subcommand(
      "keys",
      "Write the keys of a run started by hand over tcp: DIR/coupler.key (coupler --key) and "
      "DIR/<node>.key for dem-node, cfd-node and drying-node (--key), each mode 0600; copy "
      "each node's to its host");
  auto dir = std::make_shared<std::string>();
  sub->add_option("DIR", *dir, "The folder to write the key files into")->required();
  return {sub, [dir] {
            const fs::path d(*dir);
            const int rc = write_key_files(d, {v1::ROLE_DEM, v1::ROLE_CFD, v1::ROLE_DRYING});
            if (rc == kExitOk) {
              std::cout << "wrote " << (d / key_file_name(v1::ROLE_COUPLER)).string()
                        << " and the key files of dem-node, cfd-node and drying-node in "
                        << d.string() << " (mode 0600).\nStart the coupler with --key "
                        << (d / key_file_name(v1::ROLE_COUPLER)).string()
                        << ", copy each node's file to its host and start the node with --key "
                           "FILE.\n";
            }
            return rc;
          }};
}

int main_entry(int argc, char** argv) {
  // A write to a pipe or socket whose reader is gone (a peer process died; output piped into a
  // program that quit) must fail with EPIPE, which is reported, and not kill the process
  // with SIGPIPE before it can say anything.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{
      "wurster: one command for a whole Wurster-coater DEM-CFD run. "
      "`wurster COMMAND --help` lists the options of a command.",
      "wurster"};
  cli::init(app);
  // At most one (not "exactly one": CLI11 would then report a missing command before an
  // unknown option); none is answered below.
  app.require_subcommand(0, 1);
  // One line per subcommand (commands.hpp: how to add one).
  const std::vector<Command> commands{
      add_run_command(app),
      add_check_command(app),
      add_sweep_command(app),
      add_repair_command(app),
      add_config_reference_command(app),
      add_keys_command(app),
      add_study_command(app),
      add_slurm_command(app),
      add_prepare_command(app),
      add_geometry_command(app),
  };
  if (const auto rc = cli::parse(app, argc, argv)) {
    return *rc;
  }
  try {
    for (const auto& c : commands) {
      if (c.app->parsed()) {
        return c.run();
      }
    }
    std::cerr << "wurster: a command is required (run, check, sweep, ...)\nsee 'wurster --help' "
                 "for the commands\n";
    return kExitUsage;
  } catch (const config::ConfigError& e) {
    std::cerr << "wurster: config error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const transport::KeyError& e) {
    std::cerr << "wurster: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::invalid_argument& e) {
    std::cerr << "wurster: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "wurster: error: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace wurster::launcher
