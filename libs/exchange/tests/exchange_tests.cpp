// Coupling grid and exchange kernels: interpolation exactness, conservation of solid volume
// and drag across cells, and the refusal of particles outside the grid.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "wurster/coupler/exchange.hpp"
#include "wurster/coupler/gas_walls.hpp"

using wurster::coupler::CellFields;
using wurster::coupler::CouplingGrid;
using wurster::coupler::GasView;
using wurster::coupler::ParticleView;

namespace {
CouplingGrid grid() { return CouplingGrid({0, 0, 0}, {1, 2, 3}, {4, 5, 6}); }

// A built-in drag law by name, with its default parameters.
std::unique_ptr<wurster::drag::DragLaw> builtin_law(const std::string& name) {
  wurster::drag::DragRegistry reg;
  wurster::drag::register_builtin_drag_laws(reg);
  return reg.create(name);
}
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
  std::size_t q = 0;  // i + 4 * (j + 5 * k): i runs fastest
  for (int k = 0; k < 6; ++k) {
    for (int j = 0; j < 5; ++j) {
      for (int i = 0; i < 4; ++i) {
        const double x = (i + 0.5) * 0.25, y = (j + 0.5) * 0.4, z = (k + 0.5) * 0.5;
        f[q++] = 1 + 2 * x - 3 * y + 0.5 * z;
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
  wurster::coupler::map_gas_fraction(g, p, wurster::coupler::map_particles(g, p, {}), 0.0, cells);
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
  try {
    const ParticleView pv{id, pos, vel, dia};
    (void)wurster::coupler::map_particles(g, pv, {});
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
  const ParticleView pv{id, pos, vel, dia};
  const auto w = wurster::coupler::map_particles(g, pv, {});
  EXPECT_THROW(wurster::coupler::map_gas_fraction(g, pv, w, 0.0, cells), std::runtime_error);
  wurster::coupler::map_gas_fraction(g, pv, w, 0.3, cells);
  EXPECT_EQ(cells.clamped_cells, 1U);
  EXPECT_DOUBLE_EQ(cells.gas_fraction[0], 0.3);
}

TEST(Exchange, DragSumsMatchParticleForces) {
  const auto g = grid();
  const auto law = builtin_law("schiller_naumann");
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
  const auto w = wurster::coupler::map_particles(g, p, {});
  wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
  std::vector<double> f(9), kp(3), re(3), tg(3);
  wurster::coupler::compute_forces({.grid = g,
                                    .particles = p,
                                    .weights = w,
                                    .gas = gas,
                                    .law = *law,
                                    .cells = cells,
                                    .force = f,
                                    .k_p = kp,
                                    .reynolds = re,
                                    .gas_temperature = tg});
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

namespace {

using wurster::coupler::MappingOptions;

// A cloud of particles, some straddling cell faces and some touching the grid boundary.
struct Cloud {
  std::vector<std::uint64_t> id;
  std::vector<double> pos, vel, dia;
  ParticleView view() const { return {id, pos, vel, dia}; }
};

Cloud cloud() {
  Cloud c;
  for (int i = 0; i < 40; ++i) {
    c.id.push_back(static_cast<std::uint64_t>(i));
    // Deterministic scatter over the box [0,1]x[0,2]x[0,3], first few on the faces.
    const double t = 0.618033988749895 * (i + 1);
    c.pos.insert(c.pos.end(), {i < 3 ? 0.0 : t - std::floor(t), 2.0 * std::fmod(1.7 * t, 1.0),
                               i == 1 ? 3.0 : 3.0 * std::fmod(2.3 * t, 1.0)});
    c.vel.insert(c.vel.end(), {0.1 * i, -0.2, 0.05 * i});
    c.dia.push_back(0.05 + 0.002 * i);
  }
  return c;
}

// The options of mapping `name`: the parameters below where it declares them, its
// defaults for the rest.
MappingOptions options(const std::string& name, double sigma = 0.1, int k = 5) {
  const std::map<std::string, double> known{{"sigma", sigma}, {"resolution", k}};
  wurster::coupler::MappingParams params;
  for (const auto& spec : wurster::coupler::builtin_mappings().find(name)->params) {
    if (known.count(spec.name) != 0) params[spec.name] = known.at(spec.name);
  }
  return wurster::coupler::mapping_options(name, params);
}

// Every registered mapping method (the tests over all of them cover a new one too).
std::vector<std::string> all_mappings() {
  std::vector<std::string> names;
  for (const auto& m : wurster::coupler::builtin_mappings().entries()) names.push_back(m.name);
  return names;
}

}  // namespace

class MappingConservation : public ::testing::TestWithParam<std::string> {};

TEST_P(MappingConservation, SolidVolumeAndDragMomentumAreConserved) {
  const auto g = grid();
  const Cloud c = cloud();
  const auto p = c.view();
  const auto w = wurster::coupler::map_particles(g, p, options(GetParam()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    double sum = 0;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      sum += w.weight[k];
    }
    EXPECT_NEAR(sum, 1.0, 1e-14) << "particle " << i;  // normalised weights: round-off only
  }
  CellFields cells;
  wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
  double solid = 0, expected = 0;
  for (double eps : cells.gas_fraction) {
    solid += (1 - eps) * g.cell_volume();
  }
  for (double d : c.dia) {
    expected += std::numbers::pi * d * d * d / 6;
  }
  EXPECT_NEAR(solid, expected, 1e-13 * expected + 1e-16);
  const auto law = builtin_law("gidaspow");
  std::vector<double> u(3 * g.size(), 0.0), gp(3 * g.size(), 0.0);
  for (std::size_t k = 0; k < g.size(); ++k) {
    u[3 * k + 2] = 2.0;  // uniform gas velocity: cell momentum = sum of particle drag
  }
  GasView gas{u, gp, {}, 1.2, 1.8e-5};
  std::vector<double> f(3 * p.size()), kp(p.size()), re(p.size()), tg(p.size());
  wurster::coupler::compute_forces({.grid = g,
                                    .particles = p,
                                    .weights = w,
                                    .gas = gas,
                                    .law = *law,
                                    .cells = cells,
                                    .force = f,
                                    .k_p = kp,
                                    .reynolds = re,
                                    .gas_temperature = tg});
  for (int j = 0; j < 3; ++j) {
    double fp = 0, fc = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      fp += f[3 * i + j];
    }
    for (std::size_t k = 0; k < g.size(); ++k) {
      fc += g.cell_volume() *
            (cells.drag_implicit[k] * u[3 * k + j] - cells.drag_explicit[3 * k + j]);
    }
    EXPECT_NEAR(fp, fc, 1e-12 * (std::abs(fp) + 1e-12)) << "component " << j;
  }
}

INSTANTIATE_TEST_SUITE_P(AllMappings, MappingConservation, ::testing::ValuesIn(all_mappings()),
                         [](const auto& param_info) { return param_info.param; });

TEST(Mapping, DividedSplitsAParticleOnACellFaceInHalves) {
  const CouplingGrid g({0, 0, 0}, {2, 1, 1}, {2, 1, 1});
  std::vector<std::uint64_t> id{0};
  std::vector<double> pos{1.0, 0.5, 0.5}, vel{0, 0, 0}, dia{0.4};
  // 6 (even): no satellite point lies on the face itself.
  const MappingOptions o = options("divided", 0.1, 6);
  const auto w = wurster::coupler::map_particles(g, {id, pos, vel, dia}, o);
  ASSERT_EQ(w.cell.size(), 2U);
  // Symmetric satellite set about the face: exactly half each (round-off).
  EXPECT_NEAR(w.weight[0], 0.5, 1e-15);
  EXPECT_NEAR(w.weight[1], 0.5, 1e-15);
}

TEST(Mapping, GaussianWeightsAreSymmetricAboutACellCentre) {
  const CouplingGrid g({0, 0, 0}, {5, 5, 5}, {5, 5, 5});
  std::vector<std::uint64_t> id{0};
  std::vector<double> pos{2.5, 2.5, 2.5}, vel{0, 0, 0}, dia{0.1};
  const MappingOptions o = options("gaussian", 0.8);
  const auto w = wurster::coupler::map_particles(g, {id, pos, vel, dia}, o);
  double west = 0, east = 0, centre = 0;
  for (std::size_t k = 0; k < w.cell.size(); ++k) {
    if (w.cell[k] == 12 + 25 * 2) centre = w.weight[k];
    if (w.cell[k] == 11 + 25 * 2) west = w.weight[k];
    if (w.cell[k] == 13 + 25 * 2) east = w.weight[k];
  }
  EXPECT_DOUBLE_EQ(west, east);
  // Neighbour / centre = exp(-h^2 / (2 sigma^2)) with h = 1, sigma = 0.8.
  EXPECT_NEAR(west / centre, std::exp(-1.0 / (2 * 0.64)), 1e-14);
}

TEST(Exchange, ThirdLawHoldsExactlyWithMappingInterpolation) {
  // A sheared gas (u_z varies in x): with the particles' own mapping weights the drag they
  // receive equals what the cell terms take from the gas, to round-off; with trilinear
  // interpolation the two differ by the interpolation error (checked to be non-zero, so the
  // first assertion is not trivially true).
  const auto g = grid();
  const Cloud c = cloud();
  const auto p = c.view();
  const auto law = builtin_law("gidaspow");
  std::vector<double> u(3 * g.size(), 0.0), gp(3 * g.size(), 0.0);
  for (std::size_t k = 0; k < g.size(); ++k) {
    u[3 * k + 2] = 1.0 + 3.0 * static_cast<double>(k % 4);
  }
  GasView gas{u, gp, {}, 1.2, 1.8e-5};
  double gap[2] = {0, 0};
  for (int mode = 0; mode < 2; ++mode) {
    const auto w = wurster::coupler::map_particles(g, p, options("divided"));
    CellFields cells;
    wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
    std::vector<double> f(3 * p.size()), kp(p.size()), re(p.size()), tg(p.size()),
        drag(3 * p.size());
    wurster::coupler::compute_forces({.grid = g,
                                      .particles = p,
                                      .weights = w,
                                      .gas = gas,
                                      .law = *law,
                                      .cells = cells,
                                      .force = f,
                                      .k_p = kp,
                                      .reynolds = re,
                                      .gas_temperature = tg,
                                      .interpolate_with_weights = mode == 1,
                                      .drag_force = drag});
    const auto m = wurster::coupler::momentum_exchange(g, gas, cells, drag);
    gap[mode] = std::abs(m.on_particles[2] - m.from_gas[2]) / std::abs(m.on_particles[2]);
  }
  EXPECT_LT(gap[1], 1e-13);  // round-off of sums over 40 particles
  EXPECT_GT(gap[0], 1e-6);
}

TEST(HeatExchange, ParticleAmountsSumToTheCellAmounts) {
  // The cell coefficients and the per-particle amounts use the same weights, so for any cell
  // means T-bar, Y-bar the particles' heat and vapour sum to what the cells took,
  // sum_c V (b - a T-bar) and sum_c V (b_Y - a_Y Y-bar), to round-off; for every mapping.
  const auto g = grid();
  const Cloud c = cloud();
  const auto p = c.view();
  const std::size_t n = p.size();
  std::vector<double> ha(n), ts(n), gm(n), ys(n), e(n);
  for (std::size_t i = 0; i < n; ++i) {
    ha[i] = 1e-3 * (1.0 + 0.1 * static_cast<double>(i));
    ts[i] = 300.0 + static_cast<double>(i % 7);
    gm[i] = 5e-7 * (1.0 + 0.05 * static_cast<double>(i));
    ys[i] = 0.02 + 0.001 * static_cast<double>(i % 5);
    e[i] = 1e4 * static_cast<double>(i % 3);
  }
  std::vector<double> tbar(g.size()), ybar(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) {
    tbar[k] = 320.0 + std::sin(static_cast<double>(k));
    ybar[k] = 0.01 + 0.005 * std::cos(static_cast<double>(k));
  }
  for (const auto& kind : all_mappings()) {
    const auto w = wurster::coupler::map_particles(g, p, options(kind));
    const wurster::coupler::ParticleTransfer t{ha, ts, gm, ys, e};
    wurster::coupler::HeatCellFields cells;
    wurster::coupler::map_heat_exchange(g, w, t, cells);
    std::vector<double> q(n), m(n);
    wurster::coupler::distribute_heat_exchange(w, t, tbar, ybar, q, m);
    double q_cells = 0, m_cells = 0, e_cells = 0, q_part = 0, m_part = 0, e_part = 0, q_abs = 0;
    const double v = g.cell_volume();
    for (std::size_t k = 0; k < g.size(); ++k) {
      q_cells += v * (cells.heat_explicit[k] - cells.heat_implicit[k] * tbar[k]);
      m_cells += v * (cells.vapour_explicit[k] - cells.vapour_implicit[k] * ybar[k]);
      e_cells += v * (cells.enthalpy_explicit[k] - cells.enthalpy_implicit[k] * ybar[k]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      q_part += q[i];
      m_part += m[i];
      e_part += m[i] * e[i];
      q_abs += ha[i] * 320.0;
    }
    // Sums of ~100 terms of size hA T ~ 0.3 W whose total is ~1e-2 W: round-off of 1e-14 q_abs.
    EXPECT_NEAR(q_part, q_cells, 1e-14 * q_abs) << kind;
    EXPECT_NEAR(m_part, m_cells, 1e-14 * 5e-7 * 40 * 0.03) << kind;
    EXPECT_NEAR(e_part, e_cells, 1e-14 * 5e-7 * 40 * 0.03 * 2e4) << kind;
    EXPECT_GT(std::abs(q_part), 1e-3);
  }
  // A negative conductance is refused, naming the particle.
  ha[3] = -1.0;
  const auto w = wurster::coupler::map_particles(g, p, options("pcm"));
  wurster::coupler::HeatCellFields cells;
  EXPECT_THROW(wurster::coupler::map_heat_exchange(g, w, {ha, ts, gm, ys, e}, cells),
               std::invalid_argument);
}

TEST(SolidCells, NoShareStaysInASolidCellAndEachGoesToTheNearestOpenCell) {
  // grid(): 4 x 5 x 6 cells of 0.25 x 0.4 x 0.5 m. Solid: every cell with i = 0 (a wall
  // along x = 0) and cell (2, 2, 2). Every mapping: no weight left in a solid cell, weights
  // still sum to 1, rows without a solid cell bitwise unchanged, and a pcm particle of a
  // solid cell moves to the open neighbour whose centre is nearest to it.
  const auto g = grid();
  const auto& nc = g.cells();
  std::vector<std::uint8_t> open(g.size(), 1);
  for (std::size_t c = 0; c < g.size(); ++c) {
    if (c % nc[0] == 0) open[c] = 0;
  }
  const std::size_t mid = 2 + nc[0] * (2 + nc[1] * 2);
  open[mid] = 0;
  const Cloud c = cloud();
  const auto p = c.view();
  std::size_t moved_rows = 0;
  for (const auto& kind : all_mappings()) {
    const auto before = wurster::coupler::map_particles(g, p, options(kind));
    auto w = before;
    wurster::coupler::redirect_solid_shares(g, open, p, w);
    ASSERT_EQ(w.offset.size(), before.offset.size());
    for (std::size_t i = 0; i + 1 < w.offset.size(); ++i) {
      double sum = 0.0;
      bool had_solid = false;
      for (std::size_t k = before.offset[i]; k < before.offset[i + 1]; ++k) {
        had_solid |= open[before.cell[k]] == 0;
      }
      for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
        EXPECT_EQ(open[w.cell[k]], 1) << "particle " << i << " kind " << kind;
        sum += w.weight[k];
      }
      // ~30 shares of size ~1/30 summed in another order: round-off only.
      EXPECT_NEAR(sum, 1.0, 1e-13) << i;
      if (!had_solid) {
        ASSERT_EQ(w.offset[i + 1] - w.offset[i], before.offset[i + 1] - before.offset[i]);
        for (std::size_t k = 0; k < w.offset[i + 1] - w.offset[i]; ++k) {
          EXPECT_EQ(w.cell[w.offset[i] + k], before.cell[before.offset[i] + k]);
          EXPECT_EQ(w.weight[w.offset[i] + k], before.weight[before.offset[i] + k]);
        }
      } else {
        ++moved_rows;
      }
    }
  }
  EXPECT_GT(moved_rows, 10U);  // the test exercises the move (40 particles, 1/4 in i = 0)
  // pcm, one particle in the solid cell (2,2,2) near its +x face: goes to (3,2,2).
  Cloud one;
  one.id = {7};
  one.pos = {0.74, 1.0, 1.25};
  one.vel = {0, 0, 0};
  one.dia = {0.01};
  auto w = wurster::coupler::map_particles(g, one.view(), options("pcm"));
  ASSERT_EQ(w.cell[0], mid);
  wurster::coupler::redirect_solid_shares(g, open, one.view(), w);
  ASSERT_EQ(w.cell.size(), 1U);
  EXPECT_EQ(w.cell[0], mid + 1);
  EXPECT_EQ(w.weight[0], 1.0);
  // Nothing open within two cells: refused naming the particle.
  std::vector<std::uint8_t> closed(g.size(), 0);
  auto w2 = wurster::coupler::map_particles(g, one.view(), options("pcm"));
  try {
    wurster::coupler::redirect_solid_shares(g, closed, one.view(), w2);
    ADD_FAILURE() << "no open cell: expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particle 7"), std::string::npos) << e.what();
  }
}

#include "wurster/coupler/coating.hpp"

TEST(Coating, ThicknessAndClassStatisticsByHand) {
  // The shell formula against the cube root written out (1 mg of polymer on a 1.8 mm core).
  const double d = 1.8e-3, rho = 1300.0, m = 1e-6;
  const double v = m / rho;
  const double exact = 0.5 * (std::cbrt(d * d * d + 6.0 * v / std::numbers::pi) - d);
  EXPECT_NEAR(wurster::coupler::coating_thickness(d, m, rho), exact, 1e-15);
  EXPECT_EQ(wurster::coupler::coating_thickness(d, 0.0, rho), 0.0);
  // Two classes by distinct diameter; the small one with thicknesses l, 3l (mean 2l, std l,
  // CV 0.5) built by choosing the masses.
  auto mass_for = [&](double dd, double l) {
    return rho * std::numbers::pi / 6.0 * (std::pow(dd + 2 * l, 3) - dd * dd * dd);
  };
  const double l = 1e-5;
  const std::vector<double> dia{1.8e-3, 2.6e-3, 1.8e-3, 2.6e-3};
  const std::vector<double> mc{mass_for(1.8e-3, l), mass_for(2.6e-3, 2 * l),
                               mass_for(1.8e-3, 3 * l), mass_for(2.6e-3, 2 * l)};
  const auto cls = wurster::coupler::coating_classes(dia, mc, rho, {});
  ASSERT_EQ(cls.size(), 2U);
  EXPECT_EQ(cls[0].count, 2U);
  EXPECT_NEAR(cls[0].thickness_mean, 2 * l, 1e-15);
  EXPECT_NEAR(cls[0].thickness_std, l, 1e-15);
  EXPECT_NEAR(cls[0].thickness_cv, 0.5, 1e-9);
  EXPECT_NEAR(cls[1].thickness_mean, 2 * l, 1e-15);
  EXPECT_NEAR(cls[1].thickness_cv, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(cls[1].diameter_min, 2.6e-3);
  // With an edge at 2.2 mm: the same two classes.
  const std::vector<double> edges{2.2e-3};
  const auto by_edge = wurster::coupler::coating_classes(dia, mc, rho, edges);
  ASSERT_EQ(by_edge.size(), 2U);
  EXPECT_EQ(by_edge[1].count, 2U);
  EXPECT_THROW((void)wurster::coupler::coating_classes(dia, std::vector<double>(3, 0.0), rho, {}),
               std::invalid_argument);
}

// ---- Coupling grid coarser than the fluid grid -------------------------------------------
namespace {

using wurster::coupler::Coarsening;

// A small coater cross-section on a fluid grid of 24 x 24 x 12 cells over [-1.2, 1.2]^2 x
// [0, 1.2] (h = 0.1): cells whose centre lies beyond r = 1.1 are solid (the vessel wall),
// and a zero-thickness tube wall r = 0.5 for 0.3 < z < 0.9 separates the inside from the
// annulus; the coupling grid groups 3 x 3 x 3 fluid cells (L = 0.3), so coarse cells
// straddle both the vessel wall and the tube.
constexpr double kTube = 0.5, kVessel = 1.1;
CouplingGrid fluid() { return CouplingGrid({-1.2, -1.2, 0}, {1.2, 1.2, 1.2}, {24, 24, 12}); }

bool tube_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // Either point at the tube's height and the two on opposite sides of r = kTube (a
  // segment that passes over the edge counts too: conservative, only inside cut cells).
  const bool za = a.z() > 0.3 && a.z()<0.9, zb = b.z()> 0.3 && b.z() < 0.9;
  return (za || zb) && ((std::hypot(a.x(), a.y()) < kTube) != (std::hypot(b.x(), b.y()) < kTube));
}

Coarsening coater(Coarsening::Weighting wt) {
  const auto f = fluid();
  Coarsening c;
  c.factor = {3, 3, 3};
  c.weighting = wt;
  c.open.assign(f.size(), 1);
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double x = -1.2 + (static_cast<double>(k % 24) + 0.5) * 0.1;
    const double y = -1.2 + (static_cast<double>((k / 24) % 24) + 0.5) * 0.1;
    if (std::hypot(x, y) > kVessel) c.open[k] = 0;
  }
  c.wall_between = tube_between;
  return c;
}

// Particles inside the vessel, many within a diameter of the tube wall or the vessel wall.
Cloud coater_cloud() {
  Cloud c;
  for (int i = 0; i < 120; ++i) {
    const double t = 0.618033988749895 * (i + 1);
    const double r = i % 3 == 0   ? kTube + (std::fmod(3.1 * t, 1.0) - 0.5) * 0.08   // at the tube
                     : i % 3 == 1 ? kVessel - 0.02 - 0.05 * std::fmod(1.3 * t, 1.0)  // at the wall
                                  : 1.05 * std::fmod(1.7 * t, 1.0);
    const double a = 2 * std::numbers::pi * std::fmod(t, 1.0);
    c.id.push_back(static_cast<std::uint64_t>(i));
    c.pos.insert(c.pos.end(),
                 {r * std::cos(a), r * std::sin(a), 0.05 + 1.1 * std::fmod(2.3 * t, 1.0)});
    c.vel.insert(c.vel.end(), {0.1 * std::sin(a), -0.2, 0.5 - 0.01 * i});
    c.dia.push_back(0.03 + 0.0002 * i);
  }
  return c;
}

struct CoarseCase {
  std::string kind;
  Coarsening::Weighting weighting;
};

void PrintTo(const CoarseCase& c, std::ostream* os) {
  *os << c.kind << (c.weighting == Coarsening::Weighting::kUniform ? " uniform" : " length_scale");
}

}  // namespace

class CoarseConservation : public ::testing::TestWithParam<CoarseCase> {};

TEST_P(CoarseConservation, SolidVolumeAndMomentumExchangeNearWallsAndAcrossTheTube) {
  const auto f = fluid();
  const auto c = coater(GetParam().weighting);
  const auto coarse = wurster::coupler::coarsen(f, c.factor);
  ASSERT_EQ(coarse.cells()[0], 8U);
  const Cloud cl = coater_cloud();
  const auto p = cl.view();
  auto o = options(GetParam().kind, 0.2);
  o.interpolate_with_weights = true;
  const auto w = wurster::coupler::map_particles_coarse(f, coarse, p, o, c);
  std::size_t straddling = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    double sum = 0;
    const Eigen::Vector3d x(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
    const bool inside = std::hypot(x.x(), x.y()) < kTube;
    bool tube_cell = false;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      sum += w.weight[k];
      EXPECT_EQ(c.open[w.cell[k]], 1) << "particle " << i << " put volume into a solid cell";
      const std::size_t cell = w.cell[k];
      const std::size_t layer = cell / 576;  // the cell's k on the 24 x 24 x n grid
      const Eigen::Vector3d xc(-1.2 + (double(cell % 24) + 0.5) * 0.1,
                               -1.2 + (double((cell / 24) % 24) + 0.5) * 0.1,
                               (double(layer) + 0.5) * 0.1);
      if (xc.z() > 0.3 && xc.z() < 0.9 && x.z() > 0.3 && x.z() < 0.9) {
        // Nothing crosses the tube wall between particle centre and cell centre.
        EXPECT_EQ(std::hypot(xc.x(), xc.y()) < kTube, inside)
            << "particle " << i << " at r = " << std::hypot(x.x(), x.y())
            << " reached a cell across the tube";
        tube_cell = true;
      }
    }
    straddling += tube_cell && std::abs(std::hypot(x.x(), x.y()) - kTube) < 0.05;
    EXPECT_NEAR(sum, 1.0, 1e-14) << "particle " << i;
  }
  EXPECT_GT(straddling, 10U);  // the case does test the tube wall
  CellFields cells;
  wurster::coupler::map_gas_fraction(f, p, w, 0.0, cells);
  double solid = 0, expected = 0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    solid += (1 - cells.gas_fraction[k]) * f.cell_volume();
    if (c.open[k] == 0) {
      EXPECT_EQ(cells.gas_fraction[k], 1.0);
    }
  }
  for (double d : cl.dia) expected += std::numbers::pi * d * d * d / 6;
  EXPECT_NEAR(solid, expected, 1e-13 * expected);  // round-off of sums over 6,912 cells
  // A sheared, non-uniform gas, so a wrong weight would show up in the momentum sums.
  std::vector<double> u(3 * f.size()), gp(3 * f.size(), 0.0);
  for (std::size_t k = 0; k < f.size(); ++k) {
    u[3 * k] = 0.3 * static_cast<double>(k % 7);
    u[3 * k + 1] = -0.1 * static_cast<double>(k % 5);
    u[3 * k + 2] = 1.0 + 0.2 * static_cast<double>(k % 24);
  }
  GasView gas{u, gp, {}, 1.2, 1.8e-5};
  const auto law = builtin_law("gidaspow");
  std::vector<double> fo(3 * p.size()), kp(p.size()), re(p.size()), tg(p.size()),
      drag(3 * p.size());
  wurster::coupler::compute_forces({.grid = f,
                                    .particles = p,
                                    .weights = w,
                                    .gas = gas,
                                    .law = *law,
                                    .cells = cells,
                                    .force = fo,
                                    .k_p = kp,
                                    .reynolds = re,
                                    .gas_temperature = tg,
                                    .interpolate_with_weights = true,
                                    .drag_force = drag});
  const auto m = wurster::coupler::momentum_exchange(f, gas, cells, drag);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(m.on_particles[j], m.from_gas[j], 1e-12 * std::abs(m.on_particles[j]))
        << "component " << j;
  }
}

