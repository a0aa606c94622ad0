// `wurster slurm CONFIG`: a Slurm batch script for a run (docs/running.md, "On a Slurm
// cluster"), and `wurster prepare`, the step of that script that prepares the run directory
// as `wurster run` does.
//
// The script asks for one allocation and starts each process of the run as its own srun
// step (the coupler, dem-node on dem.ranks tasks, cfd-node, drying-node): each step is its
// own MPI world, so a ranked node's ranks see only each other. The command lines are those
// `wurster run` starts (role_commands.hpp); the transport is tcp between the hosts with keys
// made afresh for every job (`wurster prepare` writes them into RUN_DIR/keys, mode 0600, and
// the script removes them when it ends), so nobody without the job's keys can join the run
// or pose as its coupler.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <regex>
#include <sstream>

#include "commands.hpp"
#include "role_commands.hpp"
#include "run_setup.hpp"
#include "wurster/cfd/backend_table.hpp"
#include "wurster/cli/cli.hpp"
#include "wurster/launcher/launcher.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace fs = std::filesystem;

namespace wurster::launcher {
namespace {

struct SlurmOptions {
  std::string config, output_dir, script, partition, time, account, job_name, mpi = "pmix";
  std::vector<std::string> sets, sbatch;
  bool restart = false, overwrite = false;
  int nodes = 1, ntasks_per_node = 0, cpus_per_task = 1, port = 0;
};

// A word from the user (a path, a --set value) as the shell reads it back unchanged and
// expands nothing in: as it is when plain, else in single quotes.
std::string shell_literal(const std::string& w) {
  static const std::regex plain("[A-Za-z0-9_./:=+,@%-]+");
  if (!w.empty() && std::regex_match(w, plain)) {
    return w;
  }
  std::string q = "'";
  for (const char c : w) {
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  }
  return q + "'";
}

// A word of the script's own (the command lines built below, never the user's text): one
// that names the script's variables (${NAME}) in double quotes, so they expand.
std::string shell_word(const std::string& w) {
  return w.find("${") != std::string::npos ? "\"" + w + "\"" : shell_literal(w);
}

// Text for a comment line: control characters (a newline would end the comment) as '?'.
std::string comment_text(std::string s) {
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      c = '?';
    }
  }
  return s;
}

std::string shell_line(const std::vector<std::string>& words) {
  std::string line;
  for (const auto& w : words) {
    line += (line.empty() ? "" : " ") + shell_word(w);
  }
  return line;
}

// Refuses a value that would break an #SBATCH line or that Slurm would not take.
void check_value(const std::string& option, const std::string& value, const std::regex& allowed,
                 const std::string& what) {
  if (!std::regex_match(value, allowed)) {
    throw std::invalid_argument(option + ": '" + value + "' is not " + what);
  }
}

void check_options(const SlurmOptions& o) {
  static const std::regex name("[A-Za-z0-9_.+,:-]+");
  // Slurm's time formats: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS.
  static const std::regex time("[0-9]+(:[0-9]{1,2}){0,2}|[0-9]+-[0-9]{1,2}(:[0-9]{1,2}){0,2}");
  if (!o.partition.empty()) {
    check_value("--partition", o.partition, name, "a partition name (letters, digits, _.+,:-)");
  }
  if (!o.account.empty()) {
    check_value("--account", o.account, name, "an account name (letters, digits, _.+,:-)");
  }
  if (!o.job_name.empty()) {
    check_value("--job-name", o.job_name, name, "a job name (letters, digits, _.+,:-)");
  }
  if (!o.time.empty()) {
    check_value("--time", o.time, time,
                "a Slurm time limit (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS)");
  }
  check_value("--mpi", o.mpi, std::regex("[A-Za-z0-9_]+"),
              "an srun --mpi plugin name (pmix, pmi2, none) or default (the cluster's)");
  for (const auto& s : o.sbatch) {
    check_value("--sbatch", s, std::regex("--?[A-Za-z][^\\n\\r]*"),
                "an sbatch option on one line (such as --mem=64G)");
  }
  auto within = [](const std::string& option, int value, int low, int high,
                   const std::string& what) {
    if (value < low || value > high) {
      throw std::invalid_argument(option + ": value " + std::to_string(value) + " is not " + what);
    }
  };
  const int most = std::numeric_limits<int>::max();
  within("--nodes", o.nodes, 1, most, "a node count (at least 1)");
  within("--cpus-per-task", o.cpus_per_task, 1, most, "a CPU count (at least 1)");
  within("--ntasks-per-node", o.ntasks_per_node, 0, most,
         "a task count (at least 1; 0: Slurm decides)");
  within("--port", o.port, 0, 65535, "a tcp port (1-65535; 0: run.endpoint's or the job's)");
}

