// The drying node and the analysis see the same spray zone (docs/models/spray-cone.md):
// one config (geometry.spray_cone.*, a tilted, off-centre cone), read by the drying node's
// path (geometry::spray_cone -> drying::SprayModel) and by the analysis's path (the run's
// config.resolved.yaml -> apply_run_geometry -> RegionMap / Analyzer), must give the same
// pellets in the cone, frame by frame, along a trajectory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "wurster/analysis/analyzer.hpp"
#include "wurster/analysis/params.hpp"
#include "wurster/analysis/regions.hpp"
#include "wurster/drying/spray.hpp"
#include "wurster/geometry/vessel_config.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wa = wurster::analysis;

namespace {

constexpr const char* kConfig =
    "geometry:\n"
    "  vessel: strea1\n"
    "  spray_cone: {nozzle: [0.001, -0.002, 0.003], axis: [0.2, 0.1, 1.0], height: 0.04,\n"
    "               half_angle: 25}\n"
    "drying:\n  enabled: true\n  model: film\n  spray: {rate: 6.0, shielding: false}\n";

// The pellets' positions at time t (m): each circles the vessel axis at its own radius
// and height speed, so they cross the cone's lateral surface, its top and its apex region.
std::vector<double> frame(double t, std::size_t pellets) {
  std::vector<double> x(3 * pellets);
  for (std::size_t i = 0; i < pellets; ++i) {
    const double r = 0.002 + 0.0006 * static_cast<double>(i);
    const double w = 3.0 + 0.37 * static_cast<double>(i);
    x[3 * i] = r * std::cos(w * t);
    x[3 * i + 1] = r * std::sin(w * t);
    x[3 * i + 2] = 0.025 + 0.028 * std::sin((1.3 + 0.05 * static_cast<double>(i)) * t);
  }
  return x;
}

}  // namespace

TEST(SprayAgreement, DryingNodeAndAnalysisCountTheSamePellets) {
  const auto cfg = wurster::runconfig::parse_run_config(kConfig, "agreement.yaml");
  // The drying node's cone, as drying-node builds it.
  const wurster::drying::SprayModel spray(wurster::geometry::spray_cone(cfg),
                                          wurster::drying::Shielding::kNone);
  // The analysis's cone, from the run's resolved configuration.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("wurster_spray_agreement_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto resolved = dir / "config.resolved.yaml";
  std::ofstream(resolved) << cfg.to_yaml();
  wa::AnalysisParams params;
  ASSERT_NE(wa::apply_run_geometry(params, resolved.string()), "");
  std::filesystem::remove_all(dir);
  params.detection.hysteresis = 0.0;  // every crossing of the cone is a pass
  const wa::RegionMap regions(params.geometry, 0.06);
  wa::Analyzer analyzer(params, 0.06);

  constexpr std::size_t kPellets = 40;
  const std::vector<double> d(kPellets, 1e-4);  // small: no share is scaled down
  std::vector<std::uint64_t> ids(kPellets);
  for (std::size_t i = 0; i < kPellets; ++i) ids[i] = i + 1;
  std::vector<int> in_drying(kPellets, 0);
  std::vector<int> entries(kPellets, 0);
  std::size_t inside = 0, outside = 0;
  const int frames = 2000;
  for (int k = 0; k <= frames; ++k) {
    const double t = 0.005 * k;  // 10 s at 200 Hz
    const auto x = frame(t, kPellets);
    const auto dep = spray.distribute(1e-4, x, d);
    std::size_t receivers = 0;
    for (std::size_t i = 0; i < kPellets; ++i) {
      const bool wet = dep.rate[i] > 0.0;  // without shielding every receiver gets a share
      const bool zone = regions.in_spray(x[3 * i], x[3 * i + 1], x[3 * i + 2], 0.0);
      ASSERT_EQ(wet, zone) << "pellet " << i << " at t = " << t;
      receivers += wet ? 1 : 0;
      if (wet && k > 0 && !in_drying[i]) ++entries[i];
      in_drying[i] = wet ? 1 : 0;
    }
    EXPECT_EQ(receivers, dep.receivers);
    inside += receivers;
    outside += kPellets - receivers;
    wa::FrameView f;
    f.time = t;
    f.id = ids;
    f.position = x;
    f.diameter = d;
    analyzer.add_frame(f);
  }
  // Both sides of the surface are well sampled (not a vacuous agreement).
  EXPECT_GT(inside, 5000u);
  EXPECT_GT(outside, 5000u);
  // The analysis's passes: one per entry the drying node saw after the first frame (a
  // pellet inside at t = 0 has no known start), less those still open at the end (a pass
  // is counted when it ends).
  const auto result = analyzer.finish();
  std::size_t drying_entries = 0, open = 0;
  for (std::size_t i = 0; i < kPellets; ++i) {
    drying_entries += static_cast<std::size_t>(entries[i]);
    open += in_drying[i] && entries[i] > 0 ? 1 : 0;
  }
  EXPECT_GT(drying_entries, 100u);
  EXPECT_EQ(result.passes.size(), drying_entries - open);
}
