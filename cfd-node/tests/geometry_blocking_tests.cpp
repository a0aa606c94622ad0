// The libs/geometry vessel behind the fv kernel's BlockingGeometry (GeometryBlocking).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "wurster/cfd/fv_backend.hpp"
#include "wurster/cfd/fv_solver.hpp"
#include "wurster/cfd/geometry_blocking.hpp"
#include "wurster/cfd/porous_screen.hpp"
#include "wurster/geometry/vessel.hpp"
#include "wurster/geometry/vessel_config.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wc = wurster::cfd;
namespace wg = wurster::geometry;

namespace {

std::shared_ptr<const wc::GeometryBlocking> strea1_flat() {
  wg::Strea1Params p;
  p.distributor = wg::Distributor::kFlat;
  return std::make_shared<wc::GeometryBlocking>(
      std::make_shared<const wg::Vessel>(wg::build_strea1(p)));
}

TEST(CfdGeometryBlocking, Strea1CellsAndTubeFaces) {
  const auto b = strea1_flat();
  // Inside the cone just above the plate (D_c = 114 mm), outside it, in the chamber.
  EXPECT_FALSE(b->blocks_cell({0.0, 0.0, 0.05}));
  EXPECT_FALSE(b->blocks_cell({0.05, 0.0, 0.005}));
  EXPECT_TRUE(b->blocks_cell({0.07, 0.0, 0.005}));
  EXPECT_FALSE(b->blocks_cell({0.11, 0.0, 0.35}));
  EXPECT_TRUE(b->blocks_cell({0.13, 0.0, 0.35}));
  // The tube wall at r = 25 mm from H_p = 15 mm to 165 mm blocks radial segments there only.
  EXPECT_TRUE(b->blocks_segment({0.02, 0.0, 0.08}, {0.03, 0.0, 0.08}));
  EXPECT_FALSE(b->blocks_segment({0.02, 0.0, 0.005}, {0.03, 0.0, 0.005}));  // partition gap
  EXPECT_FALSE(b->blocks_segment({0.02, 0.0, 0.20}, {0.03, 0.0, 0.20}));    // above the tube
  EXPECT_FALSE(b->blocks_segment({0.01, 0.0, 0.08}, {0.015, 0.0, 0.08}));
  EXPECT_FALSE(b->blocks_segment({0.02, 0.0, 0.08}, {0.02, 0.0, 0.09}));  // along the wall
}

TEST(CfdGeometryBlocking, Strea1FlowConservesMassAndBlocksTube) {
  wc::FvSetup s;
  s.cells = {12, 12, 20};
  s.lower = {-0.06, -0.06, 0.0};
  s.upper = {0.06, 0.06, 0.2};
  s.blocking = strea1_flat();
  s.inlets.push_back({4, 40.0 / 3600.0, 0.0, 0.026, {0.0, 0.0}});
  s.inlets.push_back({4, 30.0 / 3600.0, 0.026, 1.0, {0.0, 0.0}});
  s.pressure_tolerance = 1e-12;
  wc::FvSolver solver(s);
  std::size_t solid = 0;
  for (std::size_t c = 0; c < solver.cell_count(); ++c) solid += solver.cell_open(c) ? 0 : 1;
  std::size_t tube_faces = 0;
  for (int d = 0; d < 2; ++d) {
    for (int k = 0; k < solver.cells(2); ++k) {
      for (int j = 0; j < solver.cells(1); ++j) {
        for (int i = 1; i < solver.cells(d); ++i) {
          const std::size_t q = d == 0 ? solver.face(0, i, j, k) : solver.face(1, j, i, k);
          const auto x = solver.face_centre(d, q);
          const double r = std::hypot(x[0], x[1]);
          if (solver.face_fixed(d, q) && r < 0.04 && x[2] > 0.015 && x[2] < 0.165) ++tube_faces;
        }
      }
    }
  }
  double worst = 0.0;
  for (int n = 0; n < 10; ++n) worst = std::max(worst, solver.advance(2e-3).mass_residual);
  std::printf(
      "strea1 (flat) blocking: %zu solid cells of %zu, %zu tube faces blocked; max continuity "
      "residual %.2e m3/s\n",
      solid, solver.cell_count(), tube_faces, worst);
  EXPECT_GT(solid, 0u);
  EXPECT_GT(tube_faces, 0u);
  // Same bound as the cylinder case (pressure solve to 1e-12 of the flux norm).
  EXPECT_LT(worst, 1e-10 * solver.inflow());
  for (int d = 0; d < 3; ++d) {
    const auto& u = solver.face_velocity(d);
    for (std::size_t f = 0; f < u.size(); ++f) {
      if (solver.face_fixed(d, f) &&
          std::hypot(solver.face_centre(d, f)[0], solver.face_centre(d, f)[1]) < 0.04 && d < 2) {
        EXPECT_EQ(u[f], 0.0);
      }
    }
  }
}

}  // namespace

