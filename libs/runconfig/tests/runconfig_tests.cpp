// Tests of the run schema as a whole: every key with a unit has a physical range and its
// reason, values outside it are refused in a file, and the memory estimate counts what a
// config asks for.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "wurster/runconfig/run_schema.hpp"

namespace wurster::runconfig {
namespace {

bool numeric(config::KeyType t) {
  return t == config::KeyType::kDouble || t == config::KeyType::kInt ||
         t == config::KeyType::kVec3 || t == config::KeyType::kInt3;
}

// Completeness: a key with a unit that had no upper bound let 1e308 m or .inf through.
TEST(RunSchema, EveryKeyWithAUnitHasAPhysicalRangeAndItsReason) {
  int with_unit = 0;
  for (const auto& k : run_schema().keys()) {
    if (!numeric(k.type)) continue;
    EXPECT_FALSE(k.allow_infinite) << k.path << ": no run key takes infinity";
    if (k.unit.empty()) continue;
    ++with_unit;
    EXPECT_TRUE(k.min.has_value()) << k.path << " [" << k.unit << "] has no lower bound";
    EXPECT_TRUE(k.max.has_value()) << k.path << " [" << k.unit << "] has no upper bound";
    EXPECT_FALSE(k.range_reason.empty()) << k.path << " has no reason for its range";
    if (k.max) {
      EXPECT_TRUE(std::isfinite(*k.max)) << k.path;
    }
  }
  EXPECT_GT(with_unit, 100);  // 114 today: the check ran over the real schema
}

std::string error_of(const std::string& yaml) {
  try {
    (void)parse_run_config(yaml, "t.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

// The values the issue found accepted, each refused naming file, line and key.
TEST(RunSchema, RefusesWhatWasAcceptedBefore) {
  EXPECT_NE(error_of("cfd:\n  backend: fv\n  fv:\n    inlet_1: {flow_rate: .inf}\n")
                .find("t.yaml:4: cfd.fv.inlet_1.flow_rate: value .inf is not finite"),
            std::string::npos);
  EXPECT_NE(error_of("cfd:\n  prescribed: {temperature: .inf}\n")
                .find("t.yaml:2: cfd.prescribed.temperature: value .inf is not finite"),
            std::string::npos);
  EXPECT_NE(error_of("dem:\n  particle: {diameter: 1.0e308}\n")
                .find("t.yaml:2: dem.particle.diameter: value 1e+308 is out of range: must be in "
                      "(0, 0.1] m ("),
            std::string::npos);
  EXPECT_NE(error_of("gravity: [0, 0, -1.0e5]\n").find("gravity: element 2: value -100000"),
            std::string::npos);
  EXPECT_NE(error_of("run: {name: \"\"}\n").find("t.yaml:1: run.name: value '' is empty"),
            std::string::npos);
  // Ranges are wide: the shipped presets' values and a hot inlet pass.
  EXPECT_EQ(error_of("cfd:\n  backend: fv\n  fv: {inlet_temperature: 353.15}\n"), "");
}

TEST(MemoryEstimate, CountsCellsAndParticles) {
  auto cfg = parse_run_config(
      "grid: {cells: [10, 20, 30]}\n"
      "dem:\n  insertion:\n    lattice: {count: [2, 3, 4], spacing: [0.002, 0.002, 0.002]}\n",
      "t.yaml");
  const auto e = estimate_memory(cfg);
  EXPECT_EQ(e.cells, 6000.0);
  EXPECT_EQ(e.particles, 24.0);
  // 3 processes x 20 MB + 1 kB per cell and per particle (memory.cpp).
  EXPECT_DOUBLE_EQ(e.bytes, 3 * 20e6 + 6000 * 1000.0 + 24 * 1000.0);
  EXPECT_GT(e.machine_bytes, 0.0);
  EXPECT_NE(e.text().find("24 particles (dem.insertion.lattice.count), 6000 cells"),
            std::string::npos)
      << e.text();
  EXPECT_NO_THROW(check_memory(cfg));

  // A fill by mass: at most mass / (rho pi/6 d^3) pellets of the smallest diameter.
  cfg = parse_run_config(
      "dem:\n  particle: {diameter: 2.0e-3, density: 1000}\n  insertion:\n    model: fill\n"
      "    fill: {target: mass, mass: 0.01}\n",
      "t.yaml");
  const double one = 1000.0 * std::numbers::pi / 6.0 * 8e-9;
  EXPECT_EQ(estimate_memory(cfg).particles, std::ceil(0.01 / one));

  // 1e12 cells (about 1 PB) fit in no machine.
  cfg = parse_run_config("grid: {cells: [10000, 10000, 10000]}\n", "t.yaml");
  try {
    check_memory(cfg);
    FAIL() << "1e12 cells accepted";
  } catch (const config::ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("grid.cells / dem.insertion.lattice.count: 1e+12 cells"),
              std::string::npos)
        << err.what();
  }
}

}  // namespace
}  // namespace wurster::runconfig
