// The gas-backend registry: every registered backend has a regression entry against an
// analytic result, its registration is complete, and the schema offers exactly its names.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "wurster/cfd/backend.hpp"
#include "wurster/cfd/cfd_node.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wc = wurster::cfd;
namespace v1 = wurster::v1;

namespace {

const wc::BackendRegistry& registry() {
  static const wc::BackendRegistry r = [] {
    wc::BackendRegistry reg;
    wc::register_builtin_backends(reg);
    return reg;
  }();
  return r;
}

wurster::config::Config config(const std::string& yaml) {
  return wurster::runconfig::parse_run_config(yaml, "<test>");
}

v1::CfdAdvance at_rest_particles(const v1::GridDescriptor& grid, int cells) {
  v1::CfdAdvance a;
  a.set_dt(1e-3);
  *a.mutable_grid() = grid;
  a.mutable_gas_fraction()->Resize(cells, 1.0);
  a.mutable_drag_implicit()->Resize(cells, 0.0);
  a.mutable_drag_explicit()->Resize(3 * cells, 0.0);
  return a;
}

// prescribed, pipe_poiseuille: u_z = 2 U (1 - r^2/R^2) inside R, 0 outside, and
// grad p = rho g + (0, 0, -8 mu U / R^2) (Hagen-Poiseuille), at every cell centre.
void regression_prescribed(const std::string& name) {
  const auto cfg = config(
      "grid: {lower: [-0.05, -0.05, 0.0], upper: [0.05, 0.05, 0.2], cells: [4, 4, 2]}\n"
      "cfd: {backend: " +
      name + ", prescribed: {profile: pipe_poiseuille, mean_velocity: 0.8, pipe_radius: 0.04}}\n");
  auto backend = registry().create(name);
  const auto f = backend->init(cfg);
  const double rho = cfg.get_double("gas.density"), mu = cfg.get_double("gas.viscosity");
  const double gz = cfg.get_vec3("gravity")[2];
  ASSERT_EQ(f.velocity_size(), 3 * 32);
  for (int c = 0; c < 32; ++c) {
    const int i = c % 4, j = (c / 4) % 4;
    const double x = -0.05 + (i + 0.5) * 0.025, y = -0.05 + (j + 0.5) * 0.025;
    const double r2 = (x * x + y * y) / (0.04 * 0.04);
    const double uz = r2 < 1.0 ? 2.0 * 0.8 * (1.0 - r2) : 0.0;
    // 1e-12: the same closed form, evaluated with other rounding.
    EXPECT_NEAR(f.velocity(3 * c + 2), uz, 1e-12) << name << " cell " << c;
    EXPECT_EQ(f.velocity(3 * c), 0.0);
    EXPECT_NEAR(f.pressure_gradient(3 * c + 2), rho * gz - 8.0 * mu * 0.8 / (0.04 * 0.04),
                1e-12 * std::abs(rho * gz))
        << name;
  }
  // One-way: the particles do not change it.
  const auto g = backend->advance(at_rest_particles(f.grid(), 32));
  EXPECT_EQ(g.SerializeAsString(),
            backend->advance(at_rest_particles(f.grid(), 32)).SerializeAsString());
}

// fv: plug inflow of Q through the whole bottom face of a closed-sided box, open at the top:
// by continuity every horizontal layer carries Q, so the layer mean of the cell-centred
// vertical velocity is Q / A (the cell-centre value is the mean of its two faces' fluxes).
void regression_fv(const std::string& name) {
  const auto cfg = config(
      "grid: {lower: [-0.05, -0.05, 0.0], upper: [0.05, 0.05, 0.2], cells: [4, 4, 4]}\n"
      "cfd: {backend: " +
      name + ", fv: {inlet_1: {flow_rate: 1.0}}}\n");
  auto backend = registry().create(name);
  auto f = backend->init(cfg);
  for (int k = 0; k < 3; ++k) {
    f = backend->advance(at_rest_particles(f.grid(), 64));
  }
  const double u_plug = 1.0 / 3600.0 / (0.1 * 0.1);  // 1 m3/h over 0.1 m x 0.1 m
  for (int layer = 0; layer < 4; ++layer) {
    double sum = 0.0;
    for (int c = 16 * layer; c < 16 * (layer + 1); ++c) {
      sum += f.velocity(3 * c + 2);
    }
    // 1e-6 relative: the pressure solve's residual (cfd.fv.pressure_tolerance 1e-8) leaves
    // a divergence of that order per cell; a lost or doubled inflow is an O(1) error.
    EXPECT_NEAR(sum / 16.0, u_plug, 1e-6 * u_plug) << name << " layer " << layer;
  }
}

const std::map<std::string, std::function<void(const std::string&)>>& regressions() {
  static const std::map<std::string, std::function<void(const std::string&)>> table = {
      {"prescribed", regression_prescribed},
      {"fv", regression_fv},
  };
  return table;
}

}  // namespace

