#pragma once
// Message channels between the coupler and the nodes.
//
// The coupler owns a HubChannel (it binds an endpoint); each node owns a NodeChannel (it
// connects). Both sides heartbeat from a background thread, so a peer that crashes or
// hangs (SIGSTOP, deadlock in its I/O) is reported as PeerLost within heartbeat_timeout,
// whatever the application thread is doing. Every receive takes a deadline. Received
// envelopes are version-checked and validated (array lengths against counts) before they
// reach the application: a bad message throws messages::ProtocolError naming the field.
// ZeroMQ is an implementation detail of the .cpp files; it never appears here.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "wurster/v1/wurster.pb.h"

namespace wurster::transport {

/// Transport failure (cannot bind/connect, socket error); message names the endpoint.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A peer stopped sending anything (no heartbeat) for longer than heartbeat_timeout, or
/// never appeared within connect_timeout.
class PeerLost : public TransportError {
 public:
  PeerLost(std::string peer_id, std::string peer_name, std::uint64_t last_step, double silent_s,
           const std::string& message);
  /// Opaque routing id of the peer (hub side) or "coupler" (node side).
  [[nodiscard]] const std::string& peer_id() const { return peer_id_; }
  /// Process name the peer gave in its messages, e.g. "dem-node", or "" if never heard.
  [[nodiscard]] const std::string& peer_name() const { return peer_name_; }
  /// Last coupling step the peer reported complete.
  [[nodiscard]] std::uint64_t last_step() const { return last_step_; }
  /// Seconds since the peer was last heard.
  [[nodiscard]] double silent_s() const { return silent_s_; }

