// ZeroMQ implementation of the channels. Each channel owns a context, an I/O thread that
// holds the network socket (ROUTER on the hub, DEALER on a node), and an inproc PAIR that
// joins the I/O thread to the application thread. The I/O thread forwards messages without
// parsing them, sends heartbeats and tracks when each peer was last heard; it reports a
// silent peer to the application as a 'lost' event. Keeping heartbeats off the
// application thread is what lets a node spend seconds in a DEM step without being
// declared dead, while a SIGSTOPped or crashed process still is.
#include <malloc.h>
#include <pthread.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <zmq.hpp>

#include "frames.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/transport/channel.hpp"

namespace wurster::transport {

PeerLost::PeerLost(std::string peer_id, std::string peer_name, std::uint64_t last_step,
                   double silent_s, const std::string& message)
    : TransportError(message),
      peer_id_(std::move(peer_id)),
      peer_name_(std::move(peer_name)),
      last_step_(last_step),
      silent_s_(silent_s) {}

namespace {

using Clock = std::chrono::steady_clock;

// Wire frame kinds (first frame after the routing id).
constexpr char kKindMessage = 'M';
constexpr char kKindHeartbeat = 'H';
// Frames between the I/O thread and the application thread.
constexpr char kCtlSend = 'S';
constexpr char kCtlQuit = 'Q';
constexpr char kCtlMessage = 'M';
constexpr char kCtlLost = 'L';
constexpr char kCtlForget = 'F';

// Signals are for the application thread (it checks its stop flag); the I/O thread must
// not be interrupted by them.
void block_signals() {
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, nullptr);
}

// Polls one socket; a signal arriving during the wait counts as a timeout, so the caller
// gets to look at its stop flag.
bool poll_in(zmq::socket_t& s, std::chrono::milliseconds timeout) {
  zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
  try {
    return zmq::poll(&item, 1, timeout) > 0;
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) {
      return false;
    }
    throw;
  }
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string inproc_name() {
  static std::atomic<int> counter{0};
  std::ostringstream os;
  os << "inproc://wurster-io-" << counter.fetch_add(1);
  return os.str();
}

zmq::message_t frame_of(char c) { return zmq::message_t(&c, 1); }

zmq::message_t frame_of(const std::string& s) { return zmq::message_t(s.data(), s.size()); }

void stamp(v1::Envelope& env, const ChannelOptions& o) {
  env.set_protocol_version(o.protocol_version != 0 ? o.protocol_version : messages::kProtocolVersion);
  env.set_sender_role(o.role);
  env.set_sender_name(o.name);
}

std::string heartbeat_bytes(const ChannelOptions& o, std::uint64_t last_step) {
  v1::Envelope env;
  stamp(env, o);
  env.set_step(last_step);
  env.mutable_heartbeat()->set_last_step(last_step);
  return env.SerializeAsString();
}

// Receives all parts of a multipart message.
std::vector<zmq::message_t> recv_parts(zmq::socket_t& s) {
  std::vector<zmq::message_t> parts;
  while (true) {
    zmq::message_t m;
    if (!s.recv(m, zmq::recv_flags::none)) {
      break;
    }
    const bool more = m.more();
    parts.push_back(std::move(m));
    if (!more) {
      break;
    }
  }
  return parts;
}

void send_parts(zmq::socket_t& s, std::vector<zmq::message_t>& parts) {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    s.send(parts[i], i + 1 < parts.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }
}

// First byte of a frame: the frame kind of the wire or of the pipe.
char kind_of(const zmq::message_t& m) { return *static_cast<const char*>(m.data()); }

// A frame's bytes as a string (routing ids).
std::string text_of(const zmq::message_t& m) {
  return {static_cast<const char*>(m.data()), m.size()};
}

// Moves parts[from..] to the end of out: the payload frames travel untouched.
void append_frames(std::vector<zmq::message_t>& out, std::vector<zmq::message_t>& parts,
                   std::size_t from) {
  for (std::size_t k = from; k < parts.size(); ++k) {
    out.push_back(std::move(parts[k]));
  }
}

// Liveness record of one peer.
struct PeerInfo {
  Clock::time_point last_seen;
  std::string name;
  std::uint64_t last_step = 0;
  bool reported = false;

