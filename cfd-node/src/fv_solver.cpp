// FvSolver: construction and the time step (advance, step), the driver of the parts in
// fv_topology.cpp (grid, blocked cells and faces, inlets), fv_jet.cpp (sub-grid jets),
// fv_momentum.cpp (explicit terms, predictor), fv_projection.cpp (pressure), fv_scalars.cpp
// (T and Y transport, contents) and fv_exchange.cpp (what the particles see and exchange).
#include "wurster/cfd/fv_solver.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "fv_internal.hpp"

namespace wurster::cfd {

using namespace fv_detail;

FvSolver::FvSolver(FvSetup setup) : setup_(std::move(setup)) {
  for (int d = 0; d < 3; ++d) {
    n_[d] = setup_.cells[d];
    if (n_[d] < 1) throw std::invalid_argument("fv: cells must be >= 1 in every direction");
    if (!(setup_.upper[d] > setup_.lower[d])) {
      throw std::invalid_argument("fv: upper corner must exceed the lower corner");
    }
    h_[d] = (setup_.upper[d] - setup_.lower[d]) / static_cast<double>(n_[d]);
    const bool lo = setup_.sides[2 * static_cast<std::size_t>(d)] == SideType::kPeriodic;
    const bool hi = setup_.sides[2 * static_cast<std::size_t>(d) + 1] == SideType::kPeriodic;
    if (lo != hi) throw std::invalid_argument("fv: a periodic side needs a periodic opposite side");
    periodic_[d] = lo;
  }
  set_window();  // the planes held: n_[2] from here on is theirs (the whole grid without slabs)
  if (!(setup_.density > 0.0) || !(setup_.viscosity >= 0.0)) {
    throw std::invalid_argument("fv: density must be > 0 and viscosity >= 0");
  }
  ncell_ = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
  threads_ = setup_.threads > 0 ? setup_.threads : omp_get_num_procs();
  parallel_ =
      threads_ > 1 && ncell_ >= static_cast<std::size_t>(std::max(0, setup_.parallel_min_cells));
  if (parallel_) fv_detail::Team::shared(threads_).set_poll(setup_.thread_poll_ns);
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
  exchange_faces(u_);  // the inlet velocities of the ghost planes
  reset_history();
  build_regular();
  if (setup_.transport_scalars && (!(setup_.heat_capacity > 0.0) || !(setup_.conductivity >= 0.0) ||
                                   !(setup_.vapour_diffusivity >= 0.0))) {
    throw std::invalid_argument("fv: heat capacity must be > 0, conductivity and D_AB >= 0");
  }
  T_.assign(ncell_, setup_.initial_temperature);
  Y_.assign(ncell_, setup_.initial_vapour_fraction);
  eps_sc_ = eps_;
}

double FvSolver::max_stable_dt() const {
  // The largest speed of each direction: over the planes held (ghosts are copies of their
  // owners' values), then over the ranks; max is exact, so the step is one process's.
  std::array<double, 3> umax{};
  for (int d = 0; d < 3; ++d) {
    for (const double v : u_[d]) umax[d] = std::max(umax[d], std::abs(v));
  }
  max_over_ranks(umax);
  double rate = 0.0;
  for (int d = 0; d < 3; ++d) rate += umax[d] / h_[d];
  const double hmin = std::min({h_[0], h_[1], h_[2]});
  double mu_max = setup_.viscosity;
  for (const double m : mu_t_) mu_max = std::max(mu_max, setup_.viscosity + m);
  const double nu = mu_max / setup_.density;
  double dt = std::numeric_limits<double>::infinity();
  if (rate > 0.0) dt = setup_.courant / rate;
  if (nu > 0.0) dt = std::min(dt, setup_.diffusion_number * hmin * hmin / nu);
  return dt;
}

FvStats FvSolver::advance(double dt, const FvStepInput& in) {
  if (!(dt > 0.0)) throw std::invalid_argument("fv: advance needs dt > 0");
  const auto t_start = Clock::now();
  check_step_input(in);
  const double in_steps0 = phase_s_[0] + phase_s_[1] + phase_s_[2] + phase_s_[3];
  if (setup_.transport_scalars) reset_exchange_means();
  const double dt_max = max_stable_dt();
  const auto n = static_cast<long>(std::max(1.0, std::ceil(dt / dt_max * (1.0 - 1e-12))));
  const double sub = dt / static_cast<double>(n);
  const std::vector<double>& eps_end = in.gas_fraction;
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
    const FvStats st = step_once(sub, *e, in);
    total.substeps += 1;
    total.pressure_iterations += st.pressure_iterations;
    total.max_pressure_iterations =
        std::max(total.max_pressure_iterations, st.max_pressure_iterations);
    total.pressure_error = std::max(total.pressure_error, st.pressure_error);
    total.mass_residual = std::max(total.mass_residual, st.mass_residual);
    total.dt = sub;
  }
  // What advance() itself spent around its steps (input checks, substep choice, eps
  // interpolation).
  const double in_steps = phase_s_[0] + phase_s_[1] + phase_s_[2] + phase_s_[3] - in_steps0;
  phase_s_[3] += std::max(0.0, seconds_since(t_start) - in_steps);
  return total;
}

