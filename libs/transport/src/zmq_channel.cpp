// ZeroMQ implementation of the channels. Each channel owns a context, the network socket
// (ROUTER on the hub, DEALER on a node) and a liveness thread. The application thread
// sends and receives on the socket itself: a message costs no hop through another thread
// of this process (measured on the 48k bubbling bench: 0.1 ms of wake-up per message on a
// 2-vCPU VM). The liveness thread sends heartbeats, drains the socket while the
// application thread is busy elsewhere (so the peer's heartbeats are heard during a long
// DEM step) and reports a peer that went silent as a 'lost' event. Keeping heartbeats off
// the application thread is what lets a node spend seconds in a DEM step without being
// declared dead, while a SIGSTOPped or crashed process still is.
//
// The two threads take turns on the socket under one mutex (a ZeroMQ socket may be used
// by several threads one at a time, with a full barrier between them). Every locked
// section ends with the socket drained (received until EAGAIN) into a queue, so the next
// message to arrive signals the socket's file descriptor afresh: an application thread
// waits with poll() on that descriptor and on a wake-up pipe the liveness thread writes
// when it queued something itself, and never on the socket.
//
// On one host, once each side has mapped the other's shared segment (shared_segment.hpp),
// a message whose arrays all went into the segment is posted whole in the segment's
// mailbox and the peer's wake-up pipe (opened through /proc/PID/fd) is rung: the message
// crosses no socket and no ZeroMQ I/O thread (the two thread wake-ups of every socket
// message cost 50-150 us on the 2-vCPU VM of the benchmarks). A sender posts there only
// when the peer has acknowledged receiving every earlier message, so nothing can be
// overtaken; heartbeats, the handshake, and everything between hosts stay on ZeroMQ.
#include <fcntl.h>
#include <malloc.h>
#include <poll.h>
#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <zmq.hpp>

#include "frames.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/transport/channel.hpp"
#include "wurster/transport/keys.hpp"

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

// Signals are for the application thread (it checks its stop flag); the liveness thread
// must not be interrupted by them.
void block_signals() {
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, nullptr);
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

zmq::message_t frame_of(char c) { return zmq::message_t(&c, 1); }

zmq::message_t frame_of(const std::string& s) { return zmq::message_t(s.data(), s.size()); }

void stamp(v1::Envelope& env, const ChannelOptions& o) {
  env.set_protocol_version(o.protocol_version != 0 ? o.protocol_version
                                                   : messages::kProtocolVersion);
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

void send_parts(zmq::socket_t& s, std::vector<zmq::message_t>& parts) {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    s.send(parts[i], i + 1 < parts.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }
}

// Sends without waiting; false if the socket has no connection to queue it on now (a
// DEALER whose handshake failed, e.g. a node without the run's key: a blocking send would
// wait for ever, with the socket's mutex held). The parts of a message go all or none.
bool try_send_parts(zmq::socket_t& s, std::vector<zmq::message_t>& parts) {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto flags = i + 1 < parts.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
    if (!s.send(parts[i], i == 0 ? flags | zmq::send_flags::dontwait : flags)) {
      return false;
    }
  }
  return true;
}

// First byte of a frame: the frame kind on the wire.
char kind_of(const zmq::message_t& m) { return *static_cast<const char*>(m.data()); }

// A frame's bytes as a string (routing ids).
std::string text_of(const zmq::message_t& m) {
  return {static_cast<const char*>(m.data()), m.size()};
}

// Liveness record of one peer.
struct PeerInfo {
  Clock::time_point last_seen;
  std::string name;
  std::uint64_t last_step = 0;
  std::uint64_t received = 0;  // number of the peer's last message taken in (mailbox or socket)
  bool reported = false;
  v1::Role key_role = v1::ROLE_UNSPECIFIED;  // the role its CURVE key is bound to (User-Id)

  /// Records the sender name and last step of a heartbeat payload.
  void note_heartbeat(const zmq::message_t& payload) {
    v1::Envelope hb;
    if (hb.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
      name = messages::printable(hb.sender_name(), 64);  // (it reaches the logs)
      last_step = hb.heartbeat().last_step();
    }
  }
};

// Application-side rebuild of a message from its frames: arrays back in place, version
// check, then validation of every array against its count.
v1::Envelope parse_envelope(std::vector<zmq::message_t>& frames, detail::SharedLink& link) {
  std::vector<const double*> finite;
  v1::Envelope env = detail::decode(frames, 0, &link, &finite);
  messages::validate(env, finite);
  return env;
}

