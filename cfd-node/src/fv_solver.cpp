#include "wurster/cfd/fv_solver.hpp"

#include <omp.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "wurster/cfd/fv_multigrid.hpp"

namespace wurster::cfd {

namespace {

/// van Leer-limited correction to the upwind value (van Leer 1974, J. Comput. Phys. 14:361):
/// phi_f = phi_U + 0.5 psi(r) (phi_D - phi_U), psi = (r + |r|)/(1 + |r|),
/// r = (phi_U - phi_UU)/(phi_D - phi_U); written as the harmonic mean of the two slopes.
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// f(i) for i in [0, n), on `threads` threads when `parallel`: for element-wise loops (each
// i writes its own entries, so the result does not depend on the thread count).
template <class F>
void for_each_index(std::size_t n, int threads, bool parallel, F&& f) {
  const long m = static_cast<long>(n);
#pragma omp parallel for schedule(static) num_threads(threads) if (parallel)
  for (long i = 0; i < m; ++i) f(static_cast<std::size_t>(i));
}

double van_leer_face(double uu, double u, double d) {
  const double a = u - uu;
  const double b = d - u;
  if (a * b <= 0.0) return u;
  return u + a * b / (a + b);
}

}  // namespace

struct FvSolver::PressureCache {
  std::vector<double> k;  // coefficients the matrix was built from (to detect changes)
  std::vector<long> row_of_cell;
  std::vector<std::size_t> cell_of_row;
  Eigen::SparseMatrix<double> a;
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                           Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>>
      cg_ic;
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                           Eigen::DiagonalPreconditioner<double>>
      cg_jacobi;
  MultigridPcg mg;
  std::vector<double> mg_b, mg_x;
  bool ready = false;
};

FvSolver::FvSolver(FvSetup setup) : setup_(std::move(setup)) {
  for (int d = 0; d < 3; ++d) {
    n_[d] = setup_.cells[d];
    if (n_[d] < 1) throw std::invalid_argument("fv: cells must be >= 1 in every direction");
    if (!(setup_.upper[d] > setup_.lower[d])) {
      throw std::invalid_argument("fv: upper corner must exceed the lower corner");
    }
    h_[d] = (setup_.upper[d] - setup_.lower[d]) / static_cast<double>(n_[d]);
    const bool lo = setup_.sides[2 * d] == SideType::kPeriodic;
    const bool hi = setup_.sides[2 * d + 1] == SideType::kPeriodic;
    if (lo != hi) throw std::invalid_argument("fv: a periodic side needs a periodic opposite side");
    periodic_[d] = lo;
  }
  if (!(setup_.density > 0.0) || !(setup_.viscosity >= 0.0)) {
    throw std::invalid_argument("fv: density must be > 0 and viscosity >= 0");
  }
  ncell_ = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
  threads_ = setup_.threads > 0 ? setup_.threads : omp_get_num_procs();
  parallel_ =
      threads_ > 1 && ncell_ >= static_cast<std::size_t>(std::max(0, setup_.parallel_min_cells));
  for (int sd = 0; sd < 6; ++sd) {
    const auto& w = setup_.wall_velocity[static_cast<std::size_t>(sd)];
    const bool moving = w[0] != 0.0 || w[1] != 0.0 || w[2] != 0.0;
    if (!moving) continue;
    if (setup_.sides[static_cast<std::size_t>(sd)] != SideType::kWall) {
      throw std::invalid_argument("fv: wall velocity on side " + std::to_string(sd) +
                                  " which is not a wall");
    }
    if (w[static_cast<std::size_t>(sd / 2)] != 0.0) {
      throw std::invalid_argument("fv: wall velocity of side " + std::to_string(sd) +
                                  " must be tangential (normal component 0)");
    }
    for (const auto& in : setup_.inlets) {
      if (in.side == sd)
        throw std::invalid_argument("fv: a moving wall side cannot carry an inlet");
    }
  }
  for (int e = 0; e < 3; ++e) {
    cstride_[e] = e == 0 ? 1 : (e == 1 ? n_[0] : static_cast<long>(n_[0]) * n_[1]);
  }
  for (int d = 0; d < 3; ++d) {
    std::array<long, 3> fn{n_[0], n_[1], n_[2]};
    fn[d] += 1;
    fstride_[d] = {1, fn[0], fn[0] * fn[1]};
  }
  build_topology();
  build_inlets();
  build_jets();
  eps_.assign(ncell_, 1.0);
  eps_old_ = eps_;
  face_eps(eps_, epsf_);
  p_.assign(ncell_, 0.0);
  for (std::size_t c = 0; c < ncell_; ++c) {
    const auto x = cell_centre(c);
    double p = 0.0;
    for (int d = 0; d < 3; ++d) {
      if (!periodic_[d]) p += setup_.density * setup_.gravity[d] * (x[d] - outlet_ref_[d]);
    }
    p_[c] = p;
  }
  inlet_scale_ = setup_.inlet_ramp.scale(0.0);
  apply_inlets(eps_);
  reset_history();
  build_regular();
  pcache_ = std::make_shared<PressureCache>();
  if (setup_.transport_scalars && (!(setup_.heat_capacity > 0.0) || !(setup_.conductivity >= 0.0) ||
                                   !(setup_.vapour_diffusivity >= 0.0))) {
    throw std::invalid_argument("fv: heat capacity must be > 0, conductivity and D_AB >= 0");
  }
  T_.assign(ncell_, setup_.initial_temperature);
  Y_.assign(ncell_, setup_.initial_vapour_fraction);
  eps_sc_ = eps_;
}

std::size_t FvSolver::cell(int i, int j, int k) const {
  return static_cast<std::size_t>(i) +
         static_cast<std::size_t>(n_[0]) *
             (static_cast<std::size_t>(j) + static_cast<std::size_t>(n_[1]) * k);
}

std::size_t FvSolver::face(int d, int i, int j, int k) const {
  const std::size_t nx = static_cast<std::size_t>(n_[0] + (d == 0 ? 1 : 0));
  const std::size_t ny = static_cast<std::size_t>(n_[1] + (d == 1 ? 1 : 0));
  return static_cast<std::size_t>(i) + nx * (static_cast<std::size_t>(j) + ny * k);
}

Point3 FvSolver::cell_centre(std::size_t c) const {
  const std::size_t nx = static_cast<std::size_t>(n_[0]);
  const std::size_t ny = static_cast<std::size_t>(n_[1]);
  const std::size_t idx[3] = {c % nx, (c / nx) % ny, c / (nx * ny)};
  Point3 x{};
  for (int d = 0; d < 3; ++d) {
    x[d] = setup_.lower[d] + (static_cast<double>(idx[d]) + 0.5) * h_[d];
  }
  return x;
}

Point3 FvSolver::face_centre(int d, std::size_t q) const {
  const std::size_t nx = static_cast<std::size_t>(n_[0] + (d == 0 ? 1 : 0));
  const std::size_t ny = static_cast<std::size_t>(n_[1] + (d == 1 ? 1 : 0));
  const std::size_t idx[3] = {q % nx, (q / nx) % ny, q / (nx * ny)};
  Point3 x{};
  for (int e = 0; e < 3; ++e) {
    const double off = (e == d) ? 0.0 : 0.5;
    x[e] = setup_.lower[e] + (static_cast<double>(idx[e]) + off) * h_[e];
  }
  return x;
}

long FvSolver::wrap(int d, long i) const {
  const long n = n_[d];
  return ((i % n) + n) % n;
}

bool FvSolver::in_cells(int d, long i) const { return periodic_[d] || (i >= 0 && i < n_[d]); }

void FvSolver::build_topology() {
  open_.assign(ncell_, 1);
  if (setup_.blocking) {
    for (std::size_t c = 0; c < ncell_; ++c) {
      if (setup_.blocking->blocks_cell(cell_centre(c))) open_[c] = 0;
    }
  }
  has_outlet_ = false;
  for (int s = 0; s < 6; ++s) {
    if (setup_.sides[s] == SideType::kOutlet && !has_outlet_) {
      has_outlet_ = true;
      const int d = s / 2;
      for (int e = 0; e < 3; ++e) {
        outlet_ref_[e] = 0.5 * (setup_.lower[e] + setup_.upper[e]);
      }
      outlet_ref_[d] = (s % 2 == 0) ? setup_.lower[d] : setup_.upper[d];
    }
  }
  if (!has_outlet_) {
    for (int e = 0; e < 3; ++e) outlet_ref_[e] = 0.5 * (setup_.lower[e] + setup_.upper[e]);
  }
  for (int d = 0; d < 3; ++d) {
    std::array<int, 3> fn = n_;
    fn[d] += 1;
    const std::size_t nf = static_cast<std::size_t>(fn[0]) * fn[1] * fn[2];
    face_type_[d].assign(nf, kFaceFixed);
    u_[d].assign(nf, 0.0);
    inlet_U_[d].assign(nf, 0.0);
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          const std::array<int, 3> f{i, j, k};
          const std::size_t q = face(d, i, j, k);
          const int m = f[d];
          std::array<int, 3> cm = f;
          std::array<int, 3> cp = f;
          cm[d] = m - 1;
          if (periodic_[d]) {
            if (m == n_[d]) {
              face_type_[d][q] = kFaceAlias;
              continue;
            }
            cm[d] = static_cast<int>(wrap(d, m - 1));
          } else if (m == 0 || m == n_[d]) {
            const int side = 2 * d + (m == n_[d] ? 1 : 0);
            std::array<int, 3> ci = f;
            ci[d] = (m == 0) ? 0 : n_[d] - 1;
            const bool open = open_[cell(ci[0], ci[1], ci[2])] != 0;
            face_type_[d][q] =
                (open && setup_.sides[side] == SideType::kOutlet) ? kFaceOutlet : kFaceFixed;
            continue;
          }
          const std::size_t a = cell(cm[0], cm[1], cm[2]);
          const std::size_t b = cell(cp[0], cp[1], cp[2]);
          bool blocked = open_[a] == 0 || open_[b] == 0;
          const bool wrapped = periodic_[d] && m == 0;
          if (!blocked && setup_.blocking && !wrapped) {
            blocked = setup_.blocking->blocks_segment(cell_centre(a), cell_centre(b));
          }
          face_type_[d][q] = blocked ? kFaceFixed : kFaceUnknown;
        }
      }
    }
  }
}

