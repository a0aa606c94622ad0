#pragma once
// Stage 1's ranks of a coupled cfd-node (docs/parallel-cfd.md, "The coupled side"): who
// this process is among them and the one collective stage 1 needs, the allgather of the
// coupling fields. std only. No mpirun run takes stage 1 any more (a coupled cfd-node on
// ranks runs on slabs); only the CfdRanks unit tests, whose ranks are threads, use it.

#include <cstdint>
#include <vector>

namespace wurster::cfd {

class CellRanks {
 public:
  CellRanks() = default;
  CellRanks(const CellRanks&) = delete;
  CellRanks& operator=(const CellRanks&) = delete;
  virtual ~CellRanks() = default;
  [[nodiscard]] virtual int rank() const = 0;
  [[nodiscard]] virtual int size() const = 0;
  /// Collective. `values` holds one block per rank in rank order, block r `counts[r]` values
  /// (the same counts on every rank); on entry this rank's block is filled, on return every
  /// block is the one its rank filled. Throws std::runtime_error when the exchange fails.
  virtual void allgather(std::vector<double>& values, const std::vector<int>& counts) = 0;
  /// Bytes this rank handed to the other ranks in allgather so far (its block once for each).
  [[nodiscard]] virtual std::uint64_t bytes_sent() const = 0;
};

}  // namespace wurster::cfd