// What the socket delivered for the application: a message (frames from its header on),
// or a lost peer (the peer's name, last step and silence).
struct Event {
  bool lost = false;
  std::string peer;  // routing id (hub side)
  std::vector<zmq::message_t> frames;
  std::string name;
  std::uint64_t last_step = 0;
  double silent_s = 0.0;
  v1::Role key_role = v1::ROLE_UNSPECIFIED;  // hub side: the sender's key's role
};

// A message off the socket, parts[kind_at] its kind frame: the peer was heard; a heartbeat
// updates its record, anything else is returned for the queue (its frames from the header
// on) and counts as received.
std::optional<Event> take_message(std::vector<zmq::message_t>& parts, std::size_t kind_at,
                                  PeerInfo& peer) {
  peer.last_seen = Clock::now();
  if (kind_of(parts[kind_at]) == kKindHeartbeat) {
    peer.note_heartbeat(parts[kind_at + 1]);
    return std::nullopt;
  }
  if (parts.size() >= kind_at + 3) {
    peer.received = std::max(peer.received, detail::message_number(parts[kind_at + 2]));
  }
  Event e;
  e.key_role = peer.key_role;
  for (std::size_t k = kind_at + 1; k < parts.size(); ++k) {
    e.frames.push_back(std::move(parts[k]));
  }
  return e;
}

// What both channel ends share: a context, the network socket with its mutex, the queue
// of events for the application thread, the pipe that wakes it, and the liveness
// thread, told to quit and joined by stop().
class SharedSocket {
 public:
  explicit SharedSocket(zmq::socket_type type) : net_(ctx_, type) {
    net_.set(zmq::sockopt::linger, 1000);  // let a final Shutdown or Error reach the peer
    net_.set(zmq::sockopt::sndhwm, 0);
    net_.set(zmq::sockopt::rcvhwm, 0);
    // A pipe, not an eventfd: a peer on this host can open it through /proc/PID/fd (an
    // eventfd cannot be reopened that way) and ring it after posting in its mailbox.
    int ends[2] = {-1, -1};
    if (::pipe2(ends, O_NONBLOCK | O_CLOEXEC) != 0) {
      throw TransportError(std::string("cannot create a pipe: ") + std::strerror(errno));
    }
    wake_fd_ = ends[0];
    wake_write_fd_ = ends[1];
    socket_fd_ = net_.get(zmq::sockopt::fd);
  }
  ~SharedSocket() {
    stop();
    ::close(wake_fd_);
    ::close(wake_write_fd_);
  }
  SharedSocket(const SharedSocket&) = delete;
  SharedSocket& operator=(const SharedSocket&) = delete;

  /// The context, for the sockets that serve this one (ZAP handler, monitor).
  zmq::context_t& context() { return ctx_; }

  /// The socket; only with mutex() held (or before start()).
  zmq::socket_t& net() { return net_; }
  std::mutex& mutex() { return mutex_; }

  /// Starts the liveness thread: tick() every `interval` (called without the mutex held).
  template <typename Tick>
  void start(std::chrono::duration<double> interval, Tick tick) {
    const auto step = std::chrono::duration_cast<Clock::duration>(interval);
    thread_ = std::thread([this, step, tick]() mutable {
      block_signals();
      auto next = Clock::now();
      std::unique_lock<std::mutex> q(quit_mutex_);
      while (!quit_) {
        if (quit_cv_.wait_until(q, next, [this] { return quit_; })) {
          return;
        }
        next = Clock::now() + step;
        q.unlock();
        if (tick()) {
          wake();
        }
        q.lock();
      }
    });
  }

  /// Tells the liveness thread to quit and waits for it. Idempotent.
  void stop() {
    if (!thread_.joinable()) {
      return;
    }
    {
      std::lock_guard<std::mutex> q(quit_mutex_);
      quit_ = true;
    }
    quit_cv_.notify_all();
    thread_.join();
  }

  /// Receives whatever the socket holds, without waiting; mutex() held. Each message's
  /// parts go to on_message(parts). Ends with the socket's pending commands processed, so
  /// that its descriptor signals the next arrival.
  template <typename OnMessage>
  void drain(OnMessage on_message) {
    while (true) {
      std::vector<zmq::message_t> parts;
      zmq::message_t m;
      if (!net_.recv(m, zmq::recv_flags::dontwait)) {
        break;
      }
      bool more = m.more();
      parts.push_back(std::move(m));
      while (more) {
        zmq::message_t next;
        (void)net_.recv(next, zmq::recv_flags::none);  // the rest of a message is there
        more = next.more();
        parts.push_back(std::move(next));
      }
      on_message(parts);
    }
    (void)net_.get(zmq::sockopt::events);
  }