void FvSolver::build_inlets() {
  std::array<std::vector<std::uint8_t>, 3> taken;
  for (int d = 0; d < 3; ++d) taken[d].assign(u_[d].size(), 0);
  for (std::size_t ip = 0; ip < setup_.inlets.size(); ++ip) {
    const auto& in = setup_.inlets[ip];
    if (in.side < 0 || in.side > 5 || setup_.sides[in.side] != SideType::kWall) {
      throw std::invalid_argument("fv: inlet " + std::to_string(ip) + " must lie on a wall side");
    }
    const int d = in.side / 2;
    const int e1 = (d + 1) % 3;
    const int e2 = (d + 2) % 3;
    const int m = (in.side % 2 == 0) ? 0 : n_[d];
    std::vector<std::size_t> faces;
    double area = 0.0;
    if (in.on_solid_surface) {
      if (in.side != 4) {
        throw std::invalid_argument("fv: inlet " + std::to_string(ip) +
                                    ": on_solid_surface needs side 4 (upward-facing surfaces)");
      }
      for (int k = 0; k < n_[2]; ++k) {
        for (int j = 0; j < n_[1]; ++j) {
          for (int i = 0; i < n_[0]; ++i) {
            const std::size_t q = face(2, i, j, k);
            if (taken[2][q] || !open_[cell(i, j, k)]) continue;
            if (k > 0 && open_[cell(i, j, k - 1)]) continue;
            const auto x = face_centre(2, q);
            const double r = std::hypot(x[0] - in.centre[0], x[1] - in.centre[1]);
            if (r < in.inner_radius || r >= in.outer_radius || x[2] > in.z_max) continue;
            faces.push_back(q);
            area += h_[0] * h_[1];
          }
        }
      }
    }
    for (std::size_t q = 0; q < u_[d].size() && !in.on_solid_surface; ++q) {
      const auto x = face_centre(d, q);
      const std::size_t nx = static_cast<std::size_t>(n_[0] + (d == 0 ? 1 : 0));
      const std::size_t ny = static_cast<std::size_t>(n_[1] + (d == 1 ? 1 : 0));
      const long idx[3] = {static_cast<long>(q % nx), static_cast<long>((q / nx) % ny),
                           static_cast<long>(q / (nx * ny))};
      if (idx[d] != m || taken[d][q]) continue;
      std::array<int, 3> ci{static_cast<int>(idx[0]), static_cast<int>(idx[1]),
                            static_cast<int>(idx[2])};
      ci[d] = (m == 0) ? 0 : n_[d] - 1;
      if (!open_[cell(ci[0], ci[1], ci[2])]) continue;
      const double r = std::hypot(x[e1] - in.centre[0], x[e2] - in.centre[1]);
      if (r < in.inner_radius || r >= in.outer_radius) continue;
      faces.push_back(q);
      area += h_[e1] * h_[e2];
    }
    inlet_area_.push_back(area);
    inlet_faces_.push_back(faces);
    if (faces.empty()) {
      if (in.flow_rate != 0.0) {
        throw std::invalid_argument("fv: inlet " + std::to_string(ip) +
                                    " covers no open face of the grid (region too small?)");
      }
      continue;
    }
    const double sign = (in.side % 2 == 0) ? 1.0 : -1.0;
    for (const auto q : faces) {
      taken[d][q] = 1;
      inlet_U_[d][q] = sign * in.flow_rate / area;
      if (face_type_[d][q] != kFaceFixed) {
        throw std::logic_error("fv: inlet face is not a fixed face");  // cannot happen
      }
    }
  }
}

void FvSolver::set_inlet_flow_rate(std::size_t i, double flow_rate) {
  if (i >= inlet_faces_.size()) throw std::invalid_argument("fv: no inlet " + std::to_string(i));
  if (!std::isfinite(flow_rate))
    throw std::invalid_argument("fv: inlet " + std::to_string(i) + ": flow not finite");
  if (inlet_faces_[i].empty()) {
    if (flow_rate != 0.0)
      throw std::invalid_argument("fv: inlet " + std::to_string(i) + " has no face");
    return;
  }
  const auto& in = setup_.inlets[i];
  const int d = in.side / 2;
  const double sign = (in.side % 2 == 0) ? 1.0 : -1.0;
  for (const auto q : inlet_faces_[i]) {
    inlet_U_[d][q] = sign * flow_rate / inlet_area_[i];
    // A face whose inlet velocity is 0 is a wall (apply_inlets_faces skips it).
    if (flow_rate == 0.0) u_[d][q] = 0.0;
  }
}

constexpr double kPiJet = 3.14159265358979323846;
// Radius of a jet's bottom-layer zone beyond its nozzle's columns, in cells: the grid-scale
// jet draws 2.5 Q sideways through the bottom layer on 7.8 mm cells and the pressure
// deficit of that inflow pulls on the wall. Balancing it over the nozzle's columns only
// brought 0.922 of rho Q U_J to the jet 3 cells up, within 2.5 cells 0.972, within 4.5
// cells 0.988 (free jet, eddy viscosity from the exit; docs/models/atomization-jet.md).
constexpr double kJetZoneCells = 4.5;

double subgrid_jet_eddy_viscosity(double exit_velocity, double diameter, double spreading_rate) {
  // Uniform-viscosity round jet (Schlichting 1933): u = 3K/(8 pi nu x) (1 + xi^2/4)^-2,
  // xi = (3K/(16 pi))^(1/2) r/(nu x), K = pi U_J^2 d^2 / 4, so r_1/2 = xi_1/2 nu x /
  // ((3/64)^(1/2) U_J d) and S = dr_1/2/dx fixes nu (docs/models/atomization-jet.md, eq. 4).
  const double xi_half = std::sqrt(4.0 * (std::sqrt(2.0) - 1.0));
  return spreading_rate * std::sqrt(3.0 / 64.0) * exit_velocity * diameter / xi_half;
}

double FvSolver::jet_exit_velocity(std::size_t i) const {
  const auto& jet = setup_.jets.at(i);
  constexpr double kPi = 3.14159265358979323846;
  return setup_.inlets[jet.inlet].flow_rate / (0.25 * kPi * jet.diameter * jet.diameter);
}

// Sub-grid jets (docs/models/atomization-jet.md): the eddy viscosity of each jet's cone
// and the z-faces that receive its momentum source.
void FvSolver::build_jets() {
  if (setup_.jets.empty()) return;
  mu_t_.assign(ncell_, 0.0);
  jet_force_.assign(u_[2].size(), 0.0);
  for (std::size_t j = 0; j < setup_.jets.size(); ++j) {
    const auto& jet = setup_.jets[j];
    const std::string who = "fv: jet " + std::to_string(j);
    if (jet.inlet >= setup_.inlets.size()) {
      throw std::invalid_argument(who + ": inlet " + std::to_string(jet.inlet) +
                                  " does not exist (" + std::to_string(setup_.inlets.size()) +
                                  " inlets)");
    }
    const auto& in = setup_.inlets[jet.inlet];
    if (in.side != 4 || in.on_solid_surface) {
      throw std::invalid_argument(who + ": its inlet must lie on the bottom of the box (side 4)");
    }
    if (!(jet.diameter > 0.0)) throw std::invalid_argument(who + ": diameter must be > 0");
    if (!(jet.spreading_rate > 0.0 && jet.spreading_rate < 1.0)) {
      throw std::invalid_argument(who + ": spreading rate must be in (0, 1)");
    }
    if (!(jet.region_half_widths > 0.0) || !(jet.length >= 0.0)) {
      throw std::invalid_argument(who + ": region_half_widths must be > 0 and length >= 0");
    }
    if (!(in.flow_rate > 0.0)) throw std::invalid_argument(who + ": its inlet carries no flow");
    if (n_[2] < 2) throw std::invalid_argument(who + ": needs at least 2 cells in z");
    const double u_j = jet_exit_velocity(j);
    const double mu_t =
        setup_.density * subgrid_jet_eddy_viscosity(u_j, jet.diameter, jet.spreading_rate);
    JetData data;
    data.exit_velocity = u_j;
    data.flow_rate = in.flow_rate;
    // The columns above the nozzle's faces always belong to the eddy-viscosity region.
    double r_cols = 0.0;
    const std::size_t nx = static_cast<std::size_t>(n_[0]);
    for (const auto q : inlet_faces_[jet.inlet]) {
      const auto x = face_centre(2, q);
      r_cols = std::max(r_cols, std::hypot(x[0] - in.centre[0], x[1] - in.centre[1]));
      const int i = static_cast<int>(q % nx);
      const int jj = static_cast<int>((q / nx) % static_cast<std::size_t>(n_[1]));
      const std::size_t q1 = face(2, i, jj, 1);
      if (face_type_[2][q1] != kFaceUnknown) {
        throw std::invalid_argument(who + ": the face above nozzle face " + std::to_string(q) +
                                    " is blocked");
      }
      data.inlet_faces.push_back(q);
      data.faces.push_back(q1);
    }
    r_cols += 1e-9 * std::min(h_[0], h_[1]);
    // Bottom layer: the zone whose momentum inflow (convective, viscous and pressure relative
    // to the ambient) the source balances, the nozzle's columns and the open cells over wall
    // faces within kJetZoneCells of them (the gas the grid-scale jet draws in through that
    // layer, docs/models/atomization-jet.md); the ambient: the other open bottom cells out
    // to one cell beyond the zone (in the coater, the central base's inlet cells).
    const double hh = std::max(h_[0], h_[1]);
    for (int jj = 0; jj < n_[1]; ++jj) {
      for (int i = 0; i < n_[0]; ++i) {
        const std::size_t c = cell(i, jj, 0);
        if (!open_[c]) continue;
        const auto x = cell_centre(c);
        const double r = std::hypot(x[0] - in.centre[0], x[1] - in.centre[1]);
        const std::size_t qb = face(2, i, jj, 0);
        const bool own = std::find(data.inlet_faces.begin(), data.inlet_faces.end(), qb) !=
                         data.inlet_faces.end();
        const double r_zone = r_cols + kJetZoneCells * hh;
        if (own || (r < r_zone && inlet_U_[2][qb] == 0.0 &&
                    face_type_[2][face(2, i, jj, 1)] == kFaceUnknown)) {
          data.zone.push_back(c);
        } else if (r < r_zone + hh) {
          data.ambient.push_back(c);
        }
      }
    }
    if (data.ambient.empty()) {
      throw std::invalid_argument(who +
                                  ": no open bottom cell in the ring just outside its zone "
                                  "(the jet's ambient pressure)");
    }
    jet_data_.push_back(std::move(data));
    const double z_exit = setup_.lower[2];
    // The uniform-viscosity jet carries Q(x) = 8 pi nu_T (x - x0) (eq. 6 of the doc); the
    // grid-scale jet leaves the nozzle's faces (area A) with momentum rho Q U_J spread over
    // A, i.e. with the volume flux (Q U_J A)^(1/2). Its eddy viscosity starts where the
    // true jet has grown to that flux, so that the far field keeps the virtual origin x0.
    const double q_grid = std::sqrt(in.flow_rate * u_j * inlet_area_[jet.inlet]);
    const double x_start = jet.virtual_origin + q_grid / (8.0 * kPiJet * mu_t / setup_.density);
    for (std::size_t c = 0; c < ncell_; ++c) {
      if (!open_[c]) continue;
      const auto x = cell_centre(c);
      const double zeta = x[2] - z_exit;
      if (jet.length > 0.0 && zeta > jet.length) continue;
      if (zeta < x_start) continue;
      const double r = std::hypot(x[0] - in.centre[0], x[1] - in.centre[1]);
      if (r > std::max(jet.region_half_widths * jet.spreading_rate * (zeta - jet.virtual_origin),
                       r_cols))
        continue;
      mu_t_[c] = std::max(mu_t_[c], mu_t);
    }
  }
}