std::vector<CoarseCase> coarse_cases() {
  std::vector<CoarseCase> cases;
  for (const auto& name : all_mappings()) {
    for (const auto wt : {Coarsening::Weighting::kUniform, Coarsening::Weighting::kLengthScale}) {
      cases.push_back({name, wt});
    }
  }
  return cases;
}

// Named by method and weighting (e.g. pcm_uniform): stable across runs, as ctest needs.
INSTANTIATE_TEST_SUITE_P(AllMappingsAndWeightings, CoarseConservation,
                         ::testing::ValuesIn(coarse_cases()), [](const auto& param_info) {
                           return param_info.param.kind +
                                  (param_info.param.weighting == Coarsening::Weighting::kUniform
                                       ? "_uniform"
                                       : "_length_scale");
                         });

TEST(Coarse, UniformWeightingGivesEveryOpenFluidCellTheCoarseSolidFraction) {
  // One particle in the middle of a coarse cell of 2 x 2 x 2 fluid cells, one of them solid:
  // the 7 open ones share its volume equally (solid fraction V_p / 7 V_f each).
  const CouplingGrid f({0, 0, 0}, {4, 4, 4}, {4, 4, 4});
  Coarsening c;
  c.factor = {2, 2, 2};
  c.open.assign(f.size(), 1);
  c.open[0] = 0;
  const auto coarse = wurster::coupler::coarsen(f, c.factor);
  std::vector<std::uint64_t> id{0};
  std::vector<double> pos{1.0, 1.0, 1.0}, vel{0, 0, 0}, dia{0.5};
  const ParticleView p{id, pos, vel, dia};
  const auto w = wurster::coupler::map_particles_coarse(f, coarse, p, {}, c);
  ASSERT_EQ(w.cell.size(), 7U);
  for (double x : w.weight) EXPECT_NEAR(x, 1.0 / 7.0, 1e-15);
  // Length-scale weighting: the particle moved toward the corner cell 1 + 4 * 0 gets more
  // there than in the opposite corner (hat of half-width L = 2).
  c.weighting = Coarsening::Weighting::kLengthScale;
  std::vector<double> pos2{1.9, 0.1, 0.1};
  const auto w2 = wurster::coupler::map_particles_coarse(f, coarse, {id, pos2, vel, dia}, {}, c);
  double near = 0, far = 0;
  for (std::size_t k = 0; k < w2.cell.size(); ++k) {
    if (w2.cell[k] == 1) near = w2.weight[k];                   // centre (1.5, 0.5, 0.5)
    if (w2.cell[k] == 0 + 4 * (1 + 4 * 1)) far = w2.weight[k];  // centre (0.5, 1.5, 1.5)
  }
  // Hat weights prod (1 - |dx| / 2): near (0.8 0.8 0.8), far (0.3 0.3 0.3).
  EXPECT_NEAR(near / far, std::pow(0.8 / 0.3, 3), 1e-12);
}

