// dem.backend = liggghts: LIGGGHTS 3.8 (Debian libliggghts-dev) as a library behind
// dem-node's protocol side (docs/dem-backends.md). The only file that includes LIGGGHTS
// headers. What it runs is written by liggghts_commands (liggghts_input.cpp).
//
// Forces from the coupler: `fix ext all external pf/callback 1 1` calls forces_callback
// every step (and at the setup of each run) with the atoms this process owns (their tags)
// and the array the fix adds to their forces after the pair and wall forces (post_force);
// the callback writes f_ext + (k/n) (f_end - f_ext) at step k of the n of the coupling step,
// as our solver interpolates. Tag t is the particle at index t - 1 of our order.
#include "liggghts_backend.hpp"

#include <mpi.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

// LIGGGHTS (the LAMMPS C++ classes it is built on).
#include "atom.h"
#include "fix_external.h"
#include "lammps.h"
#include "library.h"
#include "modify.h"
#include "update.h"
// Ours.
#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/liggghts_input.hpp"
#include "wurster/geometry/mesh.hpp"
#include "wurster/geometry/tessellate.hpp"
#include "wurster/geometry/vessel_config.hpp"
#include "wurster/node/checkpoint.hpp"

namespace wurster::dem {

namespace fs = std::filesystem;

namespace {

// STL of the vessel for LIGGGHTS' fix mesh/surface: the analytic walls tessellated within
// dem.liggghts.mesh_tolerance (the mesh lies inside the curved walls by up to that) with
// edges up to dem.liggghts.mesh_max_edge (dem-node/bench/run-coater-liggghts.sh: 2e-6 m
// and 4 cm gave the bench's agreement and speed). geometry.vessel = stl: the file itself.
std::vector<std::string> write_vessel_stl(const config::Config& cfg, const fs::path& dir) {
  std::vector<geometry::MeshPart> parts;
  if (const auto p = geometry::vessel_params(cfg)) {
    geometry::TessellationOptions opt;
    opt.chordal_tolerance = cfg.get_double("dem.liggghts.mesh_tolerance");
    opt.max_edge = cfg.get_double("dem.liggghts.mesh_max_edge");
    parts = geometry::tessellate_vessel(*p, opt);
  } else if (cfg.get_string("geometry.vessel") == "stl") {
    parts.push_back({"stl_wall", geometry::read_stl(cfg.get_string("geometry.stl.file"),
                                                    cfg.get_double("geometry.stl.scale"))});
  }
  std::vector<std::string> names;
  for (const auto& part : parts) {
    geometry::write_stl_ascii((dir / (part.name + ".stl")).string(), part.triangles, part.name);
    names.push_back(part.name);
  }
  return names;
}

// LIGGGHTS needs MPI; a coupled dem-node is one process, so it initialises MPI itself (a
// singleton) unless something else did, and finalises it at exit.
void ensure_mpi() {
  int up = 0;
  MPI_Initialized(&up);
  if (up == 0) {
    MPI_Init(nullptr, nullptr);
    std::atexit([] {
      int done = 0;
      MPI_Finalized(&done);
      if (done == 0) {
        MPI_Finalize();
      }
    });
  }
}

class LiggghtsBackend final : public DemBackend {
 public:
  explicit LiggghtsBackend(const config::Config& cfg) {
    check_liggghts_config(cfg);
    // Our insertion (lattice, fill, bed file with spin): the same particles as native, and
    // the same check of the DEM step on them.
    const auto native = make_solver(cfg);
    const TimeStep step = check_time_step(*native, cfg);
    if (!step.warning.empty()) {
      std::cerr << "[dem-node] warning: " << step.warning << "\n";
    }
    ids_ = native->ids();
    d_ = native->diameters();
    rho_ = native->densities();
    x_ = native->positions();
    v_ = native->velocities();
    for (std::size_t k = 0; k < ids_.size(); ++k) {
      index_.emplace(ids_[k], k);
    }
    static std::atomic<int> serial{0};
    dir_ = fs::temp_directory_path() /
           ("wurster-liggghts-" + std::to_string(::getpid()) + "-" + std::to_string(serial++));
    fs::create_directories(dir_);
    LiggghtsFiles files;
    files.data = (dir_ / "particles.data").string();
    files.stl_dir = dir_.string();
    files.stl_parts = write_vessel_stl(cfg, dir_);
    files.particles = ids_.size();
    write_data(cfg, *native, files.data);
    const auto commands = liggghts_commands(cfg, files, step.dt);
    dt_ = step.dt;
    open(commands);
    std::cerr << "[dem-node] dem.backend = liggghts: LIGGGHTS log " << (dir_ / "log.liggghts")
              << " (" << ids_.size() << " particles)\n";
  }

