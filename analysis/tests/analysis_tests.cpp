// Unit tests of wurster_analysis: regions, visits and cycles on synthetic trajectories
// with known crossings, jitter, PEPT text input and its errors, HDF5 run input, the
// locator, statistics, growth model and parameters.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "synthetic.hpp"
#include "wurster/analysis/analyzer.hpp"
#include "wurster/analysis/cli.hpp"
#include "wurster/analysis/errors.hpp"
#include "wurster/analysis/growth.hpp"
#include "wurster/analysis/liggghts_reader.hpp"
#include "wurster/analysis/locator.hpp"
#include "wurster/analysis/params.hpp"
#include "wurster/analysis/pept_reader.hpp"
#include "wurster/analysis/report.hpp"
#include "wurster/analysis/run_reader.hpp"
#include "wurster/analysis/statistics.hpp"
#include "wurster/io/particle_writer.hpp"

namespace wa = wurster::analysis;
using wa::Region;
using wa::testing::Path;

namespace {

// Crossing times are found by 20 bisection steps on 10 ms samples: 1e-8 s; sums of a few
// of them stay below 1e-7 s.
constexpr double kTimeTol = 1e-7;

// Scratch directories of this test process, removed when it ends (kept with
// WURSTER_KEEP_TMP set, as the integration tests do).
struct ScratchDirs {
  std::vector<std::filesystem::path> dirs;
  ~ScratchDirs() {
    if (std::getenv("WURSTER_KEEP_TMP") != nullptr) {
      return;
    }
    for (const auto& d : dirs) {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  }
};

std::filesystem::path temp_dir(const std::string& name) {
  static ScratchDirs scratch;
  auto dir = std::filesystem::temp_directory_path() /
             ("wurster_analysis_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  scratch.dirs.push_back(dir);
  return dir;
}

// Samples paths at `rate` Hz over [0, t_end] and analyses them.
wa::AnalysisResult run_paths(const std::vector<Path>& paths, double t_end,
                             const wa::AnalysisParams& params, double rate = 100.0,
                             double noise_mm = 0.0, std::vector<double> diameters = {}) {
  wa::Analyzer analyzer(params, params.geometry.bed_surface);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-noise_mm * 1e-3, noise_mm * 1e-3);
  std::vector<std::uint64_t> ids(paths.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    ids[i] = 100 + i;
  }
  if (diameters.empty()) {
    diameters.assign(paths.size(), 1.75e-3);
  }
  std::vector<double> pos(3 * paths.size());
  const auto steps = static_cast<long>(std::lround(t_end * rate));
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / rate;
    for (std::size_t i = 0; i < paths.size(); ++i) {
      const auto p = paths[i].at(t);
      for (std::size_t c = 0; c < 3; ++c) {
        pos[3 * i + c] = p[c] + (noise_mm > 0 ? u(rng) : 0.0);
      }
    }
    wa::FrameView f;
    f.time = t;
    f.id = ids;
    f.position = pos;
    f.diameter = diameters;
    analyzer.add_frame(f);
  }
  return analyzer.finish();
}

}  // namespace

TEST(Regions, ClassifiesTheStreaBaseGeometry) {
  wa::AnalysisParams p;
  const wa::RegionMap m(p.geometry, 0.060);
  EXPECT_EQ(m.classify(0.0, 0.0, 0.010), Region::kHorizontal);  // partition gap
  EXPECT_EQ(m.classify(0.0, 0.0, 0.020), Region::kTube);
  EXPECT_EQ(m.classify(0.024, 0.0, 0.160), Region::kTube);
  EXPECT_EQ(m.classify(0.0, 0.0, 0.170), Region::kFountain);
  EXPECT_EQ(m.classify(0.050, 0.0, 0.100), Region::kDownbed);
  EXPECT_EQ(m.classify(0.050, 0.0, 0.050), Region::kHorizontal);  // annular bed
  EXPECT_TRUE(m.in_spray(0.0, 0.0, 0.040, 0.0));
  EXPECT_TRUE(m.in_spray(0.020, 0.0, 0.040, 0.0));  // 40 tan 30 = 23.1 mm
  EXPECT_FALSE(m.in_spray(0.024, 0.0, 0.040, 0.0));
  EXPECT_FALSE(m.in_spray(0.0, 0.0, 0.046, 0.0));
  EXPECT_FALSE(m.in_spray(0.0, 0.0, -0.001, 0.0));
  EXPECT_TRUE(m.contains(Region::kTube, 0.026, 0.0, 0.100, 0.002));
  EXPECT_FALSE(m.contains(Region::kTube, 0.028, 0.0, 0.100, 0.002));
}