// The processes of the run: {name, tasks}, the coupler first.
std::vector<std::pair<std::string, std::int64_t>> processes(const config::Config& cfg) {
  std::vector<std::pair<std::string, std::int64_t>> p{{"coupler", 1}};
  for (const auto& n : enabled_nodes(cfg)) {
    p.emplace_back(n, node_ranks(cfg, n));
  }
  return p;
}

// The run's processes against the nodes asked for: every node gets at least one task, and
// with --ntasks-per-node they all fit.
void check_fit(const config::Config& cfg, const SlurmOptions& o) {
  std::int64_t tasks = 0;
  std::string list;
  for (const auto& [name, n] : processes(cfg)) {
    tasks += n;
    list += (list.empty() ? "" : ", ") + (n > 1 ? std::to_string(n) + " " + name + " ranks" : name);
  }
  if (o.nodes > tasks) {
    throw std::invalid_argument("--nodes " + std::to_string(o.nodes) + ": the run has only " +
                                std::to_string(tasks) + " processes (" + list +
                                "), one task each; ask for at most " + std::to_string(tasks) +
                                " nodes or raise dem.ranks");
  }
  const std::int64_t room = static_cast<std::int64_t>(o.nodes) * o.ntasks_per_node;
  if (o.ntasks_per_node > 0 && tasks > room) {
    throw std::invalid_argument(
        "dem.ranks: value " + std::to_string(cfg.get_int("dem.ranks")) + ": the run's " +
        std::to_string(tasks) + " processes (" + list + ") do not fit --nodes " +
        std::to_string(o.nodes) + " x --ntasks-per-node " + std::to_string(o.ntasks_per_node) +
        " = " + std::to_string(room) + " tasks; raise --nodes or lower dem.ranks");
  }
}

// The coupler's port: --port, else run.endpoint's (tcp), else one from the job's id (two
// jobs that share a host do not collide unless their ids are 40,000 apart).
std::string port_of(const config::Config& cfg, const SlurmOptions& o) {
  const std::string endpoint = cfg.get_string("run.endpoint");
  if (endpoint != "auto" && !transport::is_tcp(endpoint)) {
    throw config::ConfigError("run.endpoint: '" + endpoint +
                              "' does not reach other hosts: the processes of a Slurm job "
                              "connect over tcp (leave run.endpoint auto, or tcp://*:PORT)");
  }
  if (cfg.get_bool("run.insecure_tcp")) {
    throw config::ConfigError(
        "run.insecure_tcp: true would let anyone who reaches the coupler's port join the run; "
        "a Slurm job makes keys for every job (set it false)");
  }
  if (!cfg.get_string("run.hostfile").empty()) {
    throw config::ConfigError("run.hostfile: '" + cfg.get_string("run.hostfile") +
                              "' is for mpirun; in a Slurm job the allocation gives the hosts "
                              "(leave run.hostfile empty)");
  }
  if (o.port > 0) {
    return std::to_string(o.port);
  }
  if (transport::is_tcp(endpoint)) {
    std::string port = endpoint.substr(endpoint.rfind(':') + 1);
    if (!std::regex_match(port, std::regex("[0-9]{1,5}"))) {
      throw config::ConfigError("run.endpoint: '" + endpoint +
                                "' names no port; a Slurm job's coupler binds tcp://*:PORT");
    }
    return port;
  }
  return "$((20000 + SLURM_JOB_ID % 40000))";
}

// The overrides the script's `wurster prepare` applies: the user's, then the threads of
// each DEM rank and of the gas solver (its backend's threads key) = --cpus-per-task, which
// Slurm gives every task (0, all cores, would count the node's cores, not the task's).
std::vector<std::string> job_sets(const SlurmOptions& o) {
  const auto cfg = runconfig::load_run_config(o.config, o.sets);  // the backend chosen
  std::vector<std::string> keys{"dem.threads"};
  const cfd::BackendInfo* gas = cfd::find_backend_info(cfg.get_string("cfd.backend"));
  if (gas != nullptr && !gas->threads_key.empty()) {
    keys.push_back(gas->threads_key);
  }
  std::vector<std::string> sets = o.sets;
  const std::string cpus = std::to_string(o.cpus_per_task);
  for (const auto& key : keys) {
    for (const auto& s : o.sets) {
      if (s.rfind(key + "=", 0) == 0 && s != key + "=" + cpus) {
        throw std::invalid_argument("--set " + s + ": every task runs --cpus-per-task (" + cpus +
                                    ") threads; give the threads with --cpus-per-task");
      }
    }
    sets.push_back(key + "=" + cpus);
  }
  return sets;
}