  /// Records the sender name and last step of a heartbeat payload.
  void note_heartbeat(const zmq::message_t& payload) {
    v1::Envelope hb;
    if (hb.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
      name = hb.sender_name();
      last_step = hb.heartbeat().last_step();
    }
  }
};

// Application-side rebuild of a message from its frames: arrays back in place, version
// check, then validation of every array against its count.
v1::Envelope parse_envelope(std::vector<zmq::message_t>& frames, std::size_t first,
                            detail::SharedLink& link) {
  v1::Envelope env = detail::decode(frames, first, &link);
  messages::validate(env);
  return env;
}

// What both channel ends share: a context, the application's end of the pipe to the I/O
// thread, and the I/O thread itself, told to quit and joined by stop().
class IoPipe {
 public:
  IoPipe() : app_(ctx_, zmq::socket_type::pair), name_(inproc_name()) { app_.bind(name_); }
  ~IoPipe() { stop(); }
  IoPipe(const IoPipe&) = delete;
  IoPipe& operator=(const IoPipe&) = delete;

  /// Network socket of the given type with the settings both ends use.
  zmq::socket_t network_socket(zmq::socket_type type) {
    zmq::socket_t net(ctx_, type);
    net.set(zmq::sockopt::linger, 1000);  // let a final Shutdown or Error reach the peer
    net.set(zmq::sockopt::sndhwm, 0);
    net.set(zmq::sockopt::rcvhwm, 0);
    return net;
  }

  /// Starts the I/O thread: run(net, io_side) owns both sockets from then on.
  template <typename Run>
  void start(zmq::socket_t net, Run run) {
    zmq::socket_t io_side(ctx_, zmq::socket_type::pair);
    io_side.connect(name_);
    io_ = std::thread([run, n = std::move(net), s = std::move(io_side)]() mutable { run(n, s); });
  }

  /// Tells the I/O thread to quit and waits for it. Idempotent.
  void stop() {
    if (!io_.joinable()) {
      return;
    }
    try {
      app_.send(frame_of(kCtlQuit), zmq::send_flags::none);
    } catch (...) {
      // The I/O thread is gone already; nothing to stop.
    }
    io_.join();
  }

  /// The application's end of the pipe.
  zmq::socket_t& app() { return app_; }

 private:
  zmq::context_t ctx_;
  zmq::socket_t app_;
  std::string name_;
  std::thread io_;
};

// ----------------------------------------------------------------------------------------
class ZmqHub final : public HubChannel {
 public:
  ZmqHub(const std::string& endpoint, const ChannelOptions& options)
      : options_(options), app_(pipe_.app()) {
    zmq::socket_t net = pipe_.network_socket(zmq::socket_type::router);
    net.set(zmq::sockopt::router_mandatory, 1);
    try {
      net.bind(endpoint);
    } catch (const zmq::error_t& e) {
      throw TransportError("cannot bind coupler endpoint '" + endpoint + "': " + e.what());
    }
    endpoint_ = net.get(zmq::sockopt::last_endpoint);
    pipe_.start(std::move(net), [this](zmq::socket_t& n, zmq::socket_t& io) { run_io(n, io); });
  }

  // The I/O thread uses the members below; it must end before they do.
  ~ZmqHub() override { pipe_.stop(); }

  void send(const std::string& peer, v1::Envelope env) override {
    stamp(env, options_);
    std::vector<zmq::message_t> parts;
    parts.push_back(frame_of(kCtlSend));
    parts.push_back(frame_of(peer));
    for (auto& f : detail::encode(std::move(env), &link(peer))) {
      parts.push_back(std::move(f));
    }
    send_parts(app_, parts);
  }