  enum class Wait { kReady, kTimeout, kInterrupted };

  /// Waits (mutex() not held) until the socket may have something or the liveness thread
  /// queued an event, at most `timeout`.
  Wait wait(Clock::duration timeout) {
    pollfd fds[2] = {{socket_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    const auto ms = std::chrono::ceil<std::chrono::milliseconds>(timeout).count();
    const int r = ::poll(fds, 2, static_cast<int>(std::max<std::int64_t>(0, ms)));
    if (r < 0) {
      if (errno == EINTR) {
        return Wait::kInterrupted;
      }
      throw TransportError(std::string("poll failed: ") + std::strerror(errno));
    }
    if ((fds[1].revents & POLLIN) != 0) {
      char bytes[256];
      while (::read(wake_fd_, bytes, sizeof bytes) > 0) {
      }
    }
    return r == 0 ? Wait::kTimeout : Wait::kReady;
  }

  /// The pipe wait() watches (its read end): what a peer on this host rings after posting
  /// a message in its mailbox.
  [[nodiscard]] int wake_fd() const { return wake_fd_; }

  /// Wakes an application thread in wait() (a full pipe is awake already).
  void wake() {
    const char one = 1;
    (void)!::write(wake_write_fd_, &one, 1);
  }

 private:
  zmq::context_t ctx_;
  zmq::socket_t net_;
  std::mutex mutex_;
  int socket_fd_ = -1;
  int wake_fd_ = -1;        // the wake-up pipe's read end
  int wake_write_fd_ = -1;  // and its write end
  std::thread thread_;
  std::mutex quit_mutex_;
  std::condition_variable quit_cv_;
  bool quit_ = false;
};

// The application thread's receive loop of both ends: takes the first queued event,
// draining the socket first; waits for more until the deadline. nullopt on timeout or on a
// signal (the caller then looks at its stop flag).
template <typename Check>
std::optional<Event> next_event(SharedSocket& sock, std::deque<Event>& queue,
                                std::chrono::milliseconds timeout, Check check) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    {
      std::lock_guard<std::mutex> lock(sock.mutex());
      check();  // drains the socket, looks for lost peers
      if (!queue.empty()) {
        Event e = std::move(queue.front());
        queue.pop_front();
        return e;
      }
    }
    const auto now = Clock::now();
    if (now >= deadline) {
      return std::nullopt;
    }
    if (sock.wait(deadline - now) == SharedSocket::Wait::kInterrupted) {
      return std::nullopt;
    }
  }
}

// Posts a message (its header and manifest frames; its arrays are in the segment already)
// in the link's mailbox and rings the peer's doorbell; false if it does not fit.
bool post_in_mailbox(detail::SharedLink& link, const std::vector<zmq::message_t>& frames) {
  const std::uint64_t h = frames[0].size(), m = frames[1].size();
  if (h + m > detail::kMailboxCapacity) {
    return false;
  }
  std::byte* b = link.out.base();
  std::memcpy(b + detail::kMailboxSeq + 8, &h, sizeof h);
  std::memcpy(b + detail::kMailboxSeq + 16, &m, sizeof m);
  std::memcpy(b + detail::kMailboxData, frames[0].data(), h);
  std::memcpy(b + detail::kMailboxData + h, frames[1].data(), m);
  __atomic_store_n(reinterpret_cast<std::uint64_t*>(b + detail::kMailboxSeq),
                   detail::message_number(frames[1]), __ATOMIC_RELEASE);
  const char one = 1;
  (void)!::write(link.peer_doorbell, &one, 1);  // (a full pipe: the peer is awake already)
  ++link.messages_mailed;
  return true;
}

// A message the peer posted in its mailbox since the last look (its header and manifest
// frames, copied out), or nullopt.
std::optional<std::vector<zmq::message_t>> take_from_mailbox(detail::SharedLink& link,
                                                             std::uint64_t& number) {
  const std::byte* b = link.in.base();
  if (b == nullptr) {
    return std::nullopt;
  }
  number = __atomic_load_n(reinterpret_cast<const std::uint64_t*>(b + detail::kMailboxSeq),
                           __ATOMIC_ACQUIRE);
  if (number <= link.mail_seen) {
    return std::nullopt;
  }
  link.mail_seen = number;
  std::uint64_t h = 0, m = 0;
  std::memcpy(&h, b + detail::kMailboxSeq + 8, sizeof h);
  std::memcpy(&m, b + detail::kMailboxSeq + 16, sizeof m);
  std::vector<zmq::message_t> frames;
  if (h > detail::kMailboxCapacity || m > detail::kMailboxCapacity - h) {
    frames.emplace_back();  // refused by decode as a malformed message
    frames.emplace_back();
    return frames;
  }
  frames.emplace_back(b + detail::kMailboxData, h);
  frames.emplace_back(b + detail::kMailboxData + h, m);
  return frames;
}