void write_header(std::ostream& out, const config::Config& cfg, const SlurmOptions& o,
                  const std::string& script_name) {
  std::int64_t tasks = 0;
  for (const auto& [name, n] : processes(cfg)) {
    tasks += n;
  }
  const std::string run = cfg.get_string("run.name");
  out << "#!/bin/bash\n"
      << "# The Wurster run '" << comment_text(run)
      << "' as a Slurm job, written by `wurster slurm`\n"
      << "# (docs/running.md, \"On a Slurm cluster\"). Submit it with: sbatch "
      << comment_text(script_name) << "\n";
  // The run's name when #SBATCH takes it as it is (else just "wurster").
  const bool plain = std::regex_match(run, std::regex("[A-Za-z0-9_.+,:-]+"));
  const std::string job = plain ? "wurster-" + run : std::string("wurster");
  out << "#SBATCH --job-name=" << (o.job_name.empty() ? job : o.job_name) << "\n"
      << "#SBATCH --nodes=" << o.nodes << "\n"
      << "#SBATCH --ntasks=" << tasks << "\n"
      << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
  if (o.ntasks_per_node > 0) {
    out << "#SBATCH --ntasks-per-node=" << o.ntasks_per_node << "\n";
  }
  for (const auto& [key, value] :
       {std::pair{"time", o.time}, {"partition", o.partition}, {"account", o.account}}) {
    if (!value.empty()) {
      out << "#SBATCH --" << key << "=" << value << "\n";
    }
  }
  for (const auto& s : o.sbatch) {
    out << "#SBATCH " << s << "\n";
  }
  out << "set -uo pipefail\n\n# The processes of the run, one srun step each, tasks of "
      << o.cpus_per_task << " CPU(s):\n";
  for (const auto& [name, n] : processes(cfg)) {
    out << "#   " << name << std::string(13 - name.size(), ' ') << n
        << (name == "coupler"    ? " task, on the batch host: the nodes connect to it"
            : name == "dem-node" ? " task(s): dem.ranks"
                                 : " task")
        << "\n";
  }
}

