#pragma once
// cfd-node's protocol side: the gas backend of cfd.backend behind the node runtime, serving
// CfdAdvance requests with GasFields replies.

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "wurster/cfd/backend.hpp"
#include "wurster/cfd/cell_ranks.hpp"
#include "wurster/cfd/slab_comm.hpp"
#include "wurster/node/node_runtime.hpp"

namespace wurster::cfd {

/// The backend named by cfd.backend (ConfigError naming the key and the valid names for an
/// unknown one).
[[nodiscard]] std::unique_ptr<Backend> make_backend(const config::Config& cfg);

/// The ranks of a coupled cfd-node on slabs (docs/parallel-cfd.md, "The coupled side"): who
/// this process is, and the slab halo of a grid of n_z planes over them (made at init, when
/// the grid is known).
struct SlabRanks {
  int rank = 0;
  int size = 1;
  std::function<std::shared_ptr<SlabComm>(int n_z)> make;
  /// Peak resident memory of this process, MiB (for the summary line); null: not reported.
  std::function<double()> peak_memory_mib;
  /// Bytes this rank sent the other ranks so far (halo exchanges, gathers, reductions).
  std::function<std::uint64_t()> bytes_sent;
};

/// NodeLogic of the cfd-node. A computed distributor split is logged (with the tube flow)
/// to `log` every run.output_interval of gas time.
///
/// With `ranks` of several (cfd-node under mpirun, cfd.ranks; docs/parallel-cfd.md) this
/// process is one rank of the gas: it says so in its Hello, owns the z-planes of
/// slab_planes (its Ready and replies carry them, GasFields.planes) and gets the cells of
/// those planes from the coupler. With `slabs` (cfd-node under mpirun) each rank's fv backend
/// holds its slab and two ghost planes each side: the coupling fields of the ghost planes come
/// by the slab halo exchange, the reply is of the own planes, and a checkpoint is the whole
/// grid's cfd.state gathered on rank 0 (each rank reads its window back on a restart, any
/// rank count). With `ranks` instead (stage 1, kept for the thread-ranks unit tests, whose
/// ranks cannot run hypre): the ranks allgather the coupling fields to the
/// whole grid, every rank advances the whole grid as one process does (the pressure solve
/// divided by hypre), and each returns its own planes; rank 0 alone logs and writes the
/// checkpoint (the whole grid, which every rank reads back on a restart).
class CfdNode final : public node::NodeLogic {
 public:
  explicit CfdNode(std::ostream& log, CellRanks* ranks = nullptr);
  CfdNode(std::ostream& log, SlabRanks slabs);
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_CFD; }
  [[nodiscard]] std::uint32_t rank() const override {
    return static_cast<std::uint32_t>(rank_index());
  }
  [[nodiscard]] std::uint32_t rank_count() const override {
    return static_cast<std::uint32_t>(rank_total());
  }
  [[nodiscard]] std::vector<std::string> capabilities() const override;
  v1::Ready init(const config::Config& cfg) override;
  v1::Envelope handle(const v1::Envelope& request) override;
  /// cfd.state in the checkpoint folder (the backend's save_state).
  std::vector<std::string> checkpoint(const std::string& dir) override;
  v1::Ready restore(const std::string& dir) override;
  /// Several ranks: one line for the log at exit, this rank's planes (on slabs the planes it
  /// held and its peak memory) and the bytes it sent the other ranks per coupling step (on
  /// slabs the halo and the reductions; in stage 1 the allgather); "" for one process.
  [[nodiscard]] std::string summary() const;

 private:
  [[nodiscard]] int rank_index() const {
    return on_slabs() ? slab_ranks_.rank : ranks_ != nullptr ? ranks_->rank() : 0;
  }
  [[nodiscard]] int rank_total() const {
    return on_slabs() ? slab_ranks_.size : ranks_ != nullptr ? ranks_->size() : 1;
  }
  [[nodiscard]] bool on_slabs() const { return slab_ranks_.size > 1; }
  [[nodiscard]] bool ranked() const { return rank_total() > 1; }
  // A GasFields of the planes this process holds (the whole grid, or its slab's window) cut
  // to this rank's own planes (Ready and replies); as it is unranked.
  void cut(v1::GasFields& gas) const;
  // On slabs: this rank's cells of a request on its window, the ghost planes by the halo.
  [[nodiscard]] v1::CfdAdvance window_request(const v1::CfdAdvance& mine) const;
  // Stage 1: this rank's cells of a request and the other ranks' to the whole grid.
  [[nodiscard]] v1::CfdAdvance whole_request(const v1::CfdAdvance& mine) const;

  CellRanks* ranks_ = nullptr;  // not owned; null or one rank: the whole grid
  SlabRanks slab_ranks_;
  std::shared_ptr<SlabComm> slabs_;  // on slabs, after init
  v1::PlaneRange planes_;            // ranked: the planes this rank owns
  std::uint64_t advances_ = 0;
  std::ostream& log_;
  std::unique_ptr<Backend> backend_;
  v1::GridDescriptor grid_;
  double report_interval_ = 0.0, since_report_ = 0.0;
};

}  // namespace wurster::cfd
