// region_holdup RUN_DIR [--from T] [--density RHO] [--set key=value]...
//
// Solids hold-up per region and the tube's solids mass flux, frame by frame, from a run
// directory's particles.h5 (bench/run-schemes.sh and bench/run-stiffness.sh average it over
// their windows). The regions are the analysis library's (analysis/include/wurster/analysis/
// regions.hpp: tube, fountain, downbed, horizontal transport) with the run's own vessel
// (config.resolved.yaml, as wurster-analyze takes it); the bed surface (downbed above,
// horizontal transport below) as wurster-analyze finds it for a run, from the annulus's
// solids fraction (BedSurfaceEstimator), here over the frames from --from on, unless
// --set geometry.bed_surface_mm=H fixes it.
//
// Tube mass flux: the solids mass flow up the tube, averaged over its length,
//   W = sum over pellets in the tube of m_i v_z,i / H_t   (kg/s),
// the volume average of the solids mass flux rho_s eps_s v_z times the tube's cross
// section: over a time window it equals the mean flow through any cross section of the
// tube (the mass between the sections changes by a bounded amount). It needs the
// velocities in particles.h5. Mass of a pellet: RHO pi d^3 / 6 with d from the file.
//
// Output (stdout, CSV): time_s, then per region mass_<region>_kg, then tube_flux_kg_s and
// bed_surface_m (the same in every row).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "wurster/analysis/analyzer.hpp"
#include "wurster/analysis/errors.hpp"
#include "wurster/analysis/params.hpp"
#include "wurster/analysis/regions.hpp"
#include "wurster/analysis/run_reader.hpp"

namespace wa = wurster::analysis;

int main(int argc, char** argv) {
  std::string run;
  double from = -1e300;
  double density = 1500.0;
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "region_holdup: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--from") {
      from = std::stod(value());
    } else if (a == "--density") {
      density = std::stod(value());
    } else if (a == "--set") {
      sets.push_back(value());
    } else if (a.starts_with("--")) {
      std::cerr << "region_holdup: unknown option '" << a << "'\n";
      return 2;
    } else {
      run = a;
    }
  }
  if (run.empty() || !(density > 0.0)) {
    std::cerr << "usage: region_holdup RUN_DIR [--from T] [--density RHO > 0] [--set k=v]...\n";
    return 2;
  }
  try {
    wa::AnalysisParams p;
    const auto resolved = std::filesystem::path(run) / "config.resolved.yaml";
    if (std::filesystem::exists(resolved)) {
      wa::apply_run_geometry(p, resolved.string());
    }
    for (const auto& s : sets) {
      wa::apply_setting(p, s);
    }
    wa::validate(p);
    double bed = p.geometry.bed_surface;
    if (p.geometry.bed_surface_auto) {
      wa::BedSurfaceEstimator est(p.geometry);
      wa::read_run(run, [&](const wa::FrameView& f) {
        if (f.time >= from) {
          est.add_frame(f);
        }
      });
      bed = est.estimate();
    }
    const wa::RegionMap regions(p.geometry, bed);
    const double tube_length = regions.tube_top() - regions.tube_bottom();
    std::cout << "time_s";
    for (int r = 0; r < wa::kRegionCount; ++r) {
      std::cout << ",mass_" << wa::region_name(static_cast<wa::Region>(r)) << "_kg";
    }
    std::cout << ",tube_flux_kg_s,bed_surface_m\n";
    std::cout.precision(10);
    bool warned = false;
    const auto info = wa::read_run(run, [&](const wa::FrameView& f) {
      if (f.time < from) {
        return;
      }
      if (f.velocity.empty() && !warned) {
        std::cerr << "region_holdup: " << run << " has no velocities: tube flux not given\n";
        warned = true;
      }
      double mass[wa::kRegionCount] = {0, 0, 0, 0};
      double flux = 0.0;
      for (std::size_t i = 0; i < f.id.size(); ++i) {
        const double x = f.position[3 * i], y = f.position[3 * i + 1], z = f.position[3 * i + 2];
        const double d = f.diameter.empty() ? 0.0 : f.diameter[i];
        const double m = density * std::numbers::pi * d * d * d / 6.0;
        const auto r = regions.classify(x, y, z);
        mass[static_cast<int>(r)] += m;
        if (r == wa::Region::kTube && !f.velocity.empty()) {
          flux += m * f.velocity[3 * i + 2];
        }
      }
      std::cout << f.time;
      for (double v : mass) {
        std::cout << ',' << v;
      }
      std::cout << ',';
      if (!f.velocity.empty()) {
        std::cout << flux / tube_length;
      }
      std::cout << ',' << bed << '\n';
    });
    if (info.frames == 0) {
      std::cerr << "region_holdup: " << run << " has no complete frame\n";
      return 1;
    }
  } catch (const wa::InputError& e) {
    std::cerr << "region_holdup: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "region_holdup: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
