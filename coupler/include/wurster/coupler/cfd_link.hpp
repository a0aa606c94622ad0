#pragma once
// The gas over one rank or several (cfd-node under mpirun, cfd.ranks; docs/parallel-cfd.md):
// every rank is a peer of its own that owns whole z-planes of the grid (its Ready says
// which: GasFields.planes). The coupler keeps the whole-grid gas it has always had, so the
// mapping, the interpolation and the output do not change: it deals each rank the cells of
// its planes of every CfdAdvance and puts the ranks' GasFields together into whole-grid
// arrays. No gather through a rank: each rank's message goes straight between it and the
// coupler.

#include <cstdint>
#include <string>
#include <vector>

#include "wurster/coupler/session.hpp"

namespace wurster::coupler {

class CfdLink {
 public:
  explicit CfdLink(RunSession& session) : session_(session) {}

  /// Ranks of the gas solver (as its hellos said).
  [[nodiscard]] std::uint32_t ranks() const { return session_.rank_count(v1::ROLE_CFD); }

  /// The ranks' Ready gas (ready.cfd_ranks, by rank) as one on the whole grid, into
  /// ready.gas, with what the Ready alone carries moved into ready (open_cells, wall_faces,
  /// transports_scalars, the inlet air). Several ranks: their planes must tile the grid in
  /// rank order (RunFailure naming the rank otherwise); they are each rank's from now on.
  void start(ReadyData& ready);

  /// Sends `request` (a cfd_advance on the whole grid): one rank gets it as it is; with
  /// several each gets the cells of its planes of every per-cell array (written straight
  /// into its channel's room) and its planes.
  void send(v1::Envelope request);

  /// The ranks' gas_fields replies (by rank) as one: one rank, its reply untouched; several,
  /// every per-cell array on the whole grid (each rank's planes where they belong), the
  /// balance of rank 0 (the whole gas's), the largest busy_seconds and per phase the largest
  /// time of the ranks (the step waits for the slowest).
  v1::Envelope merge(std::vector<v1::Envelope> replies);

  /// Several ranks: one line per rank for the log at the end, its planes and the bytes of
  /// per-cell arrays sent to it and received from it per coupling step; "" for one rank.
  [[nodiscard]] std::string summary() const;

 private:
  // The ranks' pieces into rank 0's message (moved to `whole`), checked against their planes.
  void join(std::vector<v1::GasFields*> pieces, std::uint64_t step);

  RunSession& session_;
  std::vector<v1::PlaneRange> planes_;  // per rank, as its Ready said
  v1::GridDescriptor grid_;
  std::uint64_t cells_per_plane_ = 0, cells_ = 0;
  // Traffic, per rank: bytes of per-cell arrays sent and received, and the steps they cover.
  std::vector<std::uint64_t> sent_bytes_, received_bytes_;
  std::uint64_t steps_sent_ = 0, steps_received_ = 0;
};

}  // namespace wurster::coupler