// Momentum source of the jets for the coming step: on the solved z-face above each nozzle
// face, rho U_J U (U = the face's superficial inlet velocity, so the sum is rho Q U_J)
// minus the momentum the discretisation already brings in at the cell centre between
// them (the normal convective and viscous flux of momentum_flux_balance's lower term for
// that face, evaluated on the same fields as explicit_terms); per unit volume.
void FvSolver::update_jet_force() {
  if (jet_data_.empty()) return;
  const double rho = setup_.density;
  const bool limited = setup_.convection == ConvectionScheme::kLimited;
  const auto sd = static_cast<std::size_t>(fstride_[2][2]);
  const double area = h_[0] * h_[1];
  for (const auto& jet : jet_data_) {
    double p_amb = 0.0;
    for (const auto c : jet.ambient) p_amb += p_[c];
    p_amb /= static_cast<double>(jet.ambient.size());
    // Momentum entering the solved z-faces through the zone's cell centres, N: the lower
    // normal term of momentum_flux_balance for the face above each cell (upwind from below
    // takes the bottom face's own velocity: there is no face under the box) plus the
    // pressure relative to the ambient.
    double in_flux = 0.0;
    for (const auto c : jet.zone) {
      const std::size_t q0 = c;  // the bottom z-face of bottom-layer cell (i, j, 0): same index
      const std::size_t q1 = q0 + sd;
      const double ua = u_[2][q0];
      const double ub = u_[2][q1];
      const double Uc = 0.5 * (epsf_[2][q0] * ua + epsf_[2][q1] * ub);
      double uc = 0.5 * (ua + ub);
      if (limited) uc = Uc >= 0.0 ? ua : van_leer_face(u_[2][q1 + sd], ub, ua);
      const double conv = rho * Uc * uc;
      const double visc = 2.0 * (setup_.viscosity + mu_t_[c]) * eps_[c] * (ub - ua) / h_[2];
      in_flux += (conv - visc + p_[c] - p_amb) * area;
    }
    // rho Q U_J at the current inlet scale, the deficit shared by the faces above the
    // nozzle in proportion to their flow (equal faces: equal shares).
    const double q = inlet_scale_ * jet.flow_rate;
    const double deficit = rho * q * inlet_scale_ * jet.exit_velocity - in_flux;
    double flow = 0.0;
    for (const auto qf : jet.inlet_faces) flow += inlet_U_[2][qf];
    for (std::size_t n = 0; n < jet.faces.size(); ++n) {
      jet_force_[jet.faces[n]] = deficit * inlet_U_[2][jet.inlet_faces[n]] / flow / (area * h_[2]);
    }
  }
}

double FvSolver::inflow() const {
  double q = 0.0;
  for (int d = 0; d < 3; ++d) {
    const int e1 = (d + 1) % 3;
    const int e2 = (d + 2) % 3;
    const std::size_t nx = static_cast<std::size_t>(n_[0] + (d == 0 ? 1 : 0));
    const std::size_t ny = static_cast<std::size_t>(n_[1] + (d == 1 ? 1 : 0));
    for (std::size_t f = 0; f < u_[d].size(); ++f) {
      if (inlet_U_[d][f] == 0.0) continue;
      // Into the domain: along +d when the cell on the upper side is the open one.
      std::array<int, 3> up{static_cast<int>(f % nx), static_cast<int>((f / nx) % ny),
                            static_cast<int>(f / (nx * ny))};
      const bool upper_open = up[d] < n_[d] && open_[cell(up[0], up[1], up[2])] != 0;
      const double sign = upper_open ? 1.0 : -1.0;
      q += sign * inlet_scale_ * inlet_U_[d][f] * h_[e1] * h_[e2];
    }
  }
  return q;
}

void FvSolver::face_eps(const std::vector<double>& eps,
                        std::array<std::vector<double>, 3>& out) const {
  for (int d = 0; d < 3; ++d) {
    std::array<int, 3> fn = n_;
    fn[d] += 1;
    out[d].assign(u_[d].size(), 1.0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          std::array<int, 3> cm{i, j, k};
          std::array<int, 3> cp{i, j, k};
          cm[d] -= 1;
          double sum = 0.0;
          int cnt = 0;
          for (auto* cc : {&cm, &cp}) {
            auto& c = *cc;
            if (periodic_[d]) c[d] = static_cast<int>(wrap(d, c[d]));
            if (c[d] < 0 || c[d] >= n_[d]) continue;
            const std::size_t ic = cell(c[0], c[1], c[2]);
            if (!open_[ic]) continue;
            sum += eps[ic];
            ++cnt;
          }
          if (cnt > 0) out[d][face(d, i, j, k)] = sum / cnt;
        }
      }
    }
  }
}

void FvSolver::reset_history() {
  for (int d = 0; d < 3; ++d) {
    U_old_[d].assign(u_[d].size(), 0.0);
    N_old_[d].assign(u_[d].size(), 0.0);
  }
  eps_old_ = eps_;
  have_history_ = false;
  dt_old_ = 0.0;
}

void FvSolver::sync_periodic_faces() {
  for (int d = 0; d < 3; ++d) {
    if (!periodic_[d]) continue;
    for (int k = 0; k < n_[2] + (d == 2); ++k) {
      for (int j = 0; j < n_[1] + (d == 1); ++j) {
        for (int i = 0; i < n_[0] + (d == 0); ++i) {
          std::array<int, 3> f{i, j, k};
          if (f[d] != n_[d]) continue;
          std::array<int, 3> g = f;
          g[d] = 0;
          u_[d][face(d, i, j, k)] = u_[d][face(d, g[0], g[1], g[2])];
        }
      }
    }
  }
}

void FvSolver::set_gas_fraction(const std::vector<double>& eps) {
  if (eps.size() != ncell_) throw std::invalid_argument("fv: gas fraction size != cells");
  for (std::size_t c = 0; c < ncell_; ++c) eps_[c] = open_[c] ? eps[c] : 1.0;
  eps_sc_ = eps_;
  face_eps(eps_, epsf_);
  apply_inlets(eps_);
  reset_history();
}

void FvSolver::apply_inlets(const std::vector<double>& eps) {
  std::array<std::vector<double>, 3> ef;
  face_eps(eps, ef);
  apply_inlets_faces(ef);
}

void FvSolver::apply_inlets_faces(const std::array<std::vector<double>, 3>& ef) {
  for (int d = 0; d < 3; ++d) {
    for (std::size_t q = 0; q < u_[d].size(); ++q) {
      if (inlet_U_[d][q] != 0.0) u_[d][q] = inlet_scale_ * inlet_U_[d][q] / ef[d][q];
    }
  }
}

double FvSolver::velocity_at(int d, std::array<long, 3> f, bool& valid) const {
  for (int e = 0; e < 3; ++e) {
    if (periodic_[e]) {
      f[e] = wrap(e, f[e]);
    } else {
      const long hi = (e == d) ? n_[e] : n_[e] - 1;
      if (f[e] < 0 || f[e] > hi) {
        valid = false;
        return 0.0;
      }
    }
  }
  valid = true;
  return u_[d][face(d, static_cast<int>(f[0]), static_cast<int>(f[1]), static_cast<int>(f[2]))];
}

double FvSolver::momentum_flux_balance(int d, const std::array<int, 3>& f,
                                       double* wall_implicit) const {
  // Net of convective and viscous fluxes over the control volume of the d-face f, per unit
  // volume: N = -div(rho U u_d) + div(eps tau_d.), tau = mu (grad u + grad u^T)
  // (docs/models/gas.md).
  const double rho = setup_.density;
  const double mu = setup_.viscosity;
  const bool limited = setup_.convection == ConvectionScheme::kLimited;
  const std::array<long, 3> fl{f[0], f[1], f[2]};
  bool ok = false;
  const double uf = velocity_at(d, fl, ok);
  const double ef = epsf_[d][face(d, f[0], f[1], f[2])];
  double net = 0.0;  // outflow of momentum per unit volume (convective - viscous)
  // Normal direction: fluxes at the centres of the two cells either side.
  for (int s = -1; s <= 1; s += 2) {
    std::array<long, 3> c = fl;
    c[d] = (s < 0) ? fl[d] - 1 : fl[d];
    double conv = 0.0;
    double visc = 0.0;
    if (in_cells(d, c[d])) {
      std::array<long, 3> fa = c;  // lower d-face of that cell
      std::array<long, 3> fb = c;
      fb[d] += 1;  // upper d-face
      bool va = false;
      bool vb = false;
      const double ua = velocity_at(d, fa, va);
      const double ub = velocity_at(d, fb, vb);
      std::array<long, 3> cw = c;
      cw[d] = wrap(d, c[d]);
      const std::size_t ic =
          cell(static_cast<int>(cw[0]), static_cast<int>(cw[1]), static_cast<int>(cw[2]));
      const std::size_t qa =
          face(d, static_cast<int>(cw[0]), static_cast<int>(cw[1]), static_cast<int>(cw[2]));
      std::array<long, 3> cwb = cw;
      cwb[d] += 1;
      const std::size_t qb =
          face(d, static_cast<int>(cwb[0]), static_cast<int>(cwb[1]), static_cast<int>(cwb[2]));
      const double Uc = 0.5 * (epsf_[d][qa] * ua + epsf_[d][qb] * ub);
      double uc = 0.5 * (ua + ub);
      if (limited) {
        bool vf = false;
        if (Uc >= 0.0) {
          std::array<long, 3> g = fa;
          g[d] -= 1;
          const double uu = velocity_at(d, g, vf);
          uc = vf ? van_leer_face(uu, ua, ub) : ua;
        } else {
          std::array<long, 3> g = fb;
          g[d] += 1;
          const double uu = velocity_at(d, g, vf);
          uc = vf ? van_leer_face(uu, ub, ua) : ub;
        }
      }
      conv = rho * Uc * uc;
      const double mu_c = mu_t_.empty() ? mu : mu + mu_t_[ic];  // + the jets' eddy viscosity
      visc = 2.0 * mu_c * eps_[ic] * (ub - ua) / h_[d];
    } else {
      // Outside the box (outlet face): zero normal gradient.
      conv = rho * ef * uf * uf;
    }
    net += s * (conv - visc) / h_[d];
  }
  // Tangential directions: fluxes at the edges between this face and its neighbours.
  for (int e = 0; e < 3; ++e) {
    if (e == d) continue;
    for (int s = -1; s <= 1; s += 2) {
      // The two e-faces that transport across this edge: cells fl[d]-1 and fl[d] along d,
      // e-face index fl[e] + (s > 0).
      double Ue = 0.0;
      int nU = 0;
      bool wall = false;
      double ue_c[2] = {0.0, 0.0};
      bool ue_v[2] = {false, false};
      double eps_sum = 0.0;
      double mut_sum = 0.0;
      int eps_n = 0;
      for (int t = 0; t < 2; ++t) {
        std::array<long, 3> g = fl;
        g[d] = fl[d] - 1 + t;
        g[e] = fl[e] + (s > 0 ? 1 : 0);
        if (!in_cells(d, g[d])) continue;
        bool v = false;
        const double ue = velocity_at(e, g, v);
        if (!v) continue;
        std::array<long, 3> gw = g;
        for (int a = 0; a < 3; ++a) {
          if (periodic_[a]) gw[a] = wrap(a, gw[a]);
        }
        const std::size_t qe =
            face(e, static_cast<int>(gw[0]), static_cast<int>(gw[1]), static_cast<int>(gw[2]));
        if (face_type_[e][qe] == kFaceFixed) wall = true;
        ue_c[t] = ue;
        ue_v[t] = true;
        Ue += epsf_[e][qe] * ue;
        ++nU;
        // cells around the edge for eps
        for (int r = 0; r < 2; ++r) {
          std::array<long, 3> cc = g;
          cc[e] = g[e] - 1 + r;
          if (!in_cells(e, cc[e])) continue;
          for (int a = 0; a < 3; ++a) {
            if (periodic_[a]) cc[a] = wrap(a, cc[a]);
          }
          const std::size_t ic =
              cell(static_cast<int>(cc[0]), static_cast<int>(cc[1]), static_cast<int>(cc[2]));
          if (!open_[ic]) continue;
          eps_sum += eps_[ic];
          if (!mu_t_.empty()) mut_sum += mu_t_[ic];
          ++eps_n;
        }
      }
      if (nU > 0) Ue /= nU;
      const double eps_e = eps_n > 0 ? eps_sum / eps_n : 1.0;
      const double mu_e = eps_n > 0 ? mu + mut_sum / eps_n : mu;  // molecular + jets' eddy
      const double dued = (ue_v[0] && ue_v[1]) ? (ue_c[1] - ue_c[0]) / h_[d] : 0.0;
      std::array<long, 3> nb = fl;
      nb[e] += s;
      bool vn = false;
      const double un = velocity_at(d, nb, vn);
      double conv = 0.0;
      double grad = 0.0;  // d u_d / d x_e at the edge
      if (wall) {
        // No slip: u_d = the wall's velocity on the edge, half a cell away (zero except on
        // a moving side of the box, FvSetup::wall_velocity).
        double uw = 0.0;
        const long ge = fl[e] + (s > 0 ? 1 : 0);
        if (!periodic_[e] && (ge == 0 || ge == n_[e])) {
          uw = setup_.wall_velocity[static_cast<std::size_t>(2 * e + (ge == 0 ? 0 : 1))]
                                   [static_cast<std::size_t>(d)];
        }
        double dist = 0.5 * h_[e];
        if (!wall_frac_[d].empty()) {
          const int rank = (e < d ? e : e - 1);
          const auto it = wall_frac_[d].find(4 * face(d, f[0], f[1], f[2]) +
                                             static_cast<std::size_t>(2 * rank + (s > 0 ? 1 : 0)));
          if (it != wall_frac_[d].end()) {
            dist = it->second * h_[e];
            if (wall_implicit != nullptr) {
              // -mu eps_e u_d / (dist h_e), the face's own velocity, goes to the implicit
              // side (FvSolver::step); only the wall's velocity stays explicit.
              *wall_implicit += mu_e * eps_e / (dist * h_[e]);
              grad = s * uw / dist;
              const double tau = mu_e * eps_e * (grad + dued);
              net += s * (conv - tau) / h_[e];
              continue;
            }
          }
        }
        grad = s * (uw - uf) / dist;
      } else if (!vn) {
        // Beyond an outlet side: zero gradient.
        conv = rho * Ue * uf;
      } else {
        double uedge = 0.5 * (uf + un);
        if (limited) {
          bool vf = false;
          if (Ue * s >= 0.0) {
            std::array<long, 3> g = fl;
            g[e] -= s;
            const double uu = velocity_at(d, g, vf);
            uedge = vf ? van_leer_face(uu, uf, un) : uf;
          } else {
            std::array<long, 3> g = fl;
            g[e] += 2 * s;
            const double uu = velocity_at(d, g, vf);
            uedge = vf ? van_leer_face(uu, un, uf) : un;
          }
        }
        conv = rho * Ue * uedge;
        grad = s * (un - uf) / h_[e];
      }
      const double tau = mu_e * eps_e * (grad + dued);
      net += s * (conv - tau) / h_[e];
    }
  }
  return -net;
}

