// FvSolver, momentum: the explicit convective and viscous terms of every face (the general
// routine and the fast interior stencil).
#include <array>

#include "fv_internal.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

using namespace fv_detail;

long FvSolver::face_at(int d, std::array<long, 3> f) const {
  for (int e = 0; e < 3; ++e) {
    if (periodic_[e]) {
      f[e] = wrap(e, f[e]);
    } else {
      const long hi = (e == d) ? n_[e] : n_[e] - 1;
      if (f[e] < 0 || f[e] > hi) return -1;
    }
  }
  return static_cast<long>(
      face(d, static_cast<int>(f[0]), static_cast<int>(f[1]), static_cast<int>(f[2])));
}

double FvSolver::momentum_flux_balance(int d, const std::array<int, 3>& f,
                                       double* wall_implicit) const {
  return stencil_flux_balance(d, momentum_stencil(d, f), wall_implicit);
}

// The stencil of the d-face at f (a solved face): which faces and cells the fluxes of
// stencil_flux_balance read. Normal direction: the cells either side along d, their two
// d-faces and the faces beyond (upwind); tangential e, side s: the two e-faces that
// transport across the edge (cells f[d]-1 and f[d] along d, e-face index f[e] + (s > 0)),
// the open cells around the edge, the neighbouring d-face along e and the faces beyond.
FvSolver::MomentumStencil FvSolver::momentum_stencil(int d, const std::array<int, 3>& f) const {
  MomentumStencil st;
  const std::array<long, 3> fl{f[0], f[1], f[2]};
  st.q = static_cast<std::int32_t>(face(d, f));
  auto i32 = [](auto v) { return static_cast<std::int32_t>(v); };
  for (int k = 0; k < 2; ++k) {
    StencilSide& sd = st.side[k];
    std::array<long, 3> c = fl;
    c[d] = k == 0 ? fl[d] - 1 : fl[d];
    if (!in_cells(d, c[d])) continue;  // outside the box (outlet face): ua stays -1
    std::array<long, 3> fa = c;        // lower d-face of that cell
    std::array<long, 3> fb = c;
    fb[d] += 1;  // upper d-face
    sd.ua = i32(face_at(d, fa));
    sd.ub = i32(face_at(d, fb));
    std::array<long, 3> cw = c;
    cw[d] = wrap(d, c[d]);
    sd.ic = i32(cell(static_cast<int>(cw[0]), static_cast<int>(cw[1]), static_cast<int>(cw[2])));
    sd.qa = i32(face(d, static_cast<int>(cw[0]), static_cast<int>(cw[1]), static_cast<int>(cw[2])));
    std::array<long, 3> cwb = cw;
    cwb[d] += 1;
    sd.qb =
        i32(face(d, static_cast<int>(cwb[0]), static_cast<int>(cwb[1]), static_cast<int>(cwb[2])));
    std::array<long, 3> g = fa;
    g[d] -= 1;
    sd.uu_a = i32(face_at(d, g));
    g = fb;
    g[d] += 1;
    sd.uu_b = i32(face_at(d, g));
  }
  int slot = 0;
  for (int e = 0; e < 3; ++e) {
    if (e == d) continue;
    for (int k = 0; k < 2; ++k, ++slot) {
      const int s = 2 * k - 1;
      StencilEdge& ed = st.edge[slot];
      bool wall = false;
      for (int t = 0; t < 2; ++t) {
        std::array<long, 3> g = fl;
        g[d] = fl[d] - 1 + t;
        g[e] = fl[e] + (s > 0 ? 1 : 0);
        if (!in_cells(d, g[d])) continue;
        const long qe = face_at(e, g);
        if (qe < 0) continue;
        if (face_type_[e][static_cast<std::size_t>(qe)] == kFaceFixed) wall = true;
        ed.qe[t] = i32(qe);
        for (int r = 0; r < 2; ++r) {
          std::array<long, 3> cc = g;
          cc[e] = g[e] - 1 + r;
          if (!in_cells(e, cc[e])) continue;
          for (int a = 0; a < 3; ++a) {
            if (periodic_[a]) cc[a] = wrap(a, cc[a]);
          }
          const std::size_t ic =
              cell(static_cast<int>(cc[0]), static_cast<int>(cc[1]), static_cast<int>(cc[2]));
          if (open_[ic]) ed.cell[ed.ncell++] = i32(ic);
        }
      }
      std::array<long, 3> nb = fl;
      nb[e] += s;
      ed.un = i32(face_at(d, nb));
      std::array<long, 3> g = fl;
      g[e] -= s;
      ed.up = i32(face_at(d, g));
      g = fl;
      g[e] += 2L * s;
      ed.down = i32(face_at(d, g));
      if (wall) {
        // No slip: u_d = the wall's velocity on the edge (zero except on a moving side of
        // the box, FvSetup::wall_velocity), half a cell away or at the curved wall's true
        // distance (wall_frac_), whose term in the face's own velocity is then implicit.
        ed.kind = kEdgeWall;
        const long ge = fl[e] + (s > 0 ? 1 : 0);
        if (!periodic_[e] && (ge == 0 || ge == n_[e])) {
          ed.uw = setup_.wall_velocity[2 * static_cast<std::size_t>(e) + (ge == 0 ? 0U : 1U)]
                                      [static_cast<std::size_t>(d)];
        }
        ed.dist = 0.5 * h_[e];
        if (!wall_frac_[d].empty()) {
          const int rank = (e < d ? e : e - 1);
          const auto it = wall_frac_[d].find(4 * face(d, f) +
                                             static_cast<std::size_t>(2 * rank + (s > 0 ? 1 : 0)));
          if (it != wall_frac_[d].end()) {
            ed.dist = it->second * h_[e];
            ed.implicit = true;
          }
        }
      } else if (ed.un < 0) {
        ed.kind = kEdgeOutlet;
      }
    }
  }
  return st;
}