void write_body(std::ostream& out, const config::Config& cfg, const SlurmOptions& o,
                const std::vector<std::string>& sets, const fs::path& dir) {
  const std::string bin = fs::absolute(self_dir()).lexically_normal().string();
  out << "BIN=" << shell_literal(bin) << "\n"
      << "CONFIG=" << shell_literal(fs::absolute(o.config).lexically_normal().string()) << "\n"
      << "RUN_DIR=" << shell_literal(dir.string()) << "\n"
      << "KEYS=\"${RUN_DIR}/keys\"\n"
      << "RUN_ID=" << shell_literal(cfg.get_string("run.name")) << "-slurm-\"${SLURM_JOB_ID}\"\n"
      << "PORT=" << port_of(cfg, o) << "\n"
      << "COUPLER_HOST=\"${SLURMD_NODENAME:-$(hostname)}\"\n"
      << "# Threads that wait at a barrier sleep (as `wurster run` sets for its processes).\n"
      << "export OMP_WAIT_POLICY=\"${OMP_WAIT_POLICY:-passive}\"\n\n";
  // 1. The run directory.
  std::vector<std::string> prepare{"${BIN}/wurster", "prepare",  "${CONFIG}", "--output",
                                   "${RUN_DIR}",     "--run-id", "${RUN_ID}"};
  if (o.restart) {
    prepare.emplace_back("--restart");
  }
  if (o.overwrite) {
    prepare.emplace_back("--overwrite");
  }
  std::string line = shell_line(prepare);
  for (const auto& s : sets) {
    line += " --set " + shell_literal(s);  // the user's text: expanded by nothing
  }
  line += " --set " + shell_word("run.endpoint=tcp://*:${PORT}");
  out << "# 1. The run directory as `wurster run` prepares it: the config checked and written to\n"
      << "#    config.resolved.yaml, "
      << (o.restart ? "the latest complete checkpoint found (printed), " : "")
      << "fresh keys of this job in\n"
      << "#    ${KEYS} (mode 0600, removed when the script ends).\n"
      << (o.restart ? "RESTART_FROM=$(" + line + ") || exit $?\n"
                    : line + " > /dev/null || exit $?\n")
      << "trap 'rm -rf \"${KEYS}\"' EXIT\n\n";
  // 2. The processes.
  out << "# 2. The processes; each reads its key from $KEYS, the nodes reach the coupler over "
         "tcp.\n";
  CouplerArgs c{"${BIN}",    "${RUN_DIR}/config.resolved.yaml", "tcp://*:${PORT}", "${RUN_DIR}",
                "${RUN_ID}", o.restart ? "${RESTART_FROM}" : ""};
  // Every step names its CPUs: srun does not take --cpus-per-task from the allocation.
  const std::string cpus = "--cpus-per-task=" + std::to_string(o.cpus_per_task);
  std::vector<std::string> step{"srun", "--nodes=1", "--ntasks=1",
                                cpus,   "--exact",   "--nodelist=${COUPLER_HOST}"};
  auto argv = coupler_command(c);
  argv.insert(argv.end(), {"--key", "${KEYS}/coupler.key"});
  out << shell_line(step) << " \\\n    " << shell_line(argv)
      << " > \"${RUN_DIR}/logs/coupler.log\" 2>&1 &\nCOUPLER=$!\nNODES=()\n";
  for (const auto& name : enabled_nodes(cfg)) {
    const std::int64_t n = node_ranks(cfg, name);
    step = {"srun", "--ntasks=" + std::to_string(n), cpus, "--exact"};
    if (n > 1 && o.mpi != "default") {
      step.push_back("--mpi=" + o.mpi);
    }
    argv = node_command(cfg, "${BIN}", name, "tcp://${COUPLER_HOST}:${PORT}");
    argv.insert(argv.end(), {"--key", "${KEYS}/" + key_file_name(node_role(name))});
    out << shell_line(step) << " \\\n    " << shell_line(argv) << " > \"${RUN_DIR}/logs/" << name
        << ".log\" 2>&1 &\nNODES+=($!)\n";
  }
  out << "\n# 3. The coupler ends the run (it stops it when a node dies or stops answering\n"
      << "#    heartbeats); the nodes then get 10 s to leave on their own before they are "
         "stopped.\n"
      << "wait \"${COUPLER}\"\nRC=$?\n"
      << "for _ in $(seq 100); do\n"
      << "  [[ -z \"$(jobs -rp)\" ]] && break\n"
      << "  sleep 0.1\n"
      << "done\n"
      << "kill \"${NODES[@]}\" 2>/dev/null\nwait\n"
      << "echo \"wurster: coupler exited with ${RC}; output in ${RUN_DIR}\"\n"
      << "exit \"${RC}\"\n";
}

int write_script(const SlurmOptions& o) {
  check_options(o);
  std::vector<std::string> warnings;
  const std::vector<std::string> sets = job_sets(o);
  const config::Config cfg = load_for_cluster(o.config, sets, &warnings);
  for (const auto& w : warnings) {
    std::cerr << "wurster: warning: " << w << "\n";
  }
  check_fit(cfg, o);
  const fs::path dir =
      fs::absolute(o.output_dir.empty() ? fs::path("runs") / cfg.get_string("run.name")
                                        : fs::path(o.output_dir))
          .lexically_normal();
  std::ostringstream text;
  write_header(text, cfg, o, o.script.empty() ? "SCRIPT" : o.script);
  write_body(text, cfg, o, sets, dir);
  if (o.script.empty()) {
    std::cout << text.str();
    return kExitOk;
  }
  write_atomically(o.script, text.str());
  fs::permissions(o.script, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
  std::cerr << "wurster: wrote " << o.script << " (submit it with: sbatch " << o.script << ")\n";
  return kExitOk;
}

struct PrepareOptions {
  std::string config, output_dir, run_id;
  std::vector<std::string> sets;
  bool restart = false, overwrite = false;
};

// `wurster prepare`: the run directory as `wurster run` prepares it, fresh keys in
// RUN_DIR/keys, the checkpoint to restart from on stdout (an empty line: from the start).
int prepare(const PrepareOptions& o) {
  std::vector<std::string> warnings;
  const config::Config cfg = load_for_cluster(o.config, o.sets, &warnings);
  for (const auto& w : warnings) {
    std::cerr << "[wurster] warning: " << w << "\n";
  }
  const fs::path dir(o.output_dir);
  PreparedRun prepared;
  if (const int rc = prepare_run_dir(cfg, dir, o.restart, o.overwrite, o.run_id, prepared);
      rc != kExitOk) {
    return rc;
  }
  // Keys a killed job left behind are never used again.
  fs::remove_all(dir / "keys");
  std::vector<v1::Role> roles;
  for (const auto& name : enabled_nodes(cfg)) {
    roles.push_back(node_role(name));
  }
  if (const int rc = write_key_files(dir / "keys", roles); rc != kExitOk) {
    return rc;
  }
  std::ofstream(dir / "run.log", std::ios::app)
      << "prepared for a batch job (run id " << o.run_id << ")"
      << (prepared.restart_from.empty() ? "" : "; restart from " + prepared.restart_from) << "\n";
  std::cout << prepared.restart_from << "\n";
  return kExitOk;
}

}  // namespace