namespace {

// The fv backend from a run config: geometry.vessel builds GeometryBlocking, the
// CfdAdvance heat and vapour sources reach the transported fields of the reply.
TEST(CfdFvBackend, VesselConfigAndScalarSourcesThroughMessages) {
  const auto cfg = wurster::runconfig::parse_run_config(R"(
geometry: {vessel: strea1, strea1: {distributor: flat, closed_top: false}}
grid: {lower: [-0.125, -0.125, 0.0], upper: [0.125, 0.125, 0.40], cells: [10, 10, 16]}
cfd:
  backend: fv
  fv:
    temperature: 300.0
    inlet_temperature: 300.0
    inlet_1: {flow_rate: 40.0, inner_radius: 0.0, outer_radius: 0.026}
    inlet_2: {flow_rate: 30.0, inner_radius: 0.026, outer_radius: 0.057}
)",
                                                        "<test>");
  wc::FvBackend backend;
  const auto f0 = backend.init(cfg);
  const int nc = f0.temperature_size();
  ASSERT_EQ(nc, 10 * 10 * 16);
  wurster::v1::CfdAdvance req;
  req.set_dt(1e-3);
  // 1 MW/m3 and 1 kg/m3/s in every cell: over 1 ms, dT = 1e3 / (rho c_p) ~ 0.82 K where
  // the gas is at rest, less where the inlets flush; never below the initial 300 K.
  for (int c = 0; c < nc; ++c) {
    req.add_heat_source(1e6);
    req.add_vapour_source(1.0);
  }
  const auto f1 = backend.advance(req);
  ASSERT_EQ(f1.temperature_size(), nc);
  ASSERT_EQ(f1.vapour_fraction_size(), nc);
  double tmin = 1e9, tmax = 0.0, ymax = 0.0;
  for (int c = 0; c < nc; ++c) {
    tmin = std::min(tmin, f1.temperature(c));
    tmax = std::max(tmax, f1.temperature(c));
    ymax = std::max(ymax, f1.vapour_fraction(c));
  }
  std::printf("fv backend, strea1 vessel: T in [%.4f, %.4f] K after 1 ms of 1 MW/m3, Y max %.3e\n",
              tmin, tmax, ymax);
  const double dT =
      1e6 * 1e-3 / (cfg.get_double("gas.density") * cfg.get_double("gas.heat_capacity"));
  EXPECT_GE(tmin, 300.0 - 1e-9);             // bounded below by the initial and inlet 300 K
  EXPECT_NEAR(tmax, 300.0 + dT, 1e-6 * dT);  // at rest (solid-wall corners): the full rate
  EXPECT_NEAR(ymax, 1e-3 / cfg.get_double("gas.density"), 1e-9);
  EXPECT_NE(backend.summary().find("tube fraction"), std::string::npos);  // tube from the vessel
}

