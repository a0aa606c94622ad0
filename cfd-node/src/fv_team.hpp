#pragma once
// The threads of the fv solver's parallel loops (fv_internal.hpp, fv_multigrid.cpp); not
// installed.
//
// Why not an OpenMP parallel region per loop: a gas substep of the STREA-1 coater runs
// about 200 threaded loops (most of them in the pressure CG: 14 per iteration). Under
// OMP_WAIT_POLICY=passive, which the launcher sets so that spinning threads do not starve
// other processes on a shared machine, libgomp's idle threads sleep at once, and every
// region costs two futex hand-offs (start and join): measured on the 2-core VM at load 14,
// 19.5 us per empty 2-thread region (best of 20 batches of 500) against 1.9 us when the
// threads spin first; at about 26 ms of work per substep on 2 threads, 200 regions x 10-20
// us are 8-15 % of it. A team here can poll for a while before it sleeps (as the DEM's
// barrier does, dem-node/src/integrator.cpp; cfd.fv.thread_poll, 0 by default: on the
// loaded shared machine polling lost, docs/performance.md; 5e-5 s on a quiet one: longer
// than the serial pieces between two loops of a substep, most a few us), so a loop that follows
// another within that time starts and joins without a system call, and a thread whose
// partner was preempted wastes at most that per wait; the budget shrinks where polling
// keeps failing (a loaded machine: fv_team.cpp, wait_change).
//
// Results do not depend on the team: every loop writes disjoint entries and every sum is
// taken over fixed blocks in a fixed order (fv_internal.hpp, fv_multigrid.cpp).

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace wurster::cfd::fv_detail {

class Team {
 public:
  /// The process's team of `threads` threads (the caller and threads - 1 workers, started
  /// on first use, joined at exit); one per thread count, shared by every solver. Calls of
  /// run() from several threads at once take turns.
  static Team& shared(int threads);

  [[nodiscard]] int size() const { return n_; }
  /// The most an idle thread polls before it sleeps, ns (0: sleeps at once).
  void set_poll(long ns);

  /// f(t) on every thread t in [0, size()) (t = 0 the caller); returns when all are done.
  /// An exception of f on the caller is rethrown after the workers are done; one on a
  /// worker ends the process (as one escaping an OpenMP region does).
  template <class F>
  void run(F&& f) {
    run_erased(&f, [](void* p, int t) { (*static_cast<std::remove_reference_t<F>*>(p))(t); });
  }

  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team();

 private:
  explicit Team(int threads);
  void run_erased(void* ctx, void (*fn)(void*, int));
  void work(int t);
  unsigned wait_change(const std::atomic<unsigned>& a, unsigned old, long& spin_ns);
  void wake();

  static constexpr long kMinSpinNs = 1'000;

  int n_ = 1;
  std::vector<std::thread> workers_;
  std::mutex run_mutex_;
  std::mutex sleep_mutex_;
  std::condition_variable sleep_cv_;
  void* ctx_ = nullptr;
  void (*fn_)(void*, int) = nullptr;
  bool stop_ = false;
  long master_spin_ns_ = 0;  // the caller's polling budget (under run_mutex_)
  std::atomic<long> poll_ns_{0};
  alignas(64) std::atomic<unsigned> generation_{0};  // bumped per run (and at exit)
  alignas(64) std::atomic<unsigned> pending_{0};     // workers still in the current run
};

/// f(i) for i in [0, n), on `threads` threads of the shared team when `parallel`, each
/// thread one contiguous range: for element-wise loops (each i writes its own entries, so
/// the result does not depend on the thread count).
template <class F>
void for_each_index(std::size_t n, int threads, bool parallel, F&& f) {
  if (!parallel || threads <= 1 || n == 0) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  Team& team = Team::shared(threads);
  const auto m = static_cast<std::size_t>(team.size());
  team.run([&](int t) {
    const auto ut = static_cast<std::size_t>(t);
    for (std::size_t i = n * ut / m; i < n * (ut + 1) / m; ++i) f(i);
  });
}

/// f(k) for k in [0, nk), on `threads` threads of the shared team when `parallel`, handed
/// out one at a time (for the planes of a grid, whose costs blocked cells make uneven).
/// Returns the largest value f returned (0 when none is larger; exact, so the same for any
/// thread count); f returning void gives 0.
template <class F>
double for_each_dynamic(int nk, int threads, bool parallel, F&& f) {
  auto call = [&](int k) {
    if constexpr (std::is_void_v<decltype(f(k))>) {
      f(k);
      return 0.0;
    } else {
      return static_cast<double>(f(k));
    }
  };
  double worst = 0.0;
  if (!parallel || threads <= 1) {
    for (int k = 0; k < nk; ++k) {
      const double v = call(k);
      worst = v > worst ? v : worst;
    }
    return worst;
  }
  Team& team = Team::shared(threads);
  struct alignas(64) Slot {
    double worst = 0.0;
  };
  std::vector<Slot> slot(static_cast<std::size_t>(team.size()));
  std::atomic<int> next{0};
  team.run([&](int t) {
    double w = 0.0;
    for (int k = next.fetch_add(1, std::memory_order_relaxed); k < nk;
         k = next.fetch_add(1, std::memory_order_relaxed)) {
      const double v = call(k);
      w = v > w ? v : w;
    }
    slot[static_cast<std::size_t>(t)].worst = w;
  });
  for (const auto& s : slot) worst = s.worst > worst ? s.worst : worst;
  return worst;
}

/// Whether f(i) is true for any i in [0, n) (every i is called: f may also write its own
/// entries), threaded as for_each_index.
template <class F>
bool any_index(std::size_t n, int threads, bool parallel, F&& f) {
  if (!parallel || threads <= 1 || n == 0) {
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) any = f(i) || any;
    return any;
  }
  Team& team = Team::shared(threads);
  const auto m = static_cast<std::size_t>(team.size());
  struct alignas(64) Slot {
    bool any = false;
  };
  std::vector<Slot> slot(m);
  team.run([&](int t) {
    const auto ut = static_cast<std::size_t>(t);
    bool any = false;
    for (std::size_t i = n * ut / m; i < n * (ut + 1) / m; ++i) any = f(i) || any;
    slot[ut].any = any;
  });
  for (const auto& s : slot) {
    if (s.any) return true;
  }
  return false;
}

}  // namespace wurster::cfd::fv_detail
