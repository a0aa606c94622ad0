#include "wurster/dem/standalone.hpp"

#include <sys/resource.h>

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

/// The coupling steps of a run: from `first` + 1 to `last`, DEM step dt, `substeps` each,
/// a progress line and an output frame every `every` (and at the last).
struct Steps {
  double dt = 0.0;
  std::uint32_t substeps = 1;
  std::uint64_t first = 0, last = 0, every = 1;
};

void step_through(DemSolver& solver, const Steps& run, io::ParticleWriter* writer,
                  parallel::Communicator& comm) {
  const auto t0 = std::chrono::steady_clock::now();
  auto t_last = t0;
  std::uint64_t done_last = run.first;
  for (std::uint64_t k = run.first + 1; k <= run.last; ++k) {
    solver.advance(run.dt, run.substeps);
    if (k % run.every == 0 || k == run.last) {
      const auto now = std::chrono::steady_clock::now();
      const double wall = std::chrono::duration<double>(now - t_last).count();
      const Progress p = progress(solver, comm);
      const double rate =
          static_cast<double>(k - done_last) * run.substeps * p.particles / std::max(wall, 1e-9);
      if (comm.rank() == 0) {
        std::cout << "[dem-node] t = " << solver.time() << " s, contacts "
                  << static_cast<std::uint64_t>(p.contacts) << ", max speed " << p.vmax
                  << " m/s, kinetic energy " << p.ke << " J, " << rate << " particle-steps/s, wall "
                  << std::chrono::duration<double>(now - t0).count() << " s" << std::endl;
      }
      done_last = k;
      write_frame(writer, solver, k, comm);
      // The next interval's rate counts its steps only, not this frame's writing.
      t_last = std::chrono::steady_clock::now();
    }
  }
}

/// User + system CPU seconds of this process (all its threads) so far.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto sec = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

constexpr const char* kRanksHeader =
    "rank,owned,ghosts,builds,steps,step_bytes,step_messages,step_collectives,build_bytes,"
    "build_messages,build_collectives,step_s,build_s,step_cpu_s,build_cpu_s,cpu_s,wall_s,"
    "neighbor_s,pairs_s,walls_s,integrate_s,other_s";

/// One ranks.csv row of this rank (totals over the stepping loop; docs/output.md).
std::vector<double> rank_row(const DemSolver& s, const parallel::SlabHalo& halo,
                             parallel::Communicator& comm, std::uint64_t steps, double cpu,
                             double wall) {
  const parallel::HaloStats& h = halo.stats();
  const bool ranked = comm.size() > 1;
  const auto u = [](std::uint64_t v) { return static_cast<double>(v); };
  std::vector<double> row = {static_cast<double>(comm.rank()),
                             ranked ? u(h.owned) : u(s.size()),
                             u(h.ghosts),
                             u(ranked ? h.redistributions : s.neighbour_builds()),
                             u(steps),
                             u(h.step_traffic.bytes),
                             u(h.step_traffic.messages),
                             u(h.step_traffic.collectives),
                             u(h.build_traffic.bytes),
                             u(h.build_traffic.messages),
                             u(h.build_traffic.collectives),
                             h.step_seconds,
                             h.build_seconds,
                             h.step_cpu,
                             h.build_cpu,
                             cpu,
                             wall};
  for (const auto& [name, sec] : s.phase_seconds()) {
    row.push_back(sec);
  }
  return row;
}

/// Writes DIR/ranks.csv (rank 0): every rank's row, gathered.
void write_ranks_csv(const std::string& dir, const std::vector<double>& mine,
                     parallel::Communicator& comm) {
  const auto* b = reinterpret_cast<const std::byte*>(mine.data());
  const auto got = comm.gather(parallel::Bytes(b, b + mine.size() * sizeof(double)));
  if (comm.rank() != 0) {
    return;
  }
  std::ofstream out(std::filesystem::path(dir) / "ranks.csv");
  out << kRanksHeader << "\n";
  out.precision(10);
  for (const auto& g : got) {
    std::vector<double> row(g.size() / sizeof(double));
    std::memcpy(row.data(), g.data(), g.size());
    for (std::size_t k = 0; k < row.size(); ++k) {
      out << (k > 0 ? "," : "") << row[k];
    }
    out << "\n";
  }
}

