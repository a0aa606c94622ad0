// The geometry.* config section and build_vessel: one description for DEM, CFD, analysis.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include "wurster/geometry/mesh.hpp"
#include "wurster/geometry/vessel_config.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wg = wurster::geometry;
using Eigen::Vector3d;

namespace {

std::string config_error(const std::string& yaml) {
  try {
    (void)wurster::runconfig::parse_run_config(yaml, "test.yaml");
  } catch (const wurster::config::ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << yaml;
  return {};
}

}  // namespace

TEST(GeometryConfig, DefaultIsNoVessel) {
  const auto cfg = wurster::runconfig::parse_run_config("run: {name: x}\n", "test.yaml");
  EXPECT_EQ(cfg.get_string("geometry.vessel"), "none");
  EXPECT_FALSE(wg::vessel_params(cfg));
  const auto v = wg::build_vessel(cfg);
  EXPECT_TRUE(v.surfaces().empty());
  EXPECT_TRUE(v.contains(Vector3d(1, 2, 3)));
}

TEST(GeometryConfig, Strea1FromKeysWithOverrides) {
  const auto cfg = wurster::runconfig::parse_run_config(
      "geometry:\n  vessel: strea1\n  strea1: {h_p: 0.010, h_t: 0.100}\n"
      "  spray_cone: {half_angle: 45, nozzle: [0, 0, 0.002]}\n",
      "test.yaml");
  const auto p = wg::vessel_params(cfg);
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->h_p, 0.010);
  EXPECT_DOUBLE_EQ(p->d_c, 0.114);  // table default
  EXPECT_EQ(p->distributor, wg::Distributor::kBowl);
  // 45 deg in rad; the conversion is one multiplication and one division.
  EXPECT_NEAR(p->spray_cone.half_angle(), 0.7853981633974483, 1e-15);
  EXPECT_DOUBLE_EQ(p->spray_cone.apex().z(), 0.002);
  EXPECT_DOUBLE_EQ(p->spray_cone.height(), 0.045);  // default
  // The same cone for the drying node (wg::spray_cone) and the vessel's regions.
  EXPECT_EQ(wg::spray_cone(cfg).half_angle(), p->spray_cone.half_angle());
  const auto v = wg::build_vessel(cfg);
  ASSERT_TRUE(v.regions());
  EXPECT_DOUBLE_EQ(v.regions()->tube_bottom, 0.010);
  EXPECT_DOUBLE_EQ(v.regions()->tube_top, 0.110);
  EXPECT_TRUE(v.contains(Vector3d(0, 0, 0.05)));
}

TEST(GeometryConfig, LabCcDefaults) {
  const auto cfg =
      wurster::runconfig::parse_run_config("geometry: {vessel: lab_cc}\n", "test.yaml");
  const auto p = wg::vessel_params(cfg);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->distributor, wg::Distributor::kFlat);
  EXPECT_DOUBLE_EQ(p->h_e, 0.730);
  EXPECT_DOUBLE_EQ(p->h_t, 0.060);
  EXPECT_DOUBLE_EQ(p->h_p, 0.020);
  EXPECT_NO_THROW((void)wg::build_vessel(cfg));
}

TEST(GeometryConfig, ErrorsNameTheKey) {
  // Dimensions of a vessel that is not chosen are refused.
  EXPECT_NE(config_error("geometry: {strea1: {h_p: 0.01}}\n").find("geometry.strea1.h_p"),
            std::string::npos);
  EXPECT_NE(
      config_error("geometry: {vessel: strea1, strea1: {h_d: 0.03}}\n")
          .find("geometry.strea1.h_d: bowl height 0.03 m must be > 0 and not exceed h_0 = 0.02 m"),
      std::string::npos);
  EXPECT_NE(
      config_error("geometry: {vessel: strea1, strea1: {d_t: 0.2}}\n").find("geometry.strea1.d_t"),
      std::string::npos);
  EXPECT_NE(config_error("geometry: {vessel: lab_cc, lab_cc: {tube_wall: 0.03}}\n")
                .find("geometry.lab_cc.tube_wall"),
            std::string::npos);
  EXPECT_NE(
      config_error("geometry: {vessel: stl}\n").find("geometry.stl.file: must name an STL file"),
      std::string::npos);
  EXPECT_NE(config_error("geometry: {vessel: strea2}\n").find("geometry.vessel"),
            std::string::npos);
}