TEST(CfdFvBackend, BowlDistributorInletsOnTheStaircaseAndScreen) {
  // STREA-1 bowl: central base (r < D_b/2 = 26 mm) at z = 0, the orifice ring on the sloped
  // bowl wall (26 .. 57 mm, rising to H_d = 17 mm), entering through the tops of the solid
  // cells under the slope; the nozzle at the axis.
  const auto cfg = wurster::runconfig::parse_run_config(R"(
geometry: {vessel: strea1, strea1: {distributor: bowl, closed_top: false}}
grid: {lower: [-0.125, -0.125, 0.0], upper: [0.125, 0.125, 0.40], cells: [32, 32, 51]}
cfd:
  backend: fv
  fv:
    transport_scalars: false
    distributor: {enabled: true, fluidization_flow: 73.3, central_fraction: 0.6, atomization_flow: 3.5}
    screen: {enabled: true}
)",
                                                        "<test>");
  const auto vp = wurster::geometry::vessel_params(cfg);
  ASSERT_TRUE(vp.has_value());
  const auto d = wc::distributor_inlets(cfg, *vp);
  ASSERT_EQ(d.inlets.size(), 3u);
  wc::FvSolver solver(wc::fv_setup_from_config(cfg));
  // Flows exact whatever the staircase's area: Q_in = 73.3 + 3.5 m3/h.
  EXPECT_NEAR(solver.inflow() * 3600.0, 76.8, 1e-9);
  // Every ring face: an upward face with solid (or the box bottom) below, open above,
  // within the ring's radii and on or under the bowl rim; some above z = 0 (the slope).
  const auto& w = solver.face_velocity(2);
  int ring_faces = 0, raised = 0;
  const double h = solver.spacing(2);
  for (std::size_t q = 0; q < w.size(); ++q) {
    const auto x = solver.face_centre(2, q);
    const double r = std::hypot(x[0], x[1]);
    if (w[q] <= 0.0 || r < 0.026) continue;
    ++ring_faces;
    EXPECT_TRUE(solver.face_fixed(2, q));
    EXPECT_LT(r, 0.057);
    EXPECT_LE(x[2], 0.017 + 0.5 * h);
    if (x[2] > 0.0) ++raised;
  }
  std::printf(
      "bowl distributor, 7.8 mm cells: %d ring faces (%d above z = 0), staircase area %.0f mm2 "
      "(true sloped area %.0f mm2, horizontal projection %.0f mm2), base %.0f mm2, nozzle %.0f "
      "mm2\n",
      ring_faces, raised, solver.inlet_area(2) * 1e6, d.ring_area * 1e6,
      3.14159265358979 * (0.057 * 0.057 - 0.026 * 0.026) * 1e6, solver.inlet_area(1) * 1e6,
      solver.inlet_area(0) * 1e6);
  EXPECT_GT(raised, 0);
  // The staircase's upward faces cover the ring's horizontal projection to within the
  // cells cut by its two circles (one cell ring of 7.8 mm each side: < 50 %).
  EXPECT_NEAR(solver.inlet_area(2), 3.14159265358979 * (0.057 * 0.057 - 0.026 * 0.026),
              0.5 * 3.14159265358979 * (0.057 * 0.057 - 0.026 * 0.026));
  // Through the backend with the screen: the first open layer above the distributor.
  wc::FvBackend backend;
  backend.init(cfg);
  wurster::v1::CfdAdvance req;
  req.set_dt(1e-3);
  backend.advance(req);
  backend.advance(req);
  const auto sum = backend.summary();
  std::printf("%s", sum.c_str());
  EXPECT_NE(sum.find("fv: screen: "), std::string::npos);
  EXPECT_NE(sum.find("orifice ring 29.32"), std::string::npos);  // 0.4 x 73.3 m3/h
}