// Puts a message taken from a mailbox into the queue before any later message of the same
// peer that the socket delivered already (the socket may carry a later one while the
// mailbox's waited to be read).
void queue_in_order(std::deque<Event>& queue, Event e, std::uint64_t number) {
  auto it = queue.begin();
  for (; it != queue.end(); ++it) {
    if (!it->lost && it->peer == e.peer && it->frames.size() >= 2 &&
        detail::message_number(it->frames[1]) > number) {
      break;
    }
  }
  queue.insert(it, std::move(e));
}

// The application thread, with the socket's mutex held: the messages the peer posted in
// its mailbox, into the queue (`peer`: the hub's routing id, "" on a node); the peer counts
// as heard and as having sent them. True if there was one.
bool take_mailbox_messages(detail::SharedLink& link, const std::string& peer, PeerInfo* info,
                           std::deque<Event>& queue) {
  bool any = false;
  std::uint64_t number = 0;
  while (auto frames = take_from_mailbox(link, number)) {
    any = true;
    if (info != nullptr) {
      info->last_seen = Clock::now();
      info->received = std::max(info->received, number);
    }
    Event e;
    e.peer = peer;
    e.key_role = info != nullptr ? info->key_role : v1::ROLE_UNSPECIFIED;
    e.frames = std::move(*frames);
    queue_in_order(queue, std::move(e), number);
  }
  return any;
}

// The send side of both ends: encodes `env` for `link` (acknowledging the peer's messages
// up to `to_ack`) and posts it in the mailbox when it may go there; otherwise returns its
// frames for the socket.
std::optional<std::vector<zmq::message_t>> encode_or_post(detail::SharedLink& link,
                                                          detail::Placements& placed,
                                                          v1::Envelope env, std::uint64_t to_ack) {
  link.to_ack = to_ack;
  const bool mail = link.mailbox_usable();
  auto frames = detail::encode(std::move(env), &link, &placed);
  if (mail && frames.size() == 2 && post_in_mailbox(link, frames)) {
    return std::nullopt;
  }
  ++link.messages_socket;
  return frames;
}

// A link of this channel end: shared memory as configured, this side's wake-up pipe as
// its doorbell.
void set_up_link(detail::SharedLink& link, const ChannelOptions& options, int wake_fd) {
  link.enabled = options.shared_memory;
  link.max_array_bytes = options.max_frame_bytes;
  link.own_pid = static_cast<std::uint32_t>(getpid());
  link.own_doorbell = wake_fd;
}

// What travelled through a link, added to `s`.
void add_stats(TransportStats& s, const detail::SharedLink& link) {
  s.bytes_shared += link.bytes_shared;
  s.bytes_framed += link.bytes_framed;
  s.messages_shared += link.messages_mailed;
  s.messages_socket += link.messages_socket;
}

// The hub's ZAP handler (ZeroMQ's authentication protocol, RFC 27 of the ZeroMQ project):
// ZeroMQ asks it about every CURVE handshake on the hub's context. It accepts only the
// run's node keys and answers with the role bound to the key as the connection's User-Id,
// which every message of that connection then carries (PeerInfo::key_role). A refused key
// gets no connection at all: its bytes never reach the hub's socket.
class ZapHandler {
 public:
  ZapHandler(zmq::context_t& ctx, const std::map<std::string, v1::Role>& keys)
      : sock_(ctx, zmq::socket_type::rep) {
    for (const auto& [z85, role] : keys) {
      std::string raw(32, '\0');
      if (z85.size() != 40 ||
          zmq_z85_decode(reinterpret_cast<std::uint8_t*>(raw.data()), z85.c_str()) == nullptr) {
        throw TransportError("not a CURVE public key (40 Z85 characters): '" +
                             messages::printable(z85) + "'");
      }
      keys_[raw] = role;
    }
    sock_.set(zmq::sockopt::linger, 0);
    sock_.bind("inproc://zeromq.zap.01");
    thread_ = std::thread([this] {
      block_signals();
      serve();
    });
  }
  ~ZapHandler() {
    quit_.store(true);
    thread_.join();
  }
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  [[nodiscard]] std::uint64_t refused() const { return refused_.load(); }