  std::optional<Incoming> recv(std::chrono::milliseconds timeout) override {
    last_bad_peer_.clear();
    if (!poll_in(app_, timeout)) {
      return std::nullopt;
    }
    auto parts = recv_parts(app_);
    const char kind = kind_of(parts.at(0));
    const std::string peer = text_of(parts.at(1));
    if (kind == kCtlLost) {
      v1::Envelope info;
      info.ParseFromArray(parts.at(2).data(), static_cast<int>(parts.at(2).size()));
      const double silent = info.time();
      const std::string name = info.sender_name().empty() ? "a node" : info.sender_name();
      std::ostringstream os;
      os << name << " stopped responding: no message or heartbeat for " << silent
         << " s (limit " << options_.heartbeat_timeout_s << " s); its last completed step was "
         << info.step();
      throw PeerLost(peer, info.sender_name(), info.step(), silent, os.str());
    }
    try {
      return Incoming{peer, parse_envelope(parts, 2, link(peer))};
    } catch (const messages::ProtocolError&) {
      last_bad_peer_ = peer;
      throw;
    }
  }

  void forget(const std::string& peer) override {
    if (const auto it = links_.find(peer); it != links_.end()) {
      forgotten_.bytes_shared += it->second.bytes_shared;
      forgotten_.bytes_framed += it->second.bytes_framed;
      links_.erase(it);
    }
    std::vector<zmq::message_t> parts;
    parts.push_back(frame_of(kCtlForget));
    parts.push_back(frame_of(peer));
    send_parts(app_, parts);
  }

  void set_last_step(std::uint64_t step) override { last_step_.store(step); }
  [[nodiscard]] std::string endpoint() const override { return endpoint_; }
  [[nodiscard]] std::string last_bad_peer() const override { return last_bad_peer_; }
  [[nodiscard]] TransportStats stats() const override {
    TransportStats s = forgotten_;
    for (const auto& [peer, l] : links_) {
      s.bytes_shared += l.bytes_shared;
      s.bytes_framed += l.bytes_framed;
    }
    return s;
  }

 private:
  // The shared-memory link to a peer (application thread only).
  detail::SharedLink& link(const std::string& peer) {
    auto [it, fresh] = links_.try_emplace(peer);
    if (fresh) {
      it->second.enabled = options_.shared_memory;
    }
    return it->second;
  }

  void run_io(zmq::socket_t& net, zmq::socket_t& app) {
    block_signals();
    std::map<std::string, PeerInfo> peers;
    const auto interval = std::chrono::duration<double>(options_.heartbeat_interval_s);
    auto next_beat = Clock::now();
    while (true) {
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_beat -
                                                                              Clock::now());
      zmq::pollitem_t items[] = {{net.handle(), 0, ZMQ_POLLIN, 0},
                                 {app.handle(), 0, ZMQ_POLLIN, 0}};
      zmq::poll(items, 2, std::max(wait, std::chrono::milliseconds(0)));
      if ((items[0].revents & ZMQ_POLLIN) != 0) {
        auto parts = recv_parts(net);  // [id][kind][payload...]
        if (parts.size() >= 3) {
          auto& info = peers[text_of(parts[0])];
          info.last_seen = Clock::now();
          if (kind_of(parts[1]) == kKindHeartbeat) {
            info.note_heartbeat(parts[2]);
          } else {
            std::vector<zmq::message_t> out;
            out.push_back(frame_of(kCtlMessage));
            out.push_back(std::move(parts[0]));
            append_frames(out, parts, 2);
            send_parts(app, out);
          }
        }
      }
      if ((items[1].revents & ZMQ_POLLIN) != 0) {
        auto parts = recv_parts(app);
        const char kind = kind_of(parts.at(0));
        if (kind == kCtlQuit) {
          return;
        }
        if (kind == kCtlForget) {
          peers.erase(text_of(parts.at(1)));
        } else if (kind == kCtlSend) {
          const std::string id = text_of(parts.at(1));
          std::vector<zmq::message_t> out;
          out.push_back(std::move(parts[1]));
          out.push_back(frame_of(kKindMessage));
          append_frames(out, parts, 2);
          try {
            send_parts(net, out);
          } catch (const zmq::error_t&) {
            // Unroutable: the peer is gone. Report it as lost right away.
            auto& info = peers[id];
            info.last_seen = Clock::now() - std::chrono::hours(1);
          }
        }
      }
      const auto now = Clock::now();
      for (auto& [id, info] : peers) {
        const double silent = seconds_since(info.last_seen);
        if (!info.reported && silent > options_.heartbeat_timeout_s) {
          info.reported = true;
          v1::Envelope lost;
          lost.set_sender_name(info.name);
          lost.set_step(info.last_step);
          lost.set_time(silent > 3600 ? 0.0 : silent);
          std::vector<zmq::message_t> out;
          out.push_back(frame_of(kCtlLost));
          out.push_back(frame_of(id));
          out.push_back(frame_of(lost.SerializeAsString()));
          send_parts(app, out);
        }
      }
      if (now >= next_beat) {
        next_beat = now + std::chrono::duration_cast<Clock::duration>(interval);
        const std::string beat = heartbeat_bytes(options_, last_step_.load());
        for (auto& [id, info] : peers) {
          if (info.reported) {
            continue;
          }
          std::vector<zmq::message_t> out;
          out.push_back(frame_of(id));
          out.push_back(frame_of(kKindHeartbeat));
          out.push_back(frame_of(beat));
          try {
            send_parts(net, out);
          } catch (const zmq::error_t&) {
            info.last_seen = Clock::now() - std::chrono::hours(1);
          }
        }
      }
    }
  }

