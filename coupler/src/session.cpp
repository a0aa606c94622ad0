#include "wurster/coupler/session.hpp"

#include <algorithm>
#include <iostream>

#include "wurster/messages/protocol.hpp"

namespace wurster::coupler {

using namespace std::chrono_literals;

RunSession::RunSession(const config::Config& cfg, transport::HubChannel& hub, std::string run_id)
    : cfg_(cfg), hub_(hub), run_id_(std::move(run_id)) {}

void RunSession::set_clock(std::uint64_t step, double time) {
  step_ = step;
  time_ = time;
  hub_.set_last_step(step);
}

std::string RunSession::name_of(const std::string& peer) const {
  const auto it = names_.find(peer);
  return it == names_.end() ? "unknown process" : it->second;
}

v1::Envelope RunSession::header() const {
  v1::Envelope env;
  env.set_run_id(run_id_);
  env.set_step(step_);
  env.set_time(time_);
  return env;
}

void RunSession::send(v1::Role role, v1::Envelope env) {
  if (rank_count(role) != 1) {
    throw std::logic_error("RunSession::send: " + messages::role_name(role) + " has " +
                           std::to_string(rank_count(role)) + " ranks; send to each");
  }
  send(role, 0, std::move(env));
}

void RunSession::send(v1::Role role, std::uint32_t rank, v1::Envelope env) {
  hub_.send(peers_.at(role).at(rank), std::move(env));
}

std::span<double> RunSession::place(v1::Role role, std::uint32_t rank, const std::string& field,
                                    std::size_t count) {
  return hub_.place(peers_.at(role).at(rank), field, count);
}

std::vector<v1::Role> RunSession::roles() const {
  std::vector<v1::Role> out;
  for (const auto& [role, peer] : peers_) out.push_back(role);
  return out;
}

std::uint32_t RunSession::rank_count(v1::Role role) const {
  const auto it = peers_.find(role);
  return it == peers_.end() ? 0 : static_cast<std::uint32_t>(it->second.size());
}

std::optional<std::pair<v1::Role, std::uint32_t>> RunSession::who(const std::string& peer) const {
  for (const auto& [role, ranks] : peers_) {
    for (std::size_t r = 0; r < ranks.size(); ++r) {
      if (ranks[r] == peer) return std::make_pair(role, static_cast<std::uint32_t>(r));
    }
  }
  return std::nullopt;
}

void RunSession::broadcast_stop(const std::string& reason, bool error) noexcept {
  for (const auto& [role, ranks] : peers_) {
    for (const std::string& peer : ranks) {
      if (peer.empty()) continue;  // a rank that never said hello
      try {
        v1::Envelope env = header();
        if (error) {
          env.mutable_error()->set_code(v1::Error::CODE_PEER_LOST);
          env.mutable_error()->set_message(reason);
        } else {
          env.mutable_shutdown()->set_reason(reason);
        }
        hub_.send(peer, std::move(env));
      } catch (...) {
        // A peer that is gone cannot be told; its heartbeat loss is already reported.
      }
    }
  }
}

// A message of a peer that has not completed the handshake (a stranger, or a node that
// was refused): dropped, the peer forgotten, counted; never fatal, so nobody who can
// reach the endpoint can stop the run. Logged in full for the first 20, then at most one
// line per 10 s, so a flood cannot fill the log.
void RunSession::drop_stranger(const std::string& peer, const std::string& what) {
  constexpr std::uint64_t kStrangersLoggedInFull = 20;
  ++strangers_.dropped;
  hub_.forget(peer);
  const auto now = Clock::now();
  if (strangers_.dropped <= kStrangersLoggedInFull || now - strangers_.last_log >= 10s) {
    std::cerr << "[coupler] dropped a message from a peer that has not completed the "
                 "handshake: "
              << what << " (" << strangers_.dropped << " dropped so far)\n";
    strangers_.last_log = now;
  }
}

// Tells a peer why it was refused (a node started with the wrong build or key learns it);
// it may be gone already.
void RunSession::tell_refused(const std::string& peer, v1::Error::Code code,
                              const std::string& message, const std::string& field) {
  v1::Envelope env = header();
  env.mutable_error()->set_code(code);
  env.mutable_error()->set_message(message);
  env.mutable_error()->set_field(field);
  try {
    hub_.send(peer, std::move(env));
  } catch (...) {
    // Already gone.
  }
}

// Receives one message; translates transport and protocol failures into RunFailure.
// Whatever comes from a peer that has not completed the handshake is dropped (see
// drop_stranger), except a hello during the handshake, which handshake() judges.
std::optional<transport::Incoming> RunSession::recv_checked(const std::atomic<bool>& stop) {
  if (stop.load()) {
    throw Interrupted{};
  }
  try {
    auto in = hub_.recv(100ms);
    if (!in) {
      return in;
    }
    if (!accepted(in->peer)) {
      if (in->env.has_hello() && !handshake_done_) {
        return in;
      }
      std::string what = "sent " + messages::payload_name(in->env);
      if (in->env.has_hello()) {
        what += " for " + messages::role_name(in->env.hello().role()) +
                " after every node of the run had connected";
        tell_refused(in->peer, v1::Error::CODE_ROLE_REFUSED,
                     "coupler refused the hello: every node of the run has connected");
      } else {
        what += " before a hello";
        if (in->env.has_error()) {
          what += ": " + messages::printable(in->env.error().message());
        }
      }
      drop_stranger(in->peer, what);
      return std::nullopt;
    }
    if (in->env.has_error()) {
      throw RunFailure{name_of(in->peer), in->env.step(),
                       messages::printable(in->env.error().message()), kFailure};
    }
    return in;
  } catch (const transport::PeerLost& e) {
    if (!accepted(e.peer_id())) {
      hub_.forget(e.peer_id());  // a stranger that went quiet: nothing to stop
      return std::nullopt;
    }
    throw RunFailure{name_of(e.peer_id()), e.last_step(), e.what(), kPeerLost};
  } catch (const messages::ProtocolError& e) {
    const std::string bad = hub_.last_bad_peer();
    const auto code = e.field() == "envelope.protocol_version" ? v1::Error::CODE_VERSION_MISMATCH
                                                               : v1::Error::CODE_BAD_MESSAGE;
    const std::string refused = std::string("coupler refused the message: ") + e.what();
    if (!accepted(bad)) {
      if (!bad.empty()) {
        tell_refused(bad, code, refused, e.field());
      }
      drop_stranger(bad, std::string("refused: ") + e.what());
      return std::nullopt;
    }
    tell_refused(bad, code, refused, e.field());
    throw RunFailure{names_.at(bad), step_, std::string("message refused: ") + e.what(), kFailure};
  }
}

v1::Envelope RunSession::await(v1::Role role, v1::Envelope::PayloadCase expected,
                               const std::atomic<bool>& stop) {
  return std::move(await_all({{role, expected}}, stop)[role]);
}

std::map<v1::Role, v1::Envelope> RunSession::await_all(const std::vector<Awaited>& want,
                                                       const std::atomic<bool>& stop) {
  for (const auto& [role, payload] : want) {
    if (rank_count(role) != 1) {
      throw std::logic_error("RunSession::await_all: " + messages::role_name(role) + " has " +
                             std::to_string(rank_count(role)) + " ranks; use await_ranks");
    }
  }
  std::map<v1::Role, v1::Envelope> out;
  for (auto& [role, replies] : await_ranks(want, stop)) out[role] = std::move(replies[0]);
  return out;
}

std::map<v1::Role, std::vector<v1::Envelope>> RunSession::await_ranks(
    const std::vector<Awaited>& want, const std::atomic<bool>& stop) {
  std::map<v1::Role, std::vector<v1::Envelope>> got;
  std::set<std::pair<v1::Role, std::uint32_t>> have;
  std::size_t expected = 0;
  for (const auto& [role, payload] : want) {
    got[role].resize(rank_count(role));
    expected += rank_count(role);
  }
  while (have.size() < expected) {
    auto in = recv_checked(stop);
    if (!in) {
      continue;
    }
    bool matched = false;
    const auto from = who(in->peer);
    for (const auto& [role, payload] : want) {
      if (from && from->first == role && in->env.payload_case() == payload &&
          have.insert(*from).second) {
        got[role][from->second] = std::move(in->env);
        matched = true;
        break;
      }
    }
    if (!matched) {
      std::string waiting;
      for (const auto& [role, payload] : want) {
        waiting += (waiting.empty() ? "" : " and ") + messages::role_name(role);
      }
      throw RunFailure{
          name_of(in->peer), in->env.step(),
          "unexpected " + messages::payload_name(in->env) + " message while waiting for " + waiting,
          kFailure};
    }
  }
  return got;
}

bool RunSession::all_ready(const std::set<v1::Role>& expected,
                           const std::map<v1::Role, std::set<std::uint32_t>>& ready) const {
  for (const v1::Role r : expected) {
    const auto it = ready.find(r);
    if (rank_count(r) == 0 || it == ready.end() || it->second.size() < rank_count(r)) {
      return false;
    }
  }
  return true;
}

ReadyData RunSession::handshake(const std::atomic<bool>& stop, const std::string& restart_dir) {
  std::set<v1::Role> expected{v1::ROLE_DEM, v1::ROLE_CFD};
  if (cfg_.get_bool("drying.enabled")) {
    expected.insert(v1::ROLE_DRYING);
  }
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(cfg_.get_double("run.connect_timeout")));
  ReadyData out;
  // Hellos and readies interleave: a fast node may be ready before a slow one says hello.
  std::map<v1::Role, std::set<std::uint32_t>> ready;
  while (!all_ready(expected, ready)) {
    if (Clock::now() > deadline) {
      std::string missing;
      for (auto r : expected) {
        const std::size_t have = ready.count(r) != 0 ? ready.at(r).size() : 0;
        if (rank_count(r) > 1 && have < rank_count(r)) {
          missing += (missing.empty() ? "" : ", ") + messages::role_name(r) + " (" +
                     std::to_string(have) + " of " + std::to_string(rank_count(r)) +
                     " ranks ready)";
        } else if (have == 0) {
          missing += (missing.empty() ? "" : ", ") + messages::role_name(r);
        }
      }
      throw RunFailure{missing, 0,
                       "did not connect and get ready within run.connect_timeout = " +
                           std::to_string(cfg_.get_double("run.connect_timeout")) + " s",
                       kPeerLost};
    }
    auto in = recv_checked(stop);
    if (!in) {
      continue;
    }
    if (in->env.has_ready()) {
      const auto from = who(in->peer);
      if (!from) {  // (recv_checked passes nothing else of peers not accepted)
        throw RunFailure{name_of(in->peer), 0, "sent ready before hello", kFailure};
      }
      if (!ready[from->first].insert(from->second).second) {
        throw RunFailure{name_of(in->peer), 0, "said ready twice", kFailure};
      }
      accept_ready(from->first, from->second, in->env, out);
      continue;
    }
    if (!in->env.has_hello()) {
      throw RunFailure{name_of(in->peer), 0,
                       "sent " + messages::payload_name(in->env) + " during the handshake",
                       kFailure};
    }
    if (accepted(in->peer)) {
      throw RunFailure{name_of(in->peer), 0, "said hello twice", kFailure};
    }
    judge_hello(*in, expected, restart_dir);
  }
  handshake_done_ = true;
  return out;
}

