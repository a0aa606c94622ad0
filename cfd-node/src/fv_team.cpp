#include "fv_team.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>

namespace wurster::cfd::fv_detail {

// Waits until `a` differs from `old` (returns its new value): polls for up to `spin_ns`,
// then sleeps on the condition variable (not std::atomic::wait: libstdc++ 12's yields the
// CPU a dozen times before it sleeps, a time slice each on a loaded machine). The caller's
// budget adapts: a wait that ends while polling raises it (by an eighth of the most,
// set_poll, up to it), one that has to sleep halves it (down to 1 us), so on a loaded
// machine, where the partner is often preempted and polling fails, the team comes close to
// sleeping at once, and on a quiet one it polls.
unsigned Team::wait_change(const std::atomic<unsigned>& a, unsigned old, long& spin_ns) {
  const long most = poll_ns_.load(std::memory_order_relaxed);
  spin_ns = std::min(spin_ns, most);
  const auto t0 = std::chrono::steady_clock::now();
  for (unsigned k = 1; most > 0; ++k) {
    const unsigned v = a.load(std::memory_order_acquire);
    if (v != old) {
      spin_ns = std::min(most, spin_ns + most / 8);
      return v;
    }
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
    if ((k & 127U) == 0 &&
        std::chrono::steady_clock::now() - t0 > std::chrono::nanoseconds(spin_ns)) {
      break;
    }
  }
  spin_ns = std::max(std::min(most, kMinSpinNs), spin_ns / 2);
  std::unique_lock<std::mutex> lock(sleep_mutex_);
  sleep_cv_.wait(lock, [&] { return a.load(std::memory_order_acquire) != old; });
  return a.load(std::memory_order_acquire);
}

// After a change of generation_ or pending_: wakes the threads sleeping in wait_change (the
// lock orders the change before a sleeper's last look at it).
void Team::wake() {
  { const std::lock_guard<std::mutex> lock(sleep_mutex_); }
  sleep_cv_.notify_all();
}

Team& Team::shared(int threads) {
  static std::mutex m;
  static std::map<int, std::unique_ptr<Team>> teams;
  const std::lock_guard<std::mutex> lock(m);
  auto& t = teams[threads < 1 ? 1 : threads];
  if (!t) t.reset(new Team(threads < 1 ? 1 : threads));
  return *t;
}

void Team::set_poll(long ns) { poll_ns_.store(std::max(0L, ns), std::memory_order_relaxed); }

Team::Team(int threads) : n_(threads) {
  workers_.reserve(static_cast<std::size_t>(n_ - 1));
  for (int t = 1; t < n_; ++t) workers_.emplace_back([this, t] { work(t); });
}

Team::~Team() {
  {
    const std::lock_guard<std::mutex> lock(run_mutex_);
    stop_ = true;
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake();
  for (auto& w : workers_) w.join();
}

void Team::work(int t) {
  unsigned seen = 0;
  long spin_ns = poll_ns_.load(std::memory_order_relaxed);
  for (;;) {
    seen = wait_change(generation_, seen, spin_ns);
    if (stop_) return;
    fn_(ctx_, t);  // an exception here ends the process (std::thread)
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) wake();
  }
}

void Team::run_erased(void* ctx, void (*fn)(void*, int)) {
  const std::lock_guard<std::mutex> lock(run_mutex_);
  if (n_ == 1) {
    fn(ctx, 0);
    return;
  }
  ctx_ = ctx;
  fn_ = fn;
  pending_.store(static_cast<unsigned>(n_ - 1), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  wake();
  std::exception_ptr err;
  try {
    fn(ctx, 0);
  } catch (...) {
    err = std::current_exception();
  }
  for (unsigned left = pending_.load(std::memory_order_acquire); left != 0;) {
    left = wait_change(pending_, left, master_spin_ns_);
  }
  if (err) std::rethrow_exception(err);
}

}  // namespace wurster::cfd::fv_detail