 private:
  std::string peer_id_;
  std::string peer_name_;
  std::uint64_t last_step_;
  double silent_s_;
};

/// A CURVE key pair (ZeroMQ's Z85 text, 40 characters each).
struct KeyPair {
  std::string public_key;
  std::string secret_key;
};

/// Authentication and encryption of a channel with ZeroMQ's CURVE (elliptic-curve
/// handshake and per-message encryption, RFC 26 of the ZeroMQ project). Without keys a
/// channel is plain ZeroMQ, which the hub allows on ipc (an owner-only socket file) and on
/// tcp only with ChannelOptions::insecure_tcp.
struct Security {
  KeyPair own;              ///< this process's key pair; empty: no CURVE
  std::string coupler_key;  ///< node side: the coupler's public key
  /// Hub side: the node public keys the hub accepts, each bound to the one role it may
  /// play; a connection with any other key is refused in the handshake (ZAP).
  std::map<std::string, v1::Role> nodes;
  [[nodiscard]] bool enabled() const { return !own.secret_key.empty(); }
};

/// Settings common to both ends.
struct ChannelOptions {
  v1::Role role = v1::ROLE_UNSPECIFIED;  ///< role of this process (stamped on every send)
  std::string name;                      ///< process name, e.g. "dem-node"
  double heartbeat_interval_s = 0.2;     ///< how often to send a heartbeat
  double heartbeat_timeout_s = 2.0;      ///< silence after which a peer is lost
  double connect_timeout_s = 30.0;       ///< node side: first contact must come within this
  std::uint32_t protocol_version = 0;    ///< 0: this build's; other values only to test refusals
  /// Offer a shared-memory segment for large arrays and read the peer's: used only once the
  /// peer has shown it can read it (same host, same PID namespace); frames otherwise.
  bool shared_memory = true;
  Security security;  ///< CURVE keys (see Security); none by default
  /// Hub side: allow a tcp bind without keys (run.insecure_tcp); otherwise refused.
  bool insecure_tcp = false;
  /// Largest frame accepted from a peer (ZMQ_MAXMSGSIZE; 0: no limit). A peer that sends a
  /// larger one is disconnected before its bytes are read or stored.
  std::uint64_t max_frame_bytes = 0;
};

/// Connections the hub refused before they could send anything (counted, never fatal).
struct Refusals {
  std::uint64_t handshakes_failed = 0;  ///< ZMTP/CURVE handshakes that failed (any cause)
  std::uint64_t keys_refused = 0;       ///< CURVE keys that are not the run's (ZAP)
};

/// What the large arrays of the sent messages went through, in bytes.
struct TransportStats {
  std::uint64_t bytes_shared = 0;     ///< through a shared-memory segment
  std::uint64_t bytes_framed = 0;     ///< as socket frames
  std::uint64_t messages_shared = 0;  ///< messages sent through a segment's mailbox
  std::uint64_t messages_socket = 0;  ///< messages sent through the socket
};

/// Node side: one connection to the coupler.
class NodeChannel {
 public:
  virtual ~NodeChannel() = default;
  /// Sends an envelope; protocol_version, sender_role and sender_name are filled in.
  virtual void send(v1::Envelope env) = 0;
  /// Room for the `count` values of a repeated double field of the next message sent
  /// (`field`: its path from the envelope, e.g. "particle_state.position"; the field itself
  /// is left empty in the envelope), valid until that send(). On one host it is the memory
  /// the peer copies the arrays from, so that send() copies nothing; otherwise send() puts
  /// the values into the field. Dropped if the next message has no such field. Throws
  /// std::invalid_argument if `field` is no repeated double field.
  virtual std::span<double> place(const std::string& field, std::size_t count) = 0;
  /// Next application message within `timeout`, or nullopt on timeout. Throws PeerLost if
  /// the coupler went silent, messages::ProtocolError for an invalid message.
  virtual std::optional<v1::Envelope> recv(std::chrono::milliseconds timeout) = 0;
  /// Step reported in this side's heartbeats.
  virtual void set_last_step(std::uint64_t step) = 0;
  /// Bytes of large arrays sent so far, by path.
  [[nodiscard]] virtual TransportStats stats() const { return {}; }
};

/// A message received by the hub, with the peer that sent it.
struct Incoming {
  std::string peer;  ///< opaque routing id; pass back to send()
  v1::Envelope env;  ///< validated envelope
  /// With CURVE: the role the peer's key is bound to (Security::nodes); else unspecified.
  v1::Role key_role = v1::ROLE_UNSPECIFIED;
};

/// Coupler side: any number of peers.
class HubChannel {
 public:
  virtual ~HubChannel() = default;
  /// Sends an envelope to one peer (stamped like NodeChannel::send). Throws PeerLost if the
  /// peer is not connected.
  virtual void send(const std::string& peer, v1::Envelope env) = 0;
  /// NodeChannel::place for the next message to `peer`.
  virtual std::span<double> place(const std::string& peer, const std::string& field,
                                  std::size_t count) = 0;
  /// Next application message from any peer within `timeout`, or nullopt. Throws PeerLost
  /// when a peer that has been heard goes silent; ProtocolError for an invalid message
  /// (the offending peer is then available from last_bad_peer()).
  virtual std::optional<Incoming> recv(std::chrono::milliseconds timeout) = 0;
  /// Stops liveness tracking of a peer (after an orderly goodbye).
  virtual void forget(const std::string& peer) = 0;
  /// Step reported in this side's heartbeats.
  virtual void set_last_step(std::uint64_t step) = 0;
  /// The endpoint actually bound (a tcp port of 0 or * resolved to the real port).
  [[nodiscard]] virtual std::string endpoint() const = 0;
  /// Peer whose message failed validation in the last recv, or "".
  [[nodiscard]] virtual std::string last_bad_peer() const = 0;
  /// Bytes of large arrays sent so far (to all peers), by path.
  [[nodiscard]] virtual TransportStats stats() const { return {}; }
  /// Connections refused by the transport so far.
  [[nodiscard]] virtual Refusals refusals() const { return {}; }
};

/// Binds a ZeroMQ hub at endpoint ("tcp://*:5555", "tcp://127.0.0.1:0", "ipc:///tmp/x").
/// Throws TransportError for a tcp endpoint without keys unless options.insecure_tcp.
[[nodiscard]] std::unique_ptr<HubChannel> bind_hub(const std::string& endpoint,
                                                   const ChannelOptions& options);
/// Connects a ZeroMQ node channel to a hub's endpoint.
[[nodiscard]] std::unique_ptr<NodeChannel> connect_node(const std::string& endpoint,
                                                        const ChannelOptions& options);

/// In-process hub and nodes for tests: same semantics (validation, PeerLost when the other
/// side is destroyed), no sockets, no threads.
struct InprocNetwork {
  std::unique_ptr<HubChannel> hub;                  ///< the coupler's side
  std::vector<std::unique_ptr<NodeChannel>> nodes;  ///< one per requested node
};
/// Builds a hub and `node_count` connected nodes.
[[nodiscard]] InprocNetwork make_inproc_network(std::size_t node_count,
                                                const ChannelOptions& hub_options,
                                                const std::vector<ChannelOptions>& node_options);

}  // namespace wurster::transport