TEST(Coarse, FactorMustDivideTheFluidCells) {
  try {
    (void)wurster::coupler::coarsen(fluid(), {5, 3, 3});
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("coupling.coarsening"), std::string::npos) << m;
    EXPECT_NE(m.find("24"), std::string::npos) << m;
  }
}

TEST(Coarse, RestrictionAveragesTheOpenFluidCells) {
  const CouplingGrid f({0, 0, 0}, {2, 1, 1}, {2, 1, 1});
  Coarsening c;
  c.factor = {2, 1, 1};
  c.open = {1, 1};
  const auto coarse = wurster::coupler::coarsen(f, c.factor);
  std::vector<double> out;
  const std::vector<double> field{1.0, 3.0};
  wurster::coupler::restrict_to_coarse(f, coarse, c, field, 1, out);
  EXPECT_DOUBLE_EQ(out[0], 2.0);
  c.open = {0, 1};
  wurster::coupler::restrict_to_coarse(f, coarse, c, field, 1, out);
  EXPECT_DOUBLE_EQ(out[0], 3.0);
}

// compute_forces evaluates the particles in parallel and sums the cells serially: forces,
// K_p and the cell terms are bitwise the same for 1 and 3 threads (5,000 random particles,
// a sheared gas field, Gidaspow on both sides of its switch).
TEST(Exchange, ForcesAreBitwiseTheSameForAnyThreadCount) {
  const CouplingGrid g({0, 0, 0}, {0.05, 0.05, 0.1}, {5, 5, 10});
  const auto law = builtin_law("gidaspow");
  const std::size_t n = 5000;
  std::vector<std::uint64_t> id(n);
  std::vector<double> pos(3 * n), vel(3 * n), dia(n);
  std::uint64_t s = 12345;
  auto uniform = [&s]() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
  };
  for (std::size_t i = 0; i < n; ++i) {
    id[i] = i;
    pos[3 * i] = 0.05 * uniform();
    pos[3 * i + 1] = 0.05 * uniform();
    pos[3 * i + 2] = 0.1 * uniform() * uniform();  // denser near the bottom
    for (int j = 0; j < 3; ++j) vel[3 * i + j] = uniform() - 0.5;
    dia[i] = 1.5e-3 + 1e-3 * uniform();
  }
  ParticleView p{id, pos, vel, dia};
  std::vector<double> u(3 * g.size()), gp(3 * g.size()), t(g.size(), 300.0);
  for (std::size_t c = 0; c < g.size(); ++c) {
    u[3 * c + 2] = 1.0 + 0.1 * static_cast<double>(c % 7);
    u[3 * c] = 0.05 * static_cast<double>(c % 3);
    gp[3 * c + 2] = -100.0 - static_cast<double>(c % 5);
  }
  GasView gas{u, gp, t, 1.2, 1.8e-5};
  const auto w = wurster::coupler::map_particles(g, p, {});
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    CellFields cells;
    wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
    std::vector<double> f(3 * n), kp(n), re(n), tg(n);
    wurster::coupler::compute_forces({.grid = g,
                                      .particles = p,
                                      .weights = w,
                                      .gas = gas,
                                      .law = *law,
                                      .cells = cells,
                                      .force = f,
                                      .k_p = kp,
                                      .reynolds = re,
                                      .gas_temperature = tg});
    return std::make_tuple(f, kp, cells.drag_implicit, cells.drag_explicit);
  };
  const auto one = run(1);
  const auto three = run(3);
  EXPECT_TRUE(std::get<0>(one) == std::get<0>(three));
  EXPECT_TRUE(std::get<1>(one) == std::get<1>(three));
  EXPECT_TRUE(std::get<2>(one) == std::get<2>(three));
  EXPECT_TRUE(std::get<3>(one) == std::get<3>(three));
  double eps_min = 1.0;
  CellFields cells;
  wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
  for (double e : cells.gas_fraction) eps_min = std::min(eps_min, e);
  EXPECT_LT(eps_min, 0.8);  // the dense cells take Gidaspow's Ergun branch
}

