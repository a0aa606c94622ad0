// dem-node's standalone driver (standalone.cpp) and the DEM time-step check that the
// coupled node, the standalone driver and `wurster check` share (dem_node.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "wurster/dem/bed_file.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/standalone.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace fs = std::filesystem;

namespace {

// Four 1.75 mm pellets (E = 1e7 Pa: Rayleigh time 5.87e-5 s, docs/models/contact.md, time
// step) dropped on a floor. The shortest contact is the wall's at dem.max_impact_speed 1 m/s:
// Hertz, t_c = 2.87 (m^2 / (R E*^2 v))^(1/5) with m = 4.21e-6 kg, R = 0.875 mm and
// E* = E / (1 - nu^2) = 1.10e7 Pa (a rigid wall) gives 1.27e-4 s. run.coupling_dt 1e-3 s in
// 200 substeps gives a DEM step of 5e-6 s: 0.085 Rayleigh times and 25 steps per contact,
// which the check passes without a warning.
constexpr const char* kCase = R"(run:
  name: four-pellets
  end_time: 0.004
  coupling_dt: 1.0e-3
  output_interval: 1.0e-3
grid: {lower: [-0.01, -0.01, 0.0], upper: [0.01, 0.01, 0.02]}
dem:
  substeps: 200
  threads: 1
  max_impact_speed: 1.0
  insertion:
    model: lattice
    lattice: {count: [2, 2, 1], origin: [-0.002, -0.002, 0.002], spacing: [0.004, 0.004, 0.004]}
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
)";

fs::path case_dir(const std::string& name) {
  fs::path dir =
      fs::temp_directory_path() / ("dem_standalone_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "case.yaml") << kCase;
  return dir;
}

}  // namespace

TEST(DemStandalone, RunsTheCaseWithTheOverridesApplied) {
  const fs::path dir = case_dir("set");
  const int rc = wurster::dem::run_standalone((dir / "case.yaml").string(), (dir / "out").string(),
                                              {"run.end_time=0.002", "run.name=overridden"});
  ASSERT_EQ(rc, 0);
  EXPECT_TRUE(fs::exists(dir / "out" / "particles.h5"));
  const auto cfg =
      wurster::runconfig::load_run_config((dir / "out" / "config.resolved.yaml").string());
  EXPECT_EQ(cfg.get_double("run.end_time"), 0.002);
  EXPECT_EQ(cfg.get_string("run.name"), "overridden");
  fs::remove_all(dir);
}

TEST(DemStandalone, BadOverrideIsAConfigErrorNamingTheKey) {
  const fs::path dir = case_dir("bad");
  testing::internal::CaptureStderr();
  const int rc = wurster::dem::run_standalone((dir / "case.yaml").string(), (dir / "out").string(),
                                              {"dem.substeps=-4"});
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("dem.substeps"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(DemTimeStep, TooLargeAStepIsRefusedNamingKeyValueAndLimit) {
  const fs::path dir = case_dir("dt");
  // 10 substeps of 1e-3 s: 1e-4 s, 1.7 Rayleigh times (limit 0.5).
  const auto cfg =
      wurster::runconfig::load_run_config((dir / "case.yaml").string(), {"dem.substeps=10"});
  std::string message;
  try {
    (void)wurster::dem::check_time_step(cfg);
  } catch (const wurster::config::ConfigError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("dem.substeps: value 10"), std::string::npos) << message;
  EXPECT_NE(message.find("<= 0.5 Rayleigh time"), std::string::npos) << message;
  // The binding limit is 5 steps per contact: 1.27e-4 / 5 = 2.53e-5 s (0.5 Rayleigh time is
  // 2.93e-5 s), and 1e-3 / 2.53e-5 = 39.5, so at least 40 substeps.
  EXPECT_NE(message.find(">= 5 steps per contact"), std::string::npos) << message;
  EXPECT_NE(message.find("at least 40"), std::string::npos) << message;
  // The standalone driver refuses it with the same words (exit 2, nothing written).
  testing::internal::CaptureStderr();
  const int rc = wurster::dem::run_standalone((dir / "case.yaml").string(), (dir / "out").string(),
                                              {"dem.substeps=10"});
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find(message), std::string::npos) << err;
  // 200 substeps pass without a warning.
  const auto good = wurster::dem::check_time_step(
      wurster::runconfig::load_run_config((dir / "case.yaml").string()));
  EXPECT_DOUBLE_EQ(good.dt, 5e-6);
  EXPECT_TRUE(good.warning.empty()) << good.warning;
  fs::remove_all(dir);
}

// dem.insertion.bed_file.keep_time: a standalone run continued from its dem_state.h5 at the
// state's time ends where the uninterrupted run ends, bitwise (the state carries everything
// the next step reads: DemSolver::restore); a particles.h5 (no time, no forces) and an end
// time not after the state's are refused, naming the key.
TEST(DemStandalone, KeepTimeContinuesTheSavedRun) {
  const fs::path dir = case_dir("keep_time");
  const std::string cfg = (dir / "case.yaml").string();
  ASSERT_EQ(wurster::dem::run_standalone(cfg, (dir / "whole").string(), {}), 0);
  ASSERT_EQ(wurster::dem::run_standalone(cfg, (dir / "first").string(), {"run.end_time=0.002"}), 0);
  std::string text = kCase;
  const auto from = text.find("  insertion:"), to = text.find("  particle:");
  auto restart = [&](const fs::path& bed, bool keep) {
    const fs::path file = dir / (keep ? "restart.yaml" : "restart-new.yaml");
    std::ofstream(file) << text.substr(0, from) << "  insertion:\n    model: bed_file\n"
                        << "    bed_file: {path: " << bed.string()
                        << ", keep_time: " << (keep ? "true" : "false") << "}\n"
                        << text.substr(to);
    return file.string();
  };
  const std::string again = restart(dir / "first" / "dem_state.h5", true);
  ASSERT_EQ(wurster::dem::run_standalone(again, (dir / "second").string(), {}), 0);
  const wurster::dem::Bed a =
      wurster::dem::read_last_frame((dir / "whole" / "particles.h5").string());
  const wurster::dem::Bed b =
      wurster::dem::read_last_frame((dir / "second" / "particles.h5").string());
  EXPECT_EQ(b.step, 4u);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.position, b.position);  // bitwise: the claim is exact
  EXPECT_EQ(a.velocity, b.velocity);

  testing::internal::CaptureStderr();
  const int early =
      wurster::dem::run_standalone(again, (dir / "early").string(), {"run.end_time=0.002"});
  const std::string err_early = testing::internal::GetCapturedStderr();
  EXPECT_EQ(early, 2);
  EXPECT_NE(err_early.find("run.end_time"), std::string::npos) << err_early;

  testing::internal::CaptureStderr();
  const int frame = wurster::dem::run_standalone(restart(dir / "first" / "particles.h5", true),
                                                 (dir / "frame").string(), {});
  const std::string err_frame = testing::internal::GetCapturedStderr();
  EXPECT_EQ(frame, 2);
  EXPECT_NE(err_frame.find("keep_time"), std::string::npos) << err_frame;
  fs::remove_all(dir);
}
