// Writes small synthetic inputs for the end-to-end tests into DIR:
//   run/particles.h5   200 pellets (1.75 and 2.67 mm), 20 s at 100 Hz, with coating_mass
//                      (analysis_make_inputs DIR [particles] [seconds] changes the size)
//   tracer.csv         one PEPT tracer, 30 s at 250 Hz, y up, origin offset (see pept.yaml)
//   pept.yaml          the parameters that read tracer.csv
//   malformed.csv      a location file with a bad number on line 5, column 3
//   lors.csv           list-mode lines of response (t ms, x1 y1 z1 x2 y2 z2 mm)
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <string>

#include "synthetic.hpp"
#include "wurster/analysis/regions.hpp"
#include "wurster/io/particle_writer.hpp"

namespace wa = wurster::analysis;

namespace {

// A loop like ideal_loop() with period T, spray entry radius r_in (mm) and an optional
// recirculation (drop out of the tube bottom once).
wa::testing::Path loop(double period, double r_in, bool recirculate, double phi) {
  std::vector<wa::testing::Waypoint> w = {{0.0, 30, 5}, {0.1, r_in, 5}, {0.2, r_in, 35}};
  if (recirculate) {
    w.insert(w.end(), {{0.3, r_in, 5}, {0.4, r_in, 35}});
  }
  const double s = w.back().t;
  for (const auto& q : std::vector<wa::testing::Waypoint>{
           {0.2, r_in, 185}, {0.3, 60, 185}, {0.5, 60, 85}, {0.7, 60, 45}, {0.8, 30, 5}}) {
    w.push_back({s + q.t, q.r, q.z});
  }
  const double scale = period / w.back().t;
  for (auto& q : w) {
    q.t *= scale;
  }
  wa::testing::Path p;
  p.points = w;
  p.period = period;
  p.phi = phi;
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::cerr << "usage: analysis_make_inputs DIR [particles=200] [seconds=20]\n";
    return 2;
  }
  const std::size_t particles = argc > 2 ? std::stoul(argv[2]) : 200;
  const double seconds = argc > 3 ? std::stod(argv[3]) : 20.0;
  namespace fs = std::filesystem;
  const fs::path dir = argv[1];
  fs::create_directories(dir / "run");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);

  {
    const std::size_t n = particles;
    std::vector<wa::testing::Path> paths;
    std::vector<double> phase;
    std::vector<std::uint64_t> ids(n);
    std::vector<double> dia(n);
    for (std::size_t i = 0; i < n; ++i) {
      const bool large = i % 2 == 1;
      ids[i] = i;
      dia[i] = large ? 2.67e-3 : 1.75e-3;
      paths.push_back(loop(0.8 + 0.8 * u(rng), large ? 3.0 + 8.0 * u(rng) : 2.0 + 6.0 * u(rng),
                           u(rng) < 0.2, 2 * std::numbers::pi * u(rng)));
      phase.push_back(2.0 * u(rng));
    }
    wa::AnalysisParams params;
    const wa::RegionMap regions(params.geometry, params.geometry.bed_surface);
    std::vector<double> coat(n, 0.0);
    wurster::io::ParticleWriter w((dir / "run").string(), "particles",
                                  {{"coating_mass", "kg", "deposited coating mass"}});
    std::vector<double> pos(3 * n);
    std::vector<double> prev(3 * n);
    std::vector<double> vel(3 * n);
    const double dt = 0.01;
    const auto frames = static_cast<int>(std::lround(seconds / dt));
    for (int k = 0; k <= frames; ++k) {
      const double t = k * dt;
      for (std::size_t i = 0; i < n; ++i) {
        const auto x = paths[i].at(t + phase[i]);
        for (std::size_t c = 0; c < 3; ++c) {
          vel[3 * i + c] = k > 0 ? (x[c] - prev[3 * i + c]) / dt : 0.0;
          pos[3 * i + c] = x[c];
        }
        if (regions.in_spray(x[0], x[1], x[2], 0.0)) {
          // Deposit per time in the cone falls with the cube of the nozzle distance (section 6).
          const double r = std::max(regions.nozzle_distance(x[0], x[1], x[2]), 1e-3);
          coat[i] += 1e-15 * dt / (r * r * r) * dia[i] * dia[i];
        }
      }
      prev = pos;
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
  {
    // Tracer: file axes X = x + 100, Y = z + 50 (up), Z = -y + 100 (mm), t in ms.
    std::ofstream out(dir / "tracer.csv");
    out << "t_ms,X_mm,Y_mm,Z_mm,error_mm\n";
    std::normal_distribution<double> noise(0.0, 0.5);
    double t = 0.0;
    std::size_t cycle = 0;
    double t_cycle = 0.0;
    auto path = loop(1.2, 5.0, false, 0.3);
    while (t < 30.0) {
      if (t - t_cycle >= path.period) {
        t_cycle += path.period;
        ++cycle;
        path = loop(0.9 + 0.6 * u(rng), 2.0 + 6.0 * u(rng), cycle % 4 == 3, 0.3);
      }
      const auto x = path.at(t - t_cycle);
      const bool bad = u(rng) < 0.03;
      out << 1e3 * t << ',' << 1e3 * x[0] + 100 + noise(rng) << ',' << 1e3 * x[2] + 50 + noise(rng)
          << ',' << -1e3 * x[1] + 100 + noise(rng) << ',' << (bad ? 5.0 : 0.5) << '\n';
      t += 0.004;
    }
    std::ofstream yaml(dir / "pept.yaml");
    yaml << "pept:\n  axes: [x, -z, y]\n  origin: [100, 50, 100]\n  max_error_mm: 2\n  resample_s: "
            "0.004\n"
            "statistics:\n  bootstrap_samples: 200\n";
  }
  {
    std::ofstream out(dir / "malformed.csv");
    out << "t,x,y,z,error\n0,1,2,3,0.5\n1,1,2,3,0.5\n2,1,2,3,0.5\n3,1,1.2.3,3,0.5\n";
  }
  {
    std::ofstream out(dir / "lors.csv");
    out << "# t_ms x1 y1 z1 x2 y2 z2 (mm)\n";
    std::normal_distribution<double> blur(0.0, 2.0);
    for (int i = 0; i < 200 * 50; ++i) {
      const double t = 0.01 * i;
      const std::array<double, 3> c{50 * std::cos(0.002 * t) + blur(rng),
                                    50 * std::sin(0.002 * t) + blur(rng), 150 + blur(rng)};
      const std::array<double, 3> a{600 * u(rng) - 300, -250, 500 * u(rng) - 50};
      const double s = (250 - a[1]) / (c[1] - a[1]);
      out << t << ' ' << a[0] << ' ' << a[1] << ' ' << a[2] << ' ' << a[0] + s * (c[0] - a[0])
          << " 250 " << a[2] + s * (c[2] - a[2]) << '\n';
    }
  }
  std::cout << "inputs written to " << dir << "\n";
  return 0;
}
