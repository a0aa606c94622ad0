// CellRanks over MPI_COMM_WORLD (cell_ranks.hpp). MPI itself is started (and finalised) by
// the pressure solve's session in hypre_pressure.cpp, through rank_info().
#include <mpi.h>

#include <stdexcept>
#include <string>

#include "wurster/cfd/cell_ranks.hpp"
#include "wurster/cfd/hypre_pressure.hpp"

namespace wurster::cfd {
namespace {

class MpiCellRanks final : public CellRanks {
 public:
  explicit MpiCellRanks(RankInfo info) : info_(info) {}
  [[nodiscard]] int rank() const override { return info_.rank; }
  [[nodiscard]] int size() const override { return info_.size; }

  void allgather(std::vector<double>& values, const std::vector<int>& counts) override {
    std::vector<int> displ(counts.size(), 0);
    for (std::size_t r = 1; r < counts.size(); ++r) displ[r] = displ[r - 1] + counts[r - 1];
    if (counts.size() != static_cast<std::size_t>(info_.size) ||
        values.size() !=
            static_cast<std::size_t>(displ.back()) + static_cast<std::size_t>(counts.back())) {
      throw std::logic_error("CellRanks::allgather: counts do not match the ranks or values");
    }
    const int rc = MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, values.data(), counts.data(),
                                  displ.data(), MPI_DOUBLE, MPI_COMM_WORLD);
    if (rc != MPI_SUCCESS) {
      char text[MPI_MAX_ERROR_STRING];
      int len = 0;
      MPI_Error_string(rc, text, &len);
      throw std::runtime_error("MPI: MPI_Allgatherv of the coupling fields failed: " +
                               std::string(text, static_cast<std::size_t>(len)));
    }
    sent_ += sizeof(double) *
             static_cast<std::uint64_t>(counts[static_cast<std::size_t>(info_.rank)]) *
             static_cast<std::uint64_t>(info_.size - 1);
  }

  [[nodiscard]] std::uint64_t bytes_sent() const override { return sent_; }

 private:
  RankInfo info_;
  std::uint64_t sent_ = 0;
};

}  // namespace

std::unique_ptr<CellRanks> make_mpi_cell_ranks() {
  if (!launched_as_ranks()) return nullptr;
  return std::make_unique<MpiCellRanks>(rank_info());
}

}  // namespace wurster::cfd
