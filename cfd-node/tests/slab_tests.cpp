// The slab decomposition of the gas grid and its halo (docs/parallel-cfd.md, stage 2)
// without MPI: slab_planes / slab_window, and CommunicatorSlabs over libs/parallel's
// ThreadCommunicator (ranks as threads). The halo copies values, so the checks are exact.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <thread>

#include "wurster/cfd/slab_decomposition.hpp"
#include "wurster/cfd/slab_halo.hpp"
#include "wurster/parallel/thread_communicator.hpp"

using wurster::cfd::CommunicatorSlabs;
using wurster::cfd::OneSlab;
using wurster::cfd::PlaneField;
using wurster::cfd::slab_planes;
using wurster::cfd::slab_window;
using wurster::cfd::SlabWindow;
using wurster::parallel::ThreadCommunicator;
using wurster::parallel::ThreadGroup;

namespace {

// `body(comm, rank)` on `ranks` threads, one ThreadCommunicator each.
void on_ranks(int ranks, const std::function<void(wurster::parallel::Communicator&, int)>& body) {
  ThreadGroup g(ranks);
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      ThreadCommunicator comm(g, r);
      body(comm, r);
    });
  }
  for (auto& t : threads) t.join();
}

// A value that names its plane, its index in the plane and its field.
double tag(int field, int z, std::size_t i) {
  return 1000.0 * field + z + 1e-3 * static_cast<double>(i);
}

}  // namespace

// The documented rule: n_z / N planes each, the first n_z mod N ranks one more, tiling the
// grid in rank order.
TEST(SlabDecomposition, PlanesTileTheGridByTheRule) {
  for (int n = 1; n <= 13; ++n) {
    for (int ranks = 1; ranks <= n; ++ranks) {
      int next = 0;
      for (int r = 0; r < ranks; ++r) {
        const auto s = slab_planes(n, ranks, r);
        EXPECT_EQ(s.z0, next) << n << " " << ranks << " " << r;
        EXPECT_EQ(s.planes(), n / ranks + (r < n % ranks ? 1 : 0));
        next = s.z1;
      }
      EXPECT_EQ(next, n);
    }
  }
  EXPECT_EQ(slab_planes(10, 4, 0).z1, 3);  // 3, 3, 2, 2
  EXPECT_EQ(slab_planes(10, 4, 3).z0, 8);
}

TEST(SlabDecomposition, RefusesMoreRanksThanPlanes) {
  EXPECT_THROW((void)slab_planes(3, 4, 0), std::invalid_argument);
  EXPECT_THROW((void)slab_planes(8, 2, 2), std::invalid_argument);
  EXPECT_THROW((void)slab_planes(8, 0, 0), std::invalid_argument);
}

TEST(SlabDecomposition, WindowAddsGhostsInsideTheGrid) {
  const SlabWindow a = slab_window(10, 4, 0, 2);  // own [0, 3)
  EXPECT_EQ(a.lo, 0);
  EXPECT_EQ(a.hi, 5);
  const SlabWindow b = slab_window(10, 4, 1, 2);  // own [3, 6)
  EXPECT_EQ(b.lo, 1);
  EXPECT_EQ(b.hi, 8);
  const SlabWindow c = slab_window(10, 4, 3, 2);  // own [8, 10)
  EXPECT_EQ(c.lo, 6);
  EXPECT_EQ(c.hi, 10);
  EXPECT_TRUE(slab_window(10, 1, 0, 2).whole());
  EXPECT_FALSE(b.whole());
}