  ~LiggghtsBackend() override {
    if (lmp_ != nullptr) {
      lammps_close(lmp_);
    }
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  LiggghtsBackend(const LiggghtsBackend&) = delete;
  LiggghtsBackend& operator=(const LiggghtsBackend&) = delete;

  void set_external_forces(std::span<const std::uint64_t> ids, std::span<const double> force,
                           std::span<const double> force_end) override {
    if (force.size() != 3 * ids.size() ||
        (!force_end.empty() && force_end.size() != force.size())) {
      throw std::invalid_argument("force arrays do not match the ids (" +
                                  std::to_string(ids.size()) + " ids, " +
                                  std::to_string(force.size()) + " force values)");
    }
    f0_.assign(3 * ids_.size(), 0.0);
    f1_.clear();
    if (!force_end.empty()) {
      f1_.assign(3 * ids_.size(), 0.0);
    }
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const auto it = index_.find(ids[k]);
      if (it == index_.end()) {
        throw std::invalid_argument("unknown particle id " + std::to_string(ids[k]));
      }
      for (std::size_t a = 0; a < 3; ++a) {
        f0_[3 * it->second + a] = force[3 * k + a];
        if (!f1_.empty()) {
          f1_[3 * it->second + a] = force_end[3 * k + a];
        }
      }
    }
  }

