#pragma once
// The run session: the peers of the run (the handshake, who is who), the clock stamped on
// every message, and receiving with the protocol's rules (strangers dropped, a node's
// error or silence turned into a RunFailure naming it).

#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/coupler/run_failure.hpp"
#include "wurster/transport/channel.hpp"

namespace wurster::coupler {

/// What the nodes said in their Ready messages.
struct ReadyData {
  /// dem-node's initial particles, one state per DEM rank (by rank; one without ranks).
  std::vector<v1::ParticleState> dem_ranks;
  /// cfd-node's Ready gas, one per gas rank (by rank; one without ranks), as sent.
  std::vector<v1::GasFields> cfd_ranks;
  /// The initial gas on the whole grid (solid_cell moved to open_cells): CfdLink::start.
  v1::GasFields gas;
  /// [cells] 1 = gas, 0 = solid, as cfd-node reports them; empty = no solid cells.
  std::vector<std::uint8_t> open_cells;
  /// The faces between gas cells that a wall blocks (GasFields.wall_face), ascending.
  std::vector<std::uint32_t> wall_faces;
  /// The gas solver transports heat and vapour (GasFields.transports_scalars).
  bool transports_scalars = false;
  /// The air the gas solver lets in (GasFields.inlet_temperature, .inlet_vapour_fraction).
  double inlet_temperature = 0, inlet_vapour_fraction = 0;
  /// What drying-node's model carries (DryingState.report; empty when drying is off).
  v1::DryingReport drying;
};

/// One reply awaited: from every rank of a role, with a payload.
using Awaited = std::pair<v1::Role, v1::Envelope::PayloadCase>;

class RunSession {
 public:
  RunSession(const config::Config& cfg, transport::HubChannel& hub, std::string run_id);

  /// Hello and ready of every enabled node (dem, cfd, drying when drying.enabled), in any
  /// interleaving; `restart_dir` ("" = fresh run) goes into every Welcome. A role's rank
  /// count is what its first hello says (Hello.rank_count; the DEM and the gas may have
  /// several):
  /// the handshake ends when every rank of every role is ready.
  ReadyData handshake(const std::atomic<bool>& stop, const std::string& restart_dir);

  /// The clock: the step and time stamped on every message and reported in heartbeats.
  void set_clock(std::uint64_t step, double time);
  [[nodiscard]] std::uint64_t step() const { return step_; }
  [[nodiscard]] double time() const { return time_; }

  /// An envelope with the run id, step and time filled in.
  [[nodiscard]] v1::Envelope header() const;
  /// Sends to the one process of a role that has one rank (std::logic_error otherwise).
  void send(v1::Role role, v1::Envelope env);
  /// Sends to rank `rank` of a role.
  void send(v1::Role role, std::uint32_t rank, v1::Envelope env);
  /// HubChannel::place for the next message to rank `rank` of `role`.
  std::span<double> place(v1::Role role, std::uint32_t rank, const std::string& field,
                          std::size_t count);
  std::span<double> place(v1::Role role, const std::string& field, std::size_t count) {
    return place(role, 0, field, count);
  }
  /// Waits for one reply from every rank of each listed role, in whatever order they come;
  /// the replies by role, each by rank. Anything else is a RunFailure naming its sender.
  std::map<v1::Role, std::vector<v1::Envelope>> await_ranks(const std::vector<Awaited>& want,
                                                            const std::atomic<bool>& stop);
  /// The same for roles of one rank each: one reply per role.
  std::map<v1::Role, v1::Envelope> await_all(const std::vector<Awaited>& want,
                                             const std::atomic<bool>& stop);
  v1::Envelope await(v1::Role role, v1::Envelope::PayloadCase expected,
                     const std::atomic<bool>& stop);
  /// Tells every connected node to stop now (error) or to finish (shutdown).
  void broadcast_stop(const std::string& reason, bool error) noexcept;

  /// Roles connected, in order.
  [[nodiscard]] std::vector<v1::Role> roles() const;
  /// Ranks of a connected role (1 but for a DEM or a gas over several ranks).
  [[nodiscard]] std::uint32_t rank_count(v1::Role role) const;
  /// Messages dropped so far from peers that had not completed the handshake.
  [[nodiscard]] std::uint64_t dropped() const { return strangers_.dropped; }

 private:
  [[nodiscard]] std::string name_of(const std::string& peer) const;
  [[nodiscard]] bool accepted(const std::string& peer) const { return names_.count(peer) != 0; }
  void drop_stranger(const std::string& peer, const std::string& what);
  void tell_refused(const std::string& peer, v1::Error::Code code, const std::string& message,
                    const std::string& field = {});
  std::optional<transport::Incoming> recv_checked(const std::atomic<bool>& stop);
  // A hello during the handshake: accepted (Welcome sent) or refused (dropped).
  void judge_hello(const transport::Incoming& in, const std::set<v1::Role>& expected,
                   const std::string& restart_dir);
  // Why a hello's rank cannot be taken ("" when it can).
  [[nodiscard]] std::string rank_refusal(v1::Role role, const v1::Hello& hello) const;
  // The (role, rank) of an accepted peer.
  [[nodiscard]] std::optional<std::pair<v1::Role, std::uint32_t>> who(
      const std::string& peer) const;
  // Every rank of every expected role is ready.
  [[nodiscard]] bool all_ready(const std::set<v1::Role>& expected,
                               const std::map<v1::Role, std::set<std::uint32_t>>& ready) const;
  static void accept_ready(v1::Role role, std::uint32_t rank, const v1::Envelope& env,
                           ReadyData& out);

  const config::Config& cfg_;
  transport::HubChannel& hub_;
  std::string run_id_;
  std::map<v1::Role, std::vector<std::string>> peers_;  // role -> routing id by rank ("": none yet)
  std::map<std::string, std::string> names_;  // routing id -> name (printable), once accepted
  bool handshake_done_ = false;               // every enabled role has said hello and is ready
  struct Strangers {                          // messages dropped from peers not (yet) accepted
    std::uint64_t dropped = 0;
    Clock::time_point last_log{};
  } strangers_;
  std::uint64_t step_ = 0;
  double time_ = 0.0;
};

}  // namespace wurster::coupler