namespace {

// A random bed on a 5 x 5 x 10 grid of 1 cm cells (denser near the bottom, so Gidaspow sees
// both of its branches), in random order or sorted by cell as dem-node leaves the particles.
Cloud random_bed(const CouplingGrid& g, std::size_t n, std::uint64_t seed, bool sorted) {
  Cloud c;
  std::uint64_t s = seed;
  auto uniform = [&s]() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
  };
  std::vector<std::array<double, 7>> rows(n);
  for (auto& r : rows) {
    r = {0.05 * uniform(), 0.05 * uniform(), 0.1 * uniform() * uniform(), uniform() - 0.5,
         uniform() - 0.5,  uniform() - 0.5,  1.5e-3 + 1e-3 * uniform()};
  }
  if (sorted) {
    std::stable_sort(rows.begin(), rows.end(), [&g](const auto& a, const auto& b) {
      return *g.cell_of({a[0], a[1], a[2]}) < *g.cell_of({b[0], b[1], b[2]});
    });
  }
  for (std::size_t i = 0; i < n; ++i) {
    c.id.push_back(1000 + i);
    c.pos.insert(c.pos.end(), {rows[i][0], rows[i][1], rows[i][2]});
    c.vel.insert(c.vel.end(), {rows[i][3], rows[i][4], rows[i][5]});
    c.dia.push_back(rows[i][6]);
  }
  return c;
}

