// Lid-driven cavity for the per-cell-step cost of the fv kernel: unit cube, all sides
// no-slip walls, the top (z = 1) moving at 1 m/s along x, rho = 1, nu from --nu (default
// 1e-3, Re = 1000), started from rest, fixed step dt = courant h / U_lid. The same case as
// the OpenFOAM half of run-openfoam-comparison.sh (icoFoam, same grid, dt, nu).
//   fv_cavity_bench --cells N --steps S [--threads T] [--courant C] [--nu NU]
//                   [--tol TOL] [--precond multigrid|jacobi|incomplete_cholesky] [--poll S]
// (--poll: FvSetup::thread_poll_ns in seconds, as cfd.fv.thread_poll; default 0.)
// Prints one line per step (wall s, CPU s of the process, CG iterations) and a summary
// line "summary: ..." with the mean wall and CPU time per step (steps 2..S, the first
// step's projection from rest excluded as OpenFOAM's start-up is) per million cells.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "bench_timing.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wc = wurster::cfd;

namespace {

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: fv_cavity_bench --cells N --steps S [--threads T] [--courant C] [--nu NU] "
               "[--tol TOL] [--precond multigrid|jacobi|incomplete_cholesky] [--poll S]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  int n = 32;
  int steps = 10;
  int threads = 1;
  double courant = 0.5;
  double nu = 1e-3;
  double tol = 1e-6;
  double poll = 0.0;
  std::string precond = "multigrid";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage();
    const char* v = argv[++i];
    if (a == "--cells") {
      n = std::atoi(v);
    } else if (a == "--steps") {
      steps = std::atoi(v);
    } else if (a == "--threads") {
      threads = std::atoi(v);
    } else if (a == "--courant") {
      courant = std::atof(v);
    } else if (a == "--nu") {
      nu = std::atof(v);
    } else if (a == "--tol") {
      tol = std::atof(v);
    } else if (a == "--poll") {
      poll = std::atof(v);
    } else if (a == "--precond") {
      precond = v;
    } else {
      usage();
    }
  }
  if (n < 4 || steps < 2 || threads < 1 || !(courant > 0.0) || !(nu > 0.0) || !(poll >= 0.0)) {
    usage();
  }
  wc::FvSetup s;
  s.cells = {n, n, n};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {1.0, 1.0, 1.0};
  s.sides.fill(wc::SideType::kWall);
  s.wall_velocity[5] = {1.0, 0.0, 0.0};
  s.density = 1.0;
  s.viscosity = nu;
  s.gravity = {0.0, 0.0, 0.0};
  s.convection = wc::ConvectionScheme::kLimited;
  s.pressure_tolerance = tol;
  s.pressure_max_iterations = 5000;
  s.threads = threads;
  s.thread_poll_ns = static_cast<long>(1e9 * poll);
  if (precond == "multigrid") {
    s.preconditioner = wc::PressurePreconditioner::kMultigrid;
  } else if (precond == "jacobi") {
    s.preconditioner = wc::PressurePreconditioner::kJacobi;
  } else if (precond == "incomplete_cholesky") {
    s.preconditioner = wc::PressurePreconditioner::kIncompleteCholesky;
  } else {
    usage();
  }
  const double h = 1.0 / n;
  const double dt = courant * h / 1.0;
  std::printf(
      "cavity: %d^3 cells, dt %.6g s (Courant %.3g on the lid speed), nu %.3g, "
      "nu dt / h^2 %.4f, threads %d, pressure %s tol %.1e\n",
      n, dt, courant, nu, nu * dt / (h * h), threads, precond.c_str(), tol);
  wc::FvSolver solver(s);
  const double cells = static_cast<double>(solver.cell_count());
  double wall_sum = 0.0;
  double cpu_sum = 0.0;
  long cg_sum = 0;
  for (int st = 1; st <= steps; ++st) {
    wc::FvStats stats;
    const auto [wall, cpu] = wurster::cfd::bench::time_call([&] { stats = solver.step(dt); });
    std::printf(
        "step %d: wall %.4f s, cpu %.4f s, CG %ld, rel. residual %.2e, continuity %.2e m3/s\n", st,
        wall, cpu, stats.pressure_iterations, stats.pressure_error, stats.mass_residual);
    std::fflush(stdout);
    if (st > 1) {
      wall_sum += wall;
      cpu_sum += cpu;
      cg_sum += stats.pressure_iterations;
    }
  }
  const double m = steps - 1;
  // u_x on the vertical centre line (cells nearest x = y = 0.5), for a look against OpenFOAM.
  const auto& ux = solver.face_velocity(0);
  const int mid = n / 2;  // the cell with its centre nearest 0.5 (n even: half a cell above)
  std::printf("u_x(z) at x = 0.5, y = %.4f:", (mid + 0.5) * h);
  for (int k = n / 8; k < n; k += n / 8)
    std::printf(" z=%.3f %.5f", (k + 0.5) * h, ux[solver.face(0, mid, mid, k)]);
  std::printf("\n");
  wurster::cfd::bench::Summary sum;
  sum.add("code", std::string("fv"));
  sum.add("cells", static_cast<long>(n));
  sum.add("threads", static_cast<long>(threads));
  sum.add("steps", static_cast<long>(steps - 1));
  sum.add("wall_per_step", wall_sum / m, "%.5f");
  sum.add("cpu_per_step", cpu_sum / m, "%.5f");
  sum.add("wall_per_step_per_Mcell", wall_sum / m / (cells * 1e-6), "%.5f");
  sum.add("cpu_per_step_per_Mcell", cpu_sum / m / (cells * 1e-6), "%.5f");
  sum.add("cell_steps_per_s", cells * m / wall_sum, "%.0f");
  sum.add("cg_per_step", static_cast<double>(cg_sum) / m, "%.1f");
  sum.print();
  return 0;
}