 private:
  void serve() {
    while (!quit_.load()) {
      zmq::pollitem_t item{sock_.handle(), 0, ZMQ_POLLIN, 0};
      if (zmq::poll(&item, 1, std::chrono::milliseconds(100)) <= 0) {
        continue;
      }
      // version, request id, domain, address, routing id, mechanism, credentials...
      std::vector<zmq::message_t> req;
      bool more = true;
      while (more) {
        zmq::message_t m;
        (void)sock_.recv(m, zmq::recv_flags::none);
        more = m.more();
        req.push_back(std::move(m));
      }
      std::string status = "400", text = "key not of this run", user;
      if (req.size() >= 7 && text_of(req[0]) == "1.0" && text_of(req[5]) == "CURVE") {
        if (const auto it = keys_.find(text_of(req[6])); it != keys_.end()) {
          status = "200";
          text = "OK";
          user = std::to_string(static_cast<int>(it->second));
        }
      }
      if (status != "200") {
        refused_.fetch_add(1);
      }
      std::vector<zmq::message_t> reply;
      reply.push_back(frame_of(std::string("1.0")));
      reply.push_back(req.size() >= 2 ? std::move(req[1]) : zmq::message_t());
      reply.push_back(frame_of(status));
      reply.push_back(frame_of(text));
      reply.push_back(frame_of(user));
      reply.push_back(zmq::message_t());
      send_parts(sock_, reply);
    }
  }

  zmq::socket_t sock_;
  std::map<std::string, v1::Role> keys_;  // raw 32-byte public key -> role
  std::thread thread_;
  std::atomic<bool> quit_{false};
  std::atomic<std::uint64_t> refused_{0};
};

// The role a ZAP handler bound to the connection a message came on, from its User-Id.
v1::Role key_role_of(zmq::message_t& m) {
  const char* uid = zmq_msg_gets(m.handle(), "User-Id");
  if (uid == nullptr || *uid == '\0') {
    return v1::ROLE_UNSPECIFIED;
  }
  const int r = std::atoi(uid);
  return v1::Role_IsValid(r) ? static_cast<v1::Role>(r) : v1::ROLE_UNSPECIFIED;
}

