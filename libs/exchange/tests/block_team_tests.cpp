// The block team of the exchange kernels (block_team.hpp): every block runs exactly once
// for any thread count, and the caller never waits for a helper that has not started.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "wurster/coupler/block_team.hpp"

using wurster::coupler::BlockTeam;

TEST(BlockTeam, EveryBlockRunsExactlyOnceForAnyThreadCount) {
  BlockTeam team;
  for (int threads = 1; threads <= 4; ++threads) {
    for (const std::int64_t blocks : {1, 2, 7, 1000}) {
      for (int job = 0; job < 50; ++job) {
        std::vector<std::atomic<int>> runs(static_cast<std::size_t>(blocks));
        team.run(blocks, threads, [&](std::int64_t b) {
          runs[static_cast<std::size_t>(b)].fetch_add(1, std::memory_order_relaxed);
        });
        for (std::int64_t b = 0; b < blocks; ++b) {
          ASSERT_EQ(runs[static_cast<std::size_t>(b)].load(), 1)
              << "block " << b << " of " << blocks << ", " << threads << " threads, job " << job;
        }
      }
    }
  }
}

// Helpers that take no block (held: as if none had woken) leave the whole job to the
// calling thread, and run() returns without them (an OpenMP region would wait for its
// workers at its closing barrier). Released, they take blocks again.
TEST(BlockTeam, TheCallerDoesNotWaitForHelpersThatHaveNotStarted) {
  BlockTeam team;
  team.run(4, 2, [](std::int64_t) {});  // the helper exists and is idle
  team.hold_helpers(true);
  const auto caller = std::this_thread::get_id();
  for (int job = 0; job < 20; ++job) {
    std::vector<std::thread::id> by(64);
    team.run(64, 2, [&](std::int64_t b) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
      by[static_cast<std::size_t>(b)] = std::this_thread::get_id();
    });
    for (const auto& id : by) ASSERT_EQ(id, caller);
  }
  team.hold_helpers(false);
  // Blocks of 200 us: a helper that is awake takes some (up to 100 jobs of 13 ms each, so
  // that a helper queued behind other processes on a loaded machine gets its turn).
  bool helped = false;
  for (int job = 0; job < 100 && !helped; ++job) {
    std::atomic<bool> other{false};
    team.run(64, 2, [&](std::int64_t) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      if (std::this_thread::get_id() != caller) other.store(true);
    });
    helped = other.load();
  }
  EXPECT_TRUE(helped) << "no helper took a block in 100 jobs";
}

// Each helper is bound to one CPU of the process, not the one the caller was on when it
// placed them (see place_helpers).
TEST(BlockTeam, HelpersAreKeptOffTheCallersCpu) {
  cpu_set_t all;
  CPU_ZERO(&all);
  ASSERT_EQ(sched_getaffinity(0, sizeof all, &all), 0);
  if (CPU_COUNT(&all) < 2) GTEST_SKIP() << "one CPU: nothing to place";
  // Where threads may not be bound at all (a sandbox refusing sched_setaffinity), the
  // placement is a no-op by design; this checks that binding works here first.
  if (pthread_setaffinity_np(pthread_self(), sizeof all, &all) != 0) {
    GTEST_SKIP() << "this process may not bind threads";
  }
  BlockTeam team;
  team.run(8, 2, [](std::int64_t) {});
  const std::vector<int> cpus = team.helper_cpus();
  ASSERT_EQ(cpus.size(), 1U);
  EXPECT_GE(cpus[0], 0) << "the helper is not bound to one CPU";
  EXPECT_NE(cpus[0], team.placed_for());
  EXPECT_TRUE(CPU_ISSET(cpus[0], &all));
}
