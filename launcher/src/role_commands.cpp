#include "role_commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "wurster/transport/keys.hpp"

namespace fs = std::filesystem;

namespace wurster::launcher {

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

std::string self_dir() {
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "." : exe.parent_path().string();
}

std::vector<std::string> mpirun_prefix(const config::Config& cfg, const std::string& ranks_key) {
  const std::int64_t ranks = cfg.get_int(ranks_key);
  const std::string hostfile = cfg.get_string("run.hostfile");
  if (!hostfile.empty() && !fs::is_regular_file(hostfile)) {
    throw config::ConfigError("run.hostfile: '" + hostfile +
                              "' is not a file (an Open MPI hostfile: one `HOST slots=N` a line)");
  }
  if (!hostfile.empty() && !transport::is_tcp(cfg.get_string("run.endpoint"))) {
    throw config::ConfigError("run.hostfile: the " + ranks_key + " ranks on the hosts of " +
                              hostfile + " need a tcp:// run.endpoint to reach the coupler (got '" +
                              cfg.get_string("run.endpoint") + "')");
  }
  const std::string mpirun = find_on_path("mpirun");
  if (mpirun.empty()) {
    const std::string node = ranks_key == "cfd.ranks" ? "cfd-node" : "dem-node";
    throw config::ConfigError(ranks_key + ": value " + std::to_string(ranks) + " starts " + node +
                              " with mpirun, which is not on PATH (install Open MPI, Debian "
                              "package openmpi-bin, or set " +
                              ranks_key + ": 1)");
  }
  // Each rank runs dem.threads (cfd.fv.threads) threads: Open MPI's default binding (one
  // core a rank) would put them all on one core.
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
    // waiting for another gives its core away instead of spinning on it (on 2 busy cores a
    // spinning rank held up the one it waited for), and messages between the ranks go
    // through shared memory without cross-process copies (CMA), which containers forbid.
    // dem-node's ranks wait by sleeping between tests (its MpiCommunicator,
    // docs/parallel-dem.md "Waiting ranks"): Open MPI's yield would call sched_yield in
    // each test, which a loaded scheduler answers with milliseconds. cfd-node's ranks wait
    // inside hypre's MPI calls, which yield.
    mca("mpi_yield_when_idle", ranks_key == "cfd.ranks" ? "1" : "0");
    mca("btl_vader_single_copy_mechanism", "none");
  }
  return a;
}

std::vector<std::string> coupler_command(const CouplerArgs& a) {
  std::vector<std::string> argv{a.bin_dir + "/coupler",
                                "--config",
                                a.config,
                                "--bind",
                                a.bind,
                                "--run-dir",
                                a.run_dir,
                                "--run-id",
                                a.run_id};
  if (!a.restart_from.empty()) {
    argv.insert(argv.end(), {"--restart-from", a.restart_from});
  }
  return argv;
}

std::vector<std::string> node_command(const config::Config& cfg, const std::string& bin_dir,
                                      const std::string& name, const std::string& connect) {
  std::vector<std::string> a{bin_dir + "/" + name,
                             "--connect",
                             connect,
                             "--heartbeat-interval",
                             std::to_string(cfg.get_double("run.heartbeat_interval")),
                             "--heartbeat-timeout",
                             std::to_string(cfg.get_double("run.heartbeat_timeout")),
                             "--connect-timeout",
                             std::to_string(cfg.get_double("run.connect_timeout"))};
  if (!cfg.get_bool("run.shared_memory")) {
    a.emplace_back("--no-shared-memory");
  }
  return a;
}

v1::Role node_role(const std::string& name) {
  if (name == "dem-node") {
    return v1::ROLE_DEM;
  }
  if (name == "cfd-node") {
    return v1::ROLE_CFD;
  }
  if (name == "drying-node") {
    return v1::ROLE_DRYING;
  }
  throw std::invalid_argument("no node is called '" + name +
                              "' (dem-node, cfd-node or drying-node)");
}

std::int64_t node_ranks(const config::Config& cfg, const std::string& name) {
  if (name == "dem-node") {
    return cfg.get_int("dem.ranks");
  }
  if (name == "cfd-node") {
    return cfg.get_int("cfd.ranks");  // the gas over ranks (docs/parallel-cfd.md)
  }
  return 1;
}

std::vector<std::string> enabled_nodes(const config::Config& cfg) {
  std::vector<std::string> nodes{"dem-node", "cfd-node"};
  if (cfg.get_bool("drying.enabled")) {
    nodes.emplace_back("drying-node");
  }
  return nodes;
}

}  // namespace wurster::launcher