// ----------------------------------------------------------------------------------------
class ZmqHub final : public HubChannel {
 public:
  ZmqHub(const std::string& endpoint, const ChannelOptions& options)
      : options_(options), sock_(zmq::socket_type::router) {
    zmq::socket_t& net = sock_.net();
    net.set(zmq::sockopt::router_mandatory, 1);
    const Security& sec = options_.security;
    if (is_tcp(endpoint) && !sec.enabled() && !options_.insecure_tcp) {
      throw TransportError(
          "refusing to bind '" + endpoint +
          "' without keys: anyone who can reach it could join or stop the run. Give the "
          "coupler its key file (--key FILE, written by `wurster keys DIR`; `wurster run` "
          "makes keys itself) or set run.insecure_tcp: true on a network you trust");
    }
    if (options_.max_frame_bytes > 0) {
      net.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(options_.max_frame_bytes));
    }
    if (sec.enabled()) {
      if (sec.nodes.empty()) {
        throw TransportError("coupler keys without any node key: no node could connect");
      }
      zap_ = std::make_unique<ZapHandler>(sock_.context(), sec.nodes);
      net.set(zmq::sockopt::zap_domain, "wurster");
      net.set(zmq::sockopt::curve_server, 1);
      net.set(zmq::sockopt::curve_secretkey, sec.own.secret_key);
    }
    // Failed handshakes (random bytes, a plain client on a CURVE hub, a refused key) are
    // counted from the socket's monitor, read by the liveness thread.
    const std::string monitor =
        "inproc://wurster-monitor-" + std::to_string(reinterpret_cast<std::uintptr_t>(this));
    if (zmq_socket_monitor(net.handle(), monitor.c_str(),
                           ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL |
                               ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
                               ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) == 0) {
      monitor_.emplace(sock_.context(), zmq::socket_type::pair);
      monitor_->set(zmq::sockopt::linger, 0);
      monitor_->connect(monitor);
    }
    try {
      net.bind(endpoint);
    } catch (const zmq::error_t& e) {
      throw TransportError("cannot bind coupler endpoint '" + endpoint + "': " + e.what());
    }
    endpoint_ = net.get(zmq::sockopt::last_endpoint);
    sock_.start(std::chrono::duration<double>(options_.heartbeat_interval_s), [this] {
      read_monitor();
      std::lock_guard<std::mutex> lock(sock_.mutex());
      check();
      beat();
      check();
      return !queue_.empty();
    });
  }

  // The liveness thread uses the members below; it must end before they do.
  // ZeroMQ leaves an ipc endpoint's socket file behind when the socket closes: the hub
  // that bound it removes it (connections made already are not affected).
  ~ZmqHub() override {
    sock_.stop();
    if (endpoint_.rfind("ipc://", 0) == 0 && endpoint_.size() > 6 && endpoint_[6] != '@') {
      ::unlink(endpoint_.c_str() + 6);
    }
  }

  void send(const std::string& peer, v1::Envelope env) override {
    stamp(env, options_);
    std::uint64_t to_ack = 0;
    {
      std::lock_guard<std::mutex> lock(sock_.mutex());
      if (const auto it = peers_.find(peer); it != peers_.end()) {
        to_ack = it->second.received;
      }
    }
    auto frames = encode_or_post(link(peer), placements_[peer], std::move(env), to_ack);
    if (!frames) {
      return;  // posted in the mailbox
    }
    std::vector<zmq::message_t> parts;
    parts.push_back(frame_of(peer));
    parts.push_back(frame_of(kKindMessage));
    for (auto& f : *frames) {
      parts.push_back(std::move(f));
    }
    std::lock_guard<std::mutex> lock(sock_.mutex());
    try {
      send_parts(sock_.net(), parts);
    } catch (const zmq::error_t&) {
      // Unroutable: the peer is gone. Reported as lost by the next check.
      peers_[peer].last_seen = Clock::now() - std::chrono::hours(1);
    }
    check();
  }

  std::optional<Incoming> recv(std::chrono::milliseconds timeout) override {
    last_bad_peer_.clear();
    auto e = next_event(sock_, queue_, timeout, [this] {
      check();
      read_mailboxes();
    });
    if (!e) {
      return std::nullopt;
    }
    if (e->lost) {
      const std::string name = e->name.empty() ? "a node" : e->name;
      std::ostringstream os;
      os << name << " stopped responding: no message or heartbeat for " << e->silent_s
         << " s (limit " << options_.heartbeat_timeout_s << " s); its last completed step was "
         << e->last_step;
      throw PeerLost(e->peer, e->name, e->last_step, e->silent_s, os.str());
    }
    try {
      return Incoming{e->peer, parse_envelope(e->frames, link(e->peer)), e->key_role};
    } catch (const messages::ProtocolError&) {
      last_bad_peer_ = e->peer;
      throw;
    }
  }

  std::span<double> place(const std::string& peer, const std::string& field,
                          std::size_t count) override {
    return detail::place(placements_[peer], &link(peer), field, count);
  }

  void forget(const std::string& peer) override {
    placements_.erase(peer);
    if (const auto it = links_.find(peer); it != links_.end()) {
      add_stats(forgotten_, it->second);
      links_.erase(it);
    }
    std::lock_guard<std::mutex> lock(sock_.mutex());
    peers_.erase(peer);
  }

  void set_last_step(std::uint64_t step) override { last_step_.store(step); }
  [[nodiscard]] std::string endpoint() const override { return endpoint_; }
  [[nodiscard]] std::string last_bad_peer() const override { return last_bad_peer_; }
  [[nodiscard]] Refusals refusals() const override {
    Refusals r;
    r.handshakes_failed = handshakes_failed_.load();
    r.keys_refused = zap_ ? zap_->refused() : 0;
    return r;
  }
  [[nodiscard]] TransportStats stats() const override {
    TransportStats s = forgotten_;
    for (const auto& [peer, l] : links_) {
      add_stats(s, l);
    }
    return s;
  }

 private:
  // The shared-memory link to a peer (application thread only).
  detail::SharedLink& link(const std::string& peer) {
    auto [it, fresh] = links_.try_emplace(peer);
    if (fresh) {
      set_up_link(it->second, options_, sock_.wake_fd());
    }
    return it->second;
  }

  // Liveness thread: counts the failed handshakes the monitor reported.
  void read_monitor() {
    if (!monitor_) {
      return;
    }
    while (true) {
      zmq::message_t event, address;
      if (!monitor_->recv(event, zmq::recv_flags::dontwait)) {
        return;
      }
      if (event.more()) {
        (void)monitor_->recv(address, zmq::recv_flags::none);
      }
      handshakes_failed_.fetch_add(1);
    }
  }

  // Application thread, with the socket's mutex held: the messages the peers posted in
  // their mailboxes, into the queue.
  void read_mailboxes() {
    for (auto& [peer, l] : links_) {
      const auto it = peers_.find(peer);
      (void)take_mailbox_messages(l, peer, it != peers_.end() ? &it->second : nullptr, queue_);
    }
  }

  // With the socket's mutex held: drains the socket into the queue and reports peers
  // silent for longer than the timeout.
  void check() {
    sock_.drain([this](std::vector<zmq::message_t>& parts) {  // [id][kind][payload...]
      if (parts.size() < 3) {
        return;
      }
      const std::string id = text_of(parts[0]);
      PeerInfo& info = peers_[id];
      if (info.key_role == v1::ROLE_UNSPECIFIED) {
        info.key_role = key_role_of(parts[1]);
      }
      if (auto e = take_message(parts, 1, info)) {
        e->peer = id;
        queue_.push_back(std::move(*e));
      }
    });
    for (auto& [id, info] : peers_) {
      const double silent = seconds_since(info.last_seen);
      if (!info.reported && silent > options_.heartbeat_timeout_s) {
        info.reported = true;
        Event e;
        e.lost = true;
        e.peer = id;
        e.name = info.name;
        e.last_step = info.last_step;
        e.silent_s = silent > 3600 ? 0.0 : silent;
        queue_.push_back(std::move(e));
      }
    }
  }

  // With the socket's mutex held: a heartbeat to every peer still alive.
  void beat() {
    const std::string beat = heartbeat_bytes(options_, last_step_.load());
    for (auto& [id, info] : peers_) {
      if (info.reported) {
        continue;
      }
      std::vector<zmq::message_t> out;
      out.push_back(frame_of(id));
      out.push_back(frame_of(kKindHeartbeat));
      out.push_back(frame_of(beat));
      try {
        send_parts(sock_.net(), out);
      } catch (const zmq::error_t&) {
        info.last_seen = Clock::now() - std::chrono::hours(1);
      }
    }
  }

  ChannelOptions options_;
  std::string endpoint_;
  std::atomic<std::uint64_t> last_step_{0};
  std::string last_bad_peer_;
  std::map<std::string, detail::SharedLink> links_;       // application thread only
  std::map<std::string, detail::Placements> placements_;  // application thread only
  TransportStats forgotten_;                              // what went to peers forgotten since
  std::map<std::string, PeerInfo> peers_;                 // with the socket's mutex held
  std::deque<Event> queue_;                               // with the socket's mutex held
  std::atomic<std::uint64_t> handshakes_failed_{0};
  SharedSocket sock_;  // its liveness thread ends before the members above do
  // Sockets on sock_'s context: closed before it (declared after it).
  std::unique_ptr<ZapHandler> zap_;
  std::optional<zmq::socket_t> monitor_;  // liveness thread only (after the constructor)
};

