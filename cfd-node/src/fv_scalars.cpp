// FvSolver, scalars: transport of the gas temperature and vapour fraction (SSP-RK2,
// van Leer), their sources, contents and balance terms.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "fv_internal.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

using namespace fv_detail;

double FvSolver::sensible_heat_content() const {
  const double vol = h_[0] * h_[1] * h_[2];
  double sum = 0.0;
  for (std::size_t c = owned_begin(); c < owned_end(); ++c) {
    if (open_[c]) sum += eps_sc_[c] * (T_[c] - setup_.enthalpy_reference_temperature);
  }
  sum_over_ranks(std::span<double>(&sum, 1));
  return sum * vol * setup_.density * setup_.heat_capacity;
}

double FvSolver::gas_mass() const {
  const double vol = h_[0] * h_[1] * h_[2];
  double sum = 0.0;
  for (std::size_t c = owned_begin(); c < owned_end(); ++c) {
    if (open_[c]) sum += eps_sc_[c];
  }
  sum_over_ranks(std::span<double>(&sum, 1));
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
  for (std::size_t c = owned_begin(); c < owned_end(); ++c) {
    if (open_[c]) sum += eps_sc_[c] * T_[c];
  }
  sum_over_ranks(std::span<double>(&sum, 1));
  return sum * vol * setup_.density * setup_.heat_capacity;
}

double FvSolver::vapour_content() const {
  const double vol = h_[0] * h_[1] * h_[2];
  double sum = 0.0;
  for (std::size_t c = owned_begin(); c < owned_end(); ++c) {
    if (open_[c]) sum += eps_sc_[c] * Y_[c];
  }
  sum_over_ranks(std::span<double>(&sum, 1));
  return sum * vol * setup_.density;
}

// Rates of change of eps phi V (units phi m3/s) of T and Y for face volume fluxes F (m3/s,
// along +d), and the net boundary outflow of phi (phi m3/s). Face values: upwind with the
// van Leer correction where the upwind-upwind cell is connected (van_leer_face), upwind
// at boundaries; inlet faces carry the inlet values; diffusion central between connected
// cells only (walls, blocked faces, inlets and outlets adiabatic / zero gradient).
void FvSolver::scalar_rates(const std::vector<double>& T, const std::vector<double>& Y,
                            const std::array<std::vector<double>, 3>& F, std::vector<double>& rT,
                            std::vector<double>& rY, BoundaryFlux& out, ScalarScratch& scratch,
                            const FvStepInput& in) const {
  rT.resize(ncell_);
  rY.resize(ncell_);
  out = BoundaryFlux{};
  for (int d = 0; d < 3; ++d) scalar_face_fluxes(d, T, Y, F, scratch);
  scalar_boundary_fluxes(T, Y, F, out, scratch);
  scalar_cell_rates(F, scratch, in, rT, rY);
}

// Fluxes of T and Y along +d through the interior d-faces (threaded, each face its own
// entry), into scratch.fT / fY.
void FvSolver::scalar_face_fluxes(int d, const std::vector<double>& T, const std::vector<double>& Y,
                                  const std::array<std::vector<double>, 3>& F,
                                  ScalarScratch& scratch) const {
  const double vol = h_[0] * h_[1] * h_[2];
  const double kT = setup_.conductivity / (setup_.density * setup_.heat_capacity);  // diffusivity
  const double kY = setup_.vapour_diffusivity;
  const double area = vol / h_[d];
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
    return face_type_[d][face(d, f)] == kFaceUnknown;
  };
  auto cell_at = [&](std::array<int, 3> f, int m) {
    f[d] = periodic_[d] ? static_cast<int>(wrap(d, m)) : m;
    return cell(f[0], f[1], f[2]);
  };
  for_each_face(d, [&](std::size_t q, const std::array<int, 3>& f) {
    if (face_type_[d][q] != kFaceUnknown) return;
    const int m = f[d];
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
  });
}

