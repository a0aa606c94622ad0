// Cost of the fv gas solver in the coater: the STREA-1 base case (configs/strea1/run-02.yaml
// by default) set up through the same path as cfd-node (runconfig's load_run_config, the
// "fv" backend's init and advance: vessel blocking, bowl distributor, screen, sub-grid jet),
// fed every coupling step with the particle side of a circulating bed made here, so the
// bench needs no file:
//   * annulus bed (r >= D_t / 2, from the distributor up): packed, eps 0.42, particles
//     moving down at 2 cm/s, filled layer by layer from the bottom until it holds the
//     config's batch (dem.insertion.fill.mass less what the tube and the gap hold);
//   * partition gap under the tube (r < D_t / 2, z < H_p): eps 0.70, particles at 0.3 m/s up;
//   * tube (r < D_t / 2, H_p <= z < H_p + H_t): dilute, eps 0.95, particles at 1.0 m/s up;
//   * elsewhere gas only;
// with a small deterministic fluctuation of eps in the particle cells every step (amplitude
// 0.01, period 50 ms, phase per cell: the mapping noise of moving particles), the implicit
// drag coefficient beta of the config's drag law (coupling.drag.model, default parameters)
// at the slip of the last gas velocity, and the explicit part beta v_p. With --scalars 1
// cfd.fv.transport_scalars is on and the bed cells exchange heat and vapour through the
// implicit exchange (ScalarExchange: a Nusselt/Sherwood number of 10 on the pellet surface,
// pellets 10 K warmer than the gas and at Y 0.01): the LAB CC drying presets' path.
//   fv_coater_bench [--config FILE] [--threads T] [--scalars 0|1] [--bed 0|1] [--warmup N]
//                   [--steps M] [--set key=value]...
// (--bed 0: gas only, no particles: eps 1, no drag.)
// Runs N coupling steps to let the gas settle on the bed, then times M; prints one line
// per timed step and a line "summary: ..." (means over the M steps).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_timing.hpp"
#include "wurster/cfd/fv_backend.hpp"
#include "wurster/drag/drag_law.hpp"
#include "wurster/geometry/vessel_config.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wc = wurster::cfd;

namespace {

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: fv_coater_bench [--config FILE] [--threads T] [--scalars 0|1] "
               "[--bed 0|1] [--warmup N] [--steps M] [--set key=value]...\n");
  std::exit(2);
}

constexpr double kPi = 3.14159265358979323846;

struct Bed {
  std::vector<double> eps;  // gas fraction without the fluctuation
  std::vector<double> vp;   // particle velocity, 3 per cell
  std::vector<std::uint8_t> particles;
  double z_bed = 0.0;  // top of the annulus bed, m
};