TEST(CfdFvBackend, ComputedDistributorSplitThroughTheBackend) {
  // split: computed with the screen in the plenum: both parts take faces, the flows start at
  // the imposed share and move toward the plenum's solution; the total stays 73.3 m3/h.
  const auto cfg = wurster::runconfig::parse_run_config(R"(
geometry: {vessel: strea1, strea1: {distributor: bowl, closed_top: false}}
grid: {lower: [-0.125, -0.125, 0.0], upper: [0.125, 0.125, 0.40], cells: [32, 32, 51]}
cfd:
  backend: fv
  fv:
    transport_scalars: false
    distributor: {enabled: true, split: computed, central_fraction: 0.5, relaxation_time: 0.0}
    screen: {enabled: true, placement: plenum}
)",
                                                        "<test>");
  const auto vp = wurster::geometry::vessel_params(cfg);
  const auto d = wc::distributor_inlets(cfg, *vp);
  EXPECT_EQ(d.base_inlet, 1);
  EXPECT_EQ(d.ring_inlet, 2);
  // True base area pi/4 (52^2 - 12^2) mm2.
  EXPECT_NEAR(d.base_area * 1e6, 3.14159265358979 / 4.0 * (52.0 * 52.0 - 12.0 * 12.0), 1e-9);
  const auto split = wc::distributor_split_from_config(cfg, d);
  ASSERT_TRUE(split);
  EXPECT_TRUE(split->parts()[0].branch.screen);
  EXPECT_NEAR(split->parts()[1].branch.loss_coefficient,
              wc::perforated_plate_loss_coefficient(0.04), 1e-9);
  wc::FvBackend backend;
  backend.init(cfg);
  wurster::v1::CfdAdvance req;
  req.set_dt(1e-3);
  backend.advance(req);
  const auto sum = backend.summary();
  std::printf("%s", sum.c_str());
  EXPECT_NE(sum.find("fv: distributor split computed"), std::string::npos);
  EXPECT_EQ(sum.find("fv: screen: "), std::string::npos);  // no porous layer in the grid
  // relaxation_time 0: the first step takes the plenum's split whole, for the gas at rest:
  // hydrostatic, so the pressure referred to z = 0 is the same above both parts and the
  // split is the plenum's alone (0.7785, DistributorPlenum.ScreenedBranchesAndTheStrea1...).
  const auto at = sum.find("central fraction ");
  ASSERT_NE(at, std::string::npos);
  const double got = std::stod(sum.substr(at + 17));
  std::vector<wc::PlenumBranch> b{split->parts()[0].branch, split->parts()[1].branch};
  const auto want = wc::solve_plenum(b, {0.0, 0.0}, 73.3 / 3600.0, 1.2041, 1.813e-5);
  EXPECT_NEAR(got, want.flow[0] / (73.3 / 3600.0), 1e-5);  // 1e-5: the 6 digits printed
  // The screen correlations are the schema's choices, and nothing else.
  const auto& schema = wurster::runconfig::run_schema();
  const auto* key = schema.find("cfd.fv.screen.model");
  ASSERT_NE(key, nullptr);
  std::vector<std::string> names;
  for (const auto& m : wc::screen_models()) names.emplace_back(m.name);
  EXPECT_EQ(key->choices, names);
}

TEST(CfdFvBackend, ComputedSplitIsKeptInTheCheckpoint) {
  // The flows of a computed split relax toward the plenum's solution, so they are state: a
  // backend restored from a checkpoint has the flows of the saved one, not the start's.
  const char* text = R"(
geometry: {vessel: strea1, strea1: {distributor: bowl, closed_top: false}}
grid: {lower: [-0.125, -0.125, 0.0], upper: [0.125, 0.125, 0.40], cells: [16, 16, 26]}
cfd:
  backend: fv
  fv:
    transport_scalars: false
    distributor: {enabled: true, split: computed, central_fraction: 0.5, relaxation_time: 0.01}
    screen: {enabled: true, placement: plenum}
)";
  const auto cfg = wurster::runconfig::parse_run_config(text, "<test>");
  auto fraction = [](const std::string& sum) {
    const auto at = sum.find("central fraction ");
    return at == std::string::npos ? -1.0 : std::stod(sum.substr(at + 17));
  };
  wc::FvBackend a;
  a.init(cfg);
  wurster::v1::CfdAdvance req;
  req.set_dt(1e-3);
  for (int n = 0; n < 3; ++n) a.advance(req);
  const double fa = fraction(a.summary());
  // Three steps at weight 0.1 from 0.5 toward ~0.78: 0.5 + 0.28 (1 - 0.9^3) = 0.58.
  EXPECT_GT(fa, 0.55);
  EXPECT_LT(fa, 0.65);
  const std::string file = ::testing::TempDir() + "/computed_split.state";
  a.save_state(file);
  wc::FvBackend b;
  b.init(cfg);
  EXPECT_NEAR(fraction(b.summary()), 0.5, 1e-12);  // a fresh backend starts at the imposed share
  b.load_state(file);
  EXPECT_EQ(fraction(b.summary()), fa);
  std::remove(file.c_str());
}