// Faces whose whole momentum stencil lies inside the box (no wrap), with no wall or
// blocked face among the tangential faces that transport across its edges: there every
// branch of momentum_flux_balance takes its interior case, and momentum_flux_regular
// evaluates the same expressions in the same order from precomputed strides (bitwise the
// same result, several times faster), the jets' eddy viscosity included.
void FvSolver::build_regular() {
  for (int d = 0; d < 3; ++d) {
    regular_[d].assign(u_[d].size(), 0);
    std::array<int, 3> fn = n_;
    fn[d] += 1;
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          const std::array<int, 3> f{i, j, k};
          const std::size_t q = face(d, i, j, k);
          if (face_type_[d][q] != kFaceUnknown) continue;
          bool ok = f[d] >= 2 && f[d] <= n_[d] - 2;
          for (int e = 0; e < 3 && ok; ++e) {
            if (e == d) continue;
            ok = f[e] >= 2 && f[e] <= n_[e] - 3;
            for (int s = 0; s < 2 && ok; ++s) {
              for (int t = 0; t < 2 && ok; ++t) {
                std::array<int, 3> g = f;
                g[d] = f[d] - 1 + t;
                g[e] = f[e] + s;
                ok = face_type_[e][face(e, g[0], g[1], g[2])] != kFaceFixed;
              }
            }
          }
          regular_[d][q] = ok ? 1 : 0;
          if (ok || !setup_.wall_distance_correction || !setup_.blocking) continue;
          // Tangential edges where momentum_flux_balance sees a wall: the true distance.
          int rank = 0;
          for (int e = 0; e < 3; ++e) {
            if (e == d) continue;
            for (int s = -1; s <= 1; s += 2) {
              const int ne = f[e] + s;
              const bool inside = periodic_[e] || (ne >= 0 && ne < n_[e]);
              bool wall = !inside;  // beyond a box side: its wall, unless a solid comes first
              for (int t = 0; t < 2 && inside; ++t) {
                std::array<int, 3> g = f;
                g[d] = f[d] - 1 + t;
                g[e] = f[e] + (s > 0 ? 1 : 0);
                if (g[d] < 0 || g[d] >= n_[d]) continue;
                if (face_type_[e][face(e, g[0], g[1], g[2])] == kFaceFixed) wall = true;
              }
              if (wall && !periodic_[e]) {
                const Point3 a = face_centre(d, q);
                Point3 b = a;
                b[e] += s * h_[e];
                const double frac = setup_.blocking->wall_fraction(a, b);
                if (frac != 0.5 && (inside || frac < 0.5)) {
                  wall_frac_[d][4 * q + static_cast<std::size_t>(2 * rank + (s > 0 ? 1 : 0))] =
                      std::max(1e-3, frac);  // the wall term is implicit: only / 0 guarded
                }
              }
            }
            ++rank;
          }
        }
      }
    }
  }
}

double FvSolver::momentum_flux_regular(int d, const std::array<int, 3>& f) const {
  const double rho = setup_.density;
  const double mu = setup_.viscosity;
  const bool limited = setup_.convection == ConvectionScheme::kLimited;
  const double* u = u_[d].data();
  const double* ef = epsf_[d].data();
  const long sd = fstride_[d][d];
  std::array<int, 3> cl = f;  // the cell below the face along d
  cl[d] -= 1;
  const std::size_t c_lo = cell(cl[0], cl[1], cl[2]);
  const auto qi = static_cast<long>(face(d, f[0], f[1], f[2]));
  const double uf = u[qi];
  double net = 0.0;
  for (int s = -1; s <= 1; s += 2) {
    const long qa = s < 0 ? qi - sd : qi;
    const long qb = qa + sd;
    const std::size_t ic = s < 0 ? c_lo : c_lo + static_cast<std::size_t>(cstride_[d]);
    const double ua = u[qa];
    const double ub = u[qb];
    const double Uc = 0.5 * (ef[qa] * ua + ef[qb] * ub);
    double uc = 0.5 * (ua + ub);
    if (limited) {
      uc = Uc >= 0.0 ? van_leer_face(u[qa - sd], ua, ub) : van_leer_face(u[qb + sd], ub, ua);
    }
    const double conv = rho * Uc * uc;
    const double mu_c = mu_t_.empty() ? mu : mu + mu_t_[ic];  // + the jets' eddy viscosity
    const double visc = 2.0 * mu_c * eps_[ic] * (ub - ua) / h_[d];
    net += s * (conv - visc) / h_[d];
  }
  for (int e = 0; e < 3; ++e) {
    if (e == d) continue;
    const double* ue = u_[e].data();
    const double* efe = epsf_[e].data();
    const long se = fstride_[d][e];  // d-face stride along e
    const auto& es = fstride_[e];    // e-face strides
    const long ce = cstride_[e];
    const auto qe_lo =
        static_cast<long>(face(e, cl[0], cl[1], cl[2]));  // e-face index f[e] of the lower cell
    for (int s = -1; s <= 1; s += 2) {
      // The two e-faces transporting across the edge (cells f[d]-1 and f[d] along d).
      const long qe0 = qe_lo + (s > 0 ? es[e] : 0);
      const long qe1 = qe0 + es[d];
      const double ue0 = ue[qe0];
      const double ue1 = ue[qe1];
      double Ue = efe[qe0] * ue0;
      Ue += efe[qe1] * ue1;
      Ue /= 2;
      // The four cells around the edge, in the order of momentum_flux_balance.
      const long c0 = static_cast<long>(c_lo) + (s > 0 ? 0 : -ce);
      double eps_sum = 0.0;
      eps_sum += eps_[static_cast<std::size_t>(c0)];
      eps_sum += eps_[static_cast<std::size_t>(c0 + ce)];
      eps_sum += eps_[static_cast<std::size_t>(c0 + cstride_[d])];
      eps_sum += eps_[static_cast<std::size_t>(c0 + cstride_[d] + ce)];
      const double eps_e = eps_sum / 4;
      double mu_e = mu;
      if (!mu_t_.empty()) {
        // The jets' eddy viscosity: the mean over the same four cells, in the same order.
        double mut_sum = 0.0;
        mut_sum += mu_t_[static_cast<std::size_t>(c0)];
        mut_sum += mu_t_[static_cast<std::size_t>(c0 + ce)];
        mut_sum += mu_t_[static_cast<std::size_t>(c0 + cstride_[d])];
        mut_sum += mu_t_[static_cast<std::size_t>(c0 + cstride_[d] + ce)];
        mu_e = mu + mut_sum / 4;
      }
      const double dued = (ue1 - ue0) / h_[d];
      const double un = u[qi + s * se];
      double uedge = 0.5 * (uf + un);
      if (limited) {
        uedge = Ue * s >= 0.0 ? van_leer_face(u[qi - s * se], uf, un)
                              : van_leer_face(u[qi + 2 * s * se], un, uf);
      }
      const double conv = rho * Ue * uedge;
      const double grad = s * (un - uf) / h_[e];
      const double tau = mu_e * eps_e * (grad + dued);
      net += s * (conv - tau) / h_[e];
    }
  }
  return -net;
}

void FvSolver::explicit_terms(std::array<std::vector<double>, 3>& out,
                              std::array<std::vector<double>, 3>* wall_implicit) const {
  for (int d = 0; d < 3; ++d) {
    out[d].assign(u_[d].size(), 0.0);
    double* imp = nullptr;
    if (wall_implicit != nullptr) {
      (*wall_implicit)[d].assign(wall_frac_[d].empty() ? 0 : u_[d].size(), 0.0);
      if (!wall_frac_[d].empty()) imp = (*wall_implicit)[d].data();
    }
    std::array<int, 3> fn = n_;
    fn[d] += 1;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          const std::size_t q = face(d, i, j, k);
          const auto t = face_type_[d][q];
          if (t != kFaceUnknown && t != kFaceOutlet) continue;
          if (regular_[d][q] && setup_.momentum_fast_path) {
            out[d][q] = momentum_flux_regular(d, {i, j, k});
          } else {
            out[d][q] = momentum_flux_balance(d, {i, j, k}, imp != nullptr ? imp + q : nullptr);
          }
        }
      }
    }
  }
}

double FvSolver::max_stable_dt() const {
  double rate = 0.0;
  for (int d = 0; d < 3; ++d) {
    double umax = 0.0;
    for (const double v : u_[d]) umax = std::max(umax, std::abs(v));
    rate += umax / h_[d];
  }
  const double hmin = std::min({h_[0], h_[1], h_[2]});
  double mu_max = setup_.viscosity;
  for (const double m : mu_t_) mu_max = std::max(mu_max, setup_.viscosity + m);
  const double nu = mu_max / setup_.density;
  double dt = std::numeric_limits<double>::infinity();
  if (rate > 0.0) dt = setup_.courant / rate;
  if (nu > 0.0) dt = std::min(dt, setup_.diffusion_number * hmin * hmin / nu);
  return dt;
}