// A sheared gas with a pressure gradient and a temperature field on g.
struct Gas {
  std::vector<double> u, gp, t;
  GasView view(bool with_temperature) const {
    return {u, gp, with_temperature ? std::span<const double>(t) : std::span<const double>(), 1.2,
            1.8e-5};
  }
};

Gas sheared_gas(const CouplingGrid& g) {
  Gas gas;
  gas.u.resize(3 * g.size());
  gas.gp.resize(3 * g.size());
  gas.t.resize(g.size());
  for (std::size_t c = 0; c < g.size(); ++c) {
    gas.u[3 * c] = 0.05 * static_cast<double>(c % 3) - 0.02;
    gas.u[3 * c + 1] = -0.03 * static_cast<double>(c % 4);
    gas.u[3 * c + 2] = 1.0 + 0.1 * static_cast<double>(c % 7);
    gas.gp[3 * c] = 3.0 * static_cast<double>(c % 5);
    gas.gp[3 * c + 1] = -2.0 * static_cast<double>(c % 6);
    gas.gp[3 * c + 2] = -100.0 - static_cast<double>(c % 5);
    gas.t[c] = 300.0 + 0.7 * static_cast<double>(c % 11);
  }
  return gas;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

// compute_forces against the per-particle definition written out plainly (the trilinear
// interpolate() of each field, the weighted gas fraction, DragLaw::evaluate, model A's force):
// bitwise the same for 1, 2 and 3 threads, random and cell-sorted order, with and without
// a gas temperature, trilinear and mapping-weight interpolation, pcm and gaussian weights.
// The batched drag law, the interleaved gas and the blocked loop must change no bit.
TEST(Exchange, ForcesAreBitwiseThePerParticleDefinition) {
  const CouplingGrid g({0, 0, 0}, {0.05, 0.05, 0.1}, {5, 5, 10});
  wurster::drag::DragRegistry reg;
  wurster::drag::register_builtin_drag_laws(reg);
  const Gas gas = sheared_gas(g);
  const std::size_t n = 3001;  // not a multiple of any block size
  for (const bool sorted : {false, true}) {
    const Cloud cl = random_bed(g, n, sorted ? 77 : 78, sorted);
    const auto p = cl.view();
    for (const std::string kind : {"pcm", "gaussian"}) {
      const MappingOptions o = options(kind, 4e-3);
      const auto w = wurster::coupler::map_particles(g, p, o);
      CellFields cells;
      wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
      for (const bool with_t : {true, false}) {
        const GasView gv = gas.view(with_t);
        for (const bool by_weights : {false, true}) {
          for (const char* name : {"gidaspow", "wen_yu", "beetstra"}) {
            const auto law = reg.create(name);
            // The definition, particle by particle.
            std::vector<double> f0(3 * n), kp0(n), re0(n), t0(n, -1.0), d0(3 * n);
            for (std::size_t i = 0; i < n; ++i) {
              const Eigen::Vector3d x(p.position[3 * i], p.position[3 * i + 1],
                                      p.position[3 * i + 2]);
              const Eigen::Vector3d v(p.velocity[3 * i], p.velocity[3 * i + 1],
                                      p.velocity[3 * i + 2]);
              double u[3] = {0, 0, 0}, gp[3] = {0, 0, 0}, t = 0;
              if (by_weights) {
                for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
                  for (std::size_t j = 0; j < 3; ++j) {
                    u[j] += w.weight[k] * gv.velocity[3 * w.cell[k] + j];
                    gp[j] += w.weight[k] * gv.pressure_gradient[3 * w.cell[k] + j];
                  }
                }
              } else {
                g.interpolate(gv.velocity, 3, x, u);
                g.interpolate(gv.pressure_gradient, 3, x, gp);
              }
              if (with_t) g.interpolate(gv.temperature, 1, x, {&t, 1});
              double eps = 0;
              for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
                eps += w.weight[k] * cells.gas_fraction[w.cell[k]];
              }
              const Eigen::Vector3d slip = Eigen::Vector3d(u[0], u[1], u[2]) - v;
              const double d = p.diameter[i];
              wurster::drag::DragInput in;
              in.gas_fraction = std::min(eps, 1.0);
              in.slip_speed = slip.norm();
              in.diameter = d;
              in.gas_density = gv.density;
              in.gas_viscosity = gv.viscosity;
              const double k = law->evaluate(in).k_p;
              const Eigen::Vector3d fi = k * slip - std::numbers::pi * d * d * d / 6.0 *
                                                        Eigen::Vector3d(gp[0], gp[1], gp[2]);
              for (std::size_t j = 0; j < 3; ++j) {
                const auto e = static_cast<Eigen::Index>(j);
                f0[3 * i + j] = fi[e];
                d0[3 * i + j] = k * slip[e];
              }
              kp0[i] = k;
              re0[i] = in.gas_fraction * gv.density * d * in.slip_speed / gv.viscosity;
              if (with_t) t0[i] = t;
            }
            for (const int threads : {1, 2, 3}) {
              omp_set_num_threads(threads);
              std::vector<double> f(3 * n), kp(n), re(n), t(n, -1.0), drag(3 * n);
              CellFields c2 = cells;
              wurster::coupler::compute_forces({.grid = g,
                                                .particles = p,
                                                .weights = w,
                                                .gas = gv,
                                                .law = *law,
                                                .cells = c2,
                                                .force = f,
                                                .k_p = kp,
                                                .reynolds = re,
                                                .gas_temperature = t,
                                                .interpolate_with_weights = by_weights,
                                                .drag_force = drag});
              const std::string where = std::string(name) + (sorted ? " sorted" : " random") +
                                        (with_t ? " with T" : " no T") +
                                        (by_weights ? " weights" : " trilinear") + " " + kind +
                                        ", " + std::to_string(threads) + " threads";
              EXPECT_TRUE(same_bits(f, f0)) << where;
              EXPECT_TRUE(same_bits(kp, kp0)) << where;
              EXPECT_TRUE(same_bits(re, re0)) << where;
              EXPECT_TRUE(same_bits(t, t0)) << where;
              EXPECT_TRUE(same_bits(drag, d0)) << where;
            }
          }
        }
      }
    }
  }
  omp_set_num_threads(omp_get_num_procs());
}