// ----------------------------------------------------------------------------------------
class ZmqNode final : public NodeChannel {
 public:
  ZmqNode(const std::string& endpoint, const ChannelOptions& options)
      : options_(options), sock_(zmq::socket_type::dealer) {
    set_up_link(link_, options_, sock_.wake_fd());
    const Security& sec = options_.security;
    if (sec.enabled()) {
      zmq::socket_t& net = sock_.net();
      net.set(zmq::sockopt::curve_serverkey, sec.coupler_key);
      net.set(zmq::sockopt::curve_publickey, sec.own.public_key);
      net.set(zmq::sockopt::curve_secretkey, sec.own.secret_key);
    }
    if (options_.max_frame_bytes > 0) {
      sock_.net().set(zmq::sockopt::maxmsgsize,
                      static_cast<std::int64_t>(options_.max_frame_bytes));
    }
    try {
      sock_.net().connect(endpoint);
    } catch (const zmq::error_t& e) {
      throw TransportError("cannot connect to coupler endpoint '" + endpoint + "': " + e.what());
    }
    endpoint_ = endpoint;
    coupler_.last_seen = Clock::now();
    sock_.start(std::chrono::duration<double>(options_.heartbeat_interval_s), [this] {
      std::lock_guard<std::mutex> lock(sock_.mutex());
      check();
      std::vector<zmq::message_t> out;
      out.push_back(frame_of(kKindHeartbeat));
      out.push_back(frame_of(heartbeat_bytes(options_, last_step_.load())));
      (void)try_send_parts(sock_.net(), out);  // (no connection now: the next one goes)
      check();
      return !queue_.empty();
    });
  }

