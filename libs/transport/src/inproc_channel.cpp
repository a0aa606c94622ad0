// In-process channels for tests: queues under one mutex. A side that is destroyed is
// reported to the other as PeerLost, as a crashed process would be over ZeroMQ.
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>

#include "frames.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/transport/channel.hpp"

namespace wurster::transport {
namespace {

struct Event {
  bool lost = false;
  std::size_t from = 0;  // node index (hub queue only)
  v1::Envelope env;
};

struct Shared {
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<Event> hub_queue;
  std::vector<std::deque<Event>> node_queues;
  std::vector<bool> node_alive;
  std::vector<std::string> node_names;
  std::vector<std::uint64_t> node_steps;
  bool hub_alive = true;
  std::uint64_t hub_step = 0;
};

void stamp(v1::Envelope& env, const ChannelOptions& o) {
  env.set_protocol_version(o.protocol_version != 0 ? o.protocol_version
                                                   : messages::kProtocolVersion);
  env.set_sender_role(o.role);
  env.set_sender_name(o.name);
}

template <typename Pred>
bool wait_for(std::unique_lock<std::mutex>& lock, std::condition_variable& cv,
              std::chrono::milliseconds timeout, Pred pred) {
  return cv.wait_for(lock, timeout, pred);
}

class InprocHub final : public HubChannel {
 public:
  InprocHub(std::shared_ptr<Shared> shared, ChannelOptions options)
      : shared_(std::move(shared)), options_(std::move(options)) {}
  ~InprocHub() override {
    std::lock_guard lock(shared_->mutex);
    shared_->hub_alive = false;
    for (auto& q : shared_->node_queues) {
      q.push_back(Event{true, 0, {}});
    }
    shared_->cv.notify_all();
  }

  void send(const std::string& peer, v1::Envelope env) override {
    stamp(env, options_);
    (void)detail::attach_placed(env, placements_[peer]);  // (no segment: all in memory)
    const std::size_t i = std::stoul(peer);
    std::lock_guard lock(shared_->mutex);
    if (i >= shared_->node_alive.size() || !shared_->node_alive[i]) {
      throw PeerLost(peer, i < shared_->node_names.size() ? shared_->node_names[i] : "", 0, 0.0,
                     "peer " + peer + " is not connected");
    }
    shared_->node_queues[i].push_back(Event{false, 0, std::move(env)});
    shared_->cv.notify_all();
  }

  std::optional<Incoming> recv(std::chrono::milliseconds timeout) override {
    last_bad_peer_.clear();
    std::unique_lock lock(shared_->mutex);
    if (!wait_for(lock, shared_->cv, timeout, [&] { return !shared_->hub_queue.empty(); })) {
      return std::nullopt;
    }
    Event ev = std::move(shared_->hub_queue.front());
    shared_->hub_queue.pop_front();
    const std::string peer = std::to_string(ev.from);
    if (ev.lost) {
      const auto& name = shared_->node_names[ev.from];
      throw PeerLost(peer, name, shared_->node_steps[ev.from], 0.0,
                     name +
                         " stopped responding (in-process channel closed); its last "
                         "completed step was " +
                         std::to_string(shared_->node_steps[ev.from]));
    }
    try {
      messages::validate(ev.env);
    } catch (const messages::ProtocolError&) {
      last_bad_peer_ = peer;
      throw;
    }
    return Incoming{peer, std::move(ev.env)};
  }

  std::span<double> place(const std::string& peer, const std::string& field,
                          std::size_t count) override {
    return detail::place(placements_[peer], nullptr, field, count);
  }

  void forget(const std::string& /*peer*/) override {}
  void set_last_step(std::uint64_t step) override {
    std::lock_guard lock(shared_->mutex);
    shared_->hub_step = step;
  }
  [[nodiscard]] std::string endpoint() const override { return "inproc"; }
  [[nodiscard]] std::string last_bad_peer() const override { return last_bad_peer_; }

 private:
  std::shared_ptr<Shared> shared_;
  ChannelOptions options_;
  std::string last_bad_peer_;
  std::map<std::string, detail::Placements> placements_;
};

class InprocNode final : public NodeChannel {
 public:
  InprocNode(std::shared_ptr<Shared> shared, std::size_t index, ChannelOptions options)
      : shared_(std::move(shared)), index_(index), options_(std::move(options)) {}
  ~InprocNode() override {
    std::lock_guard lock(shared_->mutex);
    shared_->node_alive[index_] = false;
    shared_->hub_queue.push_back(Event{true, index_, {}});
    shared_->cv.notify_all();
  }

  void send(v1::Envelope env) override {
    stamp(env, options_);
    (void)detail::attach_placed(env, placements_);  // (no segment: all in memory)
    std::lock_guard lock(shared_->mutex);
    shared_->hub_queue.push_back(Event{false, index_, std::move(env)});
    shared_->cv.notify_all();
  }

  std::optional<v1::Envelope> recv(std::chrono::milliseconds timeout) override {
    std::unique_lock lock(shared_->mutex);
    auto& q = shared_->node_queues[index_];
    if (!wait_for(lock, shared_->cv, timeout, [&] { return !q.empty(); })) {
      return std::nullopt;
    }
    Event ev = std::move(q.front());
    q.pop_front();
    if (ev.lost) {
      throw PeerLost("coupler", "coupler", shared_->hub_step, 0.0,
                     "the coupler stopped responding (in-process channel closed)");
    }
    messages::validate(ev.env);
    return std::move(ev.env);
  }

  std::span<double> place(const std::string& field, std::size_t count) override {
    return detail::place(placements_, nullptr, field, count);
  }

  void set_last_step(std::uint64_t step) override {
    std::lock_guard lock(shared_->mutex);
    shared_->node_steps[index_] = step;
  }

 private:
  std::shared_ptr<Shared> shared_;
  std::size_t index_;
  ChannelOptions options_;
  detail::Placements placements_;
};

}  // namespace

InprocNetwork make_inproc_network(std::size_t node_count, const ChannelOptions& hub_options,
                                  const std::vector<ChannelOptions>& node_options) {
  auto shared = std::make_shared<Shared>();
  shared->node_queues.resize(node_count);
  shared->node_alive.assign(node_count, true);
  shared->node_steps.assign(node_count, 0);
  InprocNetwork net;
  net.hub = std::make_unique<InprocHub>(shared, hub_options);
  for (std::size_t i = 0; i < node_count; ++i) {
    const ChannelOptions o = i < node_options.size() ? node_options[i] : ChannelOptions{};
    shared->node_names.push_back(o.name);
    net.nodes.push_back(std::make_unique<InprocNode>(shared, i, o));
  }
  return net;
}

}  // namespace wurster::transport
