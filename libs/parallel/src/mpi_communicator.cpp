// The MPI side of the Communicator (communicator.hpp): the only file of libs/parallel that
// includes mpi.h; dem-node's and cfd-node's one MPI start-up (start_mpi).
#include <mpi.h>
#include <sys/prctl.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <string>
#include <vector>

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

/// Waits for a nonblocking collective of this rank: MPI_Test (which progresses it) for up to
/// kSpin, then between tests a sleep of kNap. A rank that waits so gives its core to the rank
/// it waits for (ranks oversubscribe the cores of one host, with the coupler and the gas
/// solver beside them) and wakes on time. Open MPI's own wait spins, or with
/// mpi_yield_when_idle calls sched_yield in the loop, which a loaded Linux scheduler (EEVDF,
/// 6.6 and later) answers by putting the yielding rank back behind every other task: on the
/// 2-core machine at load 8-12 a 2-rank Alltoallv of a few bytes took 3-7 ms a call with
/// yield, 0.8 us or 1.4 ms spinning (whether both ranks had a core or not), 0.04-0.2 ms
/// with this wait (docs/parallel-dem.md, "Waiting ranks"). Hence dem-node's ranks run
/// with mpi_yield_when_idle 0 (the launcher sets it): MPI_Test would yield too.
void wait_for_all(std::vector<MPI_Request>& requests, const char* what) {
  using Clock = std::chrono::steady_clock;
  constexpr auto kSpin = std::chrono::microseconds(20);
  constexpr timespec kNap{0, 20'000};
  int done = 0;
  const Clock::time_point t0 = Clock::now();
  while (true) {
    check(
        MPI_Testall(static_cast<int>(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE),
        what);
    if (done != 0) {
      return;
    }
    if (Clock::now() - t0 > kSpin) {
      nanosleep(&kNap, nullptr);
    }
  }
}

void wait_for(MPI_Request& request, const char* what) {
  std::vector<MPI_Request> one{request};
  wait_for_all(one, what);
  request = one[0];
}

/// The tag of exchange()'s point-to-point messages (nothing else sends any).
constexpr int kExchangeTag = 7;

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator() {
    start_mpi();
    // Errors come back as codes (check() turns them into exceptions with the text).
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    // The waiting thread's sleeps (wait_for) end within a microsecond of their time, not
    // Linux's default 50 us later (timer slack is per thread: the one that calls MPI).
    prctl(PR_SET_TIMERSLACK, 1UL);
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
    MPI_Request req = MPI_REQUEST_NULL;
    check(MPI_Ialltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD, &req),
          "MPI_Ialltoall");
    wait_for(req, "MPI_Ialltoall");
    count(sizeof(int) * (p - 1), p - 1);
    // Then the bytes, point to point and only where there are any: ranks with nothing
    // for each other (a build that moves nothing across a cut) exchange nothing more.
    const auto me = static_cast<std::size_t>(rank_);
    std::vector<Bytes> out(p);
    std::vector<MPI_Request> reqs;
    std::uint64_t bytes = 0, messages = 0;
    for (std::size_t r = 0; r < p; ++r) {
      if (r == me) {
        out[r] = send[r];
        continue;
      }
      out[r].resize(static_cast<std::size_t>(rcount[r]));
      if (rcount[r] > 0) {
        reqs.push_back(MPI_REQUEST_NULL);
        check(MPI_Irecv(out[r].data(), rcount[r], MPI_BYTE, static_cast<int>(r), kExchangeTag,
                        MPI_COMM_WORLD, &reqs.back()),
              "MPI_Irecv");
      }
      if (scount[r] > 0) {
        reqs.push_back(MPI_REQUEST_NULL);
        check(MPI_Isend(send[r].data(), scount[r], MPI_BYTE, static_cast<int>(r), kExchangeTag,
                        MPI_COMM_WORLD, &reqs.back()),
              "MPI_Isend");
        bytes += send[r].size();
        ++messages;
      }
    }
    wait_for_all(reqs, "exchange");
    count(bytes, messages);
    return out;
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
    MPI_Request req = MPI_REQUEST_NULL;
    check(MPI_Ialltoallv(sbuf.data(), scount.data(), sdispl.data(), MPI_BYTE, rbuf.data(),
                         rcount.data(), rdispl.data(), MPI_BYTE, MPI_COMM_WORLD, &req),
          "MPI_Ialltoallv");
    wait_for(req, "MPI_Ialltoallv");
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
    MPI_Request req = MPI_REQUEST_NULL;
    check(MPI_Igather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD, &req),
          "MPI_Igather");
    wait_for(req, "MPI_Igather");
    std::size_t total = 0;
    for (std::size_t r = 0; r < p; ++r) {
      displ[r] = to_int(total);
      total += static_cast<std::size_t>(counts[r]);
    }
    Bytes all(rank_ == 0 ? total : 0);
    check(MPI_Igatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displ.data(), MPI_BYTE,
                       0, MPI_COMM_WORLD, &req),
          "MPI_Igatherv");
    wait_for(req, "MPI_Igatherv");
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
    MPI_Request req = MPI_REQUEST_NULL;
    check(MPI_Iallreduce(MPI_IN_PLACE, v.data(), to_int(v.size()), MPI_DOUBLE, op, MPI_COMM_WORLD,
                         &req),
          "MPI_Iallreduce");
    wait_for(req, "MPI_Iallreduce");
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
