#pragma once
// A free round air jet from a nozzle in a wall, for the sub-grid jet model of the fv kernel
// (docs/models/atomization-jet.md): the case, the quantities measured on the solver's
// fields and the correlation they are compared with. Shared by cfd_tests (short, coarse
// version) and cfd-node/bench/fv_jet_bench.cpp (both resolutions, to 40 diameters).
//
// Case: box [-W/2, W/2]^2 x [0, H], cubic cells of size h; the nozzle (diameter d, volume
// flow Q) on the axis x = y = 0 of the bottom wall, as the coater's distributor builds it
// (cfd-node/src/fv_backend.cpp: the bottom faces within d/2 of the axis, or the faces
// nearest the axis when no face centre lies that close); the four sides and the top are
// fixed-pressure outlets (the ambient gas is drawn in freely), no gravity, still air at
// the start.
//
// Correlation (far field of a round jet, Hussein, Capp & George 1994, J. Fluid Mech.
// 258:31-75, laser-Doppler data; B and S also in Pope 2000, Turbulent Flows, Table 5.1):
//   U_c(x) / U_J = B d / (x - x0),  B = 5.8,  x0 = 4 d,
//   r_1/2(x) = S (x - x0),           S = 0.094,
//   U(x, r) = U_c f(r / r_1/2),      f(eta) = (1 + (2^(1/2) - 1) eta^2)^-2
// (the profile of the uniform-viscosity solution, Pope 2000 section 5.4.3, which matches
// the measured mean profile over the jet's core).
//
// What the fv solver gives on a face is a mean over the face, not a point value: on the
// coater's 7.8 mm grid the half-width r_1/2 is 2.8 mm at 10 d and 17 mm at 40 d, so the
// jet is narrower than a cell over much of the range. The comparison is therefore the
// solver's mean z-velocity over the faces nearest the axis against the correlation's
// mean over exactly those faces (face_mean_reference); the point ratio U_fv / U_c is
// reported beside it.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd::free_jet {

struct Case {
  double h = 0.0078;                ///< cell size, m
  double width = 0.156;             ///< W, m
  double height = 0.25;             ///< H, m
  double diameter = 0.005;          ///< d, m
  double flow_rate = 3.5 / 3600.0;  ///< Q, m3/s (STREA-1 atomization air)
  double density = 1.2041;          ///< kg/m3
  double viscosity = 1.813e-5;      ///< Pa s
  double spreading_rate = 0.094;
  double region_half_widths = 2.5;
  double virtual_origin_d = 4.0;  ///< x0 / d of the model (Hussein et al. 1994)
  int threads = 1;
};

struct Correlation {
  double B = 5.8;
  double x0_over_d = 4.0;
  double S = 0.094;
};

inline FvSetup setup(const Case& c) {
  FvSetup s;
  const int nxy = static_cast<int>(std::lround(c.width / c.h));
  const int nz = static_cast<int>(std::lround(c.height / c.h));
  s.cells = {nxy, nxy, nz};
  const double half = 0.5 * nxy * c.h;
  s.lower = {-half, -half, 0.0};
  s.upper = {half, half, nz * c.h};
  s.sides = {SideType::kOutlet, SideType::kOutlet, SideType::kOutlet,
             SideType::kOutlet, SideType::kWall,   SideType::kOutlet};
  s.density = c.density;
  s.viscosity = c.viscosity;
  s.gravity = {0.0, 0.0, 0.0};
  s.threads = c.threads;
  s.pressure_tolerance = 1e-8;
  // Nozzle faces: as the distributor (fv_backend.cpp, distributor_inlets) chooses them.
  double r_near = 1e300;
  for (int j = 0; j < nxy; ++j) {
    for (int i = 0; i < nxy; ++i) {
      r_near = std::min(r_near, std::hypot(-half + (i + 0.5) * c.h, -half + (j + 0.5) * c.h));
    }
  }
  InletPatch noz;
  noz.side = 4;
  noz.flow_rate = c.flow_rate;
  noz.outer_radius = std::max(0.5 * c.diameter, r_near * (1.0 + 1e-9));
  s.inlets.push_back(noz);
  SubgridJet jet;
  jet.inlet = 0;
  jet.diameter = c.diameter;
  jet.spreading_rate = c.spreading_rate;
  jet.region_half_widths = c.region_half_widths;
  jet.virtual_origin = c.virtual_origin_d * c.diameter;
  s.jets.push_back(jet);
  return s;
}

/// The z-faces at height index k whose centres are nearest the axis.
inline std::vector<std::size_t> axis_faces(const FvSolver& f, int k) {
  std::vector<std::size_t> out;
  double best = 1e300;
  for (int j = 0; j < f.cells(1); ++j) {
    for (int i = 0; i < f.cells(0); ++i) {
      const auto x = f.face_centre(2, f.face(2, i, j, k));
      best = std::min(best, std::hypot(x[0], x[1]));
    }
  }
  for (int j = 0; j < f.cells(1); ++j) {
    for (int i = 0; i < f.cells(0); ++i) {
      const std::size_t q = f.face(2, i, j, k);
      const auto x = f.face_centre(2, q);
      if (std::hypot(x[0], x[1]) <= best * (1.0 + 1e-9) + 1e-12) out.push_back(q);
    }
  }
  return out;
}