TEST(CfdFvBackend, NozzleAsSubgridJetOnTheBowlDistributor) {
  // configs/strea1: the nozzle's 3.5 m3/h as a sub-grid jet (docs/models/atomization-jet.md)
  // on the four faces around the axis; its eddy viscosity only inside the cone above them,
  // its momentum source only on the faces above the nozzle, pushing up.
  const auto cfg = wurster::runconfig::parse_run_config(R"(
geometry: {vessel: strea1, strea1: {distributor: bowl, closed_top: false}}
grid: {lower: [-0.125, -0.125, 0.0], upper: [0.125, 0.125, 0.40], cells: [32, 32, 51]}
cfd:
  backend: fv
  fv:
    transport_scalars: false
    distributor: {enabled: true, fluidization_flow: 73.3, central_fraction: 0.6, atomization_flow: 3.5}
    nozzle: {model: subgrid_jet}
)",
                                                        "<test>");
  wc::FvSolver solver(wc::fv_setup_from_config(cfg));
  ASSERT_EQ(solver.setup().jets.size(), 1u);
  EXPECT_NEAR(solver.jet_exit_velocity(0), 3.5 / 3600.0 / (0.25 * 3.14159265358979 * 0.005 * 0.005),
              1e-9);
  EXPECT_NEAR(solver.inflow() * 3600.0, 76.8, 1e-9);  // the mass flows are those of the inlets
  const double nu_t = wc::subgrid_jet_eddy_viscosity(solver.jet_exit_velocity(0), 0.005, 0.094);
  int cells = 0;
  for (std::size_t c = 0; c < solver.cell_count(); ++c) {
    const double mt = solver.eddy_viscosity()[c];
    if (mt == 0.0) continue;
    ++cells;
    EXPECT_NEAR(mt, solver.setup().density * nu_t, 1e-12);
    const auto x = solver.cell_centre(c);
    // Cone r <= 2.5 S (z - x0), x0 = 4 d, or the nozzle's columns (5.5 mm from the axis).
    EXPECT_LE(std::hypot(x[0], x[1]), std::max(2.5 * 0.094 * (x[2] - 0.02), 0.0056));
  }
  for (int s = 0; s < 3; ++s) solver.advance(1e-3);
  int forced = 0;
  for (std::size_t q = 0; q < solver.jet_force().size(); ++q) {
    if (solver.jet_force()[q] == 0.0) continue;
    ++forced;
    EXPECT_GT(solver.jet_force()[q], 0.0);
    const auto x = solver.face_centre(2, q);
    EXPECT_NEAR(x[2], solver.spacing(2), 1e-12);
    EXPECT_LT(std::hypot(x[0], x[1]), 0.0056);
  }
  std::printf(
      "STREA-1 nozzle as a sub-grid jet: U_J %.2f m/s, nu_T %.3e m2/s in %d cells, source on %d "
      "faces\n",
      solver.jet_exit_velocity(0), nu_t, cells, forced);
  EXPECT_GT(cells, 4);
  EXPECT_EQ(forced, 4);
  auto bad = [](const char* text) { (void)wurster::runconfig::parse_run_config(text, "<test>"); };
  EXPECT_THROW(bad("cfd: {backend: fv, fv: {nozzle: {model: subgrid_jet}}}\n"),
               wurster::config::ConfigError);
  EXPECT_THROW(
      bad("geometry: {vessel: strea1}\ncfd: {backend: fv, fv: {distributor: {enabled: true, "
          "atomization_flow: 0.0}, nozzle: {model: subgrid_jet}}}\n"),
      wurster::config::ConfigError);
}

TEST(CfdFvBackend, DistributorNeedsAVesselAndNoManualInlets) {
  auto bad = [](const char* text) {
    return [text] { (void)wurster::runconfig::parse_run_config(text, "<test>"); };
  };
  EXPECT_THROW(bad("cfd: {backend: fv, fv: {distributor: {enabled: true}}}\n")(),
               wurster::config::ConfigError);
  EXPECT_THROW(
      bad("geometry: {vessel: strea1}\ncfd: {backend: fv, fv: {distributor: {enabled: true}, "
          "inlet_1: {flow_rate: 1.0}}}\n")(),
      wurster::config::ConfigError);
  EXPECT_THROW(
      bad("geometry: {vessel: strea1}\ncfd: {backend: fv, fv: {screen: {enabled: true}}}\n")(),
      wurster::config::ConfigError);
}

}  // namespace