// Boundary faces with flow (outlet or inlet, one open cell inside), in face order: their
// fluxes and the boundary sums (one thread: the sums do not depend on the thread count).
void FvSolver::scalar_boundary_fluxes(const std::vector<double>& T, const std::vector<double>& Y,
                                      const std::array<std::vector<double>, 3>& F,
                                      BoundaryFlux& out, ScalarScratch& scratch) const {
  const double t_ref = setup_.enthalpy_reference_temperature;
  for (const auto& [d, q] : scratch.boundary) {
    std::array<int, 3> f = face_ijk(d, q);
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
}

// Per cell: what its faces bring (+ lower - upper, direction by direction, in the order the
// single face loop summed them: bitwise that sum), then the sources.
void FvSolver::scalar_cell_rates(const std::array<std::vector<double>, 3>& F,
                                 const ScalarScratch& scratch, const FvStepInput& in,
                                 std::vector<double>& rT, std::vector<double>& rY) const {
  const double vol = h_[0] * h_[1] * h_[2];
  const double rho = setup_.density;
  const double cT = vol / (rho * setup_.heat_capacity);
  const double cY = vol / rho;
  for_each_cell([&](std::size_t c, const std::array<int, 3>& fc) {
    if (!open_[c]) {  // no gas: nothing flows (an inlet face on it feeds the cell above)
      rT[c] = 0.0;
      rY[c] = 0.0;
      return;
    }
    double a = 0.0, b = 0.0;
    for (int d = 0; d < 3; ++d) {
      std::array<int, 3> f = fc;
      const std::size_t ql = face(d, f);
      const bool wrap_hi = periodic_[d] && f[d] + 1 == n_[d];
      f[d] = wrap_hi ? 0 : f[d] + 1;
      const std::size_t qh = face(d, f);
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
    if (!in.heat_source.empty()) a += in.heat_source[c] * cT;
    if (!in.vapour_source.empty()) b += in.vapour_source[c] * cY;
    rT[c] = a;
    rY[c] = b;
  });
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
void FvSolver::transport(double dt, const FvStepInput& in) {
  const double vol = h_[0] * h_[1] * h_[2];
  const double rho = setup_.density;
  std::array<std::vector<double>, 3> F;
  for (int d = 0; d < 3; ++d) {
    const double area = vol / h_[d];
    F[d].resize(u_[d].size());
    for (std::size_t q = 0; q < u_[d].size(); ++q) F[d][q] = epsf_[d][q] * u_[d][q] * area;
  }
  std::vector<double> div(ncell_, 0.0);
  const double mneed = scalar_cycles_needed(dt, F, div);
  // Boundary faces with flow (inlets, outlets), in face order, for scalar_rates: each
  // slab's own (a cut's edge face is fixed and may carry its owner's flow).
  ScalarScratch scratch;
  for (int d = 0; d < 3; ++d) {
    const std::size_t plane = u_[d].size() / static_cast<std::size_t>(n_[2] + (d == 2 ? 1 : 0));
    for (std::size_t q = 0; q < u_[d].size(); ++q) {
      const auto t = face_type_[d][q];
      if (t != kFaceUnknown && t != kFaceAlias && F[d][q] != 0.0 &&
          owned_face(d, static_cast<int>(q / plane)))
        scratch.boundary.emplace_back(d, q);
    }
  }
  const int m = static_cast<int>(std::min(1e6, std::ceil(mneed * (1.0 + 1e-12))));
  const double ds = dt / m;
  const double cT = rho * setup_.heat_capacity;
  std::vector<double> rT, rY, T1(ncell_), Y1(ncell_), e1(ncell_);
  BoundaryFlux b0, b1;
  double src[2] = {0.0, 0.0};  // heat, vapour
  for (std::size_t c = owned_begin(); c < owned_end(); ++c) {
    if (!open_[c]) continue;
    if (!in.heat_source.empty()) src[0] += in.heat_source[c];
    if (!in.vapour_source.empty()) src[1] += in.vapour_source[c];
  }
  sum_over_ranks(src);
  const double src_heat = src[0], src_vap = src[1];
  std::vector<double> rT1, rY1;
  for (int s = 0; s < m; ++s) {
    // The ghost planes: the upwind-upwind values of the limited fluxes across a cut.
    exchange_cells({&T_, &Y_, &eps_sc_});
    scalar_rates(T_, Y_, F, rT, rY, b0, scratch, in);
    for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
      if (!open_[c]) {
        T1[c] = T_[c];
        Y1[c] = Y_[c];
        e1[c] = eps_sc_[c];
        return;
      }
      e1[c] = eps_sc_[c] - ds * div[c] / vol;
      T1[c] = (eps_sc_[c] * T_[c] + ds * rT[c] / vol) / e1[c];
      Y1[c] = (eps_sc_[c] * Y_[c] + ds * rY[c] / vol) / e1[c];
    });
    // Second stage: q^{n+1} = (q^n + q^(1) + ds R(phi^(1))) / 2.
    exchange_cells({&T1, &Y1});
    scalar_rates(T1, Y1, F, rT1, rY1, b1, scratch, in);
    for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
      if (!open_[c]) return;
      T_[c] = 0.5 * (eps_sc_[c] * T_[c] + e1[c] * T1[c] + ds * rT1[c] / vol) / e1[c];
      Y_[c] = 0.5 * (eps_sc_[c] * Y_[c] + e1[c] * Y1[c] + ds * rY1[c] / vol) / e1[c];
      eps_sc_[c] = e1[c];
    });
    // Each slab's boundary faces, summed over the ranks.
    double bf[6] = {b0.out_T + b1.out_T,       b0.out_Y + b1.out_Y,     b0.inlet_T + b1.inlet_T,
                    b0.outlet_T + b1.outlet_T, b0.inlet_Y + b1.inlet_Y, b0.outlet_Y + b1.outlet_Y};
    sum_over_ranks(bf);
    balance_.heat_outflow += 0.5 * ds * bf[0] * cT;
    balance_.vapour_outflow += 0.5 * ds * bf[1] * rho;
    balance_.inlet_heat += 0.5 * ds * bf[2] * cT;
    balance_.outlet_heat += 0.5 * ds * bf[3] * cT;
    balance_.inlet_vapour += 0.5 * ds * bf[4] * rho;
    balance_.outlet_vapour += 0.5 * ds * bf[5] * rho;
    balance_.heat_source += ds * src_heat * vol;
    balance_.vapour_source += ds * src_vap * vol;
    ++balance_.scalar_substeps;
  }
  exchange(dt, in.exchange);
}