/// Mean z-velocity of the solver over the axis faces of height index k, m/s.
inline double axis_velocity(const FvSolver& f, int k) {
  const auto faces = axis_faces(f, k);
  double s = 0.0;
  for (const auto q : faces) s += f.face_velocity(2)[q];
  return s / static_cast<double>(faces.size());
}

/// Correlation's centreline velocity at height x above the exit, m/s.
inline double centreline(const Case& c, const Correlation& k, double x) {
  const double u_j = c.flow_rate / (0.25 * 3.14159265358979323846 * c.diameter * c.diameter);
  return k.B * c.diameter * u_j / (x - k.x0_over_d * c.diameter);
}

/// Correlation's velocity averaged over the axis faces of height index k (midpoint rule on
/// 64 x 64 points per face: the profile varies on the scale r_1/2 >= 2.8 mm at x >= 10 d,
/// 64 points per 7.8 mm resolve it to far better than the 10 % compared), m/s.
inline double face_mean_reference(const FvSolver& f, const Case& c, const Correlation& k, int kz,
                                  bool rms = false) {
  const double x = kz * f.spacing(2);
  const double uc = centreline(c, k, x);
  const double b = k.S * (x - k.x0_over_d * c.diameter);
  const double a = std::sqrt(2.0) - 1.0;
  const auto faces = axis_faces(f, kz);
  constexpr int kN = 64;
  double sum = 0.0;
  for (const auto q : faces) {
    const auto xc = f.face_centre(2, q);
    for (int j = 0; j < kN; ++j) {
      for (int i = 0; i < kN; ++i) {
        const double px = xc[0] + ((i + 0.5) / kN - 0.5) * f.spacing(0);
        const double py = xc[1] + ((j + 0.5) / kN - 0.5) * f.spacing(1);
        const double eta = std::hypot(px, py) / b;
        const double u = uc / ((1.0 + a * eta * eta) * (1.0 + a * eta * eta));
        sum += rms ? u * u : u;
      }
    }
  }
  const double m = sum / (static_cast<double>(faces.size()) * kN * kN);
  return rms ? std::sqrt(m) : m;
}

/// z-momentum flux through the z-face plane of height index k over the whole box section,
/// N: sum over its faces of [rho (eps u)^2 / eps + (p - p_amb) - 2 mu_eff du/dz] A with the
/// pressure and the viscous stress interpolated to the face from the cells either side.
/// p_amb = 0: the outlets hold p = 0 (no gravity).
inline double momentum_flux(const FvSolver& f, int k) {
  const double rho = f.setup().density;
  const double area = f.spacing(0) * f.spacing(1);
  const auto& u = f.face_velocity(2);
  const auto& p = f.pressure();
  const auto& mut = f.eddy_viscosity();
  double sum = 0.0;
  for (int j = 0; j < f.cells(1); ++j) {
    for (int i = 0; i < f.cells(0); ++i) {
      const std::size_t q = f.face(2, i, j, k);
      const std::size_t lo = f.cell(i, j, k - 1);
      const std::size_t hi = f.cell(i, j, k);
      const double pf = 0.5 * (p[lo] + p[hi]);
      auto stress = [&](std::size_t c, int kk) {
        const double mu = f.setup().viscosity + (mut.empty() ? 0.0 : mut[c]);
        return 2.0 * mu * (u[f.face(2, i, j, kk + 1)] - u[f.face(2, i, j, kk)]) / f.spacing(2);
      };
      const double tau = 0.5 * (stress(lo, k - 1) + stress(hi, k));
      sum += (rho * u[q] * u[q] + pf - tau) * area;
    }
  }
  return sum;
}

/// Upward volume flux through the z-face plane of height index k (faces with u_z > 0), m3/s.
inline double upward_flux(const FvSolver& f, int k) {
  double sum = 0.0;
  for (int j = 0; j < f.cells(1); ++j) {
    for (int i = 0; i < f.cells(0); ++i) {
      sum += std::max(0.0, f.face_velocity(2)[f.face(2, i, j, k)]);
    }
  }
  return sum * f.spacing(0) * f.spacing(1);
}

/// Correlation's volume flux at height x: the profile integrated over the plane,
/// pi r_1/2^2 U_c / (2^(1/2) - 1), m3/s.
inline double correlation_flux(const Case& c, const Correlation& k, double x) {
  const double b = k.S * (x - k.x0_over_d * c.diameter);
  return 3.14159265358979323846 * b * b * centreline(c, k, x) / (std::sqrt(2.0) - 1.0);
}

}  // namespace wurster::cfd::free_jet
