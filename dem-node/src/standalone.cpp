#include "wurster/dem/standalone.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <sstream>

#include "wurster/dem/bed_file.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/parallel/slab_halo.hpp"
#include "wurster/io/particle_writer.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wurster::dem {

namespace {

/// The particles of an output frame: one rank's in storage order; several ranks' owned
/// particles gathered on rank 0 in id order (the other ranks get none).
struct Snapshot {
  std::vector<std::uint64_t> id;
  std::vector<double> x, v, d, spin;
};

Snapshot snapshot(const DemSolver& s, parallel::Communicator& comm) {
  Snapshot out;
  const std::vector<char>& ghost = s.ghosts();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!ghost.empty() && ghost[i] != 0) {
      continue;
    }
    out.id.push_back(s.ids()[i]);
    for (int d = 0; d < 3; ++d) {
      out.x.push_back(s.positions()[i][d]);
      out.v.push_back(s.velocities()[i][d]);
    }
    out.d.push_back(s.diameters()[i]);
    out.spin.push_back(s.angular_velocities()[i].norm());
  }
  if (comm.size() == 1) {
    return out;
  }
  // Rank 0 gathers 9 values a particle (the id's bits as a double) and sorts by id.
  std::vector<double> flat;
  for (std::size_t k = 0; k < out.id.size(); ++k) {
    double id = 0.0;
    std::memcpy(&id, &out.id[k], sizeof id);
    flat.insert(flat.end(), {id, out.x[3 * k], out.x[3 * k + 1], out.x[3 * k + 2], out.v[3 * k],
                             out.v[3 * k + 1], out.v[3 * k + 2], out.d[k], out.spin[k]});
  }
  const auto* b = reinterpret_cast<const std::byte*>(flat.data());
  const auto got = comm.gather(parallel::Bytes(b, b + flat.size() * sizeof(double)));
  Snapshot all;
  std::vector<double> rows;
  for (const auto& g : got) {
    const std::size_t n = g.size() / sizeof(double);
    rows.resize(rows.size() + n);
    std::memcpy(rows.data() + rows.size() - n, g.data(), g.size());
  }
  const std::size_t n = rows.size() / 9;
  std::vector<std::uint64_t> ids(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::memcpy(&ids[k], &rows[9 * k], sizeof(double));
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t c) { return ids[a] < ids[c]; });
  for (const std::size_t k : order) {
    const double* r = &rows[9 * k];
    all.id.push_back(ids[k]);
    all.x.insert(all.x.end(), {r[1], r[2], r[3]});
    all.v.insert(all.v.end(), {r[4], r[5], r[6]});
    all.d.push_back(r[7]);
    all.spin.push_back(r[8]);
  }
  return all;
}

void write_frame(io::ParticleWriter* w, const DemSolver& s, std::uint64_t step,
                 parallel::Communicator& comm) {
  Snapshot snap = snapshot(s, comm);
  if (w == nullptr) {
    return;  // not rank 0
  }
  io::ParticleFrame f;
  f.time = s.time();
  f.step = step;
  f.id = snap.id;
  f.position = snap.x;
  f.velocity = snap.v;
  f.diameter = snap.d;
  f.extras = {snap.spin};
  w->write(f);
}

/// The progress line's numbers over all ranks' own particles.
struct Progress {
  double particles = 0.0, contacts = 0.0, ke = 0.0, vmax = 0.0;
};

Progress progress(const DemSolver& s, parallel::Communicator& comm) {
  Progress p;
  double v2max = 0.0;
  const std::vector<char>& ghost = s.ghosts();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!ghost.empty() && ghost[i] != 0) {
      continue;
    }
    const double v2 = s.velocities()[i].squaredNorm();
    v2max = std::max(v2max, v2);
    p.ke += 0.5 * s.masses()[i] * v2;
    p.particles += 1.0;
  }
  p.contacts = static_cast<double>(s.particle_contacts());
  double sums[3] = {p.particles, p.contacts, p.ke};
  comm.sum(sums);
  comm.max(std::span<double>(&v2max, 1));
  p.particles = sums[0];
  p.contacts = sums[1];
  p.ke = sums[2];
  p.vmax = std::sqrt(v2max);
  return p;
}

/// What the halo did (several ranks), summed over the ranks, for the last log line.
std::string halo_summary(const parallel::SlabHalo& halo, parallel::Communicator& comm) {
  const parallel::HaloStats& s = halo.stats();
  double v[8] = {static_cast<double>(s.migrated),        static_cast<double>(s.ghosts_sent),
                 static_cast<double>(s.springs_carried), static_cast<double>(s.refresh_bytes),
                 static_cast<double>(s.ghosts),          static_cast<double>(s.owned),
                 static_cast<double>(s.crossed),         static_cast<double>(s.springs_crossed)};
  comm.sum(v);
  std::ostringstream os;
  os << "[dem-node] ranks: " << comm.size() << ", " << s.redistributions
     << " redistributions, migrated " << v[0] << " particles (" << v[6]
     << " after the first build, with " << v[7] << " springs), ghosts sent " << v[1]
     << ", springs carried " << v[2] << ", refresh "
     << v[3] / static_cast<double>(std::max<std::uint64_t>(1, s.refreshes))
     << " bytes/step (all ranks), at the end " << v[5] << " owned + " << v[4]
     << " ghosts, slabs along "
     << "xyz"[halo.axis()];
  return os.str();
}