// A state the drag law refuses (here a NaN particle velocity, so a NaN slip) is reported as
// an exception naming the law and the particle, the lowest such particle for any thread count
// (before, the exception left an OpenMP region and ended the process).
TEST(Exchange, RefusedDragInputNamesTheParticle) {
  const CouplingGrid g({0, 0, 0}, {0.05, 0.05, 0.1}, {5, 5, 10});
  const auto law = builtin_law("gidaspow");
  Cloud cl = random_bed(g, 2000, 5, true);
  cl.vel[3 * 1500 + 1] = std::numeric_limits<double>::quiet_NaN();
  cl.vel[3 * 700 + 2] = std::numeric_limits<double>::quiet_NaN();
  const auto p = cl.view();
  const auto w = wurster::coupler::map_particles(g, p, {});
  CellFields cells;
  wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
  const Gas gas = sheared_gas(g);
  for (const int threads : {1, 3}) {
    omp_set_num_threads(threads);
    std::vector<double> f(3 * p.size()), kp(p.size()), re(p.size()), t(p.size());
    try {
      wurster::coupler::compute_forces({.grid = g,
                                        .particles = p,
                                        .weights = w,
                                        .gas = gas.view(true),
                                        .law = *law,
                                        .cells = cells,
                                        .force = f,
                                        .k_p = kp,
                                        .reynolds = re,
                                        .gas_temperature = t});
      ADD_FAILURE() << "no exception, " << threads << " threads";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("drag law 'gidaspow' at particle 1700: "), std::string::npos) << msg;
      EXPECT_NE(msg.find("slip_speed = nan"), std::string::npos) << msg;
    }
  }
  omp_set_num_threads(omp_get_num_procs());
}

