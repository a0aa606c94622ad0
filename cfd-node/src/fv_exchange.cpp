// FvSolver, exchange with the particles: the cell-centred fields they see (velocity,
// pressure gradient) and the implicit heat and vapour exchange with its time means.
#include <cmath>
#include <stdexcept>
#include <string>

#include "fv_internal.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

using namespace fv_detail;

std::vector<double> FvSolver::superficial_velocity(int d) const {
  std::vector<double> out(u_[d].size());
  for (std::size_t q = 0; q < out.size(); ++q) out[q] = epsf_[d][q] * u_[d][q];
  return out;
}

std::vector<double> FvSolver::cell_velocity() const {
  std::vector<double> out(3 * ncell_, 0.0);
  for_each_cell([&](std::size_t c, const std::array<int, 3>& f) {
    if (!open_[c]) return;
    for (int d = 0; d < 3; ++d) {
      const std::size_t qa = face(d, f);
      const std::size_t qb = qa + static_cast<std::size_t>(fstride_[d][d]);
      out[3 * c + d] = setup_.flux_consistent_drag
                           ? 0.5 * (epsf_[d][qa] * u_[d][qa] + epsf_[d][qb] * u_[d][qb]) / eps_[c]
                           : 0.5 * (u_[d][qa] + u_[d][qb]);
    }
  });
  return out;
}

std::vector<double> FvSolver::cell_pressure_gradient() const {
  std::vector<double> out(3 * ncell_, 0.0);
  for_each_cell([&](std::size_t c, const std::array<int, 3>& fc) {
    if (!open_[c]) return;
    for (int d = 0; d < 3; ++d) {
      // The mean of the gradients on the cell's two d-faces that carry flow.
      double sum = 0.0;
      int cnt = 0;
      for (int s = 0; s < 2; ++s) {
        std::array<int, 3> f = fc;
        f[d] += s;
        const std::size_t q = face(d, f);
        if (face_type_[d][q] == kFaceFixed) continue;
        const FaceCells nb = face_cells(d, f);
        if (nb.has_m && nb.has_p) {
          sum += (p_[nb.p] - p_[nb.m]) / h_[d];
        } else {
          const double pout = outlet_pressure(face_centre(d, q));
          sum += nb.has_m ? (pout - p_[c]) / (0.5 * h_[d]) : (p_[c] - pout) / (0.5 * h_[d]);
        }
        ++cnt;
      }
      out[3 * c + d] = cnt > 0 ? sum / cnt : 0.0;
    }
  });
  return out;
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
void FvSolver::exchange(double dt, const ScalarExchange& x) {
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
      // No exchange in a solid cell (check_step_input refuses coefficients there); its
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
    if (c < owned_begin() || c >= owned_end()) continue;  // a ghost: its owner books it
    q_sum += q;
    s_sum += sv;
  }
  exch_time_ += dt;
  double sums[2] = {q_sum, s_sum};
  sum_over_ranks(sums);
  balance_.exchange_heat += dt * sums[0] * vol;
  balance_.exchange_vapour += dt * sums[1] * vol;
}

}  // namespace wurster::cfd