// The run config of a standalone run: the native DEM only.
config::Config load_native_config(const std::string& path, const std::vector<std::string>& sets) {
  auto cfg = runconfig::load_run_config(path, sets);
  if (cfg.get_string("dem.backend") != "native") {
    throw config::ConfigError("dem.backend: '" + cfg.get_string("dem.backend") +
                              "': --standalone runs the native DEM only; the other backends "
                              "serve coupled runs (docs/dem-backends.md)");
  }
  return cfg;
}

}  // namespace

int run_standalone(const std::string& config_path, const std::string& output_dir,
                   const std::vector<std::string>& overrides, parallel::Communicator* comm_in) {
  parallel::SerialCommunicator serial;
  parallel::Communicator& comm = comm_in != nullptr ? *comm_in : serial;
  const bool root = comm.rank() == 0;
  const bool ranked = comm.size() > 1;
  std::unique_ptr<DemSolver> solver;
  config::Config cfg;
  double dt = 0.0;
  try {
    cfg = load_native_config(config_path, overrides);
    if (ranked && cfg.get_int("dem.neighbor.sort_interval") != 0) {
      // Each rank keeps its particles in id order (the sums of an undivided run in id order).
      cfg.set_from_string("dem.neighbor.sort_interval", "0");
      if (root) {
        std::cout << "[dem-node] ranks keep their particles in id order: "
                     "dem.neighbor.sort_interval 0\n";
      }
    }
    solver = make_solver(cfg);
    const TimeStep step = check_time_step(*solver, cfg);
    dt = step.dt;
    if (!step.warning.empty() && root) {
      std::cerr << "[dem-node] warning: " << step.warning << "\n";
    }
  } catch (const config::ConfigError& e) {
    std::cerr << "[dem-node] " << e.what() << "\n";
    return 2;
  }
  try {
    parallel::SlabHalo halo(comm, parallel::ghost_cutoff(*solver));
    const std::size_t total_particles = solver->size();
    const int threads = solver->threads();
    parallel::decompose(*solver, halo, comm);
    std::unique_ptr<io::ParticleWriter> writer;
    if (root) {
      std::filesystem::create_directories(output_dir);
      std::ofstream(std::filesystem::path(output_dir) / "config.resolved.yaml") << cfg.to_yaml();
      writer = std::make_unique<io::ParticleWriter>(
          output_dir, "particles",
          std::vector<io::ExtraField>{
              {"angular_speed", "rad/s", "magnitude of the angular velocity"}});
    }
    const double end = cfg.get_double("run.end_time");
    const double coupling_dt = cfg.get_double("run.coupling_dt");
    const auto substeps = static_cast<std::uint32_t>(cfg.get_int("dem.substeps"));
    const double interval = cfg.get_double("run.output_interval");
    const auto steps = static_cast<std::uint64_t>(std::llround(end / coupling_dt));
    // Output every k-th coupling step (interval 0: every one).
    const auto every = std::max<std::uint64_t>(
        1, static_cast<std::uint64_t>(std::llround(interval / coupling_dt)));
    if (root) {
      std::cout << "[dem-node] standalone: " << total_particles << " particles, dt " << dt << " s, "
                << steps * substeps << " steps, " << threads << " threads"
                << (ranked ? " per rank, " + std::to_string(comm.size()) + " ranks" : "") << "\n";
    }
    write_frame(writer.get(), *solver, 0, comm);
    const auto t0 = std::chrono::steady_clock::now();
    auto t_last = t0;
    std::uint64_t done_last = 0;
    for (std::uint64_t k = 1; k <= steps; ++k) {
      solver->advance(dt, substeps);
      if (k % every == 0 || k == steps) {
        const auto now = std::chrono::steady_clock::now();
        const double wall = std::chrono::duration<double>(now - t_last).count();
        const Progress p = progress(*solver, comm);
        const double rate =
            static_cast<double>(k - done_last) * substeps * p.particles / std::max(wall, 1e-9);
        if (root) {
          std::cout << "[dem-node] t = " << solver->time() << " s, contacts "
                    << static_cast<std::uint64_t>(p.contacts) << ", max speed " << p.vmax
                    << " m/s, kinetic energy " << p.ke << " J, " << rate
                    << " particle-steps/s, wall " << std::chrono::duration<double>(now - t0).count()
                    << " s" << std::endl;
        }
        done_last = k;
        write_frame(writer.get(), *solver, k, comm);
        // The next interval's rate counts its steps only, not this frame's writing.
        t_last = std::chrono::steady_clock::now();
      }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double total = static_cast<double>(steps * substeps * total_particles);
    const std::string halo_line = ranked ? halo_summary(halo, comm) : "";
    if (root) {
      std::cout << "[dem-node] done: " << wall << " s wall, " << total / wall
                << " particle-steps/s, " << solver->neighbour_builds() << " neighbour builds\n";
      std::cout << "[dem-node] phases" << (ranked ? " (rank 0)" : "") << ":";
      for (const auto& [name, sec] : solver->phase_seconds()) {
        std::cout << " " << name << " " << sec << " s";
      }
      std::cout << "\n";
      if (ranked) {
        std::cout << halo_line << "\n";
      }
      writer->close();
    }
    // The complete final state, for beds that continue without a jolt and restarts.
    if (cfg.get_bool("dem.write_state")) {
      const auto state = (std::filesystem::path(output_dir) / "dem_state.h5").string();
      if (!ranked) {
        save_bed_file(state, *solver, steps);
      } else {
        DemState st = parallel::gather_state(*solver, comm);
        st.step = steps;
        if (root) {
          write_state_file(state, st);
        }
      }
      if (root) {
        std::cout << "[dem-node] state: " << state << "\n";
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "[dem-node] " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace wurster::dem