  void advance(double dt, std::uint32_t substeps) override {
    const auto t0 = std::chrono::steady_clock::now();
    if (dt != dt_) {
      std::ostringstream os;
      os << std::setprecision(17) << "timestep " << dt;
      command(os.str());
      dt_ = dt;
    }
    auto* l = static_cast<LAMMPS_NS::LAMMPS*>(lmp_);
    step0_ = l->update->ntimestep;
    substeps_ = substeps;
    // The first run sets everything up; later ones skip the re-initialisation (pre no) but
    // still evaluate the forces of the start state with this step's external forces.
    command("run " + std::to_string(substeps) + (runs_++ == 0 ? "" : " pre no post no"));
    read_back();
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  [[nodiscard]] const std::vector<std::uint64_t>& ids() const override { return ids_; }
  [[nodiscard]] const std::vector<double>& diameters() const override { return d_; }
  [[nodiscard]] const std::vector<double>& densities() const override { return rho_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& positions() const override { return x_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& velocities() const override { return v_; }
  [[nodiscard]] std::vector<std::pair<std::string, double>> phase_seconds() const override {
    return {{"liggghts", seconds_}};
  }
  std::vector<std::string> checkpoint(const fs::path& /*dir*/) override {
    throw node::CheckpointError(
        "dem.backend = liggghts writes no checkpoints yet (docs/dem-backends.md)");
  }
  void restore(const fs::path& /*dir*/) override {
    throw node::CheckpointError(
        "dem.backend = liggghts cannot restore checkpoints yet (docs/dem-backends.md)");
  }
  [[nodiscard]] std::string summary(std::uint64_t advances) const override {
    return "LIGGGHTS: " + std::to_string(advances) + " advances, " + std::to_string(seconds_) +
           " s in LIGGGHTS' runs";
  }

 private:
  static void forces_callback(void* self, LAMMPS_NS::bigint step, int nlocal, int* tag,
                              double** /*x*/, double** fext) {
    static_cast<LiggghtsBackend*>(self)->forces(step, nlocal, tag, fext);
  }

  void forces(LAMMPS_NS::bigint step, int nlocal, const int* tag, double** fext) const {
    const bool any = !f0_.empty();
    const double fraction =
        f1_.empty() ? 0.0 : static_cast<double>(step - step0_) / static_cast<double>(substeps_);
    for (int i = 0; i < nlocal; ++i) {
      const auto k = static_cast<std::size_t>(tag[i] - 1);
      for (std::size_t a = 0; a < 3; ++a) {
        double f = any ? f0_[3 * k + a] : 0.0;
        if (!f1_.empty()) {
          f += fraction * (f1_[3 * k + a] - f0_[3 * k + a]);
        }
        fext[i][a] = f;
      }
    }
  }

  // The data file: our particles, the box around them and the walls (the least box of
  // `boundary m m m`), two largest diameters beyond.
  void write_data(const config::Config& cfg, const DemSolver& native, const std::string& path) {
    std::vector<LiggghtsParticle> p(ids_.size());
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    double dmax = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      p[k] = {x_[k], v_[k], native.angular_velocities()[k], d_[k], rho_[k]};
      lo = lo.cwiseMin(x_[k]);
      hi = hi.cwiseMax(x_[k]);
      dmax = std::max(dmax, d_[k]);
    }
    if (const auto vessel = make_vessel(cfg)) {
      lo = lo.cwiseMin(vessel->lower);
      hi = hi.cwiseMax(vessel->upper);
    }
    if (p.empty() && !(hi.array() > lo.array()).all()) {
      const auto g0 = cfg.get_vec3("grid.lower");
      const auto g1 = cfg.get_vec3("grid.upper");
      lo = Eigen::Vector3d(g0[0], g0[1], g0[2]);
      hi = Eigen::Vector3d(g1[0], g1[1], g1[2]);
    }
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(2.0 * std::max(dmax, 1e-3));
    write_liggghts_data(path, p, lo - margin, hi + margin);
  }

  void open(const std::vector<std::string>& commands) {
    ensure_mpi();
    const std::string log = (dir_ / "log.liggghts").string();
    std::vector<std::string> args = {"liggghts", "-log", log, "-screen", "none", "-nocite"};
    std::vector<char*> argv;
    argv.reserve(args.size());
    for (auto& a : args) {
      argv.push_back(a.data());
    }
    lammps_open_no_mpi(static_cast<int>(argv.size()), argv.data(), &lmp_);
    for (const auto& c : commands) {
      command(c);
    }
    auto* l = static_cast<LAMMPS_NS::LAMMPS*>(lmp_);
    const int ifix = l->modify->find_fix("ext");
    if (ifix < 0) {
      throw std::logic_error("liggghts_commands defined no fix ext");
    }
    static_cast<LAMMPS_NS::FixExternal*>(l->modify->fix[ifix])
        ->set_callback(&forces_callback, this);
    if (lammps_get_natoms(lmp_) != static_cast<int>(ids_.size())) {
      throw std::runtime_error("LIGGGHTS read " + std::to_string(lammps_get_natoms(lmp_)) +
                               " atoms of " + std::to_string(ids_.size()) + " (see " + log + ")");
    }
  }

  // A LIGGGHTS error ends the process (LIGGGHTS 3.8 has no exceptions); its message is in
  // the log named at start-up.
  void command(const std::string& c) {
    std::string copy = c;
    lammps_command(lmp_, copy.data());
  }

  void read_back() {
    auto* l = static_cast<LAMMPS_NS::LAMMPS*>(lmp_);
    const auto* atom = l->atom;
    if (atom->natoms != static_cast<LAMMPS_NS::bigint>(ids_.size())) {
      throw std::runtime_error("LIGGGHTS lost particles: " + std::to_string(atom->natoms) + " of " +
                               std::to_string(ids_.size()) + " left");
    }
    for (int i = 0; i < atom->nlocal; ++i) {
      const auto k = static_cast<std::size_t>(atom->tag[i] - 1);
      x_[k] = Eigen::Vector3d(atom->x[i][0], atom->x[i][1], atom->x[i][2]);
      v_[k] = Eigen::Vector3d(atom->v[i][0], atom->v[i][1], atom->v[i][2]);
    }
  }

  void* lmp_ = nullptr;
  fs::path dir_;
  std::vector<std::uint64_t> ids_;
  std::unordered_map<std::uint64_t, std::size_t> index_;
  std::vector<double> d_, rho_;
  std::vector<Eigen::Vector3d> x_, v_;
  std::vector<double> f0_, f1_;  // external force at the start and end of the step, [3n]
  LAMMPS_NS::bigint step0_ = 0;
  std::uint32_t substeps_ = 1;
  std::uint64_t runs_ = 0;
  double dt_ = 0.0;
  double seconds_ = 0.0;
};

}  // namespace

std::unique_ptr<DemBackend> make_liggghts_backend(const config::Config& cfg) {
  return std::make_unique<LiggghtsBackend>(cfg);
}

}  // namespace wurster::dem