// The ideal loop (synthetic.hpp), period 1 s, r and z in mm:
//   (30,5) -0.1-> (5,5) -0.2-> (5,35) -0.4-> (5,185) -0.5-> (60,185) -0.7-> (60,85)
//   -0.9-> (60,45) -1.0-> (30,5)
// Tube entry z = 15 at t = 0.1 + 10/30 * 0.1 = 0.13333; tube top z = 165 at
// 0.2 + 130/150 * 0.2 = 0.37333; downbed at z = 165 on the way down: 0.5 + 0.2 * 20/100
// = 0.54; bed surface z = 60: 0.7 + 0.2 * 25/40 = 0.825. Spray cone: r = 5 is inside for
// z >= 5 / tan 30 = 8.660 (t = 0.11220, entry point 10 mm from the nozzle) and leaves
// through the top z = 45 at 0.2 + 0.2 * 10/150 = 0.21333.
TEST(Cycles, IdealLoopReproducesKnownTimes) {
  wa::AnalysisParams p;
  const auto r = run_paths({wa::testing::ideal_loop()}, 5.5, p);
  ASSERT_EQ(r.cycles.size(), 5u);
  const double t0 = 0.1 + 0.1 / 3.0;
  for (std::size_t k = 0; k < 5; ++k) {
    const auto& c = r.cycles[k];
    EXPECT_NEAR(c.t_start, t0 + static_cast<double>(k), kTimeTol);
    EXPECT_NEAR(c.duration(), 1.0, kTimeTol);
    EXPECT_NEAR(c.region_time[0], 0.24, kTimeTol);
    EXPECT_NEAR(c.region_time[1], 0.54 - (0.2 + 0.2 * 130.0 / 150.0), kTimeTol);
    EXPECT_NEAR(c.region_time[2], 0.825 - 0.54, kTimeTol);
    EXPECT_NEAR(c.region_time[3], 1.0 + t0 - 0.825, kTimeTol);
    EXPECT_EQ(c.recirculations, 0);
    EXPECT_TRUE(c.ideal());
    EXPECT_EQ(c.spray_passes, 1);
    const double spray_in = 0.1 + 0.1 * (5.0 / std::tan(std::numbers::pi / 6.0) - 5.0) / 30.0;
    EXPECT_NEAR(c.spray_time, 0.2 + 0.2 * 10.0 / 150.0 - spray_in, kTimeTol);
  }
  EXPECT_EQ(r.visits.size(), 20u);
  ASSERT_GE(r.passes.size(), 5u);
  for (const auto& pass : r.passes) {
    EXPECT_NEAR(pass.entrance_distance, 0.010, 1e-8);  // 1e-8 m: bisection on a 0.3 mm step
  }
}

// One cycle with two recirculations: the particle drops back out of the tube bottom and
// re-enters from the gap, then leaves again and sneaks out under the tube edge to r = 40
// mm before re-entering; then it completes the loop through the downbed.
TEST(Cycles, RecirculationsIncludingUnderTheEdge) {
  Path path;
  path.points = {{0.0, 5, 5},   {0.1, 5, 35},   {0.2, 5, 5},   {0.3, 5, 35},  {0.4, 5, 5},
                 {0.5, 40, 5},  {0.6, 5, 5},    {0.7, 5, 35},  {0.9, 5, 185}, {1.0, 60, 185},
                 {1.2, 60, 85}, {1.4, 60, 45},  {1.5, 30, 5},  {1.6, 5, 5},   {1.7, 5, 35},
                 {1.9, 5, 185}, {2.0, 60, 185}, {2.2, 60, 85}, {2.4, 60, 45}, {2.5, 30, 5},
                 {2.6, 5, 5},   {2.7, 5, 35}};
  wa::AnalysisParams p;
  const auto r = run_paths({path}, 2.8, p);
  ASSERT_EQ(r.cycles.size(), 2u);
  const auto& c = r.cycles[0];
  EXPECT_NEAR(c.t_start, 0.1 / 3.0, kTimeTol);
  EXPECT_NEAR(c.t_end, 1.6 + 0.1 / 3.0, kTimeTol);
  EXPECT_EQ(c.recirculations, 2);
  EXPECT_EQ(c.recirculations_under_edge, 1);
  EXPECT_FALSE(c.ideal());
  // Tube: [0.0333, 0.1667] + [0.2333, 0.3667] + [0.6333, 0.87333].
  EXPECT_NEAR(c.region_time[0],
              0.4 / 3.0 + 0.4 / 3.0 + (0.7 + 0.2 * 130.0 / 150.0 - (0.6 + 0.1 / 3.0)), kTimeTol);
  EXPECT_NEAR(c.duration(), 1.6, kTimeTol);
  EXPECT_TRUE(r.cycles[1].ideal());
  EXPECT_NEAR(r.cycles[1].duration(), 1.0, kTimeTol);
}

TEST(Cycles, DropBackFromTheFountainIsCounted) {
  Path path;
  // Up the tube into the fountain, back down into the tube from above, up again.
  path.points = {{0.0, 5, 5},   {0.1, 5, 35},   {0.3, 5, 185}, {0.4, 5, 150},
                 {0.5, 5, 185}, {0.6, 60, 185}, {0.8, 60, 85}, {1.0, 60, 45},
                 {1.1, 30, 5},  {1.2, 5, 5},    {1.3, 5, 35}};
  wa::AnalysisParams p;
  const auto r = run_paths({path}, 1.4, p);
  ASSERT_EQ(r.cycles.size(), 1u);
  EXPECT_EQ(r.cycles[0].dropbacks, 1);
  EXPECT_EQ(r.cycles[0].recirculations, 0);
}

TEST(Cycles, BoundaryJitterCreatesNoVisits) {
  wa::AnalysisParams p;
  // +-1 mm uniform noise on every coordinate; the 2 mm hysteresis band absorbs it.
  const auto clean = run_paths({wa::testing::ideal_loop()}, 5.5, p);
  const auto noisy = run_paths({wa::testing::ideal_loop()}, 5.5, p, 100.0, 1.0);
  ASSERT_EQ(noisy.cycles.size(), clean.cycles.size());
  EXPECT_EQ(noisy.visits.size(), clean.visits.size());
  for (std::size_t k = 0; k < noisy.cycles.size(); ++k) {
    EXPECT_EQ(noisy.cycles[k].recirculations, 0);
    EXPECT_EQ(noisy.cycles[k].spray_passes, 1);
    // 1 mm of noise at >= 150 mm/s moves a crossing by < 7 ms (plus one sample).
    EXPECT_NEAR(noisy.cycles[k].duration(), 1.0, 0.02);
  }
  // A particle hovering at the tube's bottom edge (z = 15 +- 1.5 mm at 20 Hz) for 1 s.
  Path hover;
  hover.points = {{0.0, 5, 5}, {0.1, 5, 15}};
  for (int i = 0; i < 40; ++i) {
    hover.points.push_back({0.125 + 0.025 * i, 5, i % 2 ? 16.5 : 13.5});
  }
  const std::vector<wa::testing::Waypoint> rest = {{1.2, 5, 35},  {1.4, 5, 185}, {1.5, 60, 185},
                                                   {1.7, 60, 85}, {1.9, 60, 45}, {2.0, 30, 5},
                                                   {2.1, 5, 5},   {2.2, 5, 35}};
  hover.points.insert(hover.points.end(), rest.begin(), rest.end());
  const auto h = run_paths({hover}, 2.3, p);
  ASSERT_EQ(h.cycles.size(), 1u);
  EXPECT_EQ(h.cycles[0].recirculations, 0);
  // Without hysteresis every dip is an exit and re-entry: the test can see jitter.
  wa::AnalysisParams raw = p;
  raw.detection.hysteresis = 0.0;
  const auto hr = run_paths({hover}, 2.3, raw);
  ASSERT_EQ(hr.cycles.size(), 1u);
  EXPECT_GT(hr.cycles[0].recirculations, 5);
}