  ChannelOptions options_;
  IoPipe pipe_;
  zmq::socket_t& app_;  // pipe_'s application end
  std::string endpoint_;
  std::atomic<std::uint64_t> last_step_{0};
  std::string last_bad_peer_;
  std::map<std::string, detail::SharedLink> links_;
  TransportStats forgotten_;  // what went to peers forgotten since
};

// ----------------------------------------------------------------------------------------
class ZmqNode final : public NodeChannel {
 public:
  ZmqNode(const std::string& endpoint, const ChannelOptions& options)
      : options_(options), app_(pipe_.app()) {
    link_.enabled = options_.shared_memory;
    zmq::socket_t net = pipe_.network_socket(zmq::socket_type::dealer);
    try {
      net.connect(endpoint);
    } catch (const zmq::error_t& e) {
      throw TransportError("cannot connect to coupler endpoint '" + endpoint + "': " + e.what());
    }
    endpoint_ = endpoint;
    pipe_.start(std::move(net), [this](zmq::socket_t& n, zmq::socket_t& io) { run_io(n, io); });
  }

  // The I/O thread uses the members below; it must end before they do.
  ~ZmqNode() override { pipe_.stop(); }

  void send(v1::Envelope env) override {
    stamp(env, options_);
    std::vector<zmq::message_t> parts;
    parts.push_back(frame_of(kCtlSend));
    for (auto& f : detail::encode(std::move(env), &link_)) {
      parts.push_back(std::move(f));
    }
    send_parts(app_, parts);
  }

  std::optional<v1::Envelope> recv(std::chrono::milliseconds timeout) override {
    if (!poll_in(app_, timeout)) {
      return std::nullopt;
    }
    auto parts = recv_parts(app_);
    const char kind = kind_of(parts.at(0));
    if (kind == kCtlLost) {
      v1::Envelope info;
      info.ParseFromArray(parts.at(1).data(), static_cast<int>(parts.at(1).size()));
      std::ostringstream os;
      if (info.step() == 0 && info.sender_name().empty()) {
        os << "no coupler answered at " << endpoint_ << " within " << options_.connect_timeout_s
           << " s";
      } else {
        os << "the coupler stopped responding: no message or heartbeat for " << info.time()
           << " s (limit " << options_.heartbeat_timeout_s << " s)";
      }
      throw PeerLost("coupler", info.sender_name(), info.step(), info.time(), os.str());
    }
    return parse_envelope(parts, 1, link_);
  }