FvStats FvSolver::advance(double dt, const std::vector<double>& eps_end,
                          const std::vector<double>& beta, const std::vector<double>& f_explicit) {
  if (!(dt > 0.0)) throw std::invalid_argument("fv: advance needs dt > 0");
  const auto t_start = Clock::now();
  const double in_steps0 = phase_s_[0] + phase_s_[1] + phase_s_[2] + phase_s_[3];
  const double dt_max = max_stable_dt();
  const auto n = static_cast<long>(std::max(1.0, std::ceil(dt / dt_max * (1.0 - 1e-12))));
  const double sub = dt / static_cast<double>(n);
  const std::vector<double> eps0 = eps_;
  std::vector<double> eps_s(ncell_);
  FvStats total;
  for (long s = 1; s <= n; ++s) {
    const std::vector<double>* e = &eps_s;
    if (eps_end.empty()) {
      e = &eps_end;
    } else {
      const double w = static_cast<double>(s) / static_cast<double>(n);
      for_each_index(ncell_, threads_, parallel_,
                     [&](std::size_t c) { eps_s[c] = eps0[c] + w * (eps_end[c] - eps0[c]); });
    }
    const FvStats st = step(sub, *e, beta, f_explicit);
    total.substeps += 1;
    total.pressure_iterations += st.pressure_iterations;
    total.max_pressure_iterations =
        std::max(total.max_pressure_iterations, st.max_pressure_iterations);
    total.pressure_error = std::max(total.pressure_error, st.pressure_error);
    total.mass_residual = std::max(total.mass_residual, st.mass_residual);
    total.dt = sub;
  }
  // What advance() itself spent around its steps (substep choice, eps interpolation).
  const double in_steps = phase_s_[0] + phase_s_[1] + phase_s_[2] + phase_s_[3] - in_steps0;
  phase_s_[3] += std::max(0.0, seconds_since(t_start) - in_steps);
  return total;
}

std::vector<std::pair<std::string, double>> FvSolver::phase_seconds() const {
  return {{"momentum", phase_s_[0]},
          {"pressure", phase_s_[1]},
          {"scalars", phase_s_[2]},
          {"other", phase_s_[3]}};
}

FvStats FvSolver::step(double dt, const std::vector<double>& eps_new,
                       const std::vector<double>& beta, const std::vector<double>& f_explicit) {
  if (!(dt > 0.0)) throw std::invalid_argument("fv: step needs dt > 0");
  const auto t_start = Clock::now();
  if (!eps_new.empty() && eps_new.size() != ncell_)
    throw std::invalid_argument("fv: gas fraction size != cells");
  if (!beta.empty() && beta.size() != ncell_) throw std::invalid_argument("fv: beta size != cells");
  if (!f_explicit.empty() && f_explicit.size() != 3 * ncell_) {
    throw std::invalid_argument("fv: explicit drag size != 3 x cells");
  }
  FvStats stats;
  const double rho = setup_.density;
  std::vector<double> eps1 = eps_new.empty() ? eps_ : eps_new;
  for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
    if (!open_[c]) eps1[c] = 1.0;
  });
  // Variable-step BDF2: d y/dt ~ (a0 y^{n+1} + a1 y^n + a2 y^{n-1}) / dt, w = dt/dt_old;
  // explicit terms extrapolated as (1 + w) N^n - w N^{n-1}. First step: BDF1.
  double a0 = 1.0, a1 = -1.0, a2 = 0.0, x0 = 1.0, x1 = 0.0;
  if (have_history_) {
    const double w = dt / dt_old_;
    a0 = (1.0 + 2.0 * w) / (1.0 + w);
    a1 = -(1.0 + w);
    a2 = w * w / (1.0 + w);
    x0 = 1.0 + w;
    x1 = -w;
  }
  std::array<std::vector<double>, 3> N;
  std::array<std::vector<double>, 3> wimp;  // implicit wall-stress coefficients (wall distance)
  explicit_terms(N, &wimp);
  std::array<std::vector<double>, 3> ef1;
  face_eps(eps1, ef1);
  std::array<std::vector<double>, 3> U_n;
  for (int d = 0; d < 3; ++d) {
    U_n[d].resize(u_[d].size());
    for_each_index(u_[d].size(), threads_, parallel_,
                   [&](std::size_t q) { U_n[d][q] = epsf_[d][q] * u_[d][q]; });
  }
  inlet_scale_ = setup_.inlet_ramp.scale(time_ + dt);
  update_jet_force();  // on the fields explicit_terms saw, before the inlets are renewed
  apply_inlets_faces(ef1);
  // Predictor, face by face.
  std::array<std::vector<double>, 3> coef;  // eps_f / a_f: u = u* - coef grad(phi)
  for (int d = 0; d < 3; ++d) {
    coef[d].assign(u_[d].size(), 0.0);
    std::array<int, 3> fn = n_;
    fn[d] += 1;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          const std::size_t q = face(d, i, j, k);
          const auto t = face_type_[d][q];
          if (t != kFaceUnknown && t != kFaceOutlet) continue;
          std::array<int, 3> cm{i, j, k};
          std::array<int, 3> cp{i, j, k};
          cm[d] -= 1;
          if (periodic_[d]) cm[d] = static_cast<int>(wrap(d, cm[d]));
          const bool has_m = cm[d] >= 0;
          const bool has_p = cp[d] < n_[d];
          const std::size_t im = has_m ? cell(cm[0], cm[1], cm[2]) : 0;
          const std::size_t ip = has_p ? cell(cp[0], cp[1], cp[2]) : 0;
          double grad_p = 0.0;
          double b = 0.0;
          double fx = 0.0;
          if (has_m && has_p) {
            grad_p = (p_[ip] - p_[im]) / h_[d];
            if (!beta.empty()) {
              b = setup_.flux_consistent_drag
                      ? 0.5 * ef1[d][q] * (beta[im] / eps1[im] + beta[ip] / eps1[ip])
                      : 0.5 * (beta[im] + beta[ip]);
            }
            if (!f_explicit.empty()) fx = 0.5 * (f_explicit[3 * im + d] + f_explicit[3 * ip + d]);
          } else {
            const std::size_t ic = has_m ? im : ip;
            const auto x = face_centre(d, q);
            double pout = 0.0;
            for (int e = 0; e < 3; ++e) {
              if (!periodic_[e]) pout += rho * setup_.gravity[e] * (x[e] - outlet_ref_[e]);
            }
            grad_p = has_m ? (pout - p_[ic]) / (0.5 * h_[d]) : (p_[ic] - pout) / (0.5 * h_[d]);
            if (!beta.empty())
              b = setup_.flux_consistent_drag ? ef1[d][q] * beta[ic] / eps1[ic] : beta[ic];
            if (!f_explicit.empty()) fx = f_explicit[3 * ic + d];
          }
          if (d == 2 && !jet_force_.empty()) fx += jet_force_[q];
          const double e1 = ef1[d][q];
          const double a = a0 * e1 * rho / dt + b + (wimp[d].empty() ? 0.0 : wimp[d][q]);
          const double rhs = -(a1 * U_n[d][q] + a2 * U_old_[d][q]) * rho / dt - e1 * grad_p +
                             e1 * rho * setup_.gravity[d] + fx + x0 * N[d][q] + x1 * N_old_[d][q];
          u_[d][q] = rhs / a;
          coef[d][q] = e1 / a;
        }
      }
    }
  }
  sync_periodic_faces();
  const auto t_momentum = Clock::now();
  phase_s_[0] += std::chrono::duration<double>(t_momentum - t_start).count();
  // Pressure equation (projection): sum_f k_f (phi_P - phi_N) = -(V D(eps)/Dt + sum_f A eps_f u*.n)
  const double vol = h_[0] * h_[1] * h_[2];
  std::vector<double> deps(ncell_);
  for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
    deps[c] = (a0 * eps1[c] + a1 * eps_[c] + a2 * eps_old_[c]) / dt;
  });
  std::array<std::vector<double>, 3> kf;
  for (int d = 0; d < 3; ++d) {
    kf[d].assign(u_[d].size(), 0.0);
    const double fac = vol / (h_[d] * h_[d]);
    for_each_index(u_[d].size(), threads_, parallel_, [&](std::size_t q) {
      const auto t = face_type_[d][q];
      if (t == kFaceUnknown) kf[d][q] = fac * ef1[d][q] * coef[d][q];
      if (t == kFaceOutlet) kf[d][q] = 2.0 * fac * ef1[d][q] * coef[d][q];
    });
  }
  // Right-hand side: minus the continuity residual of the predicted velocity.
  std::vector<double> rhs(ncell_, 0.0);
  for (int d = 0; d < 3; ++d) {
    const double area = vol / h_[d];
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
    for (int k = 0; k < n_[2]; ++k) {
      for (int j = 0; j < n_[1]; ++j) {
        for (int i = 0; i < n_[0]; ++i) {
          const std::size_t c = cell(i, j, k);
          if (!open_[c]) continue;
          std::array<int, 3> f{i, j, k};
          const std::size_t qa = face(d, f[0], f[1], f[2]);
          f[d] += 1;
          const std::size_t qb = face(d, f[0], f[1], f[2]);
          rhs[c] -= area * (ef1[d][qb] * u_[d][qb] - ef1[d][qa] * u_[d][qa]);
        }
      }
    }
  }
  for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
    if (open_[c]) rhs[c] -= vol * deps[c];
  });
  std::vector<double> phi(ncell_, 0.0);
  solve_pressure(rhs, kf, phi, stats);
  // Correction.
  for (int d = 0; d < 3; ++d) {
    std::array<int, 3> fn = n_;
    fn[d] += 1;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          const std::size_t q = face(d, i, j, k);
          const auto t = face_type_[d][q];
          if (t != kFaceUnknown && t != kFaceOutlet) continue;
          std::array<int, 3> cm{i, j, k};
          std::array<int, 3> cp{i, j, k};
          cm[d] -= 1;
          if (periodic_[d]) cm[d] = static_cast<int>(wrap(d, cm[d]));
          const bool has_m = cm[d] >= 0;
          const bool has_p = cp[d] < n_[d];
          double g = 0.0;
          if (has_m && has_p) {
            g = (phi[cell(cp[0], cp[1], cp[2])] - phi[cell(cm[0], cm[1], cm[2])]) / h_[d];
          } else if (has_m) {
            g = (0.0 - phi[cell(cm[0], cm[1], cm[2])]) / (0.5 * h_[d]);
          } else {
            g = (phi[cell(cp[0], cp[1], cp[2])] - 0.0) / (0.5 * h_[d]);
          }
          u_[d][q] -= coef[d][q] * g;
        }
      }
    }
  }
  sync_periodic_faces();
  for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) { p_[c] += phi[c]; });
  const auto t_pressure = Clock::now();
  phase_s_[1] += std::chrono::duration<double>(t_pressure - t_momentum).count();
  // History.
  for (int d = 0; d < 3; ++d) {
    U_old_[d] = std::move(U_n[d]);
    N_old_[d] = std::move(N[d]);
  }
  eps_old_ = eps_;
  eps_ = eps1;
  epsf_ = ef1;
  dt_old_ = dt;
  have_history_ = true;
  time_ += dt;
  stats.substeps = 1;
  stats.dt = dt;
  stats.mass_residual = continuity_residual(deps);
  cumulative_.substeps += 1;
  cumulative_.pressure_iterations += stats.pressure_iterations;
  cumulative_.max_pressure_iterations =
      std::max(cumulative_.max_pressure_iterations, stats.max_pressure_iterations);
  cumulative_.pressure_error = std::max(cumulative_.pressure_error, stats.pressure_error);
  cumulative_.mass_residual = std::max(cumulative_.mass_residual, stats.mass_residual);
  cumulative_.dt = dt;
  phase_s_[3] += seconds_since(t_pressure);
  if (setup_.transport_scalars) {
    const auto t_scalars = Clock::now();
    transport(dt);
    phase_s_[2] += seconds_since(t_scalars);
  }
  return stats;
}