TEST(Cycles, MinimumDwellIgnoresShortExcursions) {
  Path path = wa::testing::ideal_loop();
  wa::AnalysisParams p;
  p.detection.min_dwell = 0.5;  // longer than the 0.24 s tube visit: no tube visit commits
  const auto r = run_paths({path}, 3.5, p);
  EXPECT_EQ(r.cycles.size(), 0u);
}

TEST(Cycles, GapRestartsTheParticle) {
  wa::AnalysisParams p;
  wa::Analyzer a(p, p.geometry.bed_surface);
  const Path loop = wa::testing::ideal_loop();
  const std::uint64_t id = 1;
  for (int k = 0; k <= 550; ++k) {
    const double t = k / 100.0;
    if (t > 2.5 && t < 3.0) {
      continue;  // 0.5 s missing > max_gap 0.1 s
    }
    const auto x = loop.at(t);
    wa::FrameView f;
    f.time = t;
    f.id = std::span<const std::uint64_t>(&id, 1);
    f.position = x;
    a.add_frame(f);
  }
  const auto r = a.finish();
  EXPECT_EQ(r.restarts, 1u);
  // [0.13, 1.13], [1.13, 2.13]; the one open at the gap is dropped; after the restart at
  // 3.0 s: [3.13, 4.13], [4.13, 5.13]; the one open at the end is dropped.
  EXPECT_EQ(r.cycles.size(), 4u);
  EXPECT_EQ(r.open_cycles_dropped, 2u);
}

TEST(Analyzer, RejectsTimeGoingBackwards) {
  wa::AnalysisParams p;
  wa::Analyzer a(p, 0.06);
  const std::uint64_t id = 1;
  const std::array<double, 3> x{0, 0, 0.01};
  wa::FrameView f;
  f.id = std::span<const std::uint64_t>(&id, 1);
  f.position = x;
  f.time = 1.0;
  a.add_frame(f);
  f.time = 0.5;
  EXPECT_THROW(a.add_frame(f), wa::InputError);
}