  void set_last_step(std::uint64_t step) override { last_step_.store(step); }
  [[nodiscard]] TransportStats stats() const override {
    return {link_.bytes_shared, link_.bytes_framed};
  }

 private:
  void run_io(zmq::socket_t& net, zmq::socket_t& app) {
    block_signals();
    PeerInfo coupler;
    coupler.last_seen = Clock::now();
    bool heard = false;
    const auto interval = std::chrono::duration<double>(options_.heartbeat_interval_s);
    auto next_beat = Clock::now();
    while (true) {
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_beat -
                                                                              Clock::now());
      zmq::pollitem_t items[] = {{net.handle(), 0, ZMQ_POLLIN, 0},
                                 {app.handle(), 0, ZMQ_POLLIN, 0}};
      zmq::poll(items, 2, std::max(wait, std::chrono::milliseconds(0)));
      if ((items[0].revents & ZMQ_POLLIN) != 0) {
        auto parts = recv_parts(net);  // [kind][payload...]
        if (parts.size() >= 2) {
          heard = true;
          coupler.last_seen = Clock::now();
          if (kind_of(parts[0]) == kKindHeartbeat) {
            coupler.note_heartbeat(parts[1]);
          } else {
            std::vector<zmq::message_t> out;
            out.push_back(frame_of(kCtlMessage));
            append_frames(out, parts, 1);
            send_parts(app, out);
          }
        }
      }
      if ((items[1].revents & ZMQ_POLLIN) != 0) {
        auto parts = recv_parts(app);
        if (kind_of(parts.at(0)) == kCtlQuit) {
          return;
        }
        std::vector<zmq::message_t> out;
        out.push_back(frame_of(kKindMessage));
        append_frames(out, parts, 1);
        send_parts(net, out);
      }
      const double limit = heard ? options_.heartbeat_timeout_s : options_.connect_timeout_s;
      const double silent = seconds_since(coupler.last_seen);
      if (!coupler.reported && silent > limit) {
        coupler.reported = true;
        v1::Envelope lost;
        lost.set_sender_name(heard ? (coupler.name.empty() ? "coupler" : coupler.name) : "");
        lost.set_step(coupler.last_step);
        lost.set_time(silent);
        std::vector<zmq::message_t> out;
        out.push_back(frame_of(kCtlLost));
        out.push_back(frame_of(lost.SerializeAsString()));
        send_parts(app, out);
      }
      if (Clock::now() >= next_beat) {
        next_beat = Clock::now() + std::chrono::duration_cast<Clock::duration>(interval);
        std::vector<zmq::message_t> out;
        out.push_back(frame_of(kKindHeartbeat));
        out.push_back(frame_of(heartbeat_bytes(options_, last_step_.load())));
        send_parts(net, out);
      }
    }
  }

  ChannelOptions options_;
  IoPipe pipe_;
  zmq::socket_t& app_;  // pipe_'s application end
  std::string endpoint_;
  std::atomic<std::uint64_t> last_step_{0};
  detail::SharedLink link_;  // application thread only
};

// Messages of 1e5 particles are megabytes. glibc serves such blocks with mmap and returns
// them on free, so every message paid for fresh zeroed pages: measured 38 ms of page faults
// per 6.7 MB round trip against 0.8 ms with the blocks kept in the heap. Every process that
// opens a channel therefore keeps large blocks in its heap for reuse.
void keep_large_blocks_in_heap() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 512 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  });
}

}  // namespace

std::unique_ptr<HubChannel> bind_hub(const std::string& endpoint, const ChannelOptions& options) {
  keep_large_blocks_in_heap();
  return std::make_unique<ZmqHub>(endpoint, options);
}

std::unique_ptr<NodeChannel> connect_node(const std::string& endpoint,
                                          const ChannelOptions& options) {
  keep_large_blocks_in_heap();
  return std::make_unique<ZmqNode>(endpoint, options);
}

}  // namespace wurster::transport
