#pragma once
// The few collective operations the decomposed nodes need (the DEM's slab halo:
// docs/parallel-dem.md; the gas solver's slab halo and reductions: docs/parallel-cfd.md),
// behind an interface so that neither kernel includes mpi.h: MpiCommunicator
// (libs/parallel/src/mpi_communicator.cpp, the only file of libs/parallel that does),
// SerialCommunicator (one rank) and ThreadCommunicator (ranks as threads of a test,
// thread_communicator.hpp).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace wurster::parallel {

using Bytes = std::vector<std::byte>;

/// What one rank handed to the communicator for the other ranks since it was made, as the
/// implementation counts it (MpiCommunicator; one rank sends nothing): the payload of every
/// buffer for another rank, the 4-byte sizes an exchange() or gather() sends first, and the
/// values a rank contributes to a reduction (once: the library's algorithm forwards them
/// about log2(P) times). Messages: one per other rank and all-to-all (empty ones too; the
/// bytes of an exchange(), sent point to point, only to ranks they are for), one per
/// reduction, two per gather to rank 0 from another rank (size and data).
struct Traffic {
  std::uint64_t bytes = 0;
  std::uint64_t messages = 0;
  std::uint64_t collectives = 0;  ///< calls that every rank makes together (synchronising)
};

class Communicator {
 public:
  Communicator() = default;
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;
  virtual ~Communicator() = default;
  [[nodiscard]] virtual int rank() const = 0;
  [[nodiscard]] virtual int size() const = 0;
  /// Every rank gives send[r] (one buffer per rank, size() of them) to rank r and gets
  /// back what each rank gave it, by source rank. Two ranks with nothing for each other
  /// exchange only the sizes.
  [[nodiscard]] virtual std::vector<Bytes> exchange(const std::vector<Bytes>& send) = 0;
  /// The same when each rank knows how many bytes it gets from each (recv_bytes[r]): one
  /// collective instead of two (the halo's refresh every step). A buffer of another size is
  /// an error (std::runtime_error).
  [[nodiscard]] virtual std::vector<Bytes> exchange_known(
      const std::vector<Bytes>& send, const std::vector<std::size_t>& recv_bytes) = 0;
  /// Rank 0 gets every rank's buffer by rank (the others get an empty vector).
  [[nodiscard]] virtual std::vector<Bytes> gather(const Bytes& mine) = 0;
  /// Element-wise sum, minimum and maximum over the ranks, in place.
  virtual void sum(std::span<double> values) = 0;
  virtual void min(std::span<double> values) = 0;
  virtual void max(std::span<double> values) = 0;
  [[nodiscard]] const Traffic& traffic() const { return traffic_; }

 protected:
  /// Implementations: one collective that sent `bytes` in `messages` to other ranks.
  void count(std::uint64_t bytes, std::uint64_t messages) {
    traffic_.bytes += bytes;
    traffic_.messages += messages;
    ++traffic_.collectives;
  }

 private:
  Traffic traffic_;
};

/// One rank: exchange and gather hand the buffers back, reductions keep the values.
class SerialCommunicator final : public Communicator {
 public:
  [[nodiscard]] int rank() const override { return 0; }
  [[nodiscard]] int size() const override { return 1; }
  [[nodiscard]] std::vector<Bytes> exchange(const std::vector<Bytes>& send) override {
    return send;
  }
  [[nodiscard]] std::vector<Bytes> exchange_known(
      const std::vector<Bytes>& send, const std::vector<std::size_t>& /*recv_bytes*/) override {
    return send;
  }
  [[nodiscard]] std::vector<Bytes> gather(const Bytes& mine) override { return {mine}; }
  void sum(std::span<double> /*values*/) override {}
  void min(std::span<double> /*values*/) override {}
  void max(std::span<double> /*values*/) override {}
};

/// True when this process was started by mpirun as one of several ranks (Open MPI's
/// OMPI_COMM_WORLD_SIZE, or PMI_SIZE of other launchers, above 1): a process started
/// without mpirun never initialises MPI.
[[nodiscard]] bool launched_as_ranks();

/// Starts MPI in this process once (MPI_Init_thread, funnelled: only the thread that
/// advances a node calls MPI) unless something else has, and finalises it when the process
/// exits (after every user that started after it, hypre included: static destruction runs
/// in reverse). Every MPI user of a node calls it first: one MPI start-up for both nodes.
void start_mpi();

/// The MPI communicator of MPI_COMM_WORLD (start_mpi on the first call); a
/// SerialCommunicator when !launched_as_ranks().
[[nodiscard]] std::unique_ptr<Communicator> make_communicator();

}  // namespace wurster::parallel