namespace {

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string parse_error_of(const std::filesystem::path& path, const wa::PeptParams& p = {}) {
  try {
    wa::read_pept_locations(path.string(), p);
  } catch (const wa::ParseError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Pept, MalformedFilesNameLineAndColumn) {
  const auto dir = temp_dir("pept_bad");
  write_file(dir / "a.csv",
             "t,x,y,z,error\n0,1,2,3,0.5\n1,1,2,3,0.5\n2,1,2,3,0.5\n3,1,1.2.3,3,0.5\n");
  EXPECT_NE(parse_error_of(dir / "a.csv").find("a.csv:5: column 3 (y): '1.2.3' is not a number"),
            std::string::npos)
      << parse_error_of(dir / "a.csv");
  write_file(dir / "b.txt", "# comment\n0 1 2 3 0.5\n1 1 2 3\n");
  EXPECT_NE(parse_error_of(dir / "b.txt").find("b.txt:3: column 5 (error): missing"),
            std::string::npos)
      << parse_error_of(dir / "b.txt");
  write_file(dir / "c.csv", "0,1,2,3,0.5\n2,1,2,3,0.5\n1,1,2,3,0.5\n");
  EXPECT_NE(parse_error_of(dir / "c.csv").find("c.csv:3: column 1 (t): time 1 does not increase"),
            std::string::npos)
      << parse_error_of(dir / "c.csv");
  write_file(dir / "d.csv", "0,1,2,,0.5\n");
  EXPECT_NE(parse_error_of(dir / "d.csv").find("d.csv:1: column 4 (z): '' is not a number"),
            std::string::npos)
      << parse_error_of(dir / "d.csv");
  // The command line exits 2 and says the same.
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(
      wa::run_cli({"analyze", (dir / "a.csv").string(), "--out", (dir / "r").string()}, out, err),
      2);
  EXPECT_NE(err.str().find("a.csv:5: column 3 (y)"), std::string::npos) << err.str();
}

TEST(Pept, AxesOriginUnitsErrorFilterAndResampling) {
  const auto dir = temp_dir("pept_map");
  // File: seconds and cm, y up, origin at (10, 5, 10) cm; vessel x = X - 10, y = -(Z - 10),
  // z = Y - 5. The third line's error (5 cm) is above the 1 mm limit.
  write_file(
      dir / "p.txt",
      "time X Y Z err\n0.000 11 6 10 0.01\n0.010 12 7 9 0.01\n0.020 13 8 8 5\n0.030 14 9 7 0.01\n");
  wa::AnalysisParams ap;
  for (const char* s : {"pept.time_unit=s", "pept.length_unit=cm", "pept.axes=[x, -z, y]",
                        "pept.origin=[10, 5, 10]", "pept.max_error_mm=1"}) {
    wa::apply_setting(ap, s);
  }
  const auto track = wa::read_pept_locations((dir / "p.txt").string(), ap.pept);
  ASSERT_EQ(track.time.size(), 3u);
  EXPECT_EQ(track.dropped_error, 1u);
  // 1e-15: one or two roundings of values of order 0.01-0.1 in the unit conversion.
  EXPECT_NEAR(track.time[2], 0.030, 1e-15);
  // Line 2: X=12, Y=7, Z=9 cm -> (0.02, 0.01, 0.02) m; 1e-15 m: two roundings of cm -> m.
  EXPECT_NEAR(track.position[3], 0.02, 1e-15);
  EXPECT_NEAR(track.position[4], 0.01, 1e-15);
  EXPECT_NEAR(track.position[5], 0.02, 1e-15);
  // Resampled to 5 ms: linear between the kept locations.
  const auto rs = wa::resample(track, 0.005, 0.1);
  ASSERT_EQ(rs.time.size(), 7u);
  // 1e-12 m: interpolation weights from times on a 5 ms grid carry rounding of ~1e-16 s.
  EXPECT_NEAR(rs.position[3 * 1 + 0], 0.015, 1e-12);                      // t = 5 ms, half way
  EXPECT_NEAR(rs.position[3 * 4 + 0], 0.02 + 0.02 * 10.0 / 20.0, 1e-12);  // t = 20 ms
}

// Found by fuzz/fuzz_pept.cpp (fuzz/corpus/pept/crash-huge-time.txt): a location at 6.7e92
// ms made resample loop for ever, growing its output, since k + 1 == k for grid indices
// k >= 2^53.
TEST(Pept, TimeTooFarFromZeroToResampleIsRefusedNotAHang) {
  wa::Track track;
  track.time = {0.002, 6.7e89};
  track.position = {0, 0, 0, 0, 0, 0};
  track.error = {0, 0};
  try {
    (void)wa::resample(track, 0.002, 0.1);
    FAIL() << "resampled a time of 6.7e89 s";
  } catch (const wa::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is too far from 0 to resample at 0.002000 s"),
              std::string::npos)
        << e.what();
  }
  // Below 2^53 intervals (4e15 here) the grid indices are exact and the loop ends.
  track.time = {0.0, 0.002 * 4.0e15};
  EXPECT_NO_THROW((void)wa::resample(track, 0.002, 0.1));
}

TEST(Pept, TrackThroughTheAnalyzerGivesTheCycles) {
  const auto dir = temp_dir("pept_loop");
  std::ofstream out(dir / "loop.csv");
  out << "t_ms,x_mm,y_mm,z_mm,err_mm\n";
  const Path loop = wa::testing::ideal_loop();
  for (int k = 0; k <= 5500; ++k) {  // 1 kHz
    const auto x = loop.at(k / 1000.0);
    out << k << ',' << 1e3 * x[0] << ',' << 1e3 * x[1] << ',' << 1e3 * x[2] << ",0.5\n";
  }
  out.close();
  wa::AnalysisParams p;
  const auto track =
      wa::resample(wa::read_pept_locations((dir / "loop.csv").string(), p.pept), 0.002, 0.1);
  wa::Analyzer a(p, p.geometry.bed_surface);
  wa::feed_tracks({track}, 1.75e-3, 0.1, a);
  const auto r = a.finish();
  ASSERT_EQ(r.cycles.size(), 5u);
  for (const auto& c : r.cycles) {
    EXPECT_NEAR(c.duration(), 1.0, 1e-6);  // 1e-6: text keeps 6 digits
  }
}

namespace {
// The ideal loop (5.5 s, 5 cycles of 1 s) as a PEPT file: `header` first, then per line
// the columns in `order` (t, x, y, z, e, label), t in t_unit per ms, lengths in l_unit per mm.
void write_loop(const Path& loop, const std::filesystem::path& file, const std::string& header,
                const std::string& order, double t_scale, double l_scale, int label = -1,
                bool append = false) {
  std::ofstream out(file, append ? std::ios::app : std::ios::trunc);
  if (!header.empty()) out << header << "\n";
  for (int k = 0; k <= 5500; ++k) {
    const auto x = loop.at(k / 1000.0);
    const double v[6] = {k * t_scale,          1e3 * x[0] * l_scale, 1e3 * x[1] * l_scale,
                         1e3 * x[2] * l_scale, 0.5 * l_scale,        static_cast<double>(label)};
    for (std::size_t c = 0; c < order.size(); ++c) {
      const auto j = std::string("txyzel").find(order[c]);
      out << (c ? "," : "") << v[j];
    }
    out << "\n";
  }
}

int analyze(const std::filesystem::path& file, std::ostringstream& out, std::ostringstream& err,
            std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"analyze", file.string(), "--out",
                                (file.parent_path() / (file.stem().string() + "-report")).string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return wa::run_cli(args, out, err);
}
}  // namespace

TEST(Pept, HeaderNamesPlaceTheColumnsAndLabelsSeparateTracers) {
  // Issue 18: header names were ignored and the pept library's label column too (two
  // tracers became one). Columns in another order under a header, then two tracers (the
  // same loop, half a cycle apart) in one file with a label column.
  const auto dir = temp_dir("pept_header");
  const Path loop = wa::testing::ideal_loop();
  write_loop(loop, dir / "reordered.csv", "x,error,z,t,y", "xezty", 1.0, 1.0);
  std::ostringstream out, err;
  ASSERT_EQ(analyze(dir / "reordered.csv", out, err), 0) << err.str();
  EXPECT_NE(out.str().find("1 particle(s), 5 cycles"), std::string::npos) << out.str();
  Path late = loop;
  late.phi = 0.5;
  write_loop(loop, dir / "two.csv", "t,x,y,z,error,label", "txyzel", 1.0, 1.0, 3);
  write_loop(late, dir / "two.csv", "", "txyzel", 1.0, 1.0, 8, true);
  std::ostringstream out2, err2;
  ASSERT_EQ(analyze(dir / "two.csv", out2, err2), 0) << err2.str();
  // Each tracer closes its 5 cycles; as one tracer the jumps between them would not.
  EXPECT_NE(out2.str().find("2 particle(s), 10 cycles"), std::string::npos) << out2.str();
  // pept.columns given: the header is not used (here it would be wrong on purpose).
  std::ostringstream out3, err3;
  EXPECT_EQ(analyze(dir / "reordered.csv", out3, err3, {"--set", "pept.columns=[3, 0, 4, 2, 1]"}),
            0)
      << err3.str();
  EXPECT_NE(out3.str().find("5 cycles"), std::string::npos) << out3.str();
}

TEST(Pept, WrongUnitsAndTooShortFilesAreRefusedNamingTheLikelyUnit) {
  // Issue 18: a file in s and m gave 0 cycles with exit 0; a one-line file a NaN mean.
  const auto dir = temp_dir("pept_units");
  const Path loop = wa::testing::ideal_loop();
  write_loop(loop, dir / "s_m.csv", "", "txyze", 1e-3, 1e-3);  // seconds and metres
  std::ostringstream out, err;
  EXPECT_EQ(analyze(dir / "s_m.csv", out, err), 2);
  EXPECT_NE(err.str().find("pept.length_unit = m they would reach"), std::string::npos)
      << err.str();
  // Lengths right (m), time still read as ms: speeds 1000 x too high, pept.time_unit named.
  std::ostringstream out2, err2;
  EXPECT_EQ(analyze(dir / "s_m.csv", out2, err2, {"--set", "pept.length_unit=m"}), 2);
  EXPECT_NE(err2.str().find("with pept.time_unit = s it would be"), std::string::npos)
      << err2.str();
  std::ostringstream out3, err3;
  EXPECT_EQ(analyze(dir / "s_m.csv", out3, err3,
                    {"--set", "pept.length_unit=m", "--set", "pept.time_unit=s"}),
            0)
      << err3.str();
  EXPECT_NE(out3.str().find("5 cycles"), std::string::npos) << out3.str();
  // Lengths in um read as mm: beyond the vessel.
  write_loop(loop, dir / "um.csv", "", "txyze", 1.0, 1e3);
  std::ostringstream out4, err4;
  EXPECT_EQ(analyze(dir / "um.csv", out4, err4), 2);
  EXPECT_NE(err4.str().find("pept.length_unit = um"), std::string::npos) << err4.str();
  write_file(dir / "one.csv", "0,10,5,40,0.5\n");
  std::ostringstream out5, err5;
  EXPECT_EQ(analyze(dir / "one.csv", out5, err5), 2);
  EXPECT_NE(err5.str().find("1 location(s); at least 10"), std::string::npos) << err5.str();
}

TEST(RunReader, ReadsWhatParticleWriterWrote) {
  const auto dir = temp_dir("run");
  const Path loop = wa::testing::ideal_loop();
  Path late = loop;
  late.phi = 1.0;
  {
    wurster::io::ParticleWriter w(dir.string(), "particles", {{"coating_mass", "kg", "film mass"}});
    for (int k = 0; k <= 350; ++k) {
      const double t = k / 100.0;
      // Particle 2 joins at t = 1 s: the particle count changes between frames.
      std::vector<std::uint64_t> ids{1};
      std::vector<Path> paths{loop};
      if (t >= 1.0) {
        ids.push_back(2);
        paths.push_back(late);
      }
      std::vector<double> pos;
      std::vector<double> vel(3 * ids.size(), 0.0);
      std::vector<double> dia(ids.size(), 1.75e-3);
      std::vector<double> coat(ids.size(), 1e-9 * t);
      for (const auto& path : paths) {
        const auto x = path.at(t);
        pos.insert(pos.end(), x.begin(), x.end());
      }
      wurster::io::ParticleFrame f;
      f.time = t;
      f.step = static_cast<std::uint64_t>(k);
      f.id = ids;
      f.position = pos;
      f.velocity = vel;
      f.diameter = dia;
      f.extras = {coat};
      w.write(f);
    }
  }
  wa::AnalysisParams p;
  wa::Analyzer a(p, p.geometry.bed_surface);
  const auto info = wa::read_run(dir.string(), [&](const wa::FrameView& f) { a.add_frame(f); });
  EXPECT_EQ(info.frames, 351u);
  EXPECT_EQ(info.rows, 351u + 251u);
  EXPECT_TRUE(info.has_coating_mass);
  const auto r = a.finish();
  ASSERT_EQ(r.particles.size(), 2u);
  EXPECT_EQ(r.cycles.size(), 3u + 2u);
  EXPECT_TRUE(r.particles[1].has_coating);
  // 1e-18 kg: a difference of two doubles of order 1e-9 (rounding ~1e-25).
  EXPECT_NEAR(r.particles[1].coating_last - r.particles[1].coating_first, 1e-9 * 2.5, 1e-18);
  EXPECT_THROW(wa::read_run((dir / "missing").string(), [](const wa::FrameView&) {}),
               wa::InputError);
}

TEST(Locator, SyntheticListModeWithin1mmRms) {
  // Detector: two 600 x 500 mm plates at y = -/+ 250 mm (a positron camera's geometry).
  // True events pass through the tracer with 2 mm Gaussian blur (positron range and
  // detector resolution); 25 % are scattered (through a point up to 40 mm off) and 15 %
  // random (two unrelated plate points).
  std::mt19937_64 rng(42);
  std::normal_distribution<double> blur(0.0, 2e-3);
  std::uniform_real_distribution<double> ux(-0.3, 0.3);
  std::uniform_real_distribution<double> uz(-0.05, 0.45);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_real_distribution<double> off(-0.04, 0.04);
  auto tracer = [](double t) {
    return std::array<double, 3>{0.05 * std::cos(2 * std::numbers::pi * t),
                                 0.05 * std::sin(2 * std::numbers::pi * t), 0.15 + 0.1 * t};
  };
  std::vector<wa::Lor> lors;
  const int n = 200 * 250;
  for (int i = 0; i < n; ++i) {
    const double t = 1e-5 * i;  // 100 kHz: 250 events = 2.5 ms, 0.8 mm of travel
    auto c = tracer(t);
    const double kind = u01(rng);
    wa::Lor l;
    l.t = t;
    if (kind < 0.15) {
      l.a = {ux(rng), -0.25, uz(rng)};
      l.b = {ux(rng), 0.25, uz(rng)};
    } else {
      if (kind < 0.40) {
        c = {c[0] + off(rng), c[1] + off(rng), c[2] + off(rng)};
      } else {
        c = {c[0] + blur(rng), c[1] + blur(rng), c[2] + blur(rng)};
      }
      // A line through c towards a random point of the lower plate, continued to the upper.
      const std::array<double, 3> a{ux(rng), -0.25, uz(rng)};
      const double s = (0.25 - a[1]) / (c[1] - a[1]);
      l.a = a;
      l.b = {a[0] + s * (c[0] - a[0]), 0.25, a[2] + s * (c[2] - a[2])};
    }
    lors.push_back(l);
  }
  wa::LocatorParams p;
  const auto loc = wa::locate(lors, p);
  ASSERT_EQ(loc.size(), 200u);
  double se = 0.0;
  for (const auto& l : loc) {
    const auto c = tracer(l.t);
    for (std::size_t k = 0; k < 3; ++k) {
      se += (l.x[k] - c[k]) * (l.x[k] - c[k]);
    }
    EXPECT_GT(l.error, 0.0);
    EXPECT_EQ(l.kept, 75);
  }
  const double rms = std::sqrt(se / static_cast<double>(loc.size()));
  EXPECT_LT(rms, 1e-3) << "RMS 3D error " << rms * 1e3 << " mm";

  // The written file reads back as a PEPT location file.
  const auto dir = temp_dir("locator");
  wa::write_locations((dir / "loc.csv").string(), loc);
  wa::AnalysisParams ap;
  const auto track = wa::read_pept_locations((dir / "loc.csv").string(), ap.pept);
  EXPECT_EQ(track.time.size(), loc.size());
}

TEST(Locator, MalformedLorFileNamesLineAndColumn) {
  const auto dir = temp_dir("lor_bad");
  write_file(dir / "l.csv", "0,0,0,0,1,1,1\n1,0,0,0,1,x1,1\n");
  try {
    wa::read_lors((dir / "l.csv").string(), wa::LocatorParams{});
    FAIL() << "no error";
  } catch (const wa::ParseError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.column(), 6u);
    EXPECT_NE(std::string(e.what()).find("(y2)"), std::string::npos) << e.what();
  }
}