double FvSolver::continuity_residual(const std::vector<double>& deps_dt) const {
  // max over cells of |V D(eps)/Dt + sum_f A eps_f u_f . n|, with the current face eps.
  const double vol = h_[0] * h_[1] * h_[2];
  double worst = 0.0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) \
    reduction(max                                                   \
              : worst) if (parallel_)
  for (int k = 0; k < n_[2]; ++k) {
    for (int j = 0; j < n_[1]; ++j) {
      for (int i = 0; i < n_[0]; ++i) {
        const std::size_t c = cell(i, j, k);
        if (!open_[c]) continue;
        double r = vol * deps_dt[c];
        for (int d = 0; d < 3; ++d) {
          std::array<int, 3> f{i, j, k};
          const std::size_t qa = face(d, f[0], f[1], f[2]);
          f[d] += 1;
          const std::size_t qb = face(d, f[0], f[1], f[2]);
          r += vol / h_[d] * (epsf_[d][qb] * u_[d][qb] - epsf_[d][qa] * u_[d][qa]);
        }
        worst = std::max(worst, std::abs(r));
      }
    }
  }
  return worst;
}

void FvSolver::solve_pressure(const std::vector<double>& rhs,
                              const std::array<std::vector<double>, 3>& k, std::vector<double>& phi,
                              FvStats& stats) {
  auto& pc = *pcache_;
  std::vector<double> kflat;
  kflat.reserve(k[0].size() + k[1].size() + k[2].size());
  for (int d = 0; d < 3; ++d) kflat.insert(kflat.end(), k[d].begin(), k[d].end());
  const bool ic = setup_.preconditioner == PressurePreconditioner::kIncompleteCholesky;
  if (setup_.preconditioner == PressurePreconditioner::kMultigrid) {
    if (!pc.ready || kflat != pc.k) {
      std::vector<double> extra(ncell_, 0.0);
      if (!has_outlet_) {
        // Pure Neumann/periodic: pin the first open cell with its own diagonal, as below.
        for (std::size_t c = 0; c < ncell_; ++c) {
          if (!open_[c]) continue;
          double dsum = 0.0;
          const std::size_t idx[3] = {
              c % static_cast<std::size_t>(n_[0]),
              (c / static_cast<std::size_t>(n_[0])) % static_cast<std::size_t>(n_[1]),
              c / (static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]))};
          for (int d = 0; d < 3; ++d) {
            std::array<int, 3> f{static_cast<int>(idx[0]), static_cast<int>(idx[1]),
                                 static_cast<int>(idx[2])};
            dsum += k[d][face(d, f[0], f[1], f[2])];
            f[d] += 1;
            if (periodic_[d] && f[d] == n_[d]) f[d] = 0;
            dsum += k[d][face(d, f[0], f[1], f[2])];
          }
          extra[c] = dsum > 0.0 ? dsum : 1.0;
          break;
        }
      }
      pc.mg.setup(n_, periodic_, k, std::move(extra), open_, threads_,
                  static_cast<std::size_t>(std::max(0, setup_.parallel_min_cells)));
      pc.k = std::move(kflat);
      pc.ready = true;
    }
    auto& b = pc.mg_b;
    b.resize(ncell_);
    for_each_index(ncell_, threads_, parallel_,
                   [&](std::size_t c) { b[c] = open_[c] ? rhs[c] : 0.0; });
    double mean = 0.0;
    std::size_t nopen = 0;
    for (std::size_t c = 0; c < ncell_ && !has_outlet_; ++c) {
      if (!open_[c]) continue;
      mean += rhs[c];
      ++nopen;
    }
    if (!has_outlet_ && nopen > 0) {
      mean /= static_cast<double>(nopen);
      for (std::size_t c = 0; c < ncell_; ++c) {
        if (open_[c]) b[c] -= mean;
      }
    }
    double bn = 0.0;
    for (const double v : b) bn += v * v;
    bn = std::sqrt(bn);
    auto& x = pc.mg_x;
    x.assign(ncell_, 0.0);
    stats.pressure_iterations = 0;
    stats.pressure_error = 0.0;
    if (bn > 0.0) {
      double scale = 0.0;
      for (int d = 0; d < 3; ++d) {
        const double area = h_[0] * h_[1] * h_[2] / h_[d];
        for (std::size_t q = 0; q < u_[d].size(); ++q)
          scale += (area * u_[d][q]) * (area * u_[d][q]);
      }
      scale = std::sqrt(scale);
      const double tol = std::min(
          0.1, std::max(setup_.pressure_tolerance, setup_.pressure_tolerance * scale / bn));
      const auto st = pc.mg.solve(b, x, tol, setup_.pressure_max_iterations);
      stats.pressure_iterations = st.iterations;
      stats.pressure_error = st.relative_residual;
    }
    stats.max_pressure_iterations = static_cast<int>(stats.pressure_iterations);
    for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
      if (open_[c]) phi[c] = x[c];
    });
    return;
  }
  if (!pc.ready || kflat != pc.k) {
    pc.row_of_cell.assign(ncell_, -1);
    pc.cell_of_row.clear();
    for (std::size_t c = 0; c < ncell_; ++c) {
      if (open_[c]) {
        pc.row_of_cell[c] = static_cast<long>(pc.cell_of_row.size());
        pc.cell_of_row.push_back(c);
      }
    }
    const auto nrow = static_cast<Eigen::Index>(pc.cell_of_row.size());
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(static_cast<std::size_t>(nrow) * 7);
    std::vector<double> diag(pc.cell_of_row.size(), 0.0);
    for (int d = 0; d < 3; ++d) {
      std::array<int, 3> fn = n_;
      fn[d] += 1;
      for (int kk = 0; kk < fn[2]; ++kk) {
        for (int j = 0; j < fn[1]; ++j) {
          for (int i = 0; i < fn[0]; ++i) {
            const std::size_t q = face(d, i, j, kk);
            const double kv = k[d][q];
            if (kv == 0.0) continue;
            std::array<int, 3> cm{i, j, kk};
            std::array<int, 3> cp{i, j, kk};
            cm[d] -= 1;
            if (periodic_[d]) cm[d] = static_cast<int>(wrap(d, cm[d]));
            const bool has_m = cm[d] >= 0;
            const bool has_p = cp[d] < n_[d];
            const long rm = has_m ? pc.row_of_cell[cell(cm[0], cm[1], cm[2])] : -1;
            const long rp = has_p ? pc.row_of_cell[cell(cp[0], cp[1], cp[2])] : -1;
            if (rm >= 0 && rp >= 0) {
              if (rm == rp) continue;  // periodic with one cell: no coupling
              diag[static_cast<std::size_t>(rm)] += kv;
              diag[static_cast<std::size_t>(rp)] += kv;
              trip.emplace_back(rm, rp, -kv);
              trip.emplace_back(rp, rm, -kv);
            } else {
              diag[static_cast<std::size_t>(rm >= 0 ? rm : rp)] += kv;  // outlet: phi = 0 outside
            }
          }
        }
      }
    }
    if (!has_outlet_ && !diag.empty()) {
      // Pure Neumann/periodic: phi is fixed up to a constant; pinning one cell selects it.
      diag[0] += diag[0] > 0.0 ? diag[0] : 1.0;
    }
    for (std::size_t r = 0; r < diag.size(); ++r) {
      const double v = diag[r] > 0.0 ? diag[r] : 1.0;  // isolated cell: phi = 0
      trip.emplace_back(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(r), v);
    }
    pc.a.resize(nrow, nrow);
    pc.a.setFromTriplets(trip.begin(), trip.end());
    if (ic) {
      pc.cg_ic.compute(pc.a);
    } else {
      pc.cg_jacobi.compute(pc.a);
    }
    pc.k = std::move(kflat);
    pc.ready = true;
  }
  const auto nrow = static_cast<Eigen::Index>(pc.cell_of_row.size());
  Eigen::VectorXd b(nrow);
  for (Eigen::Index r = 0; r < nrow; ++r) b[r] = rhs[pc.cell_of_row[static_cast<std::size_t>(r)]];
  if (!has_outlet_ && nrow > 0) b.array() -= b.mean();  // compatibility of the Neumann problem
  const double bn = b.norm();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nrow);
  if (bn > 0.0) {
    // Relative tolerance against the flux scale, so that a nearly converged flow (tiny
    // rhs) is not solved to round-off every step: |r| <= tol * (|flux| + |V deps|).
    double scale = 0.0;
    for (int d = 0; d < 3; ++d) {
      const double area = h_[0] * h_[1] * h_[2] / h_[d];
      for (std::size_t q = 0; q < u_[d].size(); ++q) scale += (area * u_[d][q]) * (area * u_[d][q]);
    }
    scale = std::sqrt(scale);
    const double tol =
        std::min(0.1, std::max(setup_.pressure_tolerance, setup_.pressure_tolerance * scale / bn));
    if (ic) {
      pc.cg_ic.setTolerance(tol);
      pc.cg_ic.setMaxIterations(setup_.pressure_max_iterations);
      x = pc.cg_ic.solve(b);
      stats.pressure_iterations = pc.cg_ic.iterations();
      stats.pressure_error = pc.cg_ic.error();
    } else {
      pc.cg_jacobi.setTolerance(tol);
      pc.cg_jacobi.setMaxIterations(setup_.pressure_max_iterations);
      x = pc.cg_jacobi.solve(b);
      stats.pressure_iterations = pc.cg_jacobi.iterations();
      stats.pressure_error = pc.cg_jacobi.error();
    }
  }
  stats.max_pressure_iterations = static_cast<int>(stats.pressure_iterations);
  for (Eigen::Index r = 0; r < nrow; ++r) phi[pc.cell_of_row[static_cast<std::size_t>(r)]] = x[r];
}

std::vector<double> FvSolver::superficial_velocity(int d) const {
  std::vector<double> out(u_[d].size());
  for (std::size_t q = 0; q < out.size(); ++q) out[q] = epsf_[d][q] * u_[d][q];
  return out;
}

std::vector<double> FvSolver::cell_velocity() const {
  std::vector<double> out(3 * ncell_, 0.0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
  for (int k = 0; k < n_[2]; ++k) {
    for (int j = 0; j < n_[1]; ++j) {
      for (int i = 0; i < n_[0]; ++i) {
        const std::size_t c = cell(i, j, k);
        if (!open_[c]) continue;
        for (int d = 0; d < 3; ++d) {
          std::array<int, 3> f{i, j, k};
          const std::size_t qa = face(d, f[0], f[1], f[2]);
          f[d] += 1;
          const std::size_t qb = face(d, f[0], f[1], f[2]);
          out[3 * c + d] =
              setup_.flux_consistent_drag
                  ? 0.5 * (epsf_[d][qa] * u_[d][qa] + epsf_[d][qb] * u_[d][qb]) / eps_[c]
                  : 0.5 * (u_[d][qa] + u_[d][qb]);
        }
      }
    }
  }
  return out;
}

std::vector<double> FvSolver::cell_pressure_gradient() const {
  std::vector<double> out(3 * ncell_, 0.0);
  const double rho = setup_.density;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
  for (int k = 0; k < n_[2]; ++k) {
    for (int j = 0; j < n_[1]; ++j) {
      for (int i = 0; i < n_[0]; ++i) {
        const std::size_t c = cell(i, j, k);
        if (!open_[c]) continue;
        for (int d = 0; d < 3; ++d) {
          double sum = 0.0;
          int cnt = 0;
          for (int s = 0; s < 2; ++s) {
            std::array<int, 3> f{i, j, k};
            f[d] += s;
            const std::size_t q = face(d, f[0], f[1], f[2]);
            const auto t = face_type_[d][q];
            if (t == kFaceFixed) continue;
            std::array<int, 3> cm = f;
            cm[d] -= 1;
            if (periodic_[d]) cm[d] = static_cast<int>(wrap(d, cm[d]));
            std::array<int, 3> cp = f;
            if (periodic_[d]) cp[d] = static_cast<int>(wrap(d, cp[d]));
            const bool has_m = cm[d] >= 0;
            const bool has_p = cp[d] < n_[d];
            if (has_m && has_p) {
              sum += (p_[cell(cp[0], cp[1], cp[2])] - p_[cell(cm[0], cm[1], cm[2])]) / h_[d];
            } else {
              const auto x = face_centre(d, q);
              double pout = 0.0;
              for (int e = 0; e < 3; ++e) {
                if (!periodic_[e]) pout += rho * setup_.gravity[e] * (x[e] - outlet_ref_[e]);
              }
              sum += has_m ? (pout - p_[c]) / (0.5 * h_[d]) : (p_[c] - pout) / (0.5 * h_[d]);
            }
            ++cnt;
          }
          out[3 * c + d] = cnt > 0 ? sum / cnt : 0.0;
        }
      }
    }
  }
  return out;
}

}  // namespace wurster::cfd

