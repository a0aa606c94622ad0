// Free round air jet with the sub-grid jet model (docs/models/atomization-jet.md): the
// case of cfd-node/tests/free_jet_case.hpp, run to t_end, then averaged over the last
// `--average` seconds. Prints, at x = 10, 20, 30, 40 nozzle diameters, the solver's mean
// z-velocity over the faces nearest the axis, the correlation's mean over the same faces
// (Hussein, Capp & George 1994; B = 5.8, x0 = 4 d, S = 0.094) and their ratio, the point
// ratio U_fv / U_c, and the z-momentum flux through the plane over rho Q U_J.
//   fv_jet_bench [--h M] [--width M] [--height M] [--t-end S] [--average S] [--threads T]
//                [--region R] [--x0 D]
// Driver with both resolutions: cfd-node/bench/run-jet-bench.sh.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../tests/free_jet_case.hpp"

namespace wc = wurster::cfd;
namespace fj = wurster::cfd::free_jet;

int main(int argc, char** argv) {
  fj::Case c;
  fj::Correlation k;
  double t_end = 0.3;
  double t_avg = 0.1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (a == "--h") {
      c.h = v;
    } else if (a == "--width") {
      c.width = v;
    } else if (a == "--height") {
      c.height = v;
    } else if (a == "--t-end") {
      t_end = v;
    } else if (a == "--average") {
      t_avg = v;
    } else if (a == "--threads") {
      c.threads = static_cast<int>(v);
    } else if (a == "--region") {
      c.region_half_widths = v;
    } else if (a == "--x0") {
      k.x0_over_d = v;
    } else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  wc::FvSolver f(fj::setup(c));
  const double d = c.diameter;
  const double u_j = f.jet_exit_velocity(0);
  const double m_j = c.density * c.flow_rate * u_j;
  std::printf(
      "cells %d x %d x %d, h = %.2f mm, U_J = %.2f m/s, nu_T = %.4e m2/s, rho Q U_J = %.5e N\n",
      f.cells(0), f.cells(1), f.cells(2), c.h * 1e3, u_j,
      wc::subgrid_jet_eddy_viscosity(u_j, d, c.spreading_rate), m_j);
  const std::vector<double> xd{10.0, 20.0, 30.0, 40.0};
  std::vector<int> kz;
  kz.reserve(xd.size());
  for (const double x : xd) kz.push_back(static_cast<int>(std::lround(x * d / c.h)));
  std::vector<double> mean_u(xd.size(), 0.0);
  std::vector<double> mean_m(xd.size(), 0.0);
  std::vector<double> mean_q(xd.size(), 0.0);
  double mean_m_exit = 0.0;
  double t_in = 0.0;
  const double dt = 1e-3;
  const auto t0 = std::chrono::steady_clock::now();
  long substeps = 0;
  while (f.time() < t_end - 1e-12) {
    substeps += f.advance(dt).substeps;
    if (f.time() > t_end - t_avg + 1e-12) {
      for (std::size_t i = 0; i < xd.size(); ++i) {
        mean_u[i] += dt * fj::axis_velocity(f, kz[i]);
        mean_m[i] += dt * fj::momentum_flux(f, kz[i]);
        mean_q[i] += dt * fj::upward_flux(f, kz[i]);
      }
      mean_m_exit += dt * fj::momentum_flux(f, 3);
      t_in += dt;
    }
    if (std::lround(f.time() / dt) % 50 == 0) {
      std::printf("t = %.3f s:", f.time());
      for (std::size_t i = 0; i < xd.size(); ++i) {
        std::printf("  %2.0fd U/ref %.3f", xd[i],
                    fj::axis_velocity(f, kz[i]) / fj::face_mean_reference(f, c, k, kz[i]));
      }
      std::printf("  M(3h)/M_J %.4f\n", fj::momentum_flux(f, 3) / m_j);
      std::fflush(stdout);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("mean over the last %.3f s (%ld substeps, %.0f s wall):\n", t_in, substeps, wall);
  std::printf("momentum flux at z = 3 h (%.1f mm): %.5f of rho Q U_J\n", 3 * c.h * 1e3,
              mean_m_exit / t_in / m_j);
  for (std::size_t i = 0; i < xd.size(); ++i) {
    const double u = mean_u[i] / t_in;
    const double ref = fj::face_mean_reference(f, c, k, kz[i]);
    const double x = kz[i] * c.h;
    const double rms = fj::face_mean_reference(f, c, k, kz[i], true);
    std::printf(
        "x = %4.1f d (z = %5.1f mm, %zu faces): U_fv %.3f m/s; correlation face mean %.3f m/s "
        "(ratio %.3f), face rms %.3f m/s (ratio %.3f), U_c %.3f m/s (ratio %.3f); M/M_J %.4f\n",
        x / d, x * 1e3, fj::axis_faces(f, kz[i]).size(), u, ref, u / ref, rms, u / rms,
        fj::centreline(c, k, x), u / fj::centreline(c, k, x), mean_m[i] / t_in / m_j);
    std::printf("    upward volume flux %.4e m3/s = %.2f Q (correlation %.2f Q)\n",
                mean_q[i] / t_in, mean_q[i] / t_in / c.flow_rate,
                fj::correlation_flux(c, k, x) / c.flow_rate);
  }
  return 0;
}
