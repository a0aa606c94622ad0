#include "wurster/node/node_runtime.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <iostream>

#include "wurster/cli/cli.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/node/checkpoint.hpp"
#include "wurster/runconfig/run_schema.hpp"
#include "wurster/transport/keys.hpp"

namespace wurster::node {
namespace {

using namespace std::chrono_literals;

std::atomic<bool> g_stop{false};

void on_signal(int /*sig*/) { g_stop.store(true); }

void send_error(transport::NodeChannel& ch, v1::Error::Code code, const std::string& msg,
                const std::string& field, std::uint64_t step) {
  v1::Envelope env;
  env.set_step(step);
  auto* e = env.mutable_error();
  e->set_code(code);
  e->set_message(msg);
  e->set_field(field);
  ch.send(std::move(env));
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) {
    return "unknown";
  }
  return buf;
}

}  // namespace

std::vector<std::string> NodeLogic::checkpoint(const std::string& /*dir*/) {
  throw NodeError("checkpoint", "this node cannot write checkpoints");
}

v1::Ready NodeLogic::restore(const std::string& /*dir*/) {
  throw NodeError("welcome.restart_directory", "this node cannot restore checkpoints");
}

int serve(transport::NodeChannel& channel, NodeLogic& logic, const std::string& name,
          const std::atomic<bool>& stop, double connect_timeout_s) {
  const std::string tag = "[" + name + "] ";
  std::uint64_t step = 0;
  struct ReplyChannel {  // the logic may place its reply's arrays while serve() serves
    NodeLogic& logic;
    ReplyChannel(NodeLogic& l, transport::NodeChannel& c) : logic(l) { logic.reply_channel = &c; }
    ~ReplyChannel() { logic.reply_channel = nullptr; }
  } reply_channel{logic, channel};
  try {
    v1::Envelope hello;
    auto* h = hello.mutable_hello();
    h->set_role(logic.role());
    for (const auto& c : logic.capabilities()) {
      h->add_capabilities(c);
    }
    h->set_host(host_name());
    h->set_pid(static_cast<std::int32_t>(getpid()));
    h->set_rank(logic.rank());
    h->set_rank_count(logic.rank_count());
    channel.send(std::move(hello));

    // Handshake: Welcome with the config, or an Error refusing us.
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(connect_timeout_s));
    std::optional<v1::Envelope> welcome;
    while (!welcome) {
      if (stop.load()) {
        return kExitInterrupted;
      }
      if (std::chrono::steady_clock::now() > deadline) {
        std::cerr << tag << "error: no welcome from the coupler within " << connect_timeout_s
                  << " s\n";
        return kExitPeerLost;
      }
      welcome = channel.recv(100ms);
    }
    if (welcome->has_error()) {
      std::cerr << tag
                << "refused by the coupler: " << messages::printable(welcome->error().message())
                << "\n";
      return kExitFailure;
    }
    if (!welcome->has_welcome()) {
      std::cerr << tag << "error: expected welcome from the coupler, got "
                << messages::payload_name(*welcome) << "\n";
      return kExitFailure;
    }
    config::Config cfg = runconfig::parse_run_config(welcome->welcome().config_yaml());
    v1::Envelope ready;
    try {
      *ready.mutable_ready() = logic.init(cfg);
      const std::string& restart = welcome->welcome().restart_directory();
      if (!restart.empty()) {
        *ready.mutable_ready() = logic.restore(restart);
        step = welcome->step();
        std::cerr << tag << "restored the state of step " << step << " from " << restart << "\n";
      }
    } catch (const config::ConfigError& e) {
      send_error(channel, v1::Error::CODE_CONFIG, name + ": " + e.what(), "", 0);
      std::cerr << tag << "config error: " << e.what() << "\n";
      return kExitUsage;
    } catch (const CheckpointError& e) {
      send_error(channel, v1::Error::CODE_INTERNAL, name + ": cannot restore: " + e.what(), "",
                 welcome->step());
      std::cerr << tag << "cannot restore: " << e.what() << "\n";
      return kExitFailure;
    } catch (const NodeError& e) {
      send_error(channel, v1::Error::CODE_INTERNAL, name + ": cannot restore: " + e.what(),
                 e.field(), welcome->step());
      std::cerr << tag << "cannot restore: " << e.what() << "\n";
      return kExitFailure;
    }
    channel.send(std::move(ready));

    while (true) {
      if (stop.load()) {
        // A Shutdown already waiting (the coupler ended the run as the signal came) is a
        // clean stop, not an interruption.
        if (auto pending = channel.recv(0ms); pending && pending->has_shutdown()) {
          std::cerr << tag << "shutdown after step " << step << ": " << pending->shutdown().reason()
                    << "\n";
          return kExitOk;
        }
        send_error(channel, v1::Error::CODE_INTERNAL, name + " was interrupted (signal)", "", step);
        std::cerr << tag << "interrupted at step " << step << "\n";
        return kExitInterrupted;
      }
      auto req = channel.recv(100ms);
      if (!req) {
        continue;
      }
      if (req->has_shutdown()) {
        std::cerr << tag << "shutdown after step " << step << ": " << req->shutdown().reason()
                  << "\n";
        return kExitOk;
      }
      if (req->has_error()) {
        std::cerr << tag
                  << "the coupler stopped the run: " << messages::printable(req->error().message())
                  << "\n";
        return kExitFailure;
      }
      if (req->has_checkpoint()) {
        try {
          const auto files = logic.checkpoint(req->checkpoint().directory());
          v1::Envelope reply;
          auto* done = reply.mutable_checkpoint_done();  // set even with no file (a rank > 0)
          for (const auto& f : files) {
            done->add_files(f);
          }
          reply.set_step(req->step());
          reply.set_time(req->time());
          reply.set_run_id(req->run_id());
          channel.send(std::move(reply));
        } catch (const std::exception& e) {
          send_error(channel, v1::Error::CODE_INTERNAL,
                     name + ": cannot write the checkpoint: " + e.what(), "checkpoint",
                     req->step());
          std::cerr << tag << "cannot write the checkpoint of step " << req->step() << ": "
                    << e.what() << "\n";
          return kExitFailure;
        }
        continue;
      }
      try {
        const auto busy_start = std::chrono::steady_clock::now();
        v1::Envelope reply = logic.handle(*req);
        reply.set_busy_seconds(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - busy_start).count());
        reply.set_step(req->step());
        step = req->step() + 1;  // steps completed, as the coupler counts them
        reply.set_time(req->time());
        reply.set_run_id(req->run_id());
        channel.send(std::move(reply));
        channel.set_last_step(step);
      } catch (const NodeError& e) {
        send_error(channel, v1::Error::CODE_BAD_MESSAGE, name + ": " + e.what(), e.field(),
                   req->step());  // the step it failed in
        std::cerr << tag << "error at step " << req->step() << ": " << e.what() << "\n";
        return kExitFailure;
      }
    }
  } catch (const transport::PeerLost& e) {
    std::cerr << tag << "error: " << e.what() << "; stopping\n";
    return kExitPeerLost;
  } catch (const messages::ProtocolError& e) {
    send_error(channel, v1::Error::CODE_BAD_MESSAGE, name + " refused a message: " + e.what(),
               e.field(), step);
    std::cerr << tag << "error: refused a message from the coupler: " << e.what() << "\n";
    return kExitFailure;
  } catch (const config::ConfigError& e) {
    std::cerr << tag << "config error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    try {
      send_error(channel, v1::Error::CODE_INTERNAL, name + " failed: " + e.what(), "", step);
    } catch (...) {
      // The channel itself is broken; the coupler will see the heartbeat stop.
    }
    std::cerr << tag << "error: " << e.what() << "\n";
    return kExitFailure;
  }
}