namespace wurster::cfd {

void FvSolver::set_scalar_sources(std::vector<double> heat, std::vector<double> vapour) {
  if (!heat.empty() && heat.size() != ncell_)
    throw std::invalid_argument("fv: heat source size != cells");
  if (!vapour.empty() && vapour.size() != ncell_) {
    throw std::invalid_argument("fv: vapour source size != cells");
  }
  heat_src_ = std::move(heat);
  vap_src_ = std::move(vapour);
}

void FvSolver::set_scalar_exchange(ScalarExchange x) {
  for (const auto* v : {&x.heat_implicit, &x.heat_explicit, &x.vapour_implicit, &x.vapour_explicit,
                        &x.enthalpy_implicit, &x.enthalpy_explicit}) {
    if (!v->empty() && v->size() != ncell_) {
      throw std::invalid_argument("fv: exchange coefficients: " + std::to_string(v->size()) +
                                  " values, expected one per cell (" + std::to_string(ncell_) +
                                  ")");
    }
  }
  if (x.heat_implicit.empty() != x.heat_explicit.empty() ||
      x.vapour_implicit.empty() != x.vapour_explicit.empty() ||
      x.enthalpy_implicit.empty() != x.enthalpy_explicit.empty()) {
    throw std::invalid_argument("fv: exchange coefficients come in implicit/explicit pairs");
  }
  for (const auto* v : {&x.heat_implicit, &x.vapour_implicit}) {
    for (const double a : *v) {
      if (!(a >= 0.0)) throw std::invalid_argument("fv: implicit exchange coefficient < 0 or NaN");
    }
  }
  // A solid cell holds no gas: an exchange coefficient there would be heat or vapour that
  // a particle gives or takes while the gas books nothing (energy and solvent lost). The
  // coupler maps no particle share into solid cells (GasFields.solid_cell in Ready).
  for (const auto* v : {&x.heat_implicit, &x.vapour_implicit}) {
    if (v->empty()) continue;
    for (std::size_t c = 0; c < ncell_; ++c) {
      if (!open_[c] && (*v)[c] != 0.0) {
        throw std::invalid_argument("fv: exchange coefficient " + std::to_string((*v)[c]) +
                                    " in solid cell " + std::to_string(c) +
                                    " (no gas there; a particle share was mapped into it)");
      }
    }
  }
  exchange_ = std::move(x);
  if (exch_T_sum_.size() != ncell_) reset_exchange_means();
}

void FvSolver::reset_exchange_means() {
  exch_T_sum_.assign(ncell_, 0.0);
  exch_Y_sum_.assign(ncell_, 0.0);
  exch_time_ = 0.0;
}

std::vector<double> FvSolver::exchange_temperature() const {
  std::vector<double> out(T_);
  if (exch_time_ > 0.0) {
    for (std::size_t c = 0; c < ncell_; ++c) out[c] = exch_T_sum_[c] / exch_time_;
  }
  return out;
}

std::vector<double> FvSolver::exchange_vapour_fraction() const {
  std::vector<double> out(Y_);
  if (exch_time_ > 0.0) {
    for (std::size_t c = 0; c < ncell_; ++c) out[c] = exch_Y_sum_[c] / exch_time_;
  }
  return out;
}

double FvSolver::sensible_heat_content() const {
  const double vol = h_[0] * h_[1] * h_[2];
  double sum = 0.0;
  for (std::size_t c = 0; c < ncell_; ++c) {
    if (open_[c]) sum += eps_sc_[c] * (T_[c] - setup_.enthalpy_reference_temperature);
  }
  return sum * vol * setup_.density * setup_.heat_capacity;
}

double FvSolver::gas_mass() const {
  const double vol = h_[0] * h_[1] * h_[2];
  double sum = 0.0;
  for (std::size_t c = 0; c < ncell_; ++c) {
    if (open_[c]) sum += eps_sc_[c];
  }
  return sum * vol * setup_.density;
}

void FvSolver::set_scalars(const std::vector<double>& temperature,
                           const std::vector<double>& vapour) {
  if (!temperature.empty()) {
    if (temperature.size() != ncell_) throw std::invalid_argument("fv: temperature size != cells");
    T_ = temperature;
  }
  if (!vapour.empty()) {
    if (vapour.size() != ncell_) throw std::invalid_argument("fv: vapour size != cells");
    Y_ = vapour;
  }
}

double FvSolver::heat_content() const {
  const double vol = h_[0] * h_[1] * h_[2];
  double sum = 0.0;
  for (std::size_t c = 0; c < ncell_; ++c) {
    if (open_[c]) sum += eps_sc_[c] * T_[c];
  }
  return sum * vol * setup_.density * setup_.heat_capacity;
}

double FvSolver::vapour_content() const {
  const double vol = h_[0] * h_[1] * h_[2];
  double sum = 0.0;
  for (std::size_t c = 0; c < ncell_; ++c) {
    if (open_[c]) sum += eps_sc_[c] * Y_[c];
  }
  return sum * vol * setup_.density;
}

// Rates of change of eps phi V (units phi m3/s) of T and Y for face volume fluxes F (m3/s,
// along +d), and the net boundary outflow of phi (phi m3/s). Face values: upwind with the
// van Leer correction where the upwind-upwind cell is connected (van_leer_face), upwind
// at boundaries; inlet faces carry the inlet values; diffusion central between connected
// cells only (walls, blocked faces, inlets and outlets adiabatic / zero gradient).
void FvSolver::scalar_rates(const std::vector<double>& T, const std::vector<double>& Y,
                            const std::array<std::vector<double>, 3>& F, std::vector<double>& rT,
                            std::vector<double>& rY, BoundaryFlux& out,
                            ScalarScratch& scratch) const {
  const double vol = h_[0] * h_[1] * h_[2];
  const double rho = setup_.density;
  const double kT = setup_.conductivity / (rho * setup_.heat_capacity);  // thermal diffusivity
  const double kY = setup_.vapour_diffusivity;
  const double t_ref = setup_.enthalpy_reference_temperature;
  rT.resize(ncell_);
  rY.resize(ncell_);
  out = BoundaryFlux{};
  // Face fluxes of T and Y along +d (interior faces: threaded, each face its own entry).
  for (int d = 0; d < 3; ++d) {
    const double area = vol / h_[d];
    std::array<int, 3> fn = n_;
    fn[d] += 1;
    auto& fT_d = scratch.fT[d];
    auto& fY_d = scratch.fY[d];
    fT_d.resize(u_[d].size());
    fY_d.resize(u_[d].size());
    // True when the d-face with index m along d (other indices from f) joins two open cells.
    auto interior = [&](std::array<int, 3> f, int m) {
      if (periodic_[d]) {
        f[d] = static_cast<int>(wrap(d, m));
      } else {
        if (m <= 0 || m >= n_[d]) return false;
        f[d] = m;
      }
      return face_type_[d][face(d, f[0], f[1], f[2])] == kFaceUnknown;
    };
    auto cell_at = [&](std::array<int, 3> f, int m) {
      f[d] = periodic_[d] ? static_cast<int>(wrap(d, m)) : m;
      return cell(f[0], f[1], f[2]);
    };
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
    for (int k = 0; k < fn[2]; ++k) {
      for (int j = 0; j < fn[1]; ++j) {
        for (int i = 0; i < fn[0]; ++i) {
          const std::array<int, 3> f{i, j, k};
          const int m = f[d];
          const std::size_t q = face(d, i, j, k);
          if (face_type_[d][q] != kFaceUnknown) continue;
          const double flux = F[d][q];
          double fT = 0.0, fY = 0.0;  // total flux of phi along +d
          const std::size_t cm = cell_at(f, m - 1);
          const std::size_t cp = cell_at(f, m);
          if (flux >= 0.0) {
            if (interior(f, m - 1)) {
              const std::size_t uu = cell_at(f, m - 2);
              fT = flux * van_leer_face(T[uu], T[cm], T[cp]);
              fY = flux * van_leer_face(Y[uu], Y[cm], Y[cp]);
            } else {
              fT = flux * T[cm];
              fY = flux * Y[cm];
            }
          } else {
            if (interior(f, m + 1)) {
              const std::size_t uu = cell_at(f, m + 1);
              fT = flux * van_leer_face(T[uu], T[cp], T[cm]);
              fY = flux * van_leer_face(Y[uu], Y[cp], Y[cm]);
            } else {
              fT = flux * T[cp];
              fY = flux * Y[cp];
            }
          }
          const double g = epsf_[d][q] * area / h_[d];
          fT -= g * kT * (T[cp] - T[cm]);
          fY -= g * kY * (Y[cp] - Y[cm]);
          fT_d[q] = fT;
          fY_d[q] = fY;
        }
      }
    }
  }
  // Boundary faces with flow (outlet or inlet, one open cell inside), in face order: their
  // fluxes and the boundary sums (one thread: the sums do not depend on the thread count).
  for (const auto& [d, q] : scratch.boundary) {
    const std::size_t nx = static_cast<std::size_t>(n_[0] + (d == 0 ? 1 : 0));
    const std::size_t ny = static_cast<std::size_t>(n_[1] + (d == 1 ? 1 : 0));
    std::array<int, 3> f{static_cast<int>(q % nx), static_cast<int>((q / nx) % ny),
                         static_cast<int>(q / (nx * ny))};
    const double flux = F[d][q];
    const int m = f[d];
    const bool upper = (m == n_[d]);
    f[d] = upper ? m - 1 : m;
    const std::size_t ci = cell(f[0], f[1], f[2]);
    const bool inflow = upper ? flux < 0.0 : flux > 0.0;
    const bool inlet = inlet_U_[d][q] != 0.0;
    const double Tf = (inflow && inlet) ? setup_.inlet_temperature : T[ci];
    const double Yf = (inflow && inlet) ? setup_.inlet_vapour_fraction : Y[ci];
    const double fT = flux * Tf;
    const double fY = flux * Yf;
    scratch.fT[d][q] = fT;
    scratch.fY[d][q] = fY;
    const double sgn = upper ? 1.0 : -1.0;  // outward
    out.out_T += sgn * fT;
    out.out_Y += sgn * fY;
    if (inlet) {
      out.inlet_T -= sgn * flux * (Tf - t_ref);
      out.inlet_Y -= sgn * fY;
    } else {
      out.outlet_T += sgn * flux * (Tf - t_ref);
      out.outlet_Y += sgn * fY;
    }
  }
  // Per cell: what its faces bring (+ lower - upper, direction by direction, in the order the
  // single face loop summed them: bitwise that sum), then the sources.
  const double cT = vol / (rho * setup_.heat_capacity);
  const double cY = vol / rho;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_)
  for (int k = 0; k < n_[2]; ++k) {
    for (int j = 0; j < n_[1]; ++j) {
      for (int i = 0; i < n_[0]; ++i) {
        const std::size_t c = cell(i, j, k);
        if (!open_[c]) {  // no gas: nothing flows (an inlet face on it feeds the cell above)
          rT[c] = 0.0;
          rY[c] = 0.0;
          continue;
        }
        double a = 0.0, b = 0.0;
        for (int d = 0; d < 3; ++d) {
          std::array<int, 3> f{i, j, k};
          const std::size_t ql = face(d, f[0], f[1], f[2]);
          const bool wrap_hi = periodic_[d] && f[d] + 1 == n_[d];
          f[d] = wrap_hi ? 0 : f[d] + 1;
          const std::size_t qh = face(d, f[0], f[1], f[2]);
          auto has = [&](std::size_t q) {
            const auto t = face_type_[d][q];
            return t == kFaceUnknown || (t != kFaceAlias && F[d][q] != 0.0);
          };
          const bool hl = has(ql);
          const bool hh = has(qh);
          // The wrapped upper face (index 0) came first in the face loop.
          if (wrap_hi && hh) {
            a -= scratch.fT[d][qh];
            b -= scratch.fY[d][qh];
          }
          if (hl) {
            a += scratch.fT[d][ql];
            b += scratch.fY[d][ql];
          }
          if (!wrap_hi && hh) {
            a -= scratch.fT[d][qh];
            b -= scratch.fY[d][qh];
          }
        }
        if (!heat_src_.empty()) a += heat_src_[c] * cT;
        if (!vap_src_.empty()) b += vap_src_[c] * cY;
        rT[c] = a;
        rY[c] = b;
      }
    }
  }
}