// The cell sums (gas fraction, drag terms of compute_forces and add_cell_terms) against the
// plain scatter in particle order, `cell[c] += share` entry by entry: bitwise the same, on
// sorted beds (long runs of one cell, summed in registers) and random ones, for every
// mapping, starting from non-zero cell terms (add_cell_terms adds to what is there).
TEST(Exchange, CellSumsAreBitwiseThePlainScatter) {
  const CouplingGrid g({0, 0, 0}, {0.05, 0.05, 0.1}, {5, 5, 10});
  const auto law = builtin_law("gidaspow");
  const Gas gas = sheared_gas(g);
  for (const bool sorted : {true, false}) {
    const Cloud cl = random_bed(g, 2500, 31, sorted);
    const auto p = cl.view();
    for (const auto& kind : all_mappings()) {
      const MappingOptions o = options(kind, 4e-3, 3);
      const auto w = wurster::coupler::map_particles(g, p, o);
      const double vc = g.cell_volume();
      std::vector<double> solid(g.size(), 0.0);
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double d = p.diameter[i];
        for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
          solid[w.cell[k]] += w.weight[k] * (std::numbers::pi * d * d * d / 6.0);
        }
      }
      std::vector<double> eps(g.size());
      for (std::size_t c = 0; c < g.size(); ++c) eps[c] = 1.0 - solid[c] / vc;
      CellFields cells;
      wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
      const std::string where = std::string(sorted ? "sorted" : "random") + " mapping " + kind;
      EXPECT_TRUE(same_bits(cells.gas_fraction, eps)) << where;
      std::vector<double> f(3 * p.size()), kp(p.size()), re(p.size()), t(p.size());
      wurster::coupler::compute_forces({.grid = g,
                                        .particles = p,
                                        .weights = w,
                                        .gas = gas.view(false),
                                        .law = *law,
                                        .cells = cells,
                                        .force = f,
                                        .k_p = kp,
                                        .reynolds = re,
                                        .gas_temperature = t});
      // The definition of the drag terms, from start values a0, e0.
      auto scatter = [&](std::vector<double> a, std::vector<double> e) {
        for (std::size_t i = 0; i < p.size(); ++i) {
          for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
            const std::size_t c = w.cell[k];
            const double share = w.weight[k] * kp[i] / vc;
            a[c] += share;
            for (std::size_t j = 0; j < 3; ++j) e[3 * c + j] += share * p.velocity[3 * i + j];
          }
        }
        return std::make_pair(a, e);
      };
      const auto fresh =
          scatter(std::vector<double>(g.size(), 0.0), std::vector<double>(3 * g.size(), 0.0));
      EXPECT_TRUE(same_bits(cells.drag_implicit, fresh.first)) << where;
      EXPECT_TRUE(same_bits(cells.drag_explicit, fresh.second)) << where;
      // add_cell_terms on top of those: the same scatter again from them.
      const auto twice = scatter(fresh.first, fresh.second);
      wurster::coupler::add_cell_terms(g, p, w, kp, gas.view(false), cells, false, {});
      EXPECT_TRUE(same_bits(cells.drag_implicit, twice.first)) << where;
      EXPECT_TRUE(same_bits(cells.drag_explicit, twice.second)) << where;
    }
  }
}

// map_particles into reused storage gives what a fresh call gives, for every mapping, also
// after a different mapping or particle count left the storage in another shape.
// The sequential scheme's cells after the DEM step in one pass (map_gas_fraction with the
// K_p): bitwise what map_gas_fraction and then add_cell_terms give, for every method and for
// sorted and random particle orders (runs of one cell and scattered cells).
TEST(Exchange, GasFractionWithDragInOnePassEqualsTheTwoPasses) {
  const CouplingGrid g({0, 0, 0}, {0.05, 0.05, 0.1}, {5, 5, 10});
  for (const bool sorted : {true, false}) {
    const Cloud cl = random_bed(g, 1500, 5, sorted);
    const auto p = cl.view();
    std::vector<double> kp(p.size());
    for (std::size_t i = 0; i < kp.size(); ++i) kp[i] = 1e-4 * (1.0 + std::sin(double(i)));
    for (const auto& kind : all_mappings()) {
      const auto w = wurster::coupler::map_particles(g, p, options(kind, 4e-3, 3));
      CellFields two, one;
      wurster::coupler::map_gas_fraction(g, p, w, 0.0, two);
      const std::vector<double> u(3 * g.size(), 0.5), gp(3 * g.size(), 0.0);
      const GasView gv{u, gp, {}, 1.2, 1.8e-5};
      wurster::coupler::add_cell_terms(g, p, w, kp, gv, two, false, {});
      wurster::coupler::map_gas_fraction(g, p, w, 0.0, one, kp);
      const std::string where = kind + (sorted ? " sorted" : " random");
      EXPECT_TRUE(same_bits(one.gas_fraction, two.gas_fraction)) << where;
      EXPECT_TRUE(same_bits(one.drag_implicit, two.drag_implicit)) << where;
      EXPECT_TRUE(same_bits(one.drag_explicit, two.drag_explicit)) << where;
      EXPECT_GT(*std::max_element(one.drag_implicit.begin(), one.drag_implicit.end()), 0.0);
    }
  }
}

TEST(Mapping, WeightsIntoReusedStorageEqualFreshOnes) {
  const CouplingGrid g({0, 0, 0}, {0.05, 0.05, 0.1}, {5, 5, 10});
  wurster::coupler::ParticleWeights reused;
  for (const std::size_t n : {700, 700, 300, 900}) {
    const Cloud cl = random_bed(g, n, n, true);
    for (const std::string kind : {"gaussian", "pcm", "divided", "pcm"}) {
      const MappingOptions o = options(kind, 4e-3, 3);
      const auto fresh = wurster::coupler::map_particles(g, cl.view(), o);
      wurster::coupler::map_particles(g, cl.view(), o, reused);
      EXPECT_EQ(reused.offset, fresh.offset) << n;
      EXPECT_EQ(reused.cell, fresh.cell) << n;
      EXPECT_TRUE(same_bits(reused.weight, fresh.weight)) << n;
    }
  }
}

