#include "run_setup.hpp"

#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "wurster/io/recovery.hpp"
#include "wurster/node/checkpoint.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace fs = std::filesystem;

namespace wurster::launcher {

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

// Keys that may differ between a run and its restart: they change nothing that is
// computed (the end time only extends or shortens the run).
bool may_differ_on_restart(const std::string& key) {
  static const std::set<std::string> keys{
      "run.end_time", "run.checkpoint_interval", "run.checkpoint_keep", "run.endpoint",
      "run.heartbeat_interval", "run.heartbeat_timeout", "run.connect_timeout", "run.shared_memory",
      "dem.threads", "run.insecure_tcp", "run.max_message_size", "run.strict_balances",
      "run.hostfile", "run.balance_tolerance", "dem.ranks",
      // The gas on another rank count (whole-grid checkpoints: docs/parallel-cfd.md): the
      // same equations, solved to the pressure tolerance; its threads change no bit.
      "cfd.ranks", "cfd.fv.threads"};
  // How the DEM keeps its contact list: whatever the skins, every pair within contact reach
  // is listed (the list is rebuilt before any pellet outruns its skin), so the same contacts
  // are computed, summed in another order; the restart rebuilds the saved list with the
  // saved skins and the new settings apply from the next build. A study can thus go on with
  // a faster list setting (docs/studies.md, "Resuming").
  return keys.count(key) != 0 || key.rfind("dem.neighbor.", 0) == 0;
}

std::vector<std::string> differing_keys(const config::Config& a, const config::Config& b,
                                        const std::function<bool(const std::string&)>& ignore) {
  std::vector<std::string> out;
  for (const auto& spec : runconfig::run_schema().keys()) {
    if (!ignore(spec.path) && a.value(spec.path) != b.value(spec.path)) {
      out.push_back(spec.path);
    }
  }
  return out;
}

namespace {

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
  for (const auto& key : differing_keys(before, cfg, may_differ_on_restart)) {
    diffs += "\n  " + key;
  }
  if (!diffs.empty()) {
    std::cerr << "wurster: --restart: the config differs from the one of the run in "
              << dir.string() << " (" << resolved.string() << ") in:" << diffs
              << "\nrestart with the same config (only run.end_time, the checkpoint, "
                 "heartbeat and endpoint keys, dem.threads, dem.ranks, dem.neighbor.*, cfd.ranks, "
                 "cfd.fv.threads and the balance checks may change)\n";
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

}  // namespace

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

int prepare_run_dir(const config::Config& cfg, const fs::path& dir, bool restart, bool overwrite,
                    const std::string& run_id, PreparedRun& out) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir, ec)) && !fs::is_directory(dir, ec)) {
    std::cerr << "wurster: " << dir.string()
              << " is a file, not a run directory; nothing was changed (choose another with "
                 "--output DIR)\n";
    return kExitUsage;
  }
  if (restart) {
    if (overwrite) {
      std::cerr << "wurster: --restart and --overwrite exclude each other\n";
      return kExitUsage;
    }
    const int rc = prepare_restart(cfg, dir, out.restart_from);
    if (rc != kExitOk) {
      return rc;
    }
  } else if (fs::exists(dir) && !fs::is_empty(dir)) {
    if (!overwrite) {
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
  // Held until `out` goes, however the process ends: the kernel drops the lock with it.
  out.lock = io::mark_run_dir(dir, run_id);
  fs::create_directories(dir / "logs");
  write_atomically(dir / "config.resolved.yaml", cfg.to_yaml());
  return kExitOk;
}

std::string key_file_name(v1::Role role) {
  static const std::map<v1::Role, std::string> names{{v1::ROLE_COUPLER, "coupler"},
                                                     {v1::ROLE_DEM, "dem-node"},
                                                     {v1::ROLE_CFD, "cfd-node"},
                                                     {v1::ROLE_DRYING, "drying-node"}};
  return names.at(role) + ".key";
}

int write_key_files(const fs::path& dir, const std::vector<v1::Role>& nodes) {
  std::vector<v1::Role> all{v1::ROLE_COUPLER};
  all.insert(all.end(), nodes.begin(), nodes.end());
  for (const auto r : all) {
    if (fs::exists(fs::symlink_status(dir / key_file_name(r)))) {
      std::cerr << "wurster: " << (dir / key_file_name(r)).string()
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
    transport::write_key_file((dir / key_file_name(r)).string(), transport::key_file_text(keys, r));
  }
  return kExitOk;
}

}  // namespace wurster::launcher