Command add_slurm_command(CLI::App& wurster) {
  auto* sub = wurster.add_subcommand(
      "slurm",
      "Write a Slurm batch script for the run: one allocation, the coupler and each node as "
      "an srun step (dem-node on dem.ranks tasks), tcp between the hosts with fresh keys for "
      "every job (docs/running.md, On a Slurm cluster)");
  auto o = std::make_shared<SlurmOptions>();
  sub->add_option("CONFIG", o->config, "The run config file")->required();
  sub->add_option("--output", o->output_dir, "Run directory (default runs/<run.name>)")
      ->type_name("DIR");
  sub->add_option("--script", o->script, "Write the script to FILE (default: standard output)")
      ->type_name("FILE");
  auto* restart =
      sub->add_flag("--restart", o->restart,
                    "The job continues the run in the run directory from its latest complete "
                    "checkpoint (from the start when it has none), as wurster run --restart");
  sub->add_flag("--overwrite", o->overwrite, "The job replaces an existing run directory")
      ->excludes(restart);
  cli::add_set(*sub, o->sets);
  sub->add_option("--nodes", o->nodes, "Nodes of the allocation")->capture_default_str();
  sub->add_option("--ntasks-per-node", o->ntasks_per_node,
                  "Tasks (processes) per node; the run's processes must fit (0: Slurm decides)")
      ->capture_default_str();
  sub->add_option("--cpus-per-task", o->cpus_per_task,
                  "CPUs of every task; each DEM rank runs this many threads (dem.threads)")
      ->capture_default_str();
  sub->add_option("--time", o->time, "Time limit (sbatch --time)");
  sub->add_option("--partition", o->partition, "Partition (sbatch --partition)");
  sub->add_option("--account", o->account, "Account (sbatch --account)");
  sub->add_option("--job-name", o->job_name, "Job name (default wurster-<run.name>)");
  sub->add_option("--sbatch", o->sbatch, "One more #SBATCH option, such as --sbatch=--mem=64G")
      ->type_name("OPTION");
  sub->add_option("--mpi", o->mpi,
                  "srun --mpi of the ranked steps (`default`: none given, the cluster's own)")
      ->capture_default_str();
  sub->add_option("--port", o->port,
                  "The coupler's tcp port (default: run.endpoint's, else 20000 + job id % 40000)");
  return {sub, [o] { return write_script(*o); }};
}

Command add_prepare_command(CLI::App& wurster) {
  auto* sub = wurster.add_subcommand(
      "prepare",
      "Prepare a run directory as wurster run does, for processes a batch script starts itself "
      "(the script of wurster slurm calls it): the checks, config.resolved.yaml, fresh keys in "
      "RUN_DIR/keys; prints the checkpoint to restart from");
  auto o = std::make_shared<PrepareOptions>();
  sub->add_option("CONFIG", o->config, "The run config file")->required();
  sub->add_option("--output", o->output_dir, "Run directory")->type_name("DIR")->required();
  sub->add_option("--run-id", o->run_id, "The run's id (the run directory's marker)")->required();
  auto* restart = sub->add_flag("--restart", o->restart, "Continue from the latest checkpoint");
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing run directory")
      ->excludes(restart);
  cli::add_set(*sub, o->sets);
  return {sub, [o] { return prepare(*o); }};
}

}  // namespace wurster::launcher
