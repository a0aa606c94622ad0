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

constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2, kExitInterrupted = 130;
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

void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  fs::rename(tmp, path);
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

// The executable `name` on PATH ("" when there is none).
std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    const fs::path p = fs::path(d.empty() ? "." : d) / name;
    if (access(p.c_str(), X_OK) == 0) {
      return p.string();
    }
  }
  return "";
}

// dem.ranks > 1: the mpirun command line that starts the DEM's ranks (prefix of dem-node's
// own). Refused with the key named when mpirun or the hostfile is missing.
std::vector<std::string> mpirun_prefix(const config::Config& cfg) {
  const std::int64_t ranks = cfg.get_int("dem.ranks");
  const std::string hostfile = cfg.get_string("run.hostfile");
  if (!hostfile.empty() && !fs::is_regular_file(hostfile)) {
    throw config::ConfigError("run.hostfile: '" + hostfile +
                              "' is not a file (an Open MPI hostfile: one `HOST slots=N` a line)");
  }
  if (!hostfile.empty() && !transport::is_tcp(cfg.get_string("run.endpoint"))) {
    throw config::ConfigError("run.hostfile: the DEM ranks on the hosts of " + hostfile +
                              " need a tcp:// run.endpoint to reach the coupler (got '" +
                              cfg.get_string("run.endpoint") + "')");
  }
  const std::string mpirun = find_on_path("mpirun");
  if (mpirun.empty()) {
    throw config::ConfigError("dem.ranks: value " + std::to_string(ranks) +
                              " starts dem-node with mpirun, which is not on PATH (install Open "
                              "MPI, Debian package openmpi-bin, or set dem.ranks: 1)");
  }
  // Each rank runs dem.threads threads: Open MPI's default binding (one core a rank) would
  // put them all on one core.
  std::vector<std::string> a{mpirun, "-np", std::to_string(ranks), "--bind-to", "none"};
  if (geteuid() == 0) {
    a.emplace_back("--allow-run-as-root");  // Open MPI refuses root without it (containers)
  }
  // An MCA parameter of ours unless the environment sets it (OMPI_MCA_NAME wins).
  auto mca = [&a](const std::string& name, const std::string& value) {
    if (std::getenv(("OMPI_MCA_" + name).c_str()) == nullptr) {
      a.insert(a.end(), {"--mca", name, value});
    }
  };
  if (!hostfile.empty()) {
    a.insert(a.end(), {"--hostfile", fs::absolute(hostfile).string()});
  } else {
    if (ranks > static_cast<std::int64_t>(std::max(1U, std::thread::hardware_concurrency()))) {
      // More ranks than cores on this host: Open MPI refuses to start them without it.
      a.emplace_back("--oversubscribe");
    }
    // On one host the ranks share the cores with the coupler and the gas solver: a rank
    // waiting for another sleeps between tests (dem-node's MpiCommunicator; Open MPI's
    // yield when idle would call sched_yield in each test, which a loaded scheduler answers
    // with milliseconds), and messages between the ranks go through shared memory without
    // cross-process copies (CMA), which containers forbid.
    mca("mpi_yield_when_idle", "0");
    mca("btl_vader_single_copy_mechanism", "none");
  }
  return a;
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
    fs::create_directories(logs);
    const fs::path resolved = dir_ / "config.resolved.yaml";
    write_atomically(resolved, cfg_.to_yaml());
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
    const bool drying = cfg_.get_bool("drying.enabled");
    if (transport::is_tcp(endpoint) && !cfg_.get_bool("run.insecure_tcp")) {
      std::vector<v1::Role> roles{v1::ROLE_DEM, v1::ROLE_CFD};
      if (drying) {
        roles.push_back(v1::ROLE_DRYING);
      }
      keys_ = transport::generate_run_keys(roles);
    }
    // The DEM over ranks: dem-node under mpirun (checked before anything starts).
    const std::vector<std::string> mpirun =
        cfg_.get_int("dem.ranks") > 1 ? mpirun_prefix(cfg_) : std::vector<std::string>{};
    int pipe_fd[2];
    if (pipe(pipe_fd) != 0) {
      throw std::runtime_error("cannot create status pipe");
    }
    fcntl(pipe_fd[0], F_SETFD, FD_CLOEXEC);
    const std::string bin = o_.bin_dir;
    const std::string& run_id = run_id_;
    std::vector<std::string> coupler_args{bin + "/coupler",
                                          "--config",
                                          resolved.string(),
                                          "--bind",
                                          endpoint,
                                          "--run-dir",
                                          dir_.string(),
                                          "--run-id",
                                          run_id,
                                          "--status-fd",
                                          std::to_string(pipe_fd[1])};
    if (!restart_from_.empty()) {
      coupler_args.insert(coupler_args.end(), {"--restart-from", restart_from_});
    }
    start("coupler", coupler_args, logs, pipe_fd[1], v1::ROLE_COUPLER);
    close(pipe_fd[1]);
    status_fd_ = pipe_fd[0];
    const std::vector<std::string> hb = {
        "--heartbeat-interval", std::to_string(cfg_.get_double("run.heartbeat_interval")),
        "--heartbeat-timeout",  std::to_string(cfg_.get_double("run.heartbeat_timeout")),
        "--connect-timeout",    std::to_string(cfg_.get_double("run.connect_timeout"))};
    auto node_args = [&](const std::string& name) {
      std::vector<std::string> a{bin + "/" + name, "--connect", connect};
      a.insert(a.end(), hb.begin(), hb.end());
      if (!cfg_.get_bool("run.shared_memory")) {
        a.emplace_back("--no-shared-memory");
      }
      return a;
    };
    if (mpirun.empty()) {
      start("dem-node", node_args("dem-node"), logs, -1, v1::ROLE_DEM);
    } else {
      std::vector<std::string> a = mpirun;
      auto own = node_args("dem-node");
      if (!cfg_.get_string("run.hostfile").empty()) {
        // Ranks on other hosts reach the coupler by this host's name, not by loopback.
        if (connect.rfind("tcp://127.0.0.1:", 0) == 0) {
          char host[256] = {};
          gethostname(host, sizeof host - 1);
          own[2] = "tcp://" + std::string(host) + connect.substr(connect.rfind(':'));
        }
      }
      a.insert(a.end(), own.begin(), own.end());
      start("dem-node", a, logs, -1, v1::ROLE_DEM, true);
    }
    start("cfd-node", node_args("cfd-node"), logs, -1, v1::ROLE_CFD);
    if (drying) {
      start("drying-node", node_args("drying-node"), logs, -1, v1::ROLE_DRYING);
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

}  // namespace

config::Config load_with_overrides(const std::string& path,
                                   const std::vector<std::string>& overrides,
                                   std::vector<std::string>* warnings, bool time_step) {
  auto cfg = runconfig::load_run_config(path, overrides);
  runconfig::check_memory(cfg);
  if (cfg.get_int("dem.ranks") > 1) {
    (void)mpirun_prefix(cfg);  // mpirun and run.hostfile, before anything starts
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

namespace {

// Keys that may differ between a run and its restart: they change nothing that is
// computed (the end time only extends or shortens the run).
bool may_differ_on_restart(const std::string& key) {
  static const std::set<std::string> keys{
      "run.end_time",        "run.checkpoint_interval", "run.checkpoint_keep",
      "run.endpoint",        "run.heartbeat_interval",  "run.heartbeat_timeout",
      "run.connect_timeout", "run.shared_memory",       "dem.threads",
      "run.insecure_tcp",    "run.max_message_size",    "run.strict_balances",
      "run.hostfile",        "run.balance_tolerance"};  // the last two: checks, not physics
  return keys.count(key) != 0;
}

// Clears the write marks a killed run left on the .h5 files of `dir` (io::repair_run_dir),
// saying which; `what` prefixes the messages ("--restart: ").
int repair(const fs::path& dir, const std::string& what) {
  try {
    for (const auto& f : io::repair_run_dir(dir)) {
      std::cerr << "[wurster] " << what << "cleared the write mark a killed run left on " << f
                << "; every frame flushed before the crash is readable\n";
      std::ofstream(dir / "run.log", std::ios::app)
          << "cleared the write mark a killed run left on " << f << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "wurster: " << what << e.what() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

// `wurster repair RUN_DIR`: a run directory whose launcher was killed becomes readable by
// any HDF5 reader.
int repair_command(const fs::path& dir) {
  if (!io::is_run_dir(dir)) {
    std::cerr << "wurster repair: " << dir.string() << " is not a Wurster run directory (it has no "
              << io::kRunMarker << "); for an .h5 of another run use h5clear -s FILE\n";
    return kExitUsage;
  }
  const int rc = repair(dir, "");
  if (rc == kExitOk) {
    std::cerr << "wurster repair: " << dir.string() << ": every .h5 opens in any reader\n";
  }
  return rc;
}

// --restart: the run directory must hold a run of the same config; finds its latest
// complete checkpoint (restart_from stays empty without one: the run starts over, its
// outputs removed, logs kept).
int prepare_restart(const config::Config& cfg, const fs::path& dir, std::string& restart_from) {
  const fs::path resolved = dir / "config.resolved.yaml";
  if (!fs::exists(resolved)) {
    std::cerr << "wurster: --restart: " << dir.string()
              << " holds no run (no config.resolved.yaml); start it without --restart\n";
    return kExitUsage;
  }
  const auto before = config::Config::load_file(resolved.string(), runconfig::run_schema());
  std::string diffs;
  for (const auto& spec : runconfig::run_schema().keys()) {
    if (before.value(spec.path) != cfg.value(spec.path) && !may_differ_on_restart(spec.path)) {
      diffs += "\n  " + spec.path;
    }
  }
  if (!diffs.empty()) {
    std::cerr << "wurster: --restart: the config differs from the one of the run in "
              << dir.string() << " (" << resolved.string() << ") in:" << diffs
              << "\nrestart with the same config (only run.end_time, the checkpoint, "
                 "heartbeat and endpoint keys, dem.threads and the balance checks may "
                 "change)\n";
    return kExitUsage;
  }
  if (io::run_in_use(dir)) {
    std::cerr << "wurster: --restart: the run in " << dir.string()
              << " is still going (a process of it holds " << io::kRunMarker << ")\n";
    return kExitUsage;
  }
  if (const int rc = repair(dir, "--restart: "); rc != kExitOk) {
    return rc;
  }
  std::vector<std::string> skipped;
  const auto found = node::latest_checkpoint(dir, &skipped);
  std::ofstream log(dir / "run.log", std::ios::app);
  for (const auto& s : skipped) {
    std::cerr << "[wurster] skipping incomplete checkpoint " << s << "\n";
    log << "skipping incomplete checkpoint " << s << "\n";
  }
  if (found) {
    restart_from = fs::absolute(found->dir).string();
    std::cerr << "[wurster] restarting from the checkpoint of step " << found->step
              << " (t = " << found->time << " s) in " << restart_from << "\n";
    log << "restart from the checkpoint of step " << found->step << " in " << restart_from << "\n";
    return kExitOk;
  }
  std::cerr << "[wurster] no complete checkpoint in " << dir.string()
            << ": starting the run from the beginning\n";
  log << "restart: no complete checkpoint; the run starts from the beginning\n";
  for (const char* name :
       {"particles.h5", "particles.xmf", "particles.xdmf.h5", "gas.h5", "gas.xmf", "gas.xdmf.h5",
        "exchange.csv", "balances.csv", "timings.csv"}) {
    std::error_code ec;
    fs::remove(dir / name, ec);
  }
  std::error_code ec;
  fs::remove_all(dir / "checkpoints", ec);
  return kExitOk;
}

std::string self_dir() {
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "." : exe.parent_path().string();
}

// `wurster keys DIR`: a key file per process of a run started by hand.
int write_run_keys(const fs::path& dir) {
  const std::vector<v1::Role> nodes{v1::ROLE_DEM, v1::ROLE_CFD, v1::ROLE_DRYING};
  std::vector<v1::Role> all{v1::ROLE_COUPLER};
  all.insert(all.end(), nodes.begin(), nodes.end());
  auto path_of = [&](v1::Role r) {
    static const std::map<v1::Role, std::string> names{{v1::ROLE_COUPLER, "coupler"},
                                                       {v1::ROLE_DEM, "dem-node"},
                                                       {v1::ROLE_CFD, "cfd-node"},
                                                       {v1::ROLE_DRYING, "drying-node"}};
    return dir / (names.at(r) + ".key");
  };
  for (const auto r : all) {
    if (fs::exists(fs::symlink_status(path_of(r)))) {
      std::cerr << "wurster: " << path_of(r).string()
                << " exists: key files are never replaced (remove them, or choose another "
                   "folder)\n";
      return kExitUsage;
    }
  }
  if (!fs::exists(dir)) {
    fs::create_directories(dir);
    fs::permissions(dir, fs::perms::owner_all);
  }
  const auto keys = transport::generate_run_keys(nodes);
  for (const auto r : all) {
    transport::write_key_file(path_of(r).string(), transport::key_file_text(keys, r));
  }
  std::cout << "wrote " << path_of(v1::ROLE_COUPLER).string() << " and the key files of "
            << "dem-node, cfd-node and drying-node in " << dir.string() << " (mode 0600).\n"
            << "Start the coupler with --key " << path_of(v1::ROLE_COUPLER).string()
            << ", copy each node's file to its host and start the node with --key FILE.\n";
  return kExitOk;
}

}  // namespace

int run(const RunOptions& options) {
  std::vector<std::string> warnings;
  config::Config cfg = load_with_overrides(options.config_path, options.overrides, &warnings);
  for (const auto& w : warnings) {
    std::cerr << "[wurster] warning: " << w << "\n";
  }
  const fs::path dir = options.output_dir.empty() ? fs::path("runs") / cfg.get_string("run.name")
                                                  : fs::path(options.output_dir);
  std::string restart_from;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir, ec)) && !fs::is_directory(dir, ec)) {
    std::cerr << "wurster: " << dir.string()
              << " is a file, not a run directory; nothing was changed (choose another with "
                 "--output DIR)\n";
    return kExitUsage;
  }
  if (options.restart) {
    if (options.overwrite) {
      std::cerr << "wurster: --restart and --overwrite exclude each other\n";
      return kExitUsage;
    }
    const int rc = prepare_restart(cfg, dir, restart_from);
    if (rc != kExitOk) {
      return rc;
    }
  } else if (fs::exists(dir) && !fs::is_empty(dir)) {
    if (!options.overwrite) {
      std::cerr << "wurster: run directory " << dir.string()
                << " exists and is not empty; choose another with --output DIR or replace it "
                   "with --overwrite\n";
      return kExitUsage;
    }
    // Only what wurster run made may go: a folder with the marker it writes.
    if (!io::is_run_dir(dir)) {
      std::cerr << "wurster: --overwrite: " << dir.string()
                << " is not a Wurster run directory (it has no " << io::kRunMarker
                << ", which wurster run writes into every run directory it creates); nothing "
                   "was removed (remove it yourself, or choose another with --output DIR)\n";
      return kExitUsage;
    }
    if (io::run_in_use(dir)) {
      std::cerr << "wurster: --overwrite: the run in " << dir.string()
                << " is still going (a process of it holds " << io::kRunMarker
                << "); nothing was removed\n";
      return kExitUsage;
    }
    fs::remove_all(dir);
  }
  fs::create_directories(dir);
  const std::string run_id = cfg.get_string("run.name") + "-" + std::to_string(getpid());
  // Held until the launcher exits, however it exits: the kernel drops the lock with it.
  const io::RunLock run_lock = io::mark_run_dir(dir, run_id);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  Run r(options, std::move(cfg), dir, run_id, restart_from);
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
  return {sub, [dir] { return write_run_keys(*dir); }};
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