TEST(BackendRegistry, EveryBackendMatchesItsRegressionEntry) {
  ASSERT_FALSE(registry().entries().empty());
  for (const auto& e : registry().entries()) {
    const auto it = regressions().find(e.info.name);
    ASSERT_NE(it, regressions().end())
        << "gas backend '" << e.info.name << "' has no regression entry in regressions()";
    it->second(e.info.name);
  }
}

TEST(BackendRegistry, RegistrationIsCompleteAndTheSchemaOffersIt) {
  // The registry holds the table's backends, in its order, each with a doc and its
  // parameter block under cfd.<name>.
  ASSERT_EQ(registry().entries().size(), wc::backend_infos().size());
  for (std::size_t i = 0; i < wc::backend_infos().size(); ++i) {
    const auto& e = registry().entries()[i];
    EXPECT_EQ(e.info.name, wc::backend_infos()[i].name);
    EXPECT_FALSE(e.info.doc.empty()) << e.info.name;
    EXPECT_EQ(e.info.keys, "cfd." + e.info.name) << e.info.name;
    EXPECT_NE(registry().create(e.info.name), nullptr);
    // A threads key, when named, is a key of its block.
    if (!e.info.threads_key.empty()) {
      EXPECT_EQ(e.info.threads_key.rfind(e.info.keys + ".", 0), 0u) << e.info.threads_key;
    }
    // The schema's default backend is the first; each name is accepted.
    const auto cfg = config("cfd: {backend: " + e.info.name + "}\n");
    EXPECT_EQ(cfg.get_string("cfd.backend"), e.info.name);
  }
  EXPECT_EQ(config("").get_string("cfd.backend"), wc::backend_infos().front().name);
  EXPECT_EQ(registry().find("lattice_boltzmann"), nullptr);
  try {
    (void)config("cfd: {backend: lattice_boltzmann}\n");
    ADD_FAILURE() << "no error";
  } catch (const wurster::config::ConfigError& err) {
    const std::string msg = err.what();
    EXPECT_NE(msg.find("cfd.backend"), std::string::npos) << msg;
    for (const auto& info : wc::backend_infos()) {
      EXPECT_NE(msg.find(info.name), std::string::npos) << msg;
    }
  }
  try {
    (void)registry().create("lattice_boltzmann");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find(registry().names()), std::string::npos) << err.what();
  }
}

TEST(BackendRegistry, DuplicateOrEmptyEntryIsALogicError) {
  wc::BackendRegistry reg;
  wc::register_builtin_backends(reg);
  EXPECT_THROW(reg.add({wc::backend_infos().front(), [] { return nullptr; }}), std::logic_error);
  EXPECT_THROW(reg.add({wc::BackendInfo{}, [] { return nullptr; }}), std::logic_error);
}

TEST(BackendRegistry, TheNodeListsEveryBackendAsACapability) {
  std::ostringstream log;
  const wc::CfdNode node(log);
  const auto caps = node.capabilities();
  for (const auto& info : wc::backend_infos()) {
    EXPECT_NE(std::find(caps.begin(), caps.end(), "backend:" + info.name), caps.end()) << info.name;
  }
}

// With the parallel scheme a backend that names a threads key shares the cores with the
// DEM (run_schema.cpp); one that does not leaves dem.threads alone.
TEST(BackendRegistry, ParallelSchemeSplitsTheCoresByTheThreadsKey) {
  for (const auto& info : wc::backend_infos()) {
    const auto cfg = config("run: {scheme: parallel}\ncfd: {backend: " + info.name + "}\n");
    EXPECT_EQ(cfg.was_set("dem.threads"), !info.threads_key.empty()) << info.name;
    if (!info.threads_key.empty()) {
      EXPECT_GE(cfg.get_int(info.threads_key), 1) << info.name;
    }
  }
}