TEST(GeometryConfig, StlVesselFromFile) {
  const auto dir = std::filesystem::temp_directory_path() / "wurster_geometry_config_stl";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "tet.stl").string();
  wg::write_stl_binary(path, {{Vector3d(0, 0, 0), Vector3d(0, 1, 0), Vector3d(1, 0, 0)},
                              {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 0, 1)},
                              {Vector3d(0, 0, 0), Vector3d(0, 0, 1), Vector3d(0, 1, 0)},
                              {Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, 0, 1)}});
  const auto cfg = wurster::runconfig::parse_run_config(
      "geometry: {vessel: stl, stl: {file: '" + path + "', scale: 0.001}}\n", "test.yaml");
  const auto v = wg::build_vessel(cfg);
  ASSERT_EQ(v.surfaces().size(), 1U);
  EXPECT_TRUE(v.contains(Vector3d(1e-4, 1e-4, 1e-4)));
  EXPECT_FALSE(v.contains(Vector3d(1e-3, 1e-3, 1e-3)));
  // A missing file is a GeometryError naming it, at build time.
  const auto bad = wurster::runconfig::parse_run_config(
      "geometry: {vessel: stl, stl: {file: '/nonexistent/x.stl'}}\n", "test.yaml");
  try {
    (void)wg::build_vessel(bad);
    ADD_FAILURE() << "no error";
  } catch (const wg::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.stl: cannot open STL file"),
              std::string::npos);
  }
}

// Every node parses the launcher's resolved config, in which every key counts as set: a
// vessel config must survive that round trip (the plane floor is off because the file did
// not ask for it), while a file that does set the floor with a vessel is still refused.
TEST(GeometryConfig, VesselConfigSurvivesResolvedRoundTrip) {
  const auto cfg =
      wurster::runconfig::parse_run_config("geometry: {vessel: strea1}\n", "test.yaml");
  EXPECT_FALSE(cfg.get_bool("dem.floor.enabled"));
  const auto again = wurster::runconfig::parse_run_config(cfg.to_yaml(), "<welcome>");
  EXPECT_FALSE(again.get_bool("dem.floor.enabled"));
  EXPECT_NE(config_error("geometry: {vessel: strea1}\ndem: {floor: {enabled: true}}\n")
                .find("dem.floor.enabled: true together with geometry.vessel = strea1"),
            std::string::npos);
}

// The parallel scheme runs DEM and fv at once: unless the file gives a thread count, each
// gets half of the cores (and the resolved config says so); a file's own count is kept.
TEST(RunConfig, ParallelSchemeSplitsTheCores) {
  namespace rc = wurster::runconfig;
  const long cores = std::max(1L, static_cast<long>(std::thread::hardware_concurrency()));
  const auto cfg = rc::parse_run_config("run: {scheme: parallel}\ncfd: {backend: fv}\n", "t.yaml");
  EXPECT_EQ(cfg.get_int("dem.threads"), std::max(1L, cores / 2));
  EXPECT_EQ(cfg.get_int("cfd.fv.threads"), std::max(1L, cores - cores / 2));
  const auto again = rc::parse_run_config(cfg.to_yaml(), "<welcome>");
  EXPECT_EQ(again.get_int("dem.threads"), cfg.get_int("dem.threads"));
  const auto own = rc::parse_run_config(
      "run: {scheme: parallel}\ncfd: {backend: fv}\ndem: {threads: 3}\n", "t.yaml");
  EXPECT_EQ(own.get_int("dem.threads"), 3);
  EXPECT_EQ(own.get_int("cfd.fv.threads"), 0);
  const auto seq = rc::parse_run_config("cfd: {backend: fv}\n", "t.yaml");
  EXPECT_EQ(seq.get_int("dem.threads"), 0);
}