void add_phase_seconds(v1::Envelope& reply, const PhaseSeconds& before, const PhaseSeconds& after) {
  auto& out = *reply.mutable_phase_seconds();
  for (const auto& [name, seconds] : after) {
    double start = 0.0;
    for (const auto& [n0, s0] : before) {
      if (n0 == name) {
        start = s0;
        break;
      }
    }
    out[name] += std::max(0.0, seconds - start);
  }
}

int node_main(int argc, char** argv, const NodeMain& node) {
  std::signal(SIGPIPE, SIG_IGN);
  try {
    CLI::App app{node.description, node.name};
    cli::init(app);
    NodeOptions options;
    options.channel.name = node.name;
    auto* connect = add_node_options(app, options);
    StandaloneOptions alone;
    add_standalone_options(app, alone, connect, node.standalone_doc);
    if (const auto rc = cli::parse(app, argc, argv)) {
      return *rc;
    }
    if (*alone.flag) {
      if (standalone_lacks_output(alone, node.name)) {
        return cli::kExitUsage;
      }
      return node.standalone(alone);
    }
    return node.serve(options);
  } catch (const std::exception& e) {
    // What the node's run loop does not report itself (e.g. out of memory while setting up).
    std::cerr << "[" << node.name << "] error: " << e.what() << "\n";
    return kExitFailure;
  }
}

