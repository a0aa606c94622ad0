#include "wurster/dem/standalone.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "wurster/dem/bed_file.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/io/particle_writer.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wurster::dem {

namespace {

void write_frame(io::ParticleWriter& w, const DemSolver& s, std::uint64_t step) {
  const std::size_t n = s.size();
  std::vector<double> x(3 * n), v(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      x[3 * i + static_cast<std::size_t>(d)] = s.positions()[i][d];
      v[3 * i + static_cast<std::size_t>(d)] = s.velocities()[i][d];
    }
  }
  std::vector<double> spin(n);
  for (std::size_t i = 0; i < n; ++i) {
    spin[i] = s.angular_velocities()[i].norm();
  }
  io::ParticleFrame f;
  f.time = s.time();
  f.step = step;
  f.id = s.ids();
  f.position = x;
  f.velocity = v;
  f.diameter = s.diameters();
  f.extras = {spin};
  w.write(f);
}

}  // namespace

int run_standalone(const std::string& config_path, const std::string& output_dir,
                   const std::vector<std::string>& overrides) {
  std::unique_ptr<DemSolver> solver;
  config::Config cfg;
  double dt = 0.0;
  try {
    cfg = runconfig::load_run_config(config_path, overrides);
    solver = make_solver(cfg);
    const TimeStep step = check_time_step(*solver, cfg);
    dt = step.dt;
    if (!step.warning.empty()) {
      std::cerr << "[dem-node] warning: " << step.warning << "\n";
    }
  } catch (const config::ConfigError& e) {
    std::cerr << "[dem-node] " << e.what() << "\n";
    return 2;
  }
  try {
    std::filesystem::create_directories(output_dir);
    std::ofstream(std::filesystem::path(output_dir) / "config.resolved.yaml") << cfg.to_yaml();
    io::ParticleWriter writer(output_dir, "particles",
                              {{"angular_speed", "rad/s", "magnitude of the angular velocity"}});
    const double end = cfg.get_double("run.end_time");
    const double coupling_dt = cfg.get_double("run.coupling_dt");
    const auto substeps = static_cast<std::uint32_t>(cfg.get_int("dem.substeps"));
    const double interval = cfg.get_double("run.output_interval");
    const auto steps = static_cast<std::uint64_t>(std::llround(end / coupling_dt));
    // Output every k-th coupling step (interval 0: every one).
    const auto every = std::max<std::uint64_t>(
        1, static_cast<std::uint64_t>(std::llround(interval / coupling_dt)));
    std::cout << "[dem-node] standalone: " << solver->size() << " particles, dt " << dt << " s, "
              << steps * substeps << " steps, " << solver->threads() << " threads\n";
    write_frame(writer, *solver, 0);
    const auto t0 = std::chrono::steady_clock::now();
    auto t_last = t0;
    std::uint64_t done_last = 0;
    for (std::uint64_t k = 1; k <= steps; ++k) {
      solver->advance(dt, substeps);
      if (k % every == 0 || k == steps) {
        const auto now = std::chrono::steady_clock::now();
        const double wall = std::chrono::duration<double>(now - t_last).count();
        const double rate =
            static_cast<double>((k - done_last) * substeps * solver->size()) / std::max(wall, 1e-9);
        double vmax = 0.0, ke = 0.0;
        for (std::size_t i = 0; i < solver->size(); ++i) {
          const double v2 = solver->velocities()[i].squaredNorm();
          vmax = std::max(vmax, v2);
          ke += 0.5 * solver->masses()[i] * v2;
        }
        std::cout << "[dem-node] t = " << solver->time() << " s, contacts "
                  << solver->particle_contacts() << ", max speed " << std::sqrt(vmax)
                  << " m/s, kinetic energy " << ke << " J, " << rate << " particle-steps/s, wall "
                  << std::chrono::duration<double>(now - t0).count() << " s" << std::endl;
        done_last = k;
        write_frame(writer, *solver, k);
        // The next interval's rate counts its steps only, not this frame's writing.
        t_last = std::chrono::steady_clock::now();
      }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double total = static_cast<double>(steps * substeps * solver->size());
    std::cout << "[dem-node] done: " << wall << " s wall, " << total / wall << " particle-steps/s, "
              << solver->neighbour_builds() << " neighbour builds\n";
    std::cout << "[dem-node] phases:";
    for (const auto& [name, sec] : solver->phase_seconds()) {
      std::cout << " " << name << " " << sec << " s";
    }
    std::cout << "\n";
    writer.close();
    // The complete final state, for beds that continue without a jolt and restarts.
    if (cfg.get_bool("dem.write_state")) {
      const auto state = (std::filesystem::path(output_dir) / "dem_state.h5").string();
      save_bed_file(state, *solver, steps);
      std::cout << "[dem-node] state: " << state << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "[dem-node] " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace wurster::dem