// The divided and gaussian weights are computed in parallel chunks: the same rows for 1, 2
// and 3 threads, and a particle outside the grid is the lowest such one for any count.
TEST(Mapping, WeightsAreBitwiseTheSameForAnyThreadCount) {
  const CouplingGrid g({0, 0, 0}, {0.05, 0.05, 0.1}, {5, 5, 10});
  Cloud cl = random_bed(g, 1999, 11, false);
  for (const std::string kind : {"divided", "gaussian"}) {
    const MappingOptions o = options(kind, 5e-3, 4);
    omp_set_num_threads(1);
    const auto one = wurster::coupler::map_particles(g, cl.view(), o);
    ASSERT_GT(one.cell.size(), one.offset.size());  // several cells per particle
    for (const int threads : {2, 3}) {
      omp_set_num_threads(threads);
      const auto many = wurster::coupler::map_particles(g, cl.view(), o);
      EXPECT_EQ(many.offset, one.offset) << threads;
      EXPECT_EQ(many.cell, one.cell) << threads;
      EXPECT_TRUE(same_bits(many.weight, one.weight)) << threads;
    }
    Cloud out = cl;
    // Two particles outside the grid: the lower one is named.
    out.pos[std::size_t{3} * 1500] = 0.07;
    out.pos[3 * 400 + 2] = -0.01;
    for (const int threads : {1, 3}) {
      omp_set_num_threads(threads);
      try {
        (void)wurster::coupler::map_particles(g, out.view(), o);
        ADD_FAILURE() << "no error, " << threads << " threads";
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("particle 1400 at"), std::string::npos) << e.what();
      }
    }
  }
  omp_set_num_threads(omp_get_num_procs());
}

#include "wurster/coupler/balance_check.hpp"

TEST(BalanceCheck, ResidualBeyondTheToleranceOfTheThroughputIsNamedWithItsFrame) {
  using wurster::coupler::Balance;
  using wurster::coupler::balance_violation;
  const wurster::coupler::BalanceFrame f{12, 1200, 1.2};
  // 1e-7 of the throughput holds at 1e-6; 2e-6 does not.
  EXPECT_FALSE(balance_violation({"energy (pellets + gas)", "J", 1e-4, 1e3}, f, 1e-6));
  EXPECT_FALSE(balance_violation({"energy (pellets + gas)", "J", -1e-3, 1e3}, f, 1e-6));
  const auto m = balance_violation({"energy (pellets + gas)", "J", -2e-3, 1e3}, f, 1e-6);
  ASSERT_TRUE(m);
  for (const char* part : {"energy (pellets + gas)", "frame 12", "step 1200", "t = 1.2 s",
                           "-0.002 J", "2e-06 of the 1e+03 J", "run.balance_tolerance = 1e-06"}) {
    EXPECT_NE(m->find(part), std::string::npos) << part << " in: " << *m;
  }
  // A NaN residual or scale never holds; nothing passed through and no residual holds.
  EXPECT_TRUE(balance_violation({"solvent", "kg", std::nan(""), 1.0}, f, 1e-6));
  EXPECT_TRUE(balance_violation({"solvent", "kg", 1e-30, std::nan("")}, f, 1e-6));
  EXPECT_FALSE(balance_violation({"solvent", "kg", 0.0, 0.0}, f, 1e-6));
  EXPECT_TRUE(balance_violation({"solvent", "kg", 1e-30, 0.0}, f, 1e-6));
}

TEST(BalanceCheck, WatchWarnsOncePerBalanceUntilTheResidualGrowsTenfold) {
  wurster::coupler::BalanceWatch w(1e-6);
  const auto frame = [](std::uint64_t k) {
    return wurster::coupler::BalanceFrame{k, 10 * k, 0.01 * static_cast<double>(k)};
  };
  std::vector<std::string> failing;
  EXPECT_TRUE(w.check({{"solvent", "kg", 1e-12, 1.0}}, frame(1), &failing).empty());
  EXPECT_TRUE(failing.empty());
  EXPECT_EQ(
      w.check({{"solvent", "kg", 1e-5, 1.0}, {"energy", "J", 0.0, 1.0}}, frame(2), &failing).size(),
      1U);
  EXPECT_EQ(failing.size(), 1U);
  EXPECT_TRUE(w.check({{"solvent", "kg", 5e-5, 1.0}}, frame(3)).empty());     // 5x: no new line
  EXPECT_EQ(w.check({{"solvent", "kg", 1.1e-4, 1.0}}, frame(4)).size(), 1U);  // 11x: again
  EXPECT_EQ(w.check({{"energy", "J", 1.0, 1.0}}, frame(5)).size(), 1U);       // another balance
}

// The walls cfd-node reports (blocked faces, solid cells) as the coarse mapping's wall
// test: on a 3 x 3 x 1 grid of unit cells the faces between columns 0 and 1 of rows 0 and 1
// are blocked, i.e. the wall is the plane x = 1 for y < 2. A segment is blocked exactly
// when it crosses that plane below y = 2 (an independent definition, checked on random
// segments; points keep 1e-6 off the cell faces so no segment passes a cell corner).
TEST(GasWalls, ASegmentIsBlockedExactlyWhenItCrossesAReportedWall) {
  const CouplingGrid grid(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 3, 1), {3, 3, 1});
  const std::vector<std::uint32_t> faces{3 * 0 + 0, 3 * 3 + 0};  // cells 0 and 3, axis x
  const wurster::coupler::GasWalls walls(grid, {}, faces);
  ASSERT_TRUE(walls.any());
  EXPECT_TRUE(walls.between({0.5, 0.5, 0.5}, {1.5, 2.5, 0.5}));   // x = 1 at y = 1.5
  EXPECT_FALSE(walls.between({0.5, 1.9, 0.5}, {1.5, 2.9, 0.5}));  // x = 1 at y = 2.4
  EXPECT_FALSE(walls.between({0.5, 0.5, 0.5}, {0.5, 2.5, 0.5}));  // along the wall
  EXPECT_TRUE(walls.between({2.5, 0.5, 0.5}, {0.2, 0.5, 0.5}));   // either direction
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  int blocked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d a(u(rng), u(rng), 0.5), b(u(rng), u(rng), 0.5);
    bool near_face = false;
    for (const auto* p : {&a, &b}) {
      for (int d = 0; d < 2; ++d) {
        near_face |= std::abs((*p)[d] - std::round((*p)[d])) < 1e-6;
      }
    }
    if (near_face) continue;
    bool expect = false;
    if ((a.x() - 1.0) * (b.x() - 1.0) < 0.0) {
      const double y = a.y() + (b.y() - a.y()) * (1.0 - a.x()) / (b.x() - a.x());
      expect = y < 2.0;
    }
    blocked += expect ? 1 : 0;
    EXPECT_EQ(walls.between(a, b), expect) << a.transpose() << " -> " << b.transpose();
  }
  EXPECT_GT(blocked, 300);  // both outcomes are well sampled
}

TEST(GasWalls, ASolidCellOnTheWayBlocksAndABadFaceIsNamed) {
  const CouplingGrid grid(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 1, 1), {4, 1, 1});
  const wurster::coupler::GasWalls walls(grid, {1, 1, 0, 1}, {});
  EXPECT_TRUE(walls.between({0.5, 0.5, 0.5}, {3.5, 0.5, 0.5}));
  EXPECT_FALSE(walls.between({0.5, 0.5, 0.5}, {1.5, 0.5, 0.5}));
  EXPECT_FALSE(wurster::coupler::GasWalls(grid, {}, {}).any());
  try {
    // Cell 3 has no neighbour along x.
    (void)wurster::coupler::GasWalls(grid, {}, std::vector<std::uint32_t>{3 * 3 + 0});
    FAIL() << "a face outside the grid was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wall face 9"), std::string::npos) << e.what();
  }
}