CLI::Option* add_node_options(CLI::App& app, NodeOptions& o) {
  auto* connect = app.add_option("--connect", o.endpoint,
                                 "Coupler endpoint to connect to, e.g. tcp://host:5555 or "
                                 "ipc:///tmp/w.sock (started by `wurster run`, or by hand with "
                                 "`coupler --config FILE --bind ENDPOINT`)")
                      ->type_name("ENDPOINT");
  app.add_option("--key", o.key_file,
                 "This node's key file of the run (`wurster keys DIR` writes DIR/<node>.key); "
                 "a coupler on tcp accepts only nodes with one")
      ->type_name("FILE");
  app.add_option("--name", o.channel.name, "Process name in messages and logs")
      ->type_name("NAME")
      ->capture_default_str();
  app.add_option("--heartbeat-interval", o.channel.heartbeat_interval_s,
                 "Seconds between heartbeats")
      ->type_name("S")
      ->capture_default_str();
  app.add_option("--heartbeat-timeout", o.channel.heartbeat_timeout_s,
                 "Silence after which the coupler counts as lost, s")
      ->type_name("S")
      ->capture_default_str();
  app.add_option("--connect-timeout", o.channel.connect_timeout_s,
                 "The coupler's first reply must come within this, s")
      ->type_name("S")
      ->capture_default_str();
  app.add_flag(
      "--no-shared-memory", [&o](std::int64_t) { o.channel.shared_memory = false; },
      "Send large arrays through the socket only, never through a shared-memory "
      "segment");
  // Hidden (group ""): the launcher's key file text on an inherited descriptor, and a
  // pretended protocol version for the tests of the refusal.
  app.add_option("--key-fd", o.key_fd, "")->group("");
  app.add_option("--protocol-version", o.channel.protocol_version, "")->group("");
  return connect;
}

void add_standalone_options(CLI::App& app, StandaloneOptions& o, CLI::Option* connect,
                            const std::string& doc) {
  o.flag = app.add_option("--standalone", o.config, doc)->type_name("CONFIG")->excludes(connect);
  app.add_option("--output", o.output, "Output folder of --standalone (created)")
      ->type_name("DIR")
      ->needs(o.flag);
  cli::add_set(app, o.sets)->needs(o.flag);
}

bool standalone_lacks_output(const StandaloneOptions& o, const std::string& program) {
  if (!o.output.empty()) return false;
  std::cerr << program << ": --standalone needs --output DIR (see '" << program << " --help')\n";
  return true;
}

int run_node(NodeOptions o, NodeLogic& logic) {
  o.channel.role = logic.role();
  if (o.endpoint.empty()) {
    std::cerr << o.channel.name << ": --connect ENDPOINT is required (see '" << o.channel.name
              << " --help')\n";
    return kExitUsage;
  }
  transport::ChannelOptions& opt = o.channel;
  const std::string& endpoint = o.endpoint;
  const std::string& key_file = o.key_file;
  const int key_fd = o.key_fd;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  try {
    if (key_fd >= 0) {
      opt.security = transport::read_key_fd(key_fd, logic.role());
    } else if (!key_file.empty()) {
      opt.security = transport::read_key_file(key_file, logic.role());
    }
  } catch (const transport::KeyError& e) {
    std::cerr << "[" << opt.name << "] key error: " << e.what() << "\n";
    return kExitUsage;
  }
  try {
    auto channel = transport::connect_node(endpoint, opt);
    return serve(*channel, logic, opt.name, g_stop, opt.connect_timeout_s);
  } catch (const transport::TransportError& e) {
    std::cerr << "[" << opt.name << "] error: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace wurster::node