TEST(Statistics, SummaryAndReproducibleBootstrap) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) {
    v.push_back(i);
  }
  wa::StatisticsParams p;
  const auto a = wa::summarize(v, {}, p);
  const auto b = wa::summarize(v, {}, p);
  EXPECT_DOUBLE_EQ(a.mean, 50.5);
  EXPECT_NEAR(a.std, 29.011491975882016, 1e-12);  // sample std of 1..100
  EXPECT_DOUBLE_EQ(a.median, 50.5);
  EXPECT_EQ(a.mean_lo, b.mean_lo);  // same seed, same interval, bit for bit
  EXPECT_EQ(a.rsd_hi, b.rsd_hi);
  EXPECT_LT(a.mean_lo, a.mean);
  EXPECT_GT(a.mean_hi, a.mean);
  // Standard error 2.9: a 95 % interval is about +-5.7; 1.5 allows for bootstrap noise.
  EXPECT_NEAR(a.mean_hi - a.mean_lo, 2 * 1.96 * 29.0115 / 10.0, 1.5);
  p.seed = 1;
  EXPECT_NE(wa::summarize(v, {}, p).mean_lo, a.mean_lo);
  const auto h = wa::make_histogram(v, 10, 0.0, 100.0);
  EXPECT_EQ(h.total(), 100u);
  EXPECT_EQ(h.counts[0], 9u);   // [0, 10): 1..9
  EXPECT_EQ(h.counts[9], 11u);  // [90, 100]: the last bin is closed
}

