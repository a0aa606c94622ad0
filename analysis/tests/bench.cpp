// Performance of the analysis: N particles x T s at R Hz of synthetic loops, generated
// frame by frame in memory (no file), then statistics and optionally the report.
//   analysis_bench [particles=100000] [seconds=10] [rate=100] [report_dir]
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <numbers>
#include <random>
#include <string>

#include "synthetic.hpp"
#include "wurster/analysis/analyzer.hpp"
#include "wurster/analysis/report.hpp"

namespace wa = wurster::analysis;
using Clock = std::chrono::steady_clock;

namespace {
// CPU time of this process, s: on a shared machine wall time says more about the
// neighbours than about the code.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::stoul(argv[1]) : 100000;
  const double seconds = argc > 2 ? std::stod(argv[2]) : 10.0;
  const double rate = argc > 3 ? std::stod(argv[3]) : 100.0;
  const std::string report_dir = argc > 4 ? argv[4] : "";

  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<wa::testing::Path> paths(n, wa::testing::ideal_loop());
  std::vector<double> phase(n);
  std::vector<double> dia(n);
  std::vector<std::uint64_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double period = 0.8 + 0.8 * u(rng);
    for (auto& w : paths[i].points) {
      w.t *= period;
      if (w.r == 5) {
        w.r = 2 + 6 * u(rng);
      }
    }
    paths[i].period = period;
    paths[i].phi = 2 * std::numbers::pi * u(rng);
    phase[i] = 2 * u(rng);
    dia[i] = i % 2 ? 2.67e-3 : 1.75e-3;
    ids[i] = i;
  }
  wa::AnalysisParams params;
  wa::Analyzer analyzer(params, params.geometry.bed_surface);
  std::vector<double> pos(3 * n);
  std::vector<double> prev(3 * n);
  std::vector<double> vel(3 * n);
  const auto frames = static_cast<long>(seconds * rate);
  double t_generate = 0.0;
  double t_analyse = 0.0;
  double c_analyse = 0.0;
  for (long k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) / rate;
    const auto g0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) {
      const auto x = paths[i].at(t + phase[i]);
      for (std::size_t c = 0; c < 3; ++c) {
        vel[3 * i + c] = (x[c] - prev[3 * i + c]) * rate;
        pos[3 * i + c] = x[c];
      }
    }
    prev = pos;
    wa::FrameView f;
    f.time = t;
    f.id = ids;
    f.position = pos;
    f.velocity = vel;
    f.diameter = dia;
    const auto a0 = Clock::now();
    const double ca0 = cpu_seconds();
    analyzer.add_frame(f);
    c_analyse += cpu_seconds() - ca0;
    const auto a1 = Clock::now();
    t_generate += std::chrono::duration<double>(a0 - g0).count();
    t_analyse += std::chrono::duration<double>(a1 - a0).count();
  }
  const auto f0 = Clock::now();
  const double cf0 = cpu_seconds();
  const auto result = analyzer.finish();
  const auto f1 = Clock::now();
  const double cf1 = cpu_seconds();
  const auto report = wa::build_report(result, params, "bench", "synthetic", "run");
  const auto f2 = Clock::now();
  const double cf2 = cpu_seconds();
  double t_write = 0.0;
  double c_write = 0.0;
  if (!report_dir.empty()) {
    wa::write_report(report, result, params, report_dir);
    t_write = std::chrono::duration<double>(Clock::now() - f2).count();
    c_write = cpu_seconds() - cf2;
  }
  const double t_finish = std::chrono::duration<double>(f1 - f0).count();
  const double t_stats = std::chrono::duration<double>(f2 - f1).count();
  std::cout << "samples " << result.samples << " (" << n << " particles x " << frames
            << " frames)\n"
            << "cycles " << result.cycles.size() << ", visits " << result.visits.size()
            << ", spray passes " << result.passes.size() << "\n"
            << "phase                   wall s     cpu s\n"
            << "generate (not counted)  " << t_generate << "\n"
            << "detect (add_frame)      " << t_analyse << "  " << c_analyse << " ("
            << 1e9 * c_analyse / static_cast<double>(result.samples) << " cpu ns/sample)\n"
            << "finish                  " << t_finish << "  " << cf1 - cf0 << "\n"
            << "statistics + bootstrap  " << t_stats << "  " << cf2 - cf1 << "\n"
            << "write report            " << t_write << "  " << c_write << "\n"
            << "total analysis          " << t_analyse + t_finish + t_stats + t_write << "  "
            << c_analyse + (cf2 - cf0) + c_write << "\n"
            << "CTD mean " << report.classes.front().find("cycle_time", "all")->summary.mean
            << " s\n";
  return 0;
}