FvStats FvSolver::step(double dt, const FvStepInput& in) {
  if (!(dt > 0.0)) throw std::invalid_argument("fv: step needs dt > 0");
  const auto t_start = Clock::now();
  check_step_input(in);
  if (setup_.transport_scalars) reset_exchange_means();
  phase_s_[3] += seconds_since(t_start);
  return step_once(dt, in.gas_fraction, in);
}

// Sizes of every input, and the exchange coefficients: in pairs, >= 0, none in a solid cell.
void FvSolver::check_step_input(const FvStepInput& in) const {
  auto size = [&](const std::vector<double>& v, std::size_t per_cell, const char* what) {
    if (!v.empty() && v.size() != per_cell * ncell_) {
      throw std::invalid_argument("fv: " + std::string(what) + ": " + std::to_string(v.size()) +
                                  " values, expected " + std::to_string(per_cell * ncell_) +
                                  (per_cell == 1 ? " (one per cell)" : " (3 per cell)"));
    }
  };
  size(in.gas_fraction, 1, "gas fraction");
  size(in.drag_implicit, 1, "implicit drag (beta)");
  size(in.drag_explicit, 3, "explicit drag");
  size(in.heat_source, 1, "heat source");
  size(in.vapour_source, 1, "vapour source");
  const ScalarExchange& x = in.exchange;
  for (const auto* v : {&x.heat_implicit, &x.heat_explicit, &x.vapour_implicit, &x.vapour_explicit,
                        &x.enthalpy_implicit, &x.enthalpy_explicit}) {
    size(*v, 1, "exchange coefficients");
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
}

std::vector<std::pair<std::string, double>> FvSolver::phase_seconds() const {
  return {{"momentum", phase_s_[0]},
          {"pressure", phase_s_[1]},
          {"scalars", phase_s_[2]},
          {"other", phase_s_[3]}};
}

// One step of dt to the gas fraction eps_new (empty: unchanged), inputs checked.
FvStats FvSolver::step_once(double dt, const std::vector<double>& eps_new, const FvStepInput& in) {
  const auto t_start = Clock::now();
  FvStats stats;
  // The work arrays of a step are members (scratch_, eps1_, ...): reused, not allocated and
  // zeroed on one thread every substep.
  std::vector<double>& eps1 = eps1_;
  eps1.resize(ncell_);
  const std::vector<double>& eps_src = eps_new.empty() ? eps_ : eps_new;
  for_each_index(ncell_, threads_, parallel_,
                 [&](std::size_t c) { eps1[c] = open_[c] ? eps_src[c] : 1.0; });
  // Variable-step BDF2: d y/dt ~ (a0 y^{n+1} + a1 y^n + a2 y^{n-1}) / dt, w = dt/dt_old;
  // explicit terms extrapolated as (1 + w) N^n - w N^{n-1}. First step: BDF1.
  Bdf2 bdf;
  if (have_history_) {
    const double w = dt / dt_old_;
    bdf.a0 = (1.0 + 2.0 * w) / (1.0 + w);
    bdf.a1 = -(1.0 + w);
    bdf.a2 = w * w / (1.0 + w);
    bdf.x0 = 1.0 + w;
    bdf.x1 = -w;
  }
  StepFaces& sf = scratch_;
  predict_momentum(dt, bdf, eps1, in, sf);
  exchange_faces(u_);  // u* of the ghost planes: the divergence at a cut reads the owner's
  const auto t_momentum = Clock::now();
  phase_s_[0] += std::chrono::duration<double>(t_momentum - t_start).count();
  const std::vector<double>& deps = project(dt, bdf, eps1, sf, stats);
  const auto t_pressure = Clock::now();
  phase_s_[1] += std::chrono::duration<double>(t_pressure - t_momentum).count();
  // History (swaps: the old arrays become the next step's work arrays).
  for (int d = 0; d < 3; ++d) {
    std::swap(U_old_[d], sf.U_n[d]);
    std::swap(N_old_[d], sf.N[d]);
    std::swap(epsf_[d], sf.ef1[d]);
  }
  std::swap(eps_old_, eps_);  // eps_old_ = eps^n
  std::swap(eps_, eps1);      // eps_ = eps^{n+1}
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
    transport(dt, in);
    phase_s_[2] += seconds_since(t_scalars);
  }
  return stats;
}

}  // namespace wurster::cfd