  // The liveness thread uses the members below; it must end before they do.
  ~ZmqNode() override { sock_.stop(); }

  void send(v1::Envelope env) override {
    stamp(env, options_);
    std::uint64_t to_ack = 0;
    {
      std::lock_guard<std::mutex> lock(sock_.mutex());
      to_ack = coupler_.received;
    }
    auto frames = encode_or_post(link_, placements_, std::move(env), to_ack);
    if (!frames) {
      return;  // posted in the mailbox
    }
    std::vector<zmq::message_t> parts;
    parts.push_back(frame_of(kKindMessage));
    for (auto& f : *frames) {
      parts.push_back(std::move(f));
    }
    // Queued as soon as the socket has a connection; without one for connect_timeout (the
    // coupler refused the handshake, or is not there) the coupler counts as lost.
    const auto since = Clock::now();
    while (true) {
      {
        std::lock_guard<std::mutex> lock(sock_.mutex());
        if (try_send_parts(sock_.net(), parts)) {
          check();
          return;
        }
      }
      if (seconds_since(since) > options_.connect_timeout_s) {
        std::ostringstream os;
        os << "cannot send to the coupler at " << endpoint_ << ": no connection for "
           << options_.connect_timeout_s << " s";
        if (options_.security.enabled()) {
          os << " (the coupler may have refused this node's key)";
        } else if (is_tcp(endpoint_)) {
          os << " (a coupler on tcp accepts only nodes with the run's key: --key FILE)";
        }
        throw PeerLost("coupler", "", 0, seconds_since(since), os.str());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  std::optional<v1::Envelope> recv(std::chrono::milliseconds timeout) override {
    auto e = next_event(sock_, queue_, timeout, [this] {
      check();
      heard_ = take_mailbox_messages(link_, "", &coupler_, queue_) || heard_;
    });
    if (!e) {
      return std::nullopt;
    }
    if (e->lost) {
      std::ostringstream os;
      if (e->last_step == 0 && e->name.empty()) {
        os << "no coupler answered at " << endpoint_ << " within " << options_.connect_timeout_s
           << " s";
        if (options_.security.enabled()) {
          os << " (or it refused this node's key: is it the key file of this run?)";
        } else if (is_tcp(endpoint_)) {
          os << " (a coupler on tcp accepts only nodes with the run's key: --key FILE)";
        }
      } else {
        os << "the coupler stopped responding: no message or heartbeat for " << e->silent_s
           << " s (limit " << options_.heartbeat_timeout_s << " s)";
      }
      throw PeerLost("coupler", e->name, e->last_step, e->silent_s, os.str());
    }
    return parse_envelope(e->frames, link_);
  }

  std::span<double> place(const std::string& field, std::size_t count) override {
    return detail::place(placements_, &link_, field, count);
  }

  void set_last_step(std::uint64_t step) override { last_step_.store(step); }
  [[nodiscard]] TransportStats stats() const override {
    TransportStats s;
    add_stats(s, link_);
    return s;
  }

 private:
  // With the socket's mutex held: drains the socket into the queue and reports a coupler
  // silent for longer than the timeout (or never heard within the connect timeout).
  void check() {
    sock_.drain([this](std::vector<zmq::message_t>& parts) {  // [kind][payload...]
      if (parts.size() < 2) {
        return;
      }
      heard_ = true;
      if (auto e = take_message(parts, 0, coupler_)) {
        queue_.push_back(std::move(*e));
      }
    });
    const double limit = heard_ ? options_.heartbeat_timeout_s : options_.connect_timeout_s;
    const double silent = seconds_since(coupler_.last_seen);
    if (!coupler_.reported && silent > limit) {
      coupler_.reported = true;
      Event e;
      e.lost = true;
      e.name = heard_ ? (coupler_.name.empty() ? "coupler" : coupler_.name) : "";
      e.last_step = coupler_.last_step;
      e.silent_s = silent;
      queue_.push_back(std::move(e));
    }
  }

  ChannelOptions options_;
  std::string endpoint_;
  std::atomic<std::uint64_t> last_step_{0};
  detail::SharedLink link_;        // application thread only
  detail::Placements placements_;  // application thread only
  PeerInfo coupler_;               // with the socket's mutex held
  bool heard_ = false;             // with the socket's mutex held
  std::deque<Event> queue_;        // with the socket's mutex held
  SharedSocket sock_;              // last: its liveness thread ends before the members above do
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
