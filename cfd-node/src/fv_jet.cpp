// FvSolver, sub-grid jets (docs/models/atomization-jet.md): the eddy-viscosity region and
// the momentum source of each nozzle.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fv_internal.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

using namespace fv_detail;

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

}  // namespace wurster::cfd
