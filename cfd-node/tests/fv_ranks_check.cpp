// The fv kernel with its pressure solved by hypre over MPI ranks (docs/parallel-cfd.md),
// run by tests/integration/test_cfd_ranks.py under mpirun -np 1, 2 and 4:
//
//   fv_ranks_check DIR      (writes DIR/cavity.bin and DIR/vessel.bin)
//
// cavity: lid-driven cube (all walls, the top moving at 1 m/s along x), Re = 100, 12^3;
// vessel: a 12 x 12 x 18 box holding a cylinder (cells outside r = 0.45 solid) and a
// thin-walled draft tube (blocked faces), air in through a bottom ring, out at the top.
// Both cases, 10 steps each (short: every hypre iteration is tens of messages, slow between
// oversubscribed ranks on a loaded machine). Every rank advances the same solver with hypre's
// pressure solve; rank 0 also advances the same case with the kernel's own multigrid CG, prints the
// largest difference of the face velocities (relative to the case's velocity scale) and the
// iterations, and writes the hypre run's face velocities and pressure to DIR/CASE.bin (raw doubles)
// for the test to compare across rank counts. Exit 0 when it ran (the test judges the numbers).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "wurster/cfd/blocking.hpp"
#include "wurster/cfd/fv_solver.hpp"
#include "wurster/cfd/hypre_pressure.hpp"

namespace wc = wurster::cfd;

namespace {

struct Case {
  wc::FvSetup setup;
  double dt = 0.0;
  int steps = 0;
  double velocity_scale = 1.0;  // m/s, for the relative differences
};

Case make_case(const std::string& name) {
  Case c;
  auto& s = c.setup;
  s.density = 1.0;
  s.gravity = {0.0, 0.0, 0.0};
  s.threads = 1;
  s.pressure_tolerance = 1e-10;
  s.pressure_max_iterations = 2000;
  if (name == "cavity") {
    s.cells = {12, 12, 12};
    s.sides.fill(wc::SideType::kWall);
    s.wall_velocity[5] = {1.0, 0.0, 0.0};
    s.viscosity = 1e-2;  // Re = U L / nu = 100
    c.dt = 0.5 / 12.0;   // Courant 0.5 on the lid speed
    c.steps = 10;
    c.velocity_scale = 1.0;
  } else if (name == "vessel") {
    s.cells = {12, 12, 18};
    s.lower = {-0.5, -0.5, 0.0};
    s.upper = {0.5, 0.5, 1.5};
    s.viscosity = 1e-3;
    s.blocking = std::make_shared<wc::CylinderBlocking>(
        0.45, std::vector<wc::TubeShell>{{.radius = 0.2, .z0 = 0.2, .z1 = 1.0}});
    wc::InletPatch in;
    in.side = 4;
    in.flow_rate = 0.05;  // m3/s: about 0.08 m/s over the open bottom
    in.inner_radius = 0.0;
    in.outer_radius = 0.3;
    s.inlets = {in};
    c.dt = 0.02;
    c.steps = 10;
    c.velocity_scale = 0.05 / (3.14159265358979 * 0.3 * 0.3);
  } else {
    std::fprintf(stderr, "fv_ranks_check: unknown case '%s' (cavity or vessel)\n", name.c_str());
    std::exit(2);
  }
  return c;
}

// Runs one case on every rank; rank 0 compares and writes DIR/NAME.bin.
void run_case(const std::string& name, const std::string& dir, const wc::RankInfo& ranks) {
  Case c = make_case(name);
  wc::FvSetup hs = c.setup;
  hs.pressure_solver = wc::make_hypre_pressure_solver();
  wc::FvSolver hypre(hs);
  std::unique_ptr<wc::FvSolver> own;
  if (ranks.rank == 0) own = std::make_unique<wc::FvSolver>(c.setup);
  long it_h = 0;
  long it_o = 0;
  for (int st = 0; st < c.steps; ++st) {
    const auto sh = hypre.step(c.dt);
    it_h += sh.pressure_iterations;
    if (own) it_o += own->step(c.dt).pressure_iterations;
  }
  if (ranks.rank != 0) return;
  double diff = 0.0;
  double umax = 0.0;
  std::ofstream out(dir + "/" + name + ".bin", std::ios::binary);
  for (int d = 0; d < 3; ++d) {
    const auto& a = hypre.face_velocity(d);
    const auto& b = own->face_velocity(d);
    for (std::size_t q = 0; q < a.size(); ++q) {
      diff = std::max(diff, std::abs(a[q] - b[q]));
      umax = std::max(umax, std::abs(b[q]));
    }
    out.write(reinterpret_cast<const char*>(a.data()),
              static_cast<std::streamsize>(a.size() * sizeof(double)));
  }
  const auto& p = hypre.pressure();
  out.write(reinterpret_cast<const char*>(p.data()),
            static_cast<std::streamsize>(p.size() * sizeof(double)));
  std::printf(
      "case %s ranks %d cells %d %d %d steps %d tolerance %.1e hypre_iterations %ld "
      "own_iterations %ld max_velocity %.6e velocity_scale %.6e "
      "max_velocity_difference %.3e relative %.3e\n",
      name.c_str(), ranks.size, c.setup.cells[0], c.setup.cells[1], c.setup.cells[2], c.steps,
      c.setup.pressure_tolerance, it_h, it_o, umax, c.velocity_scale, diff,
      diff / c.velocity_scale);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fv_ranks_check DIR\n");
    return 2;
  }
  try {
    const wc::RankInfo ranks = wc::rank_info();
    for (const char* name : {"cavity", "vessel"}) run_case(name, argv[1], ranks);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fv_ranks_check: %s\n", e.what());
    return 1;
  }
}
