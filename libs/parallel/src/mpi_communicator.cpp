// The MPI side of the Communicator (communicator.hpp): the only file of libs/parallel that
// includes mpi.h; dem-node's and cfd-node's one MPI start-up (start_mpi).
#include <mpi.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "wurster/parallel/communicator.hpp"

namespace wurster::parallel {

namespace {

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, len));
  }
}

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator() {
    start_mpi();
    // Errors come back as codes (check() turns them into exceptions with the text).
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  [[nodiscard]] int rank() const override { return rank_; }
  [[nodiscard]] int size() const override { return size_; }

  [[nodiscard]] std::vector<Bytes> exchange(const std::vector<Bytes>& send) override {
    const auto p = static_cast<std::size_t>(size_);
    if (send.size() != p) {
      throw std::invalid_argument("exchange: " + std::to_string(send.size()) + " buffers for " +
                                  std::to_string(size_) + " ranks");
    }
    // The sizes first (one MPI_Alltoall), then the bytes as exchange_known does.
    std::vector<int> scount(p), rcount(p);
    for (std::size_t r = 0; r < p; ++r) {
      scount[r] = to_int(send[r].size());
    }
    check(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD),
          "MPI_Alltoall");
    count(sizeof(int) * (p - 1), p - 1);
    std::vector<std::size_t> recv_bytes(p);
    for (std::size_t r = 0; r < p; ++r) {
      recv_bytes[r] = static_cast<std::size_t>(rcount[r]);
    }
    return exchange_known(send, recv_bytes);
  }

  [[nodiscard]] std::vector<Bytes> exchange_known(
      const std::vector<Bytes>& send, const std::vector<std::size_t>& recv_bytes) override {
    const auto p = static_cast<std::size_t>(size_);
    if (send.size() != p || recv_bytes.size() != p) {
      throw std::invalid_argument("exchange_known: " + std::to_string(send.size()) + " and " +
                                  std::to_string(recv_bytes.size()) + " sizes for " +
                                  std::to_string(size_) + " ranks");
    }
    std::vector<int> scount(p), rcount(p), sdispl(p), rdispl(p);
    Bytes sbuf;
    std::size_t total = 0, to_others = 0;
    for (std::size_t r = 0; r < p; ++r) {
      to_others += r == static_cast<std::size_t>(rank_) ? 0 : send[r].size();
      scount[r] = to_int(send[r].size());
      sdispl[r] = to_int(sbuf.size());
      sbuf.insert(sbuf.end(), send[r].begin(), send[r].end());
      rcount[r] = to_int(recv_bytes[r]);
      rdispl[r] = to_int(total);
      total += recv_bytes[r];
    }
    Bytes rbuf(total);
    // A sender's count that differs from the receiver's is MPI_ERR_TRUNCATE (or a short
    // message, caught by the caller's check of the content).
    check(MPI_Alltoallv(sbuf.data(), scount.data(), sdispl.data(), MPI_BYTE, rbuf.data(),
                        rcount.data(), rdispl.data(), MPI_BYTE, MPI_COMM_WORLD),
          "MPI_Alltoallv");
    count(to_others, p - 1);
    std::vector<Bytes> out(p);
    for (std::size_t r = 0; r < p; ++r) {
      const auto b = rbuf.begin() + rdispl[r];
      out[r].assign(b, b + rcount[r]);
    }
    return out;
  }

  [[nodiscard]] std::vector<Bytes> gather(const Bytes& mine) override {
    const auto p = static_cast<std::size_t>(size_);
    int n = to_int(mine.size());
    std::vector<int> counts(p), displ(p);
    check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
    std::size_t total = 0;
    for (std::size_t r = 0; r < p; ++r) {
      displ[r] = to_int(total);
      total += static_cast<std::size_t>(counts[r]);
    }
    Bytes all(rank_ == 0 ? total : 0);
    check(MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displ.data(), MPI_BYTE,
                      0, MPI_COMM_WORLD),
          "MPI_Gatherv");
    // Counted as one collective: the size and the bytes of a rank other than 0.
    count(rank_ == 0 ? 0 : sizeof(int) + mine.size(), rank_ == 0 ? 0 : 2);
    std::vector<Bytes> out;
    if (rank_ == 0) {
      out.resize(p);
      for (std::size_t r = 0; r < p; ++r) {
        out[r].assign(all.begin() + displ[r], all.begin() + displ[r] + counts[r]);
      }
    }
    return out;
  }

  void sum(std::span<double> v) override { reduce(v, MPI_SUM); }
  void min(std::span<double> v) override { reduce(v, MPI_MIN); }
  void max(std::span<double> v) override { reduce(v, MPI_MAX); }

 private:
  static int to_int(std::size_t n) {
    if (n > static_cast<std::size_t>(2147483647)) {
      throw std::length_error("MPI message over 2^31 - 1 bytes");
    }
    return static_cast<int>(n);
  }
  void reduce(std::span<double> v, MPI_Op op) {
    check(MPI_Allreduce(MPI_IN_PLACE, v.data(), to_int(v.size()), MPI_DOUBLE, op, MPI_COMM_WORLD),
          "MPI_Allreduce");
    count(sizeof(double) * v.size(), 1);
  }
  int rank_ = 0, size_ = 1;
};

// MPI for the life of the process: started by the first start_mpi(), finalised at exit
// (if this process started it and nothing finalised it since).
class MpiSession {
 public:
  MpiSession() {
    int ready = 0;
    MPI_Initialized(&ready);
    if (ready == 0) {
      // The kernels' OpenMP threads never call MPI: only the thread that advances does.
      int provided = 0;
      check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
      own_ = true;
    }
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  ~MpiSession() {
    int done = 0;
    MPI_Finalized(&done);
    if (own_ && done == 0) {
      MPI_Finalize();
    }
  }

 private:
  bool own_ = false;
};

long env_size(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::strtol(v, nullptr, 10) : 0;
}

}  // namespace

void start_mpi() { static const MpiSession session; }

bool launched_as_ranks() {
  return env_size("OMPI_COMM_WORLD_SIZE") > 1 || env_size("PMI_SIZE") > 1;
}

std::unique_ptr<Communicator> make_communicator() {
  if (!launched_as_ranks()) {
    return std::make_unique<SerialCommunicator>();
  }
  return std::make_unique<MpiCommunicator>();
}

}  // namespace wurster::parallel