// Net of convective and viscous fluxes over the control volume of the d-face of stencil
// st, per unit volume: N = -div(rho U u_d) + div(eps tau_d.), tau = mu (grad u + grad u^T)
// (docs/models/gas.md). With a curved wall at an edge (StencilEdge::implicit) and
// wall_implicit given, the wall term of the face's own velocity goes to *wall_implicit.
double FvSolver::stencil_flux_balance(int d, const MomentumStencil& st,
                                      double* wall_implicit) const {
  const double rho = setup_.density;
  const double mu = setup_.viscosity;
  const bool limited = setup_.convection == ConvectionScheme::kLimited;
  const double* u = u_[d].data();
  const double* ef = epsf_[d].data();
  const double uf = u[st.q];
  double net = 0.0;  // outflow of momentum per unit volume (convective - viscous)
  // Normal direction: the fluxes at the centres of the two cells either side of the face.
  for (int k = 0; k < 2; ++k) {
    const int s = 2 * k - 1;
    const StencilSide& sd = st.side[k];
    double conv = 0.0;
    double visc = 0.0;
    if (sd.ua >= 0) {
      const double ua = u[sd.ua];
      const double ub = u[sd.ub];
      const double Uc = 0.5 * (ef[sd.qa] * ua + ef[sd.qb] * ub);
      double uc = 0.5 * (ua + ub);
      if (limited) {
        if (Uc >= 0.0) {
          uc = sd.uu_a >= 0 ? van_leer_face(u[sd.uu_a], ua, ub) : ua;
        } else {
          uc = sd.uu_b >= 0 ? van_leer_face(u[sd.uu_b], ub, ua) : ub;
        }
      }
      conv = rho * Uc * uc;
      const double mu_c = mu_t_.empty() ? mu : mu + mu_t_[sd.ic];  // + the jets' eddy viscosity
      visc = 2.0 * mu_c * eps_[sd.ic] * (ub - ua) / h_[d];
    } else {
      // Outside the box (outlet face): zero normal gradient.
      conv = rho * ef[st.q] * uf * uf;
    }
    net += s * (conv - visc) / h_[d];
  }
  // Tangential directions: fluxes at the edges between this face and its neighbours.
  int slot = 0;
  for (int e = 0; e < 3; ++e) {
    if (e == d) continue;
    const double* ue = u_[e].data();
    const double* efe = epsf_[e].data();
    for (int k = 0; k < 2; ++k, ++slot) {
      const int s = 2 * k - 1;
      const StencilEdge& ed = st.edge[slot];
      // Mean superficial velocity across the edge, gas fraction and viscosity around it.
      double Ue = 0.0;
      double uev[2] = {0.0, 0.0};
      int nU = 0;
      for (int t = 0; t < 2; ++t) {
        if (ed.qe[t] < 0) continue;
        uev[t] = ue[ed.qe[t]];
        Ue += efe[ed.qe[t]] * uev[t];
        ++nU;
      }
      if (nU > 0) Ue /= nU;
      double eps_sum = 0.0;
      double mut_sum = 0.0;
      for (int r = 0; r < ed.ncell; ++r) {
        eps_sum += eps_[static_cast<std::size_t>(ed.cell[r])];
        if (!mu_t_.empty()) mut_sum += mu_t_[static_cast<std::size_t>(ed.cell[r])];
      }
      const int ncell = ed.ncell;
      const double eps_e = ncell > 0 ? eps_sum / ncell : 1.0;
      const double mu_e = ncell > 0 ? mu + mut_sum / ncell : mu;  // molecular + jets' eddy
      const double dued = (ed.qe[0] >= 0 && ed.qe[1] >= 0) ? (uev[1] - uev[0]) / h_[d] : 0.0;
      double conv = 0.0;
      double grad = 0.0;  // d u_d / d x_e at the edge
      if (ed.kind == kEdgeWall) {
        if (ed.implicit && wall_implicit != nullptr) {
          // -mu eps_e u_d / (dist h_e), the face's own velocity, goes to the implicit
          // side (FvSolver::step); only the wall's velocity stays explicit.
          *wall_implicit += mu_e * eps_e / (ed.dist * h_[e]);
          grad = s * ed.uw / ed.dist;
        } else {
          grad = s * (ed.uw - uf) / ed.dist;
        }
      } else if (ed.kind == kEdgeOutlet) {
        // Beyond an outlet side: zero gradient.
        conv = rho * Ue * uf;
      } else {
        const double un = u[ed.un];
        double uedge = 0.5 * (uf + un);
        if (limited) {
          if (Ue * s >= 0.0) {
            uedge = ed.up >= 0 ? van_leer_face(u[ed.up], uf, un) : uf;
          } else {
            uedge = ed.down >= 0 ? van_leer_face(u[ed.down], un, uf) : un;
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
                              : van_leer_face(u[qi + 2L * s * se], un, uf);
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
    out[d].resize(u_[d].size());  // every face written below (0 where not solved)
    double* imp = nullptr;
    if (wall_implicit != nullptr) {
      (*wall_implicit)[d].resize(wall_frac_[d].empty() ? 0 : u_[d].size());
      if (!wall_frac_[d].empty()) imp = (*wall_implicit)[d].data();
    }
    auto& o = out[d];
    for_each_face(d, [&](std::size_t q, const std::array<int, 3>& f) {
      if (imp != nullptr) imp[q] = 0.0;  // summed into by momentum_flux_balance
      if (!solved(face_type_[d][q])) {
        o[q] = 0.0;
        return;
      }
      double* wq = imp != nullptr ? imp + q : nullptr;
      if (!setup_.momentum_fast_path) {
        o[q] = momentum_flux_balance(d, f, wq);
      } else if (regular_[d][q]) {
        o[q] = momentum_flux_regular(d, f);
      } else {
        o[q] =
            stencil_flux_balance(d, stencils_[d][static_cast<std::size_t>(stencil_of_[d][q])], wq);
      }
    });
  }
}

// The momentum half of FvSolver::step: explicit terms and face gas fractions, the inlets
// and jets at the new time, then the predicted velocity u* of every solved face (BDF2 with
// the pressure of the last step, drag point-implicit) and its projection coefficient.
void FvSolver::predict_momentum(double dt, const Bdf2& bdf, const std::vector<double>& eps1,
                                const FvStepInput& in, StepFaces& sf) {
  const std::vector<double>& beta = in.drag_implicit;
  const std::vector<double>& f_explicit = in.drag_explicit;
  explicit_terms(sf.N, &sf.wimp);
  face_eps(eps1, sf.ef1);
  for (int d = 0; d < 3; ++d) {
    sf.U_n[d].resize(u_[d].size());
    for_each_index(u_[d].size(), threads_, parallel_,
                   [&](std::size_t q) { sf.U_n[d][q] = epsf_[d][q] * u_[d][q]; });
  }
  inlet_scale_ = setup_.inlet_ramp.scale(time_ + dt);
  update_jet_force();  // on the fields explicit_terms saw, before the inlets are renewed
  apply_inlets_faces(sf.ef1);
  const double rho = setup_.density;
  // Predictor, face by face.
  for (int d = 0; d < 3; ++d) {
    sf.coef[d].resize(u_[d].size());  // every face written below (0 where not solved)
    const auto& ef1 = sf.ef1[d];
    const auto& wimp = sf.wimp[d];
    for_each_face(d, [&](std::size_t q, const std::array<int, 3>& f) {
      if (!solved(face_type_[d][q])) {
        sf.coef[d][q] = 0.0;
        return;
      }
      const FaceCells fc = face_cells(d, f);
      const std::size_t im = fc.m;
      const std::size_t ip = fc.p;
      double grad_p = 0.0;
      double b = 0.0;
      double fx = 0.0;
      if (fc.has_m && fc.has_p) {
        grad_p = (p_[ip] - p_[im]) / h_[d];
        if (!beta.empty()) {
          b = setup_.flux_consistent_drag
                  ? 0.5 * ef1[q] * (beta[im] / eps1[im] + beta[ip] / eps1[ip])
                  : 0.5 * (beta[im] + beta[ip]);
        }
        if (!f_explicit.empty()) fx = 0.5 * (f_explicit[3 * im + d] + f_explicit[3 * ip + d]);
      } else {
        const std::size_t ic = fc.has_m ? im : ip;
        const double pout = outlet_pressure(face_centre(d, q));
        grad_p = fc.has_m ? (pout - p_[ic]) / (0.5 * h_[d]) : (p_[ic] - pout) / (0.5 * h_[d]);
        if (!beta.empty())
          b = setup_.flux_consistent_drag ? ef1[q] * beta[ic] / eps1[ic] : beta[ic];
        if (!f_explicit.empty()) fx = f_explicit[3 * ic + d];
      }
      if (d == 2 && !jet_force_.empty()) fx += jet_force_[q];
      const double e1 = ef1[q];
      const double a = bdf.a0 * e1 * rho / dt + b + (wimp.empty() ? 0.0 : wimp[q]);
      const double rhs = -(bdf.a1 * sf.U_n[d][q] + bdf.a2 * U_old_[d][q]) * rho / dt - e1 * grad_p +
                         e1 * rho * setup_.gravity[d] + fx + bdf.x0 * sf.N[d][q] +
                         bdf.x1 * N_old_[d][q];
      u_[d][q] = rhs / a;
      sf.coef[d][q] = e1 / a;
    });
  }
  sync_periodic_faces();
}

// The hydrostatic pressure of the outlet at x (rho g . (x - outlet centre), periodic
// directions left out): the pressure beyond a boundary face.
double FvSolver::outlet_pressure(const Point3& x) const {
  double pout = 0.0;
  for (int e = 0; e < 3; ++e) {
    if (!periodic_[e]) pout += setup_.density * setup_.gravity[e] * (x[e] - outlet_ref_[e]);
  }
  return pout;
}

}  // namespace wurster::cfd
