// Coupling grid and exchange kernels: interpolation exactness, conservation of solid volume
// and drag across cells, and the refusal of particles outside the grid.
#include <gtest/gtest.h>

#include <numbers>

#include "wurster/coupler/exchange.hpp"

using wurster::coupler::CellFields;
using wurster::coupler::CouplingGrid;
using wurster::coupler::GasView;
using wurster::coupler::ParticleView;

namespace {
CouplingGrid grid() { return CouplingGrid({0, 0, 0}, {1, 2, 3}, {4, 5, 6}); }
}  // namespace

TEST(CouplingGrid, CellOfAndBounds) {
  const auto g = grid();
  EXPECT_EQ(g.size(), 120U);
  EXPECT_EQ(*g.cell_of({0.1, 0.1, 0.1}), 0U);
  EXPECT_EQ(*g.cell_of({1.0, 2.0, 3.0}), 119U);  // upper face belongs to the last cell
  EXPECT_FALSE(g.cell_of({1.01, 0, 0}).has_value());
  EXPECT_FALSE(g.cell_of({0, -1e-9, 0}).has_value());
}

TEST(CouplingGrid, TrilinearIsExactForLinearFields) {
  const auto g = grid();
  std::vector<double> f(g.size());
  for (int k = 0; k < 6; ++k) {
    for (int j = 0; j < 5; ++j) {
      for (int i = 0; i < 4; ++i) {
        const double x = (i + 0.5) * 0.25, y = (j + 0.5) * 0.4, z = (k + 0.5) * 0.5;
        f[static_cast<std::size_t>(i + 4 * (j + 5 * k))] = 1 + 2 * x - 3 * y + 0.5 * z;
      }
    }
  }
  double out = 0;
  // Inside the hull of cell centres a linear field is reproduced to round-off.
  g.interpolate(f, 1, {0.41, 1.13, 2.2}, {&out, 1});
  EXPECT_NEAR(out, 1 + 2 * 0.41 - 3 * 1.13 + 0.5 * 2.2, 1e-12);
}

TEST(Exchange, SolidVolumeIsConservedAcrossCells) {
  const auto g = grid();
  std::vector<std::uint64_t> id;
  std::vector<double> pos, vel, dia;
  for (int i = 0; i < 50; ++i) {
    id.push_back(i);
    pos.insert(pos.end(), {0.019 * i + 0.01, 0.037 * i + 0.01, 0.057 * i + 0.01});
    vel.insert(vel.end(), {0, 0, 0});
    dia.push_back(0.01 + 0.001 * i);
  }
  ParticleView p{id, pos, vel, dia};
  CellFields cells;
  wurster::coupler::map_gas_fraction(g, p, 0.0, cells);
  double solid = 0, expected = 0;
  for (double eps : cells.gas_fraction) {
    solid += (1 - eps) * g.cell_volume();
  }
  for (double d : dia) {
    expected += std::numbers::pi * d * d * d / 6;
  }
  // Summation order differs: round-off only.
  EXPECT_NEAR(solid, expected, 1e-14);
}

TEST(Exchange, ParticleOutsideGridIsNamed) {
  const auto g = grid();
  std::vector<std::uint64_t> id{17};
  std::vector<double> pos{5, 0, 0}, vel{0, 0, 0}, dia{0.01};
  CellFields cells;
  try {
    wurster::coupler::map_gas_fraction(g, {id, pos, vel, dia}, 0.0, cells);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particle 17"), std::string::npos) << e.what();
  }
}

TEST(Exchange, OverfullCellIsAnErrorUnlessClampIsConfigured) {
  const CouplingGrid g({0, 0, 0}, {0.01, 0.01, 0.01}, {1, 1, 1});
  std::vector<std::uint64_t> id{0};
  std::vector<double> pos{0.005, 0.005, 0.005}, vel{0, 0, 0}, dia{0.02};
  CellFields cells;
  EXPECT_THROW(wurster::coupler::map_gas_fraction(g, {id, pos, vel, dia}, 0.0, cells),
               std::runtime_error);
  wurster::coupler::map_gas_fraction(g, {id, pos, vel, dia}, 0.3, cells);
  EXPECT_EQ(cells.clamped_cells, 1U);
  EXPECT_DOUBLE_EQ(cells.gas_fraction[0], 0.3);
}

TEST(Exchange, DragSumsMatchParticleForces) {
  const auto g = grid();
  wurster::drag::DragRegistry reg;
  wurster::drag::register_builtin_drag_laws(reg);
  const auto law = reg.create("schiller_naumann");
  std::vector<std::uint64_t> id{0, 1, 2};
  std::vector<double> pos{0.1, 0.1, 0.1, 0.12, 0.1, 0.1, 0.9, 1.9, 2.9};
  std::vector<double> vel{0, 0, -1, 0, 0, -2, 1, 0, 0};
  std::vector<double> dia{2e-3, 2e-3, 3e-3};
  ParticleView p{id, pos, vel, dia};
  std::vector<double> u(3 * g.size(), 0.0), gp(3 * g.size(), 0.0), t(g.size(), 300.0);
  for (std::size_t c = 0; c < g.size(); ++c) {
    u[3 * c + 2] = 1.5;
  }
  GasView gas{u, gp, t, 1.2, 1.8e-5};
  CellFields cells;
  wurster::coupler::map_gas_fraction(g, p, 0.0, cells);
  std::vector<double> f(9), kp(3), re(3), tg(3);
  wurster::coupler::compute_forces(g, p, gas, *law, cells, f, kp, re, tg);
  // Momentum given by the gas = sum over cells of V_cell (A u - B); with uniform u this is
  // sum_i K_p (u - v_i), which equals the sum of the drag forces (no pressure gradient).
  double fz = 0, cell_z = 0;
  for (int i = 0; i < 3; ++i) {
    fz += f[3 * i + 2];
  }
  for (std::size_t c = 0; c < g.size(); ++c) {
    cell_z += g.cell_volume() * (cells.drag_implicit[c] * 1.5 - cells.drag_explicit[3 * c + 2]);
  }
  EXPECT_NEAR(fz, cell_z, 1e-15 * std::abs(fz) + 1e-18);
  EXPECT_DOUBLE_EQ(tg[2], 300.0);
}
