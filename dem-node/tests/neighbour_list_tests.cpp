// The neighbour-list build (CellGrid search cells, branch-free row scan): the listed pairs
// are exactly those of a brute-force search, in list order (rows by storage index, sorted
// by j), for a random polydisperse box, a bed with a sparse cloud far above it (rows of
// cells mostly empty: the ragged grid) and a spread so wide that the grid must grow its
// cells; with uniform and per-particle skins; for 1 and 2 threads.
#include <gtest/gtest.h>

#include <random>
#include <utility>
#include <vector>

#include "wurster/dem/cell_grid.hpp"
#include "wurster/dem/dem_solver.hpp"

using Eigen::Vector3d;
using wurster::dem::DemSettings;
using wurster::dem::DemSolver;
using wurster::dem::SkinModel;

namespace {

using PairList = std::vector<std::pair<std::uint64_t, std::uint64_t>>;

// Every (id_i, id_j), i < j in storage order, with |x_i - x_j|^2 < (R_i + R_j + s_ij)^2
// (s_ij = skin, or h_i + h_j with per-particle skins), rows by i, each by j: the list a
// correct build gives, by the same arithmetic (squaredNorm of the difference).
PairList brute_force(const DemSolver& dem) {
  const auto st = dem.state();
  const std::size_t n = dem.size();
  PairList out;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double extra =
          st.half_skin.empty() ? dem.settings().skin : st.half_skin[i] + st.half_skin[j];
      const double reach = 0.5 * dem.diameters()[i] + 0.5 * dem.diameters()[j] + extra;
      if ((dem.positions()[j] - dem.positions()[i]).squaredNorm() < reach * reach) {
        out.emplace_back(dem.ids()[i], dem.ids()[j]);
      }
    }
  }
  return out;
}

DemSettings settings(int threads, SkinModel model, double min_fraction) {
  DemSettings s;
  s.particle = {1e7, 0.3, false};
  s.skin = 2.5e-4;
  s.skin_model = model;
  s.skin_min_fraction = min_fraction;
  s.skin_steps = 100.0;
  s.threads = threads;
  s.gravity.setZero();
  return s;
}

// `dense` spheres of 1.6-2.4 mm at random (overlaps allowed: only the list is tested) in a
// 24 mm cube, a tenth of them moving at up to 3 m/s (per-particle skins: fast ones), plus
// `cloud` spheres scattered over a box of edge `spread` above it.
void fill(DemSolver& dem, int dense, int cloud, double spread) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uint64_t id = 7;
  for (int k = 0; k < dense + cloud; ++k) {
    const bool in_bed = k < dense;
    const Vector3d x = in_bed ? Vector3d(0.024 * u(rng), 0.024 * u(rng), 0.024 * u(rng))
                              : Vector3d(spread * u(rng), spread * u(rng), 0.03 + spread * u(rng));
    const Vector3d v = (k % 10 == 0 ? 3.0 : 0.05) * Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng));
    dem.add_particle(id, x, v, 1.6e-3 + 8e-4 * u(rng), 1500.0);
    id += 2;
  }
}

PairList built(int threads, SkinModel model, double min_fraction, int dense, int cloud,
               double spread) {
  DemSolver dem(settings(threads, model, min_fraction));
  fill(dem, dense, cloud, spread);
  dem.advance(1e-5, 1);                // sets the step for the skins: h_i from |v_i| 100 x 1e-5 s
  dem.rebuild_neighbours();            // the list of the present positions
  PairList list = dem.listed_pairs();  // not const: returned by move
  EXPECT_EQ(list, brute_force(dem))
      << threads << " threads, " << dense << " + " << cloud << " spheres, spread " << spread
      << " m, floor " << min_fraction;
  return list;
}

}  // namespace

TEST(NeighbourList, PairsAreThoseOfABruteForceSearch) {
  // Uniform skins; per-particle skins with the floor skin/2 and with 0.3 skin/2 (the slow
  // spheres' h_i from their speeds, pairs within R_i + R_j + h_i + h_j).
  for (const auto& [model, floor] : {std::pair{SkinModel::kUniform, 1.0},
                                     {SkinModel::kPerParticle, 1.0},
                                     {SkinModel::kPerParticle, 0.3}}) {
    // A dense box; the box with a cloud up to 0.3 m above (most rows of cells empty); a
    // cloud over 30 m (the grid would need ~1e12 cells of the cutoff: it grows them).
    for (const auto& [cloud, spread] : {std::pair{0, 0.0}, {300, 0.3}, {300, 30.0}}) {
      const PairList one = built(1, model, floor, 2000, cloud, spread);
      EXPECT_GT(one.size(), 4000u);  // dense (solids fraction 0.6): several pairs per sphere
      EXPECT_EQ(built(2, model, floor, 2000, cloud, spread), one);
    }
  }
}

TEST(NeighbourList, CellGridVisitsTheCellsAroundASphere) {
  // Four spheres on the x axis over 5.5 mm: with a 1 mm cutoff, 5 cells of 1.1 mm in one
  // row; the spheres in cells 0, 1, 2 and 4 (the last clamped into the grid).
  const std::vector<Vector3d> x = {Vector3d(0, 0, 0), Vector3d(1.5e-3, 0, 0), Vector3d(3e-3, 0, 0),
                                   Vector3d(5.5e-3, 0, 0)};
  const std::vector<double> d(x.size(), 5e-4);
  wurster::dem::CellGrid grid;
  grid.build(x, d, 1e-3, 1e6);
  auto found = [&](std::uint32_t i, std::int64_t reach) {
    std::vector<std::uint32_t> out;
    grid.for_each_near(i, reach, [&](std::uint32_t k) { out.push_back(grid.item()[k]); });
    return out;
  };
  EXPECT_EQ(found(0, 1), (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(found(1, 1), (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(found(3, 1), (std::vector<std::uint32_t>{3}));
  EXPECT_EQ(found(0, 5), (std::vector<std::uint32_t>{0, 1, 2, 3}));
  EXPECT_DOUBLE_EQ(grid.rs()[0], 2.5e-4);
  EXPECT_EQ(grid.cells(), 5u);  // 5 cells along x, one row: all stored
}