TEST(Statistics, ClustersAreResampledWhole) {
  // Two clusters with very different means: with clusters the interval is wide.
  std::vector<double> v;
  std::vector<std::uint32_t> c;
  for (int i = 0; i < 50; ++i) {
    v.push_back(1.0);
    c.push_back(0);
    v.push_back(3.0);
    c.push_back(1);
  }
  wa::StatisticsParams p;
  const auto s = wa::summarize(v, c, p);
  EXPECT_EQ(s.clusters, 2u);
  // The replicate that drew cluster 0 twice (resp. 1 twice); 1e-12: sums of 100 values.
  EXPECT_NEAR(s.mean_lo, 1.0, 1e-12);
  EXPECT_NEAR(s.mean_hi, 3.0, 1e-12);
}

TEST(Growth, ModelRatioFollowsSection6) {
  // Large particles: same spray fraction, entrance 1.2 x farther -> rate ratio 1/1.728.
  // 1e-12: a few roundings of a ratio of order 1.
  EXPECT_NEAR(wa::growth_rate_model(0.1, 1.0, 0.012) / wa::growth_rate_model(0.1, 1.0, 0.010),
              1.0 / 1.728, 1e-12);
  // A mixture through the whole chain: the large class enters the spray at 20 mm, the
  // small one at 10 mm (r = 10 and r = 5 on the same loop shape): ratio (10/20)^3 x time
  // fraction ratio.
  Path small = wa::testing::ideal_loop();
  Path large = wa::testing::ideal_loop();
  for (auto& w : large.points) {
    if (w.r == 5) {
      w.r = 10;
    }
  }
  wa::AnalysisParams p;
  const auto r = run_paths({small, large}, 5.5, p, 100.0, 0.0, {1.75e-3, 2.67e-3});
  const auto rep = wa::build_report(r, p, "mix", "synthetic", "run");
  ASSERT_EQ(rep.classes.size(), 3u);  // all, small, large (auto split at the 53 % gap)
  ASSERT_EQ(rep.growth.classes.size(), 2u);
  const auto& gs = rep.growth.classes[0];
  const auto& gl = rep.growth.classes[1];
  // 1e-8 m: the entry point is found by bisection on a 0.3-0.6 mm sample step.
  EXPECT_NEAR(gs.entrance_distance, 0.010, 1e-8);
  EXPECT_NEAR(gl.entrance_distance, 0.020, 1e-8);
  const double expect = (gl.spray_time / gl.cycle_time) / (gs.spray_time / gs.cycle_time) *
                        std::pow(gs.entrance_distance / gl.entrance_distance, 3);
  // 1e-12: the same class means enter both sides; only rounding differs.
  EXPECT_NEAR(rep.growth.ratio_model[1], expect, 1e-12);
  // Every pass of a class has the same r_e and duration, so pass weighting agrees; 1e-9:
  // the crossings' bisection error enters each pass differently.
  EXPECT_NEAR(rep.growth.ratio_pass_weighted[1], expect, 1e-9);
  // And it is the section 6 prediction for entrance distances 10 and 20 mm: (1/2)^3 times
  // the spray-time fraction ratio; 1e-5 relative: r_e from bisection to 1e-8 m.
  EXPECT_NEAR(rep.growth.ratio_model[1] * 8.0 /
                  ((gl.spray_time / gl.cycle_time) / (gs.spray_time / gs.cycle_time)),
              1.0, 1e-5);
}