// The sub-cycles transport() needs over dt for bounded stages (at least 1; fractional: the
// caller rounds up) and div F per cell; throws when a cell's transported gas fraction
// would reach zero.
double FvSolver::scalar_cycles_needed(double dt, const std::array<std::vector<double>, 3>& F,
                                      std::vector<double>& div) const {
  const double vol = h_[0] * h_[1] * h_[2];
  const double kmax = std::max(setup_.conductivity / (setup_.density * setup_.heat_capacity),
                               setup_.vapour_diffusivity);
  std::atomic<bool> emptied{false};
  double worst = max_over_cells([&](std::size_t c, const std::array<int, 3>& f) {
    if (!open_[c] || !owned_plane(f[2])) return 0.0;  // each slab its own cells
    double sabs = 0.0;
    for (int d = 0; d < 3; ++d) {
      const std::size_t qa = face(d, f);
      const std::size_t qb = qa + static_cast<std::size_t>(fstride_[d][d]);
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
      emptied.store(true, std::memory_order_relaxed);  // thrown below, not from the loop
      return 0.0;
    }
    return (dt * sabs / vol + std::abs(e1 - e0)) / emin;
  });
  double flags[2] = {worst, emptied.load() ? 1.0 : 0.0};
  max_over_ranks(flags);  // every rank the same count of cycles (or the same throw)
  if (flags[1] != 0.0) throw std::runtime_error("fv: scalar transport gas fraction <= 0");
  worst = flags[0];
  return std::max(1.0, worst);
}

}  // namespace wurster::cfd