// Every ghost plane of every field gets its owner's values, also where the owner is not the
// next rank (one plane per rank: the second ghost plane comes from two ranks away); owned
// planes and the extra face plane of a z-face field are left alone.
TEST(SlabHalo, GhostPlanesGetTheirOwnersValues) {
  for (const auto& grid : {std::pair{4, 4}, std::pair{7, 2}, std::pair{9, 4}, std::pair{5, 3}}) {
    const int nz = grid.first;
    const int ranks = grid.second;
    on_ranks(ranks, [&](wurster::parallel::Communicator& comm, int rank) {
      CommunicatorSlabs slabs(comm, nz);
      const SlabWindow& w = slabs.window();
      EXPECT_EQ(w.own.z0, slab_planes(nz, ranks, rank).z0);
      const std::size_t cells = 6, faces = 4;  // values per plane of the two fields
      const double nan = std::numeric_limits<double>::quiet_NaN();
      std::vector<double> a(cells * static_cast<std::size_t>(w.planes()), nan);
      std::vector<double> zf(faces * static_cast<std::size_t>(w.planes() + 1), nan);
      for (int z = w.own.z0; z < w.own.z1; ++z) {
        for (std::size_t i = 0; i < cells; ++i)
          a[static_cast<std::size_t>(z - w.lo) * cells + i] = tag(0, z, i);
        for (std::size_t i = 0; i < faces; ++i)
          zf[static_cast<std::size_t>(z - w.lo) * faces + i] = tag(1, z, i);
      }
      const PlaneField fields[] = {{a.data(), cells}, {zf.data(), faces}};
      slabs.exchange(fields);
      for (int z = w.lo; z < w.hi; ++z) {
        for (std::size_t i = 0; i < cells; ++i)
          EXPECT_EQ(a[static_cast<std::size_t>(z - w.lo) * cells + i], tag(0, z, i))
              << "rank " << rank << " plane " << z;
        for (std::size_t i = 0; i < faces; ++i)
          EXPECT_EQ(zf[static_cast<std::size_t>(z - w.lo) * faces + i], tag(1, z, i))
              << "rank " << rank << " plane " << z;
      }
      for (std::size_t i = 0; i < faces; ++i)
        EXPECT_TRUE(std::isnan(zf[static_cast<std::size_t>(w.planes()) * faces + i]));
    });
  }
}

// gather: rank 0 gets the owned planes of every rank in order (the whole grid); the others
// nothing. Reductions: the same value on every rank.
TEST(SlabHalo, GatherAndReductions) {
  const int nz = 7;
  on_ranks(3, [&](wurster::parallel::Communicator& comm, int rank) {
    CommunicatorSlabs slabs(comm, nz);
    const SlabWindow& w = slabs.window();
    std::vector<double> a(2 * static_cast<std::size_t>(w.planes()), -1.0);
    for (int z = w.own.z0; z < w.own.z1; ++z) {
      for (std::size_t i = 0; i < 2; ++i)
        a[static_cast<std::size_t>(z - w.lo) * 2 + i] = tag(0, z, i);
    }
    const auto whole = slabs.gather(a.data(), 2);
    if (rank == 0) {
      ASSERT_EQ(whole.size(), 2U * nz);
      for (int z = 0; z < nz; ++z)
        for (std::size_t i = 0; i < 2; ++i)
          EXPECT_EQ(whole[2 * static_cast<std::size_t>(z) + i], tag(0, z, i));
    } else {
      EXPECT_TRUE(whole.empty());
    }
    double v[3] = {static_cast<double>(rank), 1.0, -static_cast<double>(rank)};
    slabs.sum(std::span<double>(v, 1));
    slabs.max(std::span<double>(v + 1, 1));
    slabs.min(std::span<double>(v + 2, 1));
    EXPECT_EQ(v[0], 3.0);
    EXPECT_EQ(v[1], 1.0);
    EXPECT_EQ(v[2], -2.0);
  });
}

TEST(SlabHalo, OneSlabIsTheWholeGrid) {
  OneSlab one(5);
  EXPECT_TRUE(one.window().whole());
  std::vector<double> a{1, 2, 3, 4, 5};
  const PlaneField f[] = {{a.data(), 1}};
  one.exchange(f);
  EXPECT_EQ(one.gather(a.data(), 1), a);
}