TEST(Params, YamlAndSetAgreeAndErrorsNameTheKey) {
  const auto dir = temp_dir("params");
  write_file(dir / "a.yaml",
             "geometry:\n  gap_mm: 10\n  tube_length_mm: 100\ndetection: {hysteresis_mm: 1.5}\n");
  wa::AnalysisParams a;
  wa::apply_yaml_file(a, (dir / "a.yaml").string());
  EXPECT_DOUBLE_EQ(a.geometry.gap, 0.010);
  EXPECT_DOUBLE_EQ(a.geometry.tube_length, 0.100);
  EXPECT_DOUBLE_EQ(a.detection.hysteresis, 0.0015);
  wa::AnalysisParams b;
  wa::apply_setting(b, "geometry.gap_mm=10");
  EXPECT_DOUBLE_EQ(b.geometry.gap, a.geometry.gap);
  write_file(dir / "bad.yaml", "geometry:\n  gap_mm: 10\n  gapp_mm: 3\n");
  try {
    wa::apply_yaml_file(b, (dir / "bad.yaml").string());
    FAIL();
  } catch (const wa::InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find(
            "bad.yaml:3: unknown parameter 'geometry.gapp_mm' (did you mean 'geometry.gap_mm'?)"),
        std::string::npos)
        << e.what();
  }
  EXPECT_THROW(wa::apply_setting(b, "geometry.gap_mm=-1"), wa::InputError);
  EXPECT_THROW(wa::apply_setting(b, "pept.axes=[x, x, z]"), wa::InputError);
  std::ostringstream ref;
  wa::write_param_reference(ref);
  EXPECT_NE(ref.str().find("`geometry.tube_diameter_mm` | mm | `50`"), std::string::npos);
}