std::string RunSession::rank_refusal(v1::Role role, const v1::Hello& hello) const {
  // A node of an older build sends no rank count (0): one rank.
  const std::uint32_t count = std::max<std::uint32_t>(hello.rank_count(), 1);
  const std::string name = messages::role_name(role);
  if (hello.rank() >= count) {
    return "its rank " + std::to_string(hello.rank()) + " is not below its rank_count " +
           std::to_string(count);
  }
  if (count > 1 && role != v1::ROLE_DEM && role != v1::ROLE_CFD) {
    return "hello.rank_count " + std::to_string(count) +
           ": only the DEM and the gas run over several ranks (dem.ranks, cfd.ranks)";
  }
  const auto it = peers_.find(role);
  if (it == peers_.end()) {
    return "";
  }
  if (it->second.size() != count) {
    return "it says " + std::to_string(count) + " ranks, but the " + name +
           " that connected first said " + std::to_string(it->second.size());
  }
  if (!it->second[hello.rank()].empty()) {
    return count > 1
               ? "rank " + std::to_string(hello.rank()) + " of " + name + " is already connected"
               : "a " + name + " is already connected";
  }
  return "";
}

void RunSession::judge_hello(const transport::Incoming& in, const std::set<v1::Role>& expected,
                             const std::string& restart_dir) {
  const v1::Hello& hello = in.env.hello();
  const v1::Role role = hello.role();
  const std::string name = messages::role_name(role);
  v1::Envelope reply = header();
  // A role (a rank of it) is taken by the first hello for it; with keys (tcp), only by a peer
  // whose key is bound to the role. A hello for a taken one is refused, never a take-over.
  std::string why;
  if (expected.count(role) == 0) {
    why = name + " is not enabled in this run";
  } else if (in.key_role != v1::ROLE_UNSPECIFIED && in.key_role != role) {
    why = "its key is the key of " + messages::role_name(in.key_role);
  } else {
    why = rank_refusal(role, hello);
  }
  if (!why.empty()) {
    tell_refused(in.peer, v1::Error::CODE_ROLE_REFUSED, "coupler refused " + name + ": " + why);
    drop_stranger(in.peer, "hello for " + name + " (pid " + std::to_string(hello.pid()) +
                               ") refused: " + why);
    return;
  }
  const std::uint32_t count = std::max<std::uint32_t>(hello.rank_count(), 1);
  auto& ranks = peers_[role];
  ranks.resize(count);
  ranks[hello.rank()] = in.peer;
  names_[in.peer] =
      in.env.sender_name().empty() ? name : messages::printable(in.env.sender_name(), 64);
  std::cerr << "[coupler] " << names_[in.peer] << " connected (pid " << hello.pid() << " on "
            << messages::printable(hello.host(), 256)
            << (count > 1
                    ? ", rank " + std::to_string(hello.rank()) + " of " + std::to_string(count)
                    : "")
            << (in.key_role != v1::ROLE_UNSPECIFIED ? ", with its key" : "") << ")\n";
  auto* w = reply.mutable_welcome();
  w->set_config_yaml(cfg_.to_yaml());
  w->set_heartbeat_interval(cfg_.get_double("run.heartbeat_interval"));
  w->set_heartbeat_timeout(cfg_.get_double("run.heartbeat_timeout"));
  if (!restart_dir.empty()) {
    w->set_restart_directory(restart_dir);
  }
  hub_.send(in.peer, std::move(reply));
}

