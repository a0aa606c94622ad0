#pragma once
// cfd-node's protocol side: the gas backend of cfd.backend behind the node runtime, serving
// CfdAdvance requests with GasFields replies.

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "wurster/cfd/backend.hpp"
#include "wurster/cfd/cell_ranks.hpp"
#include "wurster/node/node_runtime.hpp"

namespace wurster::cfd {

/// The backend named by cfd.backend (ConfigError naming the key and the valid names for an
/// unknown one).
[[nodiscard]] std::unique_ptr<Backend> make_backend(const config::Config& cfg);

/// NodeLogic of the cfd-node. A computed distributor split is logged (with the tube flow)
/// to `log` every run.output_interval of gas time.
///
/// With `ranks` of several (cfd-node under mpirun, cfd.ranks; docs/parallel-cfd.md) this
/// process is one rank of the gas: it says so in its Hello, owns the z-planes of
/// slab_planes (its Ready and replies carry them, GasFields.planes) and gets the cells of
/// those planes from the coupler. Stage 1: the ranks allgather the coupling fields to the
/// whole grid, every rank advances the whole grid as one process does (the pressure solve
/// divided by hypre), and each returns its own planes; rank 0 alone logs and writes the
/// checkpoint (the whole grid, which every rank reads back on a restart).
class CfdNode final : public node::NodeLogic {
 public:
  explicit CfdNode(std::ostream& log, CellRanks* ranks = nullptr);
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_CFD; }
  [[nodiscard]] std::uint32_t rank() const override {
    return ranked() ? static_cast<std::uint32_t>(ranks_->rank()) : 0;
  }
  [[nodiscard]] std::uint32_t rank_count() const override {
    return ranked() ? static_cast<std::uint32_t>(ranks_->size()) : 1;
  }
  [[nodiscard]] std::vector<std::string> capabilities() const override;
  v1::Ready init(const config::Config& cfg) override;
  v1::Envelope handle(const v1::Envelope& request) override;
  /// cfd.state in the checkpoint folder (the backend's save_state).
  std::vector<std::string> checkpoint(const std::string& dir) override;
  v1::Ready restore(const std::string& dir) override;
  /// Several ranks: one line for the log at exit, this rank's planes and the bytes it sent
  /// the other ranks per coupling step (the allgather of stage 1); "" for one process.
  [[nodiscard]] std::string summary() const;

 private:
  [[nodiscard]] bool ranked() const { return ranks_ != nullptr && ranks_->size() > 1; }
  // A whole-grid GasFields cut to this rank's planes (Ready and replies); as it is unranked.
  void cut(v1::GasFields& gas) const;
  // Stage 1: this rank's cells of a request and the other ranks' to the whole grid.
  [[nodiscard]] v1::CfdAdvance whole_request(const v1::CfdAdvance& mine) const;

  CellRanks* ranks_ = nullptr;  // not owned; null or one rank: the whole grid
  v1::PlaneRange planes_;       // ranked: the planes this rank owns
  std::uint64_t advances_ = 0;
  std::ostream& log_;
  std::unique_ptr<Backend> backend_;
  v1::GridDescriptor grid_;
  double report_interval_ = 0.0, since_report_ = 0.0;
};

}  // namespace wurster::cfd
