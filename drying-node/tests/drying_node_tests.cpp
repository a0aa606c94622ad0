// drying-node's protocol side (DryingNode), the registries of drying models and transfer
// correlations (a regression entry required for each), and the standalone driver.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>
#include <string>

#include "wurster/drying/drying_models.hpp"
#include "wurster/drying/drying_node.hpp"
#include "wurster/drying/standalone.hpp"
#include "wurster/drying/transfer.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace fs = std::filesystem;
namespace dry = wurster::drying;
namespace v1 = wurster::v1;

namespace {

constexpr double kC = 273.15;

// A run config with drying on: prescribed gas on a 2 x 2 x 2 grid (tall enough for the
// default pellet lattice, which the config checks), plus the drying lines given.
std::string case_yaml(const std::string& drying) {
  return "run:\n  end_time: 0.01\n  coupling_dt: 1.0e-3\n  output_interval: 5.0e-3\n"
         "grid: {lower: [-0.05, -0.05, 0.0], upper: [0.05, 0.05, 0.2], cells: [2, 2, 2]}\n"
         "cfd:\n  backend: prescribed\n  prescribed: {velocity: [0.0, 0.0, 1.5]}\n"
         "drying:\n  enabled: true\n" +
         drying;
}

wurster::config::Config config(const std::string& drying) {
  return wurster::runconfig::parse_run_config(case_yaml(drying), "<test>");
}

// One pellet (id 4, d = 2 mm, 1500 kg/m3) in still gas (Re = 0) at gas_temperature.
v1::Envelope advance_one(double dt, double gas_temperature) {
  v1::Envelope e;
  auto* a = e.mutable_drying_advance();
  a->set_dt(dt);
  a->set_count(1);
  a->add_id(4);
  a->add_diameter(2e-3);
  a->add_density(1500.0);
  a->add_gas_temperature(gas_temperature);
  a->add_reynolds(0.0);
  return e;
}

// ---- regression entries, one per registered drying model --------------------------------

// lumped_heat: at Re = 0, Nu = 2 (Ranz-Marshall's conduction limit), so h = 2 k / d and the
// pellet follows T_g + (T_0 - T_g) exp(-t / tau), tau = m c_p / (h A) = rho d^2 c_p / (12 k).
void regression_lumped_heat(const dry::ModelInfo& info) {
  const auto cfg = config("  model: " + info.name + "\n  initial_temperature: 293.15\n");
  dry::DryingNode node;
  (void)node.init(cfg);
  const double tg = 333.15, dt = 0.01;
  double heat_to_gas = 0.0;
  double t = 0.0;
  for (int k = 0; k < 100; ++k) {
    const auto reply = node.handle(advance_one(dt, tg));
    heat_to_gas += reply.drying_state().heat_to_gas(0) * dt;
    t = reply.drying_state().temperature(0);
  }
  const double k_gas = cfg.get_double("gas.conductivity");
  const double cp = cfg.get_double("drying.heat_capacity");
  const double d = 2e-3, rho = 1500.0;
  const double tau = rho * d * d * cp / (12.0 * k_gas);
  const double expected = tg + (293.15 - tg) * std::exp(-1.0 / tau);
  // The model integrates each step exactly (constant coefficients): only round-off of 100
  // steps remains, ~1e-13 K; a wrong Nu or h shows at > 1e-3 K.
  EXPECT_NEAR(t, expected, 1e-9) << info.name;
  // What the gas lost is what the pellet gained, to round-off (~1e-15 J of ~2e-3 J).
  const double m = rho * std::numbers::pi * d * d * d / 6.0;
  EXPECT_NEAR(-heat_to_gas, m * cp * (t - 293.15), 1e-12) << info.name;
}

// film: a wet pellet in dry still air at 40 C (Gunn at eps = 1, Re = 0 gives Nu = Sh = 2)
// settles at the wet bulb of docs/models/drying.md's table, Nu = Sh = 2 column: 13.03 C.
void regression_film(const dry::ModelInfo& info) {
  const double t_wet_table = 13.03 + kC;
  const auto cfg = config("  model: " + info.name + "\n  initial_temperature: " +
                          std::to_string(t_wet_table + 3.0) + "\n  film: {initial_liquid: 0.4}\n");
  dry::DryingNode node;
  (void)node.init(cfg);
  double t = 0.0, liquid = 0.0;
  // Relaxation time 10-20 s (docs/models/drying.md, wet bulb); 200 s are 10-20 of them.
  for (int k = 0; k < 4000; ++k) {
    const auto reply = node.handle(advance_one(0.05, 40.0 + kC));
    t = reply.drying_state().temperature(0);
    liquid = reply.drying_state().liquid_mass(0);
  }
  ASSERT_GT(liquid, 0.0) << "still in stage 1";
  // The table is quoted to 0.01 K: half a digit plus its own bisection (0.006 K) and what
  // is left of the 3 K start offset after 10 time constants (1e-4 K).
  EXPECT_NEAR(t, t_wet_table, 0.007) << info.name;
}

const std::map<std::string, std::function<void(const dry::ModelInfo&)>>& model_regressions() {
  static const std::map<std::string, std::function<void(const dry::ModelInfo&)>> table = {
      {"lumped_heat", regression_lumped_heat},
      {"film", regression_film},
  };
  return table;
}

// ---- regression entries, one per transfer correlation ------------------------------------

// Nu at (eps, Re, Pr), with the correlation's default parameters, evaluated independently
// (Python, double precision) from the formulas in drying_models.hpp.
struct NuPoint {
  double eps, re, pr, nu;
};
const std::map<std::string, std::vector<NuPoint>>& correlation_regressions() {
  static const std::map<std::string, std::vector<NuPoint>> table = {
      {"gunn", {{1.0, 0.0, 0.71, 2.0}, {0.5, 100.0, 0.7, 17.914314645076452}}},
      {"ranz_marshall",
       {{1.0, 0.0, 0.71, 2.0},
        {1.0, 100.0, 0.7, 7.327424010455604},
        {0.4, 500.0, 0.623, 13.458618703564735}}},
  };
  return table;
}

fs::path case_dir(const std::string& name) {
  fs::path dir =  // not const: returned by move
      fs::temp_directory_path() / ("drying_node_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST(DryingModels, EveryModelMatchesItsRegressionEntry) {
  ASSERT_FALSE(dry::drying_model_infos().empty());
  for (const auto& info : dry::drying_model_infos()) {
    const auto it = model_regressions().find(info.name);
    ASSERT_NE(it, model_regressions().end())
        << "drying model '" << info.name << "' has no regression entry in model_regressions()";
    it->second(info);
  }
}

TEST(DryingModels, EveryModelIsDocumentedAndBuilds) {
  for (const auto& info : dry::drying_model_infos()) {
    EXPECT_NE(info.doc.find("docs/models/drying.md"), std::string::npos) << info.name;
    for (const auto& p : info.params) {
      EXPECT_LE(p.min, p.default_value) << info.name << "." << p.name;
      EXPECT_LE(p.default_value, p.max) << info.name << "." << p.name;
      EXPECT_FALSE(p.doc.empty()) << info.name << "." << p.name;
    }
    EXPECT_NE(dry::make_drying_model(config("  model: " + info.name + "\n")), nullptr);
  }
  // The schema offers exactly the registered names, the first as its default.
  EXPECT_EQ(config("").get_string("drying.model"), dry::drying_model_infos().front().name);
  const std::string err = [] {
    try {
      (void)config("  model: spouted\n");
    } catch (const wurster::config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(err.find("drying.model"), std::string::npos) << err;
  for (const auto& info : dry::drying_model_infos()) {
    EXPECT_NE(err.find(info.name), std::string::npos) << err;
  }
}

TEST(DryingModels, EveryCorrelationMatchesItsRegressionEntry) {
  ASSERT_FALSE(dry::transfer_correlation_infos().empty());
  for (const auto& info : dry::transfer_correlation_infos()) {
    const auto it = correlation_regressions().find(info.name);
    ASSERT_NE(it, correlation_regressions().end())
        << "transfer correlation '" << info.name << "' has no entry in correlation_regressions()";
    // The schema declares its parameters under drying.film.<name>. with these defaults.
    const auto cfg = config("  model: film\n  film: {transfer: " + info.name + "}\n");
    double coefficient = 0.6;
    for (const auto& p : info.params) {
      EXPECT_EQ(cfg.get_double("drying.film." + info.name + "." + p.name), p.default_value);
      if (p.name == "coefficient") coefficient = p.default_value;
    }
    const auto c = dry::transfer_correlation_by_name(info.name);
    for (const auto& pt : it->second) {
      // 1e-12 relative: the same algebra in double precision; any coefficient change shows
      // at >= 1e-4.
      EXPECT_NEAR(dry::transfer_number(c, pt.eps, pt.re, pt.pr, coefficient), pt.nu, 1e-12 * pt.nu)
          << info.name << " eps " << pt.eps << " Re " << pt.re;
    }
  }
  try {
    (void)dry::transfer_correlation_by_name("whitaker");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gunn, ranz_marshall"), std::string::npos) << e.what();
  }
}

TEST(DryingNode, ListsTheRegisteredModelsAndRefusesOtherPayloads) {
  dry::DryingNode node;
  EXPECT_EQ(node.role(), v1::ROLE_DRYING);
  std::vector<std::string> expected;
  for (const auto& info : dry::drying_model_infos()) expected.push_back("model:" + info.name);
  EXPECT_EQ(node.capabilities(), expected);
  (void)node.init(config(""));
  v1::Envelope other;
  other.mutable_cfd_advance()->set_dt(1e-3);
  try {
    (void)node.handle(other);
    ADD_FAILURE() << "no error";
  } catch (const wurster::node::NodeError& e) {
    EXPECT_EQ(e.field(), "envelope.payload");
    EXPECT_NE(std::string(e.what()).find("cfd_advance"), std::string::npos) << e.what();
  }
}

TEST(DryingNode, ABadAdvanceIsANodeErrorNamingIt) {
  dry::DryingNode node;
  (void)node.init(config("  model: film\n"));
  auto e = advance_one(1e-3, 330.0);
  auto* a = e.mutable_drying_advance();
  a->set_count(2);  // two pellets, but one vapour fraction
  a->add_id(5);
  a->add_diameter(2e-3);
  a->add_density(1500.0);
  a->add_gas_temperature(330.0);
  a->add_reynolds(0.0);
  a->add_vapour_fraction(0.0);
  try {
    (void)node.handle(e);
    ADD_FAILURE() << "no error";
  } catch (const wurster::node::NodeError& err) {
    EXPECT_EQ(err.field(), "drying_advance");
  }
}

// The Ready tells the coupler what the model carries (DryingReport), from the model's own
// keys, after a restore too; and each claim holds for what the model then does.
TEST(DryingNode, ReadyReportsWhatTheModelCarries) {
  const auto film_cfg = config(
      "  model: film\n  initial_temperature: 300.0\n  film: {initial_liquid: 0.01, "
      "polymer_density: 1100.0}\n  spray: {polymer_fraction: 0.1}\n"
      "  coating: {size_threshold: 2.2e-3}\n");
  dry::DryingNode film;
  const v1::DryingReport r = film.init(film_cfg).drying().report();
  EXPECT_TRUE(r.implicit_exchange());
  EXPECT_TRUE(r.pellet_enthalpy());
  EXPECT_EQ(r.initial_temperature(), 300.0);
  EXPECT_EQ(r.initial_liquid(), 0.01);
  EXPECT_EQ(r.spray_solids_fraction(), 0.1);
  EXPECT_EQ(r.coating_density(), 1100.0);
  EXPECT_EQ(std::vector<double>(r.coating_class_edge().begin(), r.coating_class_edge().end()),
            std::vector<double>{2.2e-3});
  const fs::path dir = case_dir("report_restore");
  (void)film.checkpoint(dir.string());
  dry::DryingNode restored;
  (void)restored.init(film_cfg);
  EXPECT_EQ(restored.restore(dir.string()).drying().report().SerializeAsString(),
            r.SerializeAsString());
  fs::remove_all(dir);

  dry::DryingNode lumped;
  const v1::DryingReport l =
      lumped.init(config("  model: lumped_heat\n  initial_temperature: 310.0\n")).drying().report();
  EXPECT_FALSE(l.implicit_exchange());
  EXPECT_FALSE(l.pellet_enthalpy());
  EXPECT_EQ(l.initial_temperature(), 310.0);
  EXPECT_EQ(l.initial_liquid(), 0.0);
  EXPECT_EQ(l.spray_solids_fraction(), 0.0);
  EXPECT_EQ(l.coating_density(), 0.0);
  EXPECT_EQ(l.coating_class_edge_size(), 0);

  // What each model then does: a sprayed pellet (id 4, 2 mm, 1500 kg/m3) over a tiny step
  // starts from the reported temperature and liquid, gains coating only where a coating
  // density is reported, and hands out conductances only where it takes part in the
  // implicit exchange.
  for (auto* node : {&film, &lumped}) {
    const v1::DryingReport& rep = node == &film ? r : l;
    v1::Envelope e = advance_one(1e-9, rep.initial_temperature());
    auto* a = e.mutable_drying_advance();
    a->add_spray_flux(1e-6);  // kg/s of solution
    a->set_exchange_imposed(true);
    a->add_heat_exchanged(0.0);
    a->add_vapour_exchanged(0.0);
    a->set_inlet_temperature(333.15);
    const auto s = node->handle(e).drying_state();
    const double m = 1500.0 * std::numbers::pi * 8e-9 / 6.0;
    // 1e-9 s: the temperature moves by < 1e-6 K, the liquid by < 1e-12 kg/kg of evaporation
    // and by the 1e-15 kg of spray.
    EXPECT_NEAR(s.temperature(0), rep.initial_temperature(), 1e-6);
    EXPECT_NEAR(s.liquid_mass(0), rep.initial_liquid() * m, 1e-14);
    EXPECT_EQ(s.coating_mass(0) > 0.0, rep.coating_density() > 0.0);
    EXPECT_EQ(s.heat_conductance_size() > 0, rep.implicit_exchange());
  }
}

TEST(DryingNode, RestoredNodeContinuesBitwise) {
  for (const std::string model : {"lumped_heat", "film"}) {
    const auto cfg = config("  model: " + model + "\n" +
                            (model == "film" ? "  film: {initial_liquid: 0.01}\n" : ""));
    dry::DryingNode node;
    (void)node.init(cfg);
    for (int k = 0; k < 3; ++k) (void)node.handle(advance_one(1e-2, 340.0));
    const fs::path dir = case_dir("restore_" + model);
    EXPECT_EQ(node.checkpoint(dir.string()), std::vector<std::string>{"drying.state"});
    const std::string next = node.handle(advance_one(1e-2, 340.0)).SerializeAsString();
    dry::DryingNode restored;
    (void)restored.init(cfg);
    (void)restored.restore(dir.string());
    EXPECT_EQ(restored.handle(advance_one(1e-2, 340.0)).SerializeAsString(), next) << model;
    fs::remove_all(dir);
  }
}

TEST(DryingStandalone, WritesARowPerPelletAtEveryOutputTime) {
  const fs::path dir = case_dir("standalone");
  std::ofstream(dir / "case.yaml") << case_yaml("  model: film\n  film: {initial_liquid: 0.01}\n") +
                                          "dem:\n  insertion:\n    lattice: {count: [2, 1, 1]}\n";
  testing::internal::CaptureStderr();
  const int rc = dry::run_standalone((dir / "case.yaml").string(), (dir / "out").string(),
                                     {"run.end_time=0.004", "run.output_interval=0.002"});
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(rc, 0) << err;
  std::ifstream csv(dir / "out" / "drying.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("time_s,id,", 0), 0u) << line;
  std::map<std::string, int> rows_at;
  while (std::getline(csv, line)) ++rows_at[line.substr(0, line.find(','))];
  // Rows at 0, 0.002 and 0.004 s (the overrides), two pellets each.
  EXPECT_EQ(rows_at, (std::map<std::string, int>{{"0", 2}, {"0.002", 2}, {"0.004", 2}}));
  EXPECT_NE(err.find("solvent on pellets"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(DryingStandalone, NeedsTheFilmModelNamingTheKey) {
  const fs::path dir = case_dir("standalone_lumped");
  std::ofstream(dir / "case.yaml") << case_yaml("  model: lumped_heat\n");
  testing::internal::CaptureStderr();
  const int rc = dry::run_standalone((dir / "case.yaml").string(), (dir / "out").string());
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("drying.model"), std::string::npos) << err;
  EXPECT_NE(err.find("lumped_heat"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}