void RunSession::accept_ready(v1::Role role, std::uint32_t rank, const v1::Envelope& env,
                              ReadyData& out) {
  if (role == v1::ROLE_DEM) {
    if (!env.ready().has_particles()) {
      throw RunFailure{"dem-node", 0, "ready without initial particles", kFailure};
    }
    if (out.dem_ranks.size() <= rank) out.dem_ranks.resize(rank + 1);
    out.dem_ranks[rank] = env.ready().particles();
  } else if (role == v1::ROLE_CFD) {
    if (!env.ready().has_gas()) {
      throw RunFailure{"cfd-node", 0, "ready without initial gas fields", kFailure};
    }
    // Put together (several ranks) and taken apart by CfdLink::start.
    if (out.cfd_ranks.size() <= rank) out.cfd_ranks.resize(rank + 1);
    out.cfd_ranks[rank] = env.ready().gas();
  } else if (role == v1::ROLE_DRYING) {
    // The coupler reads none of the drying model's keys: the node tells what it carries.
    if (!env.ready().has_drying() || !env.ready().drying().has_report()) {
      throw RunFailure{"drying-node", 0,
                       "ready without drying_state.report (what its drying model carries; a "
                       "drying-node of an older build?)",
                       kFailure};
    }
    out.drying = env.ready().drying().report();
  }
}

}  // namespace wurster::coupler