Bed make_bed(const wurster::config::Config& cfg, const wc::FvSolver& s) {
  const auto vp = wurster::geometry::vessel_params(cfg);
  if (!vp) {
    std::fprintf(stderr, "fv_coater_bench: the config has no geometry.vessel\n");
    std::exit(2);
  }
  const double r_t = 0.5 * vp->d_t;
  const double vol = s.spacing(0) * s.spacing(1) * s.spacing(2);
  const double solid_volume =
      cfg.get_double("dem.insertion.fill.mass") / cfg.get_double("dem.particle.density");
  Bed b;
  const std::size_t nc = s.cell_count();
  b.eps.assign(nc, 1.0);
  b.vp.assign(3 * nc, 0.0);
  b.particles.assign(nc, 0);
  double held = 0.0;  // solid volume in the gap and the tube
  for (std::size_t c = 0; c < nc; ++c) {
    if (!s.cell_open(c)) continue;
    const auto x = s.cell_centre(c);
    if (std::hypot(x[0], x[1]) >= r_t) continue;
    if (x[2] < vp->h_p) {
      b.eps[c] = 0.70;
      b.vp[3 * c + 2] = 0.3;
    } else if (x[2] < vp->h_p + vp->h_t) {
      b.eps[c] = 0.95;
      b.vp[3 * c + 2] = 1.0;
    } else {
      continue;
    }
    b.particles[c] = 1;
    held += (1.0 - b.eps[c]) * vol;
  }
  // Annulus, layer by layer from the bottom; the last layer takes what is left.
  double left = solid_volume - held;
  for (int k = 0; k < s.cells(2) && left > 0.0; ++k) {
    std::vector<std::size_t> layer;
    for (int j = 0; j < s.cells(1); ++j) {
      for (int i = 0; i < s.cells(0); ++i) {
        const std::size_t c = s.cell(i, j, k);
        const auto x = s.cell_centre(c);
        if (s.cell_open(c) && std::hypot(x[0], x[1]) >= r_t) layer.push_back(c);
      }
    }
    if (layer.empty()) continue;
    const double full = (1.0 - 0.42) * vol * static_cast<double>(layer.size());
    const double phi = full <= left ? 0.58 : 0.58 * left / full;
    for (const auto c : layer) {
      b.eps[c] = 1.0 - phi;
      b.vp[3 * c + 2] = -0.02;
      b.particles[c] = 1;
    }
    left -= phi * vol * static_cast<double>(layer.size());
    b.z_bed = s.cell_centre(layer.front())[2] + 0.5 * s.spacing(2);
  }
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config = "configs/strea1/run-02.yaml";
  int threads = 1;
  int scalars = 0;
  int with_bed = 1;
  int warmup = 40;
  int steps = 20;
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage();
    const char* v = argv[++i];
    if (a == "--config") {
      config = v;
    } else if (a == "--threads") {
      threads = std::atoi(v);
    } else if (a == "--scalars") {
      scalars = std::atoi(v);
    } else if (a == "--bed") {
      with_bed = std::atoi(v);
    } else if (a == "--warmup") {
      warmup = std::atoi(v);
    } else if (a == "--steps") {
      steps = std::atoi(v);
    } else if (a == "--set") {
      sets.emplace_back(v);
    } else {
      usage();
    }
  }
  if (threads < 1 || warmup < 0 || steps < 1 || (scalars != 0 && scalars != 1)) usage();
  auto cfg = wurster::runconfig::load_run_config(config);
  cfg.set_from_string("cfd.fv.threads", std::to_string(threads));
  cfg.set_from_string("cfd.fv.transport_scalars", scalars != 0 ? "true" : "false");
  for (const auto& kv : sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) usage();
    cfg.set_from_string(kv.substr(0, eq), kv.substr(eq + 1));
  }
  if (cfg.get_string("cfd.backend") != "fv") {
    std::fprintf(stderr, "fv_coater_bench: cfd.backend is not fv\n");
    return 2;
  }
  wc::FvBackend backend;
  auto fields = backend.init(cfg);
  const wc::FvSolver& solver = backend.solver();
  const Bed bed = make_bed(cfg, solver);
  const std::size_t nc = solver.cell_count();
  std::size_t open = 0, packed = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    open += solver.cell_open(c) ? 1 : 0;
    packed += bed.eps[c] < 0.5 ? 1 : 0;
  }
  wurster::drag::DragRegistry reg;
  wurster::drag::register_builtin_drag_laws(reg);
  const auto law = reg.create(cfg.get_string("coupling.drag.model"));
  const double dt = cfg.get_double("run.coupling_dt");
  const double d_p = cfg.get_double("dem.particle.diameter");
  const double rho = cfg.get_double("gas.density");
  const double mu = cfg.get_double("gas.viscosity");
  std::printf(
      "coater: %s, %d x %d x %d cells (%zu open, %zu packed), bed top %.4f m, coupling dt %.3g "
      "s, threads %d, scalars %s, drag %s, warm-up %d steps, timed %d\n",
      config.c_str(), solver.cells(0), solver.cells(1), solver.cells(2), open, packed, bed.z_bed,
      dt, threads, scalars != 0 ? "on" : "off", cfg.get_string("coupling.drag.model").c_str(),
      warmup, steps);
  wurster::v1::CfdAdvance req;
  req.set_dt(dt);
  *req.mutable_grid() = fields.grid();
  const int n = static_cast<int>(nc);
  req.mutable_gas_fraction()->Resize(n, 1.0);
  req.mutable_drag_implicit()->Resize(n, 0.0);
  req.mutable_drag_explicit()->Resize(3 * n, 0.0);
  if (scalars != 0) {
    for (auto* r : {req.mutable_heat_implicit(), req.mutable_heat_explicit(),
                    req.mutable_vapour_implicit(), req.mutable_vapour_explicit()}) {
      r->Resize(n, 0.0);
    }
  }
  const double k_gas = cfg.get_double("gas.conductivity");
  const double d_ab = cfg.get_double("cfd.fv.vapour_diffusivity");
  const double t_pellet = cfg.get_double("cfd.fv.temperature") + 10.0;
  std::vector<double> wall, cpu, mom, pres, scal, oth;
  std::vector<long> subs, cgs;
  auto phases = [&] {
    std::array<double, 4> p{};
    const auto ps = solver.phase_seconds();
    for (std::size_t i = 0; i < 4; ++i) p[i] = ps[i].second;
    return p;
  };
  for (int st = 1; st <= warmup + steps; ++st) {
    const double t = solver.time();
    for (std::size_t c = 0; c < nc; ++c) {
      const int ci = static_cast<int>(c);
      if (!bed.particles[c] || with_bed == 0) {
        req.set_gas_fraction(ci, 1.0);
        req.set_drag_implicit(ci, 0.0);
        for (int d = 0; d < 3; ++d) req.set_drag_explicit(3 * ci + d, 0.0);
        continue;
      }
      // Fluctuation: phase from the cell index (golden-ratio sequence, deterministic).
      const double phase = std::fmod(0.6180339887498949 * static_cast<double>(c), 1.0);
      const double amp = std::min(0.01, 0.5 * (1.0 - bed.eps[c]));
      const double eps = bed.eps[c] + amp * std::sin(2.0 * kPi * (t / 0.05 + phase));
      double slip2 = 0.0;
      for (int d = 0; d < 3; ++d) {
        const double w = fields.velocity(3 * ci + d) - bed.vp[3 * c + static_cast<std::size_t>(d)];
        slip2 += w * w;
      }
      wurster::drag::DragInput in;
      in.gas_fraction = eps;
      in.slip_speed = std::sqrt(slip2);
      in.diameter = d_p;
      in.gas_density = rho;
      in.gas_viscosity = mu;
      const double beta = law->evaluate(in).beta;
      req.set_gas_fraction(ci, eps);
      req.set_drag_implicit(ci, beta);
      for (int d = 0; d < 3; ++d) {
        req.set_drag_explicit(3 * ci + d, beta * bed.vp[3 * c + static_cast<std::size_t>(d)]);
      }
      if (scalars != 0) {
        // Surface per volume a = 6 (1 - eps) / d, h = Nu k / d, k_m = Sh D / d (Nu = Sh = 10).
        const double a = 6.0 * (1.0 - eps) / d_p;
        const double ha = 10.0 * k_gas / d_p * a;
        const double ka = rho * 10.0 * d_ab / d_p * a;
        req.set_heat_implicit(ci, ha);
        req.set_heat_explicit(ci, ha * t_pellet);
        req.set_vapour_implicit(ci, ka);
        req.set_vapour_explicit(ci, ka * 0.01);
      }
    }
    const auto p0 = phases();
    const auto s0 = solver.cumulative_stats();
    const auto [w, cp] = wurster::cfd::bench::time_call([&] { fields = backend.advance(req); });
    const auto p1 = phases();
    const auto s1 = solver.cumulative_stats();
    if (st <= warmup) continue;
    const long ns = s1.substeps - s0.substeps;
    const long ncg = s1.pressure_iterations - s0.pressure_iterations;
    // Backend work outside the solver (screen coefficients, distributor, fields) is "other".
    const double in_solver = (p1[0] - p0[0]) + (p1[1] - p0[1]) + (p1[2] - p0[2]) + (p1[3] - p0[3]);
    wall.push_back(w);
    cpu.push_back(cp);
    mom.push_back(p1[0] - p0[0]);
    pres.push_back(p1[1] - p0[1]);
    scal.push_back(p1[2] - p0[2]);
    oth.push_back(p1[3] - p0[3] + (w - in_solver));
    subs.push_back(ns);
    cgs.push_back(ncg);
    const double cs = static_cast<double>(ns) * static_cast<double>(nc);
    std::printf(
        "step %d: t %.4f s, wall %.4f s, cpu %.4f s, substeps %ld, CG %ld (%.1f/substep), %.0f "
        "cell-steps/s, "
        "us/cell-step momentum %.3f pressure %.3f scalars %.3f other %.3f\n",
        st, solver.time(), w, cp, ns, ncg, static_cast<double>(ncg) / static_cast<double>(ns),
        cs / w, 1e6 * mom.back() / cs, 1e6 * pres.back() / cs, 1e6 * scal.back() / cs,
        1e6 * oth.back() / cs);
    std::fflush(stdout);
  }
  const double max_res = solver.cumulative_stats().pressure_error;
  const double sub_cycles = static_cast<double>(solver.scalar_balance().scalar_substeps) /
                            static_cast<double>(std::max(1, solver.cumulative_stats().substeps));
  double sc = 0, sw = 0, sm = 0, sp = 0, ss = 0, so = 0;
  long ns = 0, ncg = 0;
  for (std::size_t i = 0; i < wall.size(); ++i) {
    sw += wall[i];
    sc += cpu[i];
    sm += mom[i];
    sp += pres[i];
    ss += scal[i];
    so += oth[i];
    ns += subs[i];
    ncg += cgs[i];
  }
  const double m = static_cast<double>(wall.size());
  const double cs = static_cast<double>(ns) * static_cast<double>(nc);
  wurster::cfd::bench::Summary sum;
  sum.add("code", std::string("fv-coater"));
  sum.add("cells", static_cast<long>(nc));
  sum.add("threads", static_cast<long>(threads));
  sum.add("scalars", static_cast<long>(scalars));
  sum.add("steps", static_cast<long>(steps));
  sum.add("substeps_per_step", static_cast<double>(ns) / m, "%.2f");
  sum.add("cg_per_substep", static_cast<double>(ncg) / static_cast<double>(ns), "%.2f");
  sum.add("max_rel_residual", max_res, "%.2e");
  sum.add("wall_per_step", sw / m, "%.5f");
  sum.add("cpu_per_step", sc / m, "%.5f");
  sum.add("cell_steps_per_s", cs / sw, "%.0f");
  sum.add("us_per_cell_step", 1e6 * sw / cs, "%.4f");
  sum.add("cpu_us_per_cell_step", 1e6 * sc / cs, "%.4f");
  sum.add("momentum", 1e6 * sm / cs, "%.4f");
  sum.add("pressure", 1e6 * sp / cs, "%.4f");
  sum.add("scalars", 1e6 * ss / cs, "%.4f");
  sum.add("other", 1e6 * so / cs, "%.4f");
  sum.add("scalar_cycles_per_substep", sub_cycles, "%.2f");
  sum.print();
  // What limits the substep (FvSolver::max_stable_dt: sum over d of max |u_d| / h_d): the
  // fastest face of each direction, and how many faces are within 80 % of it.
  for (int d = 0; d < 3; ++d) {
    const auto& u = solver.face_velocity(d);
    std::size_t qm = 0;
    for (std::size_t q = 0; q < u.size(); ++q) {
      if (std::abs(u[q]) > std::abs(u[qm])) qm = q;
    }
    int near = 0;
    for (const double v : u) near += std::abs(v) >= 0.8 * std::abs(u[qm]) ? 1 : 0;
    const auto x = solver.face_centre(d, qm);
    std::printf("max |u_%c| %.3f m/s at r %.4f m, z %.4f m (%d faces within 80 %%), h %.4g m\n",
                "xyz"[d], std::abs(u[qm]), std::hypot(x[0], x[1]), x[2], near, solver.spacing(d));
  }
  std::printf("max_stable_dt %.4g s (courant %.2f)\n", solver.max_stable_dt(),
              solver.setup().courant);
  // Bits of the final state (FNV-1a over the face velocities, pressure, T and Y): equal
  // lines mean bitwise equal results (thread counts, builds).
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const std::vector<double>& v) {
    for (const double x : v) {
      std::uint64_t b = 0;
      std::memcpy(&b, &x, sizeof b);
      for (int i = 0; i < 8; ++i) h = (h ^ ((b >> (8 * i)) & 0xffU)) * 1099511628211ULL;
    }
  };
  for (int d = 0; d < 3; ++d) mix(solver.face_velocity(d));
  mix(solver.pressure());
  mix(solver.temperature());
  mix(solver.vapour_fraction());
  std::printf("state fingerprint %016llx\n", static_cast<unsigned long long>(h));
  std::printf("%s", backend.summary().c_str());
  return 0;
}