// One fluid substep of the scalars with the new face fluxes eps_f u A, which satisfy the
// discrete continuity of the projection. The transport's own gas fraction eps_sc is
// advanced by the same fluxes, eps_sc' = eps_sc - dt div F / V, so a uniform field stays
// uniform and the content changes by exactly sources - boundary outflow. SSP-RK2
// (Shu & Osher 1988, J. Comput. Phys. 77:439) in m sub-cycles; m is chosen so that each
// forward-Euler stage is a convex combination of neighbour values: per cell,
// dt_s sum_f (|F_f| + D_f) / V <= min(eps) - |d eps_sc| over the sub-cycle (the van Leer
// correction keeps every neighbour coefficient within [0, |F_f|]: Sweby 1984, SIAM
// J. Numer. Anal. 21:995, psi <= 2 and psi/r <= 2), so T and Y stay within their bounds.
void FvSolver::transport(double dt) {
  const double vol = h_[0] * h_[1] * h_[2];
  const double rho = setup_.density;
  const double kmax =
      std::max(setup_.conductivity / (rho * setup_.heat_capacity), setup_.vapour_diffusivity);
  std::array<std::vector<double>, 3> F;
  for (int d = 0; d < 3; ++d) {
    const double area = vol / h_[d];
    F[d].resize(u_[d].size());
    for (std::size_t q = 0; q < u_[d].size(); ++q) F[d][q] = epsf_[d][q] * u_[d][q] * area;
  }
  std::vector<double> div(ncell_, 0.0);
  double mneed = 1.0;
  bool emptied = false;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (parallel_) \
    reduction(max                                                                  \
              : mneed) reduction(||                                                \
                                 : emptied)
  for (int k = 0; k < n_[2]; ++k) {
    for (int j = 0; j < n_[1]; ++j) {
      for (int i = 0; i < n_[0]; ++i) {
        const std::size_t c = cell(i, j, k);
        if (!open_[c]) continue;
        double sabs = 0.0;
        for (int d = 0; d < 3; ++d) {
          std::array<int, 3> f{i, j, k};
          const std::size_t qa = face(d, f[0], f[1], f[2]);
          f[d] += 1;
          const std::size_t qb = face(d, f[0], f[1], f[2]);
          div[c] += F[d][qb] - F[d][qa];
          sabs += std::abs(F[d][qa]) + std::abs(F[d][qb]);
          const double g = kmax * vol / (h_[d] * h_[d]);
          if (face_type_[d][qa] == kFaceUnknown) sabs += g * epsf_[d][qa];
          if (face_type_[d][qb] == kFaceUnknown || face_type_[d][qb] == kFaceAlias) {
            sabs += g * epsf_[d][qb];
          }
        }
        const double e0 = eps_sc_[c];
        const double e1 = e0 - dt * div[c] / vol;
        const double emin = std::min(e0, e1);
        if (!(emin > 0.0)) {
          emptied = true;  // thrown below (not from inside the parallel loop)
          continue;
        }
        mneed = std::max(mneed, (dt * sabs / vol + std::abs(e1 - e0)) / emin);
      }
    }
  }
  if (emptied) throw std::runtime_error("fv: scalar transport gas fraction <= 0");
  // Boundary faces with flow (inlets, outlets), in face order, for scalar_rates.
  ScalarScratch scratch;
  for (int d = 0; d < 3; ++d) {
    for (std::size_t q = 0; q < u_[d].size(); ++q) {
      const auto t = face_type_[d][q];
      if (t != kFaceUnknown && t != kFaceAlias && F[d][q] != 0.0)
        scratch.boundary.emplace_back(d, q);
    }
  }
  const int m = static_cast<int>(std::min(1e6, std::ceil(mneed * (1.0 + 1e-12))));
  const double ds = dt / m;
  const double cT = rho * setup_.heat_capacity;
  std::vector<double> rT, rY, T1(ncell_), Y1(ncell_), e1(ncell_);
  BoundaryFlux b0, b1;
  double src_heat = 0.0, src_vap = 0.0;
  for (std::size_t c = 0; c < ncell_; ++c) {
    if (!open_[c]) continue;
    if (!heat_src_.empty()) src_heat += heat_src_[c];
    if (!vap_src_.empty()) src_vap += vap_src_[c];
  }
  std::vector<double> rT1, rY1;
  const long nc = static_cast<long>(ncell_);
  for (int s = 0; s < m; ++s) {
    scalar_rates(T_, Y_, F, rT, rY, b0, scratch);
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
    for (long cl = 0; cl < nc; ++cl) {
      const auto c = static_cast<std::size_t>(cl);
      if (!open_[c]) {
        T1[c] = T_[c];
        Y1[c] = Y_[c];
        e1[c] = eps_sc_[c];
        continue;
      }
      e1[c] = eps_sc_[c] - ds * div[c] / vol;
      T1[c] = (eps_sc_[c] * T_[c] + ds * rT[c] / vol) / e1[c];
      Y1[c] = (eps_sc_[c] * Y_[c] + ds * rY[c] / vol) / e1[c];
    }
    // Second stage: q^{n+1} = (q^n + q^(1) + ds R(phi^(1))) / 2.
    scalar_rates(T1, Y1, F, rT1, rY1, b1, scratch);
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_)
    for (long cl = 0; cl < nc; ++cl) {
      const auto c = static_cast<std::size_t>(cl);
      if (!open_[c]) continue;
      T_[c] = 0.5 * (eps_sc_[c] * T_[c] + e1[c] * T1[c] + ds * rT1[c] / vol) / e1[c];
      Y_[c] = 0.5 * (eps_sc_[c] * Y_[c] + e1[c] * Y1[c] + ds * rY1[c] / vol) / e1[c];
      eps_sc_[c] = e1[c];
    }
    balance_.heat_outflow += 0.5 * ds * (b0.out_T + b1.out_T) * cT;
    balance_.vapour_outflow += 0.5 * ds * (b0.out_Y + b1.out_Y) * rho;
    balance_.inlet_heat += 0.5 * ds * (b0.inlet_T + b1.inlet_T) * cT;
    balance_.outlet_heat += 0.5 * ds * (b0.outlet_T + b1.outlet_T) * cT;
    balance_.inlet_vapour += 0.5 * ds * (b0.inlet_Y + b1.inlet_Y) * rho;
    balance_.outlet_vapour += 0.5 * ds * (b0.outlet_Y + b1.outlet_Y) * rho;
    balance_.heat_source += ds * src_heat * vol;
    balance_.vapour_source += ds * src_vap * vol;
    ++balance_.scalar_substeps;
  }
  exchange(dt);
}

// Implicit gas-particle exchange over dt, split from the transport (Lie splitting: the
// transport of this substep first, then the exchange with the face fluxes off). Per open
// cell, with C = eps rho c_p (J m-3 K-1) and a, b the ScalarExchange coefficients,
//   C dT/dt = b - a T   has the exact solution   T(t) = T* + (T0 - T*) exp(-a t / C),
// T* = b/a. Its time mean over dt is  T-bar = T* + (T0 - T*) phi(x),  x = a dt / C,
// phi(x) = (1 - e^-x)/x (phi(0) = 1), and the heat the gas takes is exactly
//   Q = V dt (b - a T-bar),   T1 = T0 + Q / (C V),
// which is the exact solution for any a dt / C (no stability limit: a dense wet bed relaxes
// the gas in ~1 ms against a 2 ms coupling step, and T1 lands between T0 and T* whatever x).
// The same for the vapour with eps rho in place of C. The sensible enthalpy the vapour
// brings, e = e_b - e_a Y, is then added with the same Y-bar: E = V dt (e_b - e_a Y-bar).
// Every per-particle amount the coupler hands back is w hA (T_s - T-bar) dt (and likewise),
// so the particles' totals equal Q, the vapour and E to round-off.
void FvSolver::exchange(double dt) {
  const ScalarExchange& x = exchange_;
  const bool heat = !x.heat_implicit.empty();
  const bool vap = !x.vapour_implicit.empty();
  if (!heat && !vap) return;
  const double vol = h_[0] * h_[1] * h_[2];
  const double rho = setup_.density;
  const double cp = setup_.heat_capacity;
  auto relax = [dt](double y0, double a, double b, double cap, double& mean) {
    // Returns b - a mean (the source, per m3) and sets the time mean.
    if (!(a > 0.0)) {
      mean = y0;
      return b;
    }
    const double r = a * dt / cap;
    const double phi = r > 1e-12 ? -std::expm1(-r) / r : 1.0 - 0.5 * r;
    const double star = b / a;
    mean = star + (y0 - star) * phi;
    return b - a * mean;
  };
  double q_sum = 0.0, s_sum = 0.0;
  for (std::size_t c = 0; c < ncell_; ++c) {
    if (!open_[c]) {
      // No exchange in a solid cell (set_scalar_exchange refuses coefficients there); its
      // means are its own (constant) values, not 0 K.
      exch_T_sum_[c] += dt * T_[c];
      exch_Y_sum_[c] += dt * Y_[c];
      continue;
    }
    const double e = eps_sc_[c];
    double t_mean = T_[c], y_mean = Y_[c];
    double q = 0.0, sv = 0.0;
    if (vap) {
      sv = relax(Y_[c], x.vapour_implicit[c], x.vapour_explicit[c], e * rho, y_mean);
      Y_[c] += dt * sv / (e * rho);
    }
    if (heat) {
      q = relax(T_[c], x.heat_implicit[c], x.heat_explicit[c], e * rho * cp, t_mean);
    }
    if (vap && !x.enthalpy_implicit.empty()) {
      q += x.enthalpy_explicit[c] - x.enthalpy_implicit[c] * y_mean;
    }
    T_[c] += dt * q / (e * rho * cp);
    exch_T_sum_[c] += dt * t_mean;
    exch_Y_sum_[c] += dt * y_mean;
    q_sum += q;
    s_sum += sv;
  }
  exch_time_ += dt;
  balance_.exchange_heat += dt * q_sum * vol;
  balance_.exchange_vapour += dt * s_sum * vol;
}

}  // namespace wurster::cfd