/// Traffic per step of this rank (all ranks summed in `line` of the log): refreshes per
/// step, redistributions per build.
std::string traffic_summary(const parallel::SlabHalo& halo, parallel::Communicator& comm) {
  const parallel::HaloStats& h = halo.stats();
  double v[6] = {static_cast<double>(h.step_traffic.bytes),
                 static_cast<double>(h.step_traffic.messages),
                 static_cast<double>(h.build_traffic.bytes),
                 static_cast<double>(h.build_traffic.messages),
                 h.step_seconds,
                 h.build_seconds};
  comm.sum(v);
  const double p = comm.size();
  const double steps = static_cast<double>(std::max<std::uint64_t>(1, h.refreshes));
  const double builds = static_cast<double>(std::max<std::uint64_t>(1, h.redistributions));
  std::ostringstream os;
  os << "[dem-node] traffic per rank (mean of " << comm.size() << "): per step " << v[0] / p / steps
     << " bytes in " << v[1] / p / steps << " messages (ghost refresh), per "
     << "build " << v[2] / p / builds << " bytes in " << v[3] / p / builds
     << " messages (migration, ghosts, balance); " << (v[0] + v[2]) / p / steps
     << " bytes/step in all; halo " << v[4] / p << " s in refreshes, " << v[5] / p
     << " s in builds (rows by rank: ranks.csv)";
  return os.str();
}

/// The first coupling step of the run: 0, or with dem.insertion.bed_file.keep_time the step
/// of the restored state's time (a restart). Throws config::ConfigError.
std::uint64_t first_step(const config::Config& cfg, const DemSolver& solver, std::uint64_t steps) {
  if (cfg.get_string("dem.insertion.model") != "bed_file" ||
      !cfg.get_bool("dem.insertion.bed_file.keep_time")) {
    return 0;
  }
  const double coupling_dt = cfg.get_double("run.coupling_dt");
  const auto k0 = static_cast<std::uint64_t>(std::llround(solver.time() / coupling_dt));
  if (k0 >= steps) {
    std::ostringstream os;
    os << "run.end_time: " << cfg.get_double("run.end_time") << " s is not after the time "
       << solver.time() << " s of " << cfg.get_string("dem.insertion.bed_file.path")
       << " (dem.insertion.bed_file.keep_time: true continues to run.end_time)";
    throw config::ConfigError(os.str());
  }
  return k0;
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
  std::uint64_t steps = 0, k0 = 0;
  try {
    cfg = runconfig::load_run_config(config_path, overrides);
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
    steps = static_cast<std::uint64_t>(
        std::llround(cfg.get_double("run.end_time") / cfg.get_double("run.coupling_dt")));
    k0 = first_step(cfg, *solver, steps);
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
    const double coupling_dt = cfg.get_double("run.coupling_dt");
    const auto substeps = static_cast<std::uint32_t>(cfg.get_int("dem.substeps"));
    const double interval = cfg.get_double("run.output_interval");
    // Output every k-th coupling step (interval 0: every one).
    const auto every = std::max<std::uint64_t>(
        1, static_cast<std::uint64_t>(std::llround(interval / coupling_dt)));
    if (root) {
      std::cout << "[dem-node] standalone: " << total_particles << " particles, dt " << dt << " s, "
                << (steps - k0) * substeps << " steps, " << threads << " threads"
                << (ranked ? " per rank, " + std::to_string(comm.size()) + " ranks" : "")
                << (k0 > 0 ? ", from step " + std::to_string(k0) + " (keep_time)" : "") << "\n";
    }
    write_frame(writer.get(), *solver, k0, comm);
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = cpu_seconds();
    step_through(*solver, Steps{dt, substeps, k0, steps, every}, writer.get(), comm);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    const double total = static_cast<double>((steps - k0) * substeps * total_particles);
    const std::string halo_line = ranked ? halo_summary(halo, comm) : "";
    const std::string traffic_line = ranked ? traffic_summary(halo, comm) : "";
    write_ranks_csv(output_dir, rank_row(*solver, halo, comm, (steps - k0) * substeps, cpu, wall),
                    comm);
    if (root) {
      std::cout << "[dem-node] done: " << wall << " s wall, " << total / wall
                << " particle-steps/s, " << solver->neighbour_builds() << " neighbour builds\n";
      std::cout << "[dem-node] phases" << (ranked ? " (rank 0)" : "") << ":";
      for (const auto& [name, sec] : solver->phase_seconds()) {
        std::cout << " " << name << " " << sec << " s";
      }
      std::cout << "\n";
      if (ranked) {
        std::cout << halo_line << "\n" << traffic_line << "\n";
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