// A run directory's own vessel (config.resolved.yaml of `wurster run`) sets the regions;
// a config without a vessel changes nothing; a damaged value is named.
TEST(Params, RunGeometryFromTheResolvedConfig) {
  const auto dir = temp_dir("rungeom");
  write_file(dir / "config.resolved.yaml",
             "geometry:\n  vessel: strea1  # comment\n  strea1:\n    d_e: 0.125\n    d_t: 0.025\n"
             "    d_c: 0.057\n    h_c: 0.11\n    h_t: 0.075\n    h_p: 0.01\n"
             "    spray_height: 0.025\n    spray_half_angle: 20\n"
             "drying:\n  enabled: true\n  spray:\n    nozzle: [0, 0, 0.002]\n");
  wa::AnalysisParams p;
  const std::string note = wa::apply_run_geometry(p, (dir / "config.resolved.yaml").string());
  EXPECT_NE(note.find("tube 25 mm x 75 mm at a 10 mm gap"), std::string::npos) << note;
  EXPECT_DOUBLE_EQ(p.geometry.tube_diameter, 0.025);
  EXPECT_DOUBLE_EQ(p.geometry.gap, 0.010);
  EXPECT_DOUBLE_EQ(p.geometry.tube_length, 0.075);
  EXPECT_DOUBLE_EQ(p.geometry.spray_height, 0.025);
  EXPECT_NEAR(p.geometry.spray_half_angle, 20.0 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(p.geometry.vessel_bottom_diameter, 0.057);
  EXPECT_DOUBLE_EQ(p.geometry.vessel_top_diameter, 0.125);
  EXPECT_DOUBLE_EQ(p.geometry.cone_height, 0.11);
  EXPECT_DOUBLE_EQ(p.geometry.nozzle[2], 0.002);
  EXPECT_TRUE(p.geometry.bed_surface_auto);
  // A run written since the one set of keys: the cone is geometry.spray_cone.*.
  write_file(
      dir / "new.yaml",
      "geometry:\n  vessel: lab_cc\n  lab_cc: {d_e: 0.25, d_t: 0.05, d_c: 0.1, h_c: 0.33,"
      " h_t: 0.06, h_p: 0.02}\n"
      "  spray_cone: {nozzle: [0, 0, 0.001], axis: [0, 1, 1], height: 0.03, half_angle: 25}\n");
  wa::AnalysisParams n;
  EXPECT_NE(wa::apply_run_geometry(n, (dir / "new.yaml").string()).find("spray cone 30 mm"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(n.geometry.spray_height, 0.03);
  EXPECT_DOUBLE_EQ(n.geometry.nozzle[2], 0.001);
  EXPECT_DOUBLE_EQ(n.geometry.spray_axis[1], 1.0);
  EXPECT_DOUBLE_EQ(n.geometry.spray_half_angle, 25.0 * std::numbers::pi / 180.0);
  // An older run where the drying node's cone (drying.spray.*) and the regions' keys
  // differed: the drying node's is taken, and the note names the difference.
  write_file(
      dir / "old.yaml",
      "geometry:\n  vessel: strea1\n  strea1: {d_e: 0.125, d_t: 0.025, d_c: 0.057,"
      " h_c: 0.11, h_t: 0.075, h_p: 0.015, spray_height: 0.025, spray_half_angle: 30}\n"
      "drying:\n  enabled: true\n  model: film\n  spray: {nozzle: [0, 0, 0], axis: [0, 0, 1],"
      " cone_height: 0.045, cone_half_angle: 30}\n");
  wa::AnalysisParams o;
  const std::string old_note = wa::apply_run_geometry(o, (dir / "old.yaml").string());
  EXPECT_DOUBLE_EQ(o.geometry.spray_height, 0.045);
  EXPECT_NE(old_note.find("geometry.strea1.spray_height 25 -> 45 mm"), std::string::npos)
      << old_note;
  write_file(dir / "neither.yaml",
             "geometry:\n  vessel: strea1\n  strea1: {d_e: 0.125, d_t: 0.025, d_c: 0.057,"
             " h_c: 0.11, h_t: 0.075, h_p: 0.015}\n");
  try {
    (void)wa::apply_run_geometry(o, (dir / "neither.yaml").string());
    FAIL();
  } catch (const wa::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("neither geometry.spray_cone nor"), std::string::npos)
        << e.what();
  }
  write_file(dir / "none.yaml", "geometry: {vessel: none}\n");
  wa::AnalysisParams q;
  EXPECT_EQ(wa::apply_run_geometry(q, (dir / "none.yaml").string()), "");
  EXPECT_DOUBLE_EQ(q.geometry.tube_diameter, wa::AnalysisParams{}.geometry.tube_diameter);
  write_file(dir / "bad.yaml", "geometry:\n  vessel: lab_cc\n  lab_cc: {d_t: wide}\n");
  try {
    (void)wa::apply_run_geometry(q, (dir / "bad.yaml").string());
    FAIL();
  } catch (const wa::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("geometry.lab_cc.d_t: 'wide' is not a length"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(BedSurface, EstimatedFromThePackedAnnulus) {
  // A packed annulus (solids fraction ~0.6) of 2 mm spheres from z = 0 to 50 mm.
  wa::GeometryParams g;
  wa::BedSurfaceEstimator est(g);
  std::vector<std::uint64_t> ids;
  std::vector<double> pos;
  std::vector<double> dia;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double d = 2e-3;
  const double vol =
      std::numbers::pi * (0.057 * 0.057 - 0.025 * 0.025) * 0.05;  // approx. (the cone widens)
  const auto n = static_cast<std::size_t>(0.6 * vol / (std::numbers::pi / 6 * d * d * d));
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::sqrt(0.025 * 0.025 + u(rng) * (0.057 * 0.057 - 0.025 * 0.025));
    const double phi = 2 * std::numbers::pi * u(rng);
    ids.push_back(i);
    pos.insert(pos.end(), {r * std::cos(phi), r * std::sin(phi), 0.05 * u(rng)});
    dia.push_back(d);
  }
  wa::FrameView f;
  f.id = ids;
  f.position = pos;
  f.diameter = dia;
  est.add_frame(f);
  // 3 mm: the 5 mm averaging window around the sharp top edge.
  EXPECT_NEAR(est.estimate(), 0.050, 0.003);
}

TEST(Liggghts, DumpOfTheIdealLoopGivesItsCycles) {
  const auto dir = temp_dir("liggghts");
  {
    std::ofstream out(dir / "dump.loop");
    const Path loop = wa::testing::ideal_loop();
    for (int k = 0; k <= 550; ++k) {
      const auto x = loop.at(k / 100.0);
      // Step 1000 * k at a 1e-5 s time step: 100 Hz; lengths in mm (liggghts.length_unit).
      out << "ITEM: TIMESTEP\n"
          << 1000 * k << "\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n"
          << "-125 125\n-125 125\n0 380\nITEM: ATOMS id type x y z vx vy vz radius\n"
          << "7 1 " << 1e3 * x[0] << ' ' << 1e3 * x[1] << ' ' << 1e3 * x[2] << " 0 0 0 0.875\n";
    }
  }
  wa::AnalysisParams p;
  wa::apply_setting(p, "liggghts.length_unit=mm");
  wa::Analyzer a(p, p.geometry.bed_surface);
  EXPECT_EQ(wa::read_liggghts((dir / "dump.loop").string(), p.liggghts,
                              [&](const wa::FrameView& f) { a.add_frame(f); }),
            551u);
  const auto r = a.finish();
  ASSERT_EQ(r.cycles.size(), 5u);
  EXPECT_NEAR(r.cycles[0].duration(), 1.0, 1e-6);  // 1e-6: positions printed with 6 digits
  EXPECT_DOUBLE_EQ(r.particles[0].diameter, 1.75e-3);
  EXPECT_EQ(r.particles[0].id, 7u);

  std::ofstream(dir / "bad.dump")
      << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n"
         "0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n1 0 0 0\n2 0 zz 0\n";
  try {
    wa::read_liggghts((dir / "bad.dump").string(), p.liggghts, [](const wa::FrameView&) {});
    FAIL() << "no error";
  } catch (const wa::ParseError& e) {
    EXPECT_EQ(e.line(), 11u);
    EXPECT_EQ(e.column(), 3u);
  }
}
