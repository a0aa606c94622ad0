// coupler: owns the run clock and the exchange. Started by `wurster run`, or by hand:
//   wurster keys keys/            (once: a key file per process)
//   coupler --config run.yaml --bind tcp://*:5555 --key keys/coupler.key --run-dir runs/x
// then start each node with --connect tcp://HOST:5555 --key keys/<node>.key.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "wurster/cli/cli.hpp"
#include "wurster/coupler/coupler.hpp"
#include "wurster/io/run_dir.hpp"
#include "wurster/runconfig/run_schema.hpp"
#include "wurster/transport/keys.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) { g_stop.store(true); }

int run(int argc, char** argv) {
  // A write to a pipe or socket whose reader is gone (a peer process died; output piped into a
  // program that quit) must fail with EPIPE, which is reported, and not kill the process
  // with SIGPIPE before it can say anything.
  std::signal(SIGPIPE, SIG_IGN);
  std::string config_path, bind, run_dir = ".", run_id, restart_from, key_file;
  std::vector<std::string> sets;
  int status_fd = -1, key_fd = -1;
  CLI::App app{
      "coupler: owns the run clock and the exchange. Binds ENDPOINT (tcp://*:5555, "
      "tcp://127.0.0.1:0, ipc:///tmp/w.sock), waits for the nodes the config enables, "
      "runs to run.end_time and writes the run output into the run directory. "
      "`wurster run` starts it; by hand, start each node with --connect.",
      "coupler"};
  wurster::cli::init(app);
  app.add_option("--config", config_path, "The run config file")->type_name("FILE")->required();
  wurster::cli::add_set(app, sets);
  app.add_option("--bind", bind, "Endpoint to bind")->type_name("ENDPOINT")->required();
  app.add_option("--run-dir", run_dir, "Run directory (created)")
      ->type_name("DIR")
      ->capture_default_str();
  app.add_option("--run-id", run_id, "Run id in messages (default: run-<random>)")->type_name("ID");
  app.add_option("--status-fd", status_fd, "Descriptor for the launcher's status lines")
      ->type_name("FD");
  app.add_option("--restart-from", restart_from, "Continue from this checkpoint folder")
      ->type_name("CHECKPOINT_DIR");
  app.add_option("--key", key_file,
                 "The coupler's key file (`wurster keys DIR` writes DIR/coupler.key): only nodes "
                 "with a key of the same run may connect, each for the role of its key. A tcp "
                 "ENDPOINT needs it unless the config sets run.insecure_tcp: true")
      ->type_name("FILE");
  // Hidden (group ""): the launcher's key file text on an inherited descriptor.
  app.add_option("--key-fd", key_fd, "")->group("");
  if (const auto rc = wurster::cli::parse(app, argc, argv)) {
    return *rc;
  }
  if (run_id.empty()) {
    std::random_device rd;
    run_id = "run-" + std::to_string(rd());
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  FILE* status_file = status_fd >= 0 ? fdopen(status_fd, "w") : nullptr;
  auto status = [&](const std::string& line) {
    if (status_file != nullptr) {
      std::fprintf(status_file, "%s\n", line.c_str());
      std::fflush(status_file);
    }
  };
  try {
    const auto cfg = wurster::runconfig::load_run_config(config_path, sets);
    std::filesystem::create_directories(run_dir);
    // A shared lock on the launcher's marker for as long as this process lives, so nobody
    // clears write marks or removes the folder under a live coupler (libs/io/run_dir.hpp).
    const auto run_lock = wurster::io::lock_run_dir(run_dir);
    wurster::transport::ChannelOptions opt;
    opt.role = wurster::v1::ROLE_COUPLER;
    opt.name = "coupler";
    opt.heartbeat_interval_s = cfg.get_double("run.heartbeat_interval");
    opt.heartbeat_timeout_s = cfg.get_double("run.heartbeat_timeout");
    opt.shared_memory = cfg.get_bool("run.shared_memory");
    opt.insecure_tcp = cfg.get_bool("run.insecure_tcp");
    opt.max_frame_bytes = static_cast<std::uint64_t>(cfg.get_double("run.max_message_size") * 1e6);
    if (key_fd >= 0) {
      opt.security = wurster::transport::read_key_fd(key_fd, wurster::v1::ROLE_COUPLER);
    } else if (!key_file.empty()) {
      opt.security = wurster::transport::read_key_file(key_file, wurster::v1::ROLE_COUPLER);
    }
    auto hub = wurster::transport::bind_hub(bind, opt);
    std::cerr << "[coupler] run " << run_id << " listening on " << hub->endpoint()
              << (opt.security.enabled() ? " (CURVE: only the run's keys)" : "") << "\n";
    wurster::coupler::Coupler coupler(cfg, *hub, run_dir, run_id, status);
    if (!restart_from.empty()) {
      coupler.set_restart(restart_from);
    }
    const int rc = coupler.run(g_stop);
    const auto& t = coupler.timings();
    {
      std::ofstream csv(std::filesystem::path(run_dir) / "timings.csv");
      wurster::coupler::write_timings_csv(t, coupler.timings_at_start(), csv);
    }
    wurster::coupler::log_breakdown(t, std::cerr);
    const auto ts = hub->stats();
    std::cerr << "[coupler] large arrays sent: " << 1e-6 * static_cast<double>(ts.bytes_shared)
              << " MB through shared memory, " << 1e-6 * static_cast<double>(ts.bytes_framed)
              << " MB through the socket; messages sent: " << ts.messages_shared
              << " through shared memory (mailbox), " << ts.messages_socket
              << " through the socket\n";
    const auto refused = hub->refusals();
    std::cerr << "[coupler] strangers: " << coupler.dropped_messages()
              << " message(s) dropped from peers that had not completed the handshake; "
              << refused.handshakes_failed << " connection(s) failed the handshake ("
              << refused.keys_refused << " with a key not of this run)\n";
    std::cerr << "[coupler] wall time: total " << t.total << " s (dem " << t.dem << ", cfd "
              << t.cfd << ", drying " << t.drying << ", exchange " << t.exchange << ", output "
              << t.output << ")\n";
    return rc;
  } catch (const wurster::transport::KeyError& e) {
    std::cerr << "[coupler] key error: " << e.what() << "\n";
    status(std::string("failed process=coupler step=0 message=key error: ") + e.what());
    return 2;
  } catch (const wurster::config::ConfigError& e) {
    std::cerr << "[coupler] config error: " << e.what() << "\n";
    status(std::string("failed process=coupler step=0 message=config error: ") + e.what());
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "[coupler] error: " << e.what() << "\n";
    status(std::string("failed process=coupler step=0 message=") + e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // setting up the command line (the run reports its own)
    std::cerr << "[coupler] error: " << e.what() << "\n";
    return 1;
  }
}
