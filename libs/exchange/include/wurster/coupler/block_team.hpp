#pragma once
// The threads of the coupler's exchange kernels: a job is a number of independent blocks,
// and the calling thread works through them together with those helper threads that are
// awake. The caller never waits for a helper that has not started: a block is taken by
// whichever thread claims it first, so a helper that wakes late (on a loaded machine, one
// queued behind other processes) takes fewer blocks or none, and the job ends when the
// blocks are done, not when every thread has arrived at a barrier.
//
// Why not an OpenMP team: a parallel region ends at a barrier that every thread of the team
// must reach, so a late worker holds up the whole region. On this 2-core machine under the
// other agents' load that wait was most of the coupler's time (bench/coupler_share.py,
// bubbling-48k at load 12-15, medians of three: the mapping and drag 4.3 % of a coupling
// step with two OpenMP threads, 1.6 % with the coupler on one; docs/performance.md).
// Results do not depend on which thread runs a block: each block writes only its own
// outputs.

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace wurster::coupler {

class BlockTeam {
 public:
  /// The team of the exchange kernels (one per process; helpers start on first use).
  static BlockTeam& shared();

  BlockTeam() = default;
  ~BlockTeam();
  BlockTeam(const BlockTeam&) = delete;
  BlockTeam& operator=(const BlockTeam&) = delete;

  /// Calls block(b) exactly once for every b in [0, blocks), on this thread and on up to
  /// threads - 1 helpers, and returns when every call has returned. block must not throw
  /// (a kernel records its failure and reports it after run()). One job at a time: calls
  /// from several threads are run one after the other. threads <= 1, or a single block:
  /// all on this thread, in order.
  void run(std::int64_t blocks, int threads, const std::function<void(std::int64_t)>& block);

  /// The number of threads the kernels use: OpenMP's setting (OMP_NUM_THREADS,
  /// omp_set_num_threads), at most kMaxThreads.
  static int threads();
  static constexpr int kMaxThreads = 64;

  /// Tests: while held, the helpers take no block (as if none had woken), so run() must
  /// finish every job on the calling thread.
  void hold_helpers(bool hold) { held_.store(hold, std::memory_order_release); }

  /// Tests: the CPU each helper is bound to (-1: not bound to one), and the caller's CPU at
  /// the last placement.
  std::vector<int> helper_cpus();
  [[nodiscard]] int placed_for() const { return placed_for_; }

 private:
  void start_helpers(int count);
  // Binds helper h to the h-th CPU of the process's mask other than the caller's, again
  // whenever the caller has moved. This machine's scheduler wakes a sleeping thread on the
  // waker's CPU and can leave it queued there while the other CPU idles (0.94 ms seen in
  // the bubbling-48k run); bound elsewhere, it starts at once on an idle machine, and on a
  // busy one a helper that does not get its CPU holds up nothing (it takes no block).
  void place_helpers();
  void helper_loop(int index);
  // Claims and runs blocks of the current job until none is left (a helper: or until held).
  void work(bool helper);

  // The job's word: [generation 16 | block count 24 | next unclaimed block 24]. A thread
  // claims block `next` by raising it with a compare-and-swap, so a block is taken once.
  static constexpr int kNextBits = 24;
  static constexpr std::uint64_t kField = (std::uint64_t{1} << kNextBits) - 1;
  std::atomic<std::uint64_t> ticket_{0};
  std::atomic<std::int64_t> finished_{0};  // blocks of the current job done
  std::atomic<std::uint32_t> posted_{0};   // raised with each job: the helpers wake on it
  std::atomic<int> job_helpers_{0};        // helpers that may take part in the current job
  std::atomic<bool> stop_{false}, held_{false};
  const std::function<void(std::int64_t)>* block_ = nullptr;  // the job (set before ticket_)
  std::uint64_t generation_ = 0;
  std::mutex job_mutex_;   // one job at a time
  std::vector<int> cpus_;  // the process's CPUs, in order (place_helpers)
  int placed_for_ = -1;    // the caller's CPU the helpers were placed for
  std::vector<std::thread> helpers_;
};

}  // namespace wurster::coupler
