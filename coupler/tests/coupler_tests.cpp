// Coupling grid and exchange kernels: interpolation exactness, conservation of solid volume
// and drag across cells, and the refusal of particles outside the grid.
#include <gtest/gtest.h>

#include <cmath>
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
  const auto w = wurster::coupler::map_particles(g, p, {});
  wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
  std::vector<double> f(9), kp(3), re(3), tg(3);
  wurster::coupler::compute_forces(g, p, w, gas, *law, cells, f, kp, re, tg);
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

MappingOptions options(MappingOptions::Kind k) {
  MappingOptions o;
  o.kind = k;
  o.sigma = 0.1;
  return o;
}

}  // namespace

class MappingConservation : public ::testing::TestWithParam<MappingOptions::Kind> {};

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
  wurster::drag::DragRegistry reg;
  wurster::drag::register_builtin_drag_laws(reg);
  const auto law = reg.create("gidaspow");
  std::vector<double> u(3 * g.size(), 0.0), gp(3 * g.size(), 0.0);
  for (std::size_t k = 0; k < g.size(); ++k) {
    u[3 * k + 2] = 2.0;  // uniform gas velocity: cell momentum = sum of particle drag
  }
  GasView gas{u, gp, {}, 1.2, 1.8e-5};
  std::vector<double> f(3 * p.size()), kp(p.size()), re(p.size()), tg(p.size());
  wurster::coupler::compute_forces(g, p, w, gas, *law, cells, f, kp, re, tg);
  for (int j = 0; j < 3; ++j) {
    double fp = 0, fc = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      fp += f[3 * i + j];
    }
    for (std::size_t k = 0; k < g.size(); ++k) {
      fc += g.cell_volume() * (cells.drag_implicit[k] * u[3 * k + j] - cells.drag_explicit[3 * k + j]);
    }
    EXPECT_NEAR(fp, fc, 1e-12 * (std::abs(fp) + 1e-12)) << "component " << j;
  }
}

INSTANTIATE_TEST_SUITE_P(AllMappings, MappingConservation,
                         ::testing::Values(MappingOptions::Kind::kPcm,
                                           MappingOptions::Kind::kDivided,
                                           MappingOptions::Kind::kGaussian));

TEST(Mapping, DividedSplitsAParticleOnACellFaceInHalves) {
  const CouplingGrid g({0, 0, 0}, {2, 1, 1}, {2, 1, 1});
  std::vector<std::uint64_t> id{0};
  std::vector<double> pos{1.0, 0.5, 0.5}, vel{0, 0, 0}, dia{0.4};
  MappingOptions o;
  o.kind = MappingOptions::Kind::kDivided;
  o.divided_k = 6;  // even: no satellite point lies on the face itself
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
  MappingOptions o;
  o.kind = MappingOptions::Kind::kGaussian;
  o.sigma = 0.8;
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
  wurster::drag::DragRegistry reg;
  wurster::drag::register_builtin_drag_laws(reg);
  const auto law = reg.create("gidaspow");
  std::vector<double> u(3 * g.size(), 0.0), gp(3 * g.size(), 0.0);
  for (std::size_t k = 0; k < g.size(); ++k) {
    u[3 * k + 2] = 1.0 + 3.0 * static_cast<double>(k % 4);
  }
  GasView gas{u, gp, {}, 1.2, 1.8e-5};
  double gap[2] = {0, 0};
  for (int mode = 0; mode < 2; ++mode) {
    const auto w = wurster::coupler::map_particles(g, p, options(MappingOptions::Kind::kDivided));
    CellFields cells;
    wurster::coupler::map_gas_fraction(g, p, w, 0.0, cells);
    std::vector<double> f(3 * p.size()), kp(p.size()), re(p.size()), tg(p.size()),
        drag(3 * p.size());
    wurster::coupler::compute_forces(g, p, w, gas, *law, cells, f, kp, re, tg, mode == 1, drag);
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
  for (const auto kind : {MappingOptions::Kind::kPcm, MappingOptions::Kind::kDivided,
                          MappingOptions::Kind::kGaussian}) {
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
    EXPECT_NEAR(q_part, q_cells, 1e-14 * q_abs) << static_cast<int>(kind);
    EXPECT_NEAR(m_part, m_cells, 1e-14 * 5e-7 * 40 * 0.03) << static_cast<int>(kind);
    EXPECT_NEAR(e_part, e_cells, 1e-14 * 5e-7 * 40 * 0.03 * 2e4) << static_cast<int>(kind);
    EXPECT_GT(std::abs(q_part), 1e-3);
  }
  // A negative conductance is refused, naming the particle.
  ha[3] = -1.0;
  const auto w = wurster::coupler::map_particles(g, p, options(MappingOptions::Kind::kPcm));
  wurster::coupler::HeatCellFields cells;
  EXPECT_THROW(wurster::coupler::map_heat_exchange(g, w, {ha, ts, gm, ys, e}, cells),
               std::invalid_argument);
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
  const std::vector<double> mc{mass_for(1.8e-3, l), mass_for(2.6e-3, 2 * l), mass_for(1.8e-3, 3 * l),
                               mass_for(2.6e-3, 2 * l)};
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
