#include "wurster/coupler/block_team.hpp"

#include <omp.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>

namespace wurster::coupler {

BlockTeam& BlockTeam::shared() {
  static BlockTeam team;
  return team;
}

int BlockTeam::threads() { return std::clamp(omp_get_max_threads(), 1, kMaxThreads); }

BlockTeam::~BlockTeam() {
  stop_.store(true, std::memory_order_release);
  posted_.fetch_add(1, std::memory_order_acq_rel);
  posted_.notify_all();
  for (auto& h : helpers_) h.join();
}

void BlockTeam::start_helpers(int count) {
  const std::uint32_t now = posted_.load(std::memory_order_acquire);
  if (static_cast<int>(helpers_.size()) < count) placed_for_ = -1;  // place the new ones too
  while (static_cast<int>(helpers_.size()) < count) {
    const int index = static_cast<int>(helpers_.size());
    helpers_.emplace_back([this, index, now] {
      std::uint32_t seen = now;
      for (;;) {
        posted_.wait(seen, std::memory_order_acquire);
        seen = posted_.load(std::memory_order_acquire);
        if (stop_.load(std::memory_order_acquire)) return;
        if (index < job_helpers_.load(std::memory_order_relaxed)) work(true);
      }
    });
  }
}

void BlockTeam::place_helpers() {
  const int here = sched_getcpu();
  if (here < 0 || here == placed_for_) return;
  placed_for_ = here;
  if (cpus_.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return;
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) cpus_.push_back(c);
    }
  }
  if (cpus_.size() < helpers_.size() + 1) return;
  std::size_t k = 0;
  for (auto& h : helpers_) {
    if (cpus_[k] == here) ++k;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpus_[k], &one);
    ++k;
    (void)pthread_setaffinity_np(h.native_handle(), sizeof one, &one);  // a refusal costs speed
  }
}

std::vector<int> BlockTeam::helper_cpus() {
  std::vector<int> out;
  for (auto& h : helpers_) {
    cpu_set_t set;
    CPU_ZERO(&set);
    int cpu = -1;
    if (pthread_getaffinity_np(h.native_handle(), sizeof set, &set) == 0 && CPU_COUNT(&set) == 1) {
      for (int c = 0; c < CPU_SETSIZE; ++c) {
        if (CPU_ISSET(c, &set)) cpu = c;
      }
    }
    out.push_back(cpu);
  }
  return out;
}

void BlockTeam::work(bool helper) {
  std::uint64_t t = ticket_.load(std::memory_order_acquire);
  for (;;) {
    const std::uint64_t next = t & kField, count = (t >> kNextBits) & kField;
    if (next >= count || (helper && held_.load(std::memory_order_acquire))) return;
    if (ticket_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel,
                                      std::memory_order_acquire)) {
      // Claimed: the job cannot end (nor block_ change) before this block is counted.
      (*block_)(static_cast<std::int64_t>(next));
      finished_.fetch_add(1, std::memory_order_acq_rel);
      t = ticket_.load(std::memory_order_acquire);
    }
  }
}

void BlockTeam::run(std::int64_t blocks, int threads,
                    const std::function<void(std::int64_t)>& block) {
  if (blocks <= 0) return;
  const auto max_blocks = static_cast<std::int64_t>(kField);
  if (threads <= 1 || blocks == 1 || blocks > max_blocks) {
    for (std::int64_t b = 0; b < blocks; ++b) block(b);
    return;
  }
  const std::lock_guard<std::mutex> lock(job_mutex_);
  threads = std::min(threads, kMaxThreads);
  start_helpers(threads - 1);
  place_helpers();
  block_ = &block;
  finished_.store(0, std::memory_order_relaxed);
  job_helpers_.store(threads - 1, std::memory_order_relaxed);
  generation_ = (generation_ + 1) & 0xffffU;
  ticket_.store(
      (generation_ << (2 * kNextBits)) | (static_cast<std::uint64_t>(blocks) << kNextBits),
      std::memory_order_release);
  posted_.fetch_add(1, std::memory_order_acq_rel);
  posted_.notify_all();
  work(false);
  // Only blocks that a helper has claimed and not finished are left: wait for those (a
  // few microseconds each; longer only if that helper is preempted inside its block).
  for (unsigned spin = 0; finished_.load(std::memory_order_acquire) != blocks; ++spin) {
    if (spin < 4096) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }
}

}  // namespace wurster::coupler
