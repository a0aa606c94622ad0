// FvSolver, topology: cell and face geometry, the blocked cells and faces, the faces of the
// fast momentum stencil and the true wall distances, the inlets, face gas fractions and
// the periodic alias faces.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fv_internal.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

using namespace fv_detail;

// Positions are the whole grid's: plane k of this solver is plane window_.lo + k.
Point3 FvSolver::cell_centre(std::size_t c) const {
  auto idx = cell_ijk(c);
  idx[2] += window_.lo;
  Point3 x{};
  for (int d = 0; d < 3; ++d) {
    x[d] = setup_.lower[d] + (static_cast<double>(idx[d]) + 0.5) * h_[d];
  }
  return x;
}

Point3 FvSolver::face_centre(int d, std::size_t q) const {
  auto idx = face_ijk(d, q);
  idx[2] += window_.lo;
  Point3 x{};
  for (int e = 0; e < 3; ++e) {
    const double off = (e == d) ? 0.0 : 0.5;
    x[e] = setup_.lower[e] + (static_cast<double>(idx[e]) + off) * h_[e];
  }
  return x;
}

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
    auto& type = face_type_[d];
    // One thread: BlockingGeometry need not be thread-safe.
    for_each_face(
        d,
        [&](std::size_t q, const std::array<int, 3>& f) {
          const int m = f[d];
          if (d == 2 && ((m == 0 && window_.lo > 0) || (m == n_[d] && !top_of_grid_))) {
            type[q] = kFaceFixed;  // the edge of the planes held at a cut: a ghost face
            return;
          }
          if (periodic_[d] && m == n_[d]) {
            type[q] = kFaceAlias;
            return;
          }
          if (!periodic_[d] && (m == 0 || m == n_[d])) {
            const int side = 2 * d + (m == n_[d] ? 1 : 0);
            std::array<int, 3> ci = f;
            ci[d] = (m == 0) ? 0 : n_[d] - 1;
            const bool open = open_[cell(ci[0], ci[1], ci[2])] != 0;
            type[q] = (open && setup_.sides[side] == SideType::kOutlet) ? kFaceOutlet : kFaceFixed;
            return;
          }
          const FaceCells fc = face_cells(d, f);
          bool blocked = open_[fc.m] == 0 || open_[fc.p] == 0;
          const bool wrapped = periodic_[d] && m == 0;
          if (!blocked && setup_.blocking && !wrapped) {
            blocked = setup_.blocking->blocks_segment(cell_centre(fc.m), cell_centre(fc.p));
          }
          type[q] = blocked ? kFaceFixed : kFaceUnknown;
        },
        false, true);  // every plane held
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
    // Each slab takes the faces of its own planes (owned_face); the area is the count over
    // the ranks times one face's area, added face by face as one process does (bitwise).
    std::vector<std::size_t> faces;
    const double face_area = in.on_solid_surface ? h_[0] * h_[1] : h_[e1] * h_[e2];
    if (in.on_solid_surface) {
      if (in.side != 4) {
        throw std::invalid_argument("fv: inlet " + std::to_string(ip) +
                                    ": on_solid_surface needs side 4 (upward-facing surfaces)");
      }
      for (int k = own_lo_; k < own_hi_; ++k) {  // plane 0 of a slab above a cut is a ghost
        for (int j = 0; j < n_[1]; ++j) {
          for (int i = 0; i < n_[0]; ++i) {
            const std::size_t q = face(2, i, j, k);
            if (taken[2][q] || !open_[cell(i, j, k)]) continue;
            if (k > 0 && open_[cell(i, j, k - 1)]) continue;
            const auto x = face_centre(2, q);
            const double r = std::hypot(x[0] - in.centre[0], x[1] - in.centre[1]);
            if (r < in.inner_radius || r >= in.outer_radius || x[2] > in.z_max) continue;
            faces.push_back(q);
          }
        }
      }
    }
    for (std::size_t q = 0; q < u_[d].size() && !in.on_solid_surface; ++q) {
      const auto x = face_centre(d, q);
      std::array<int, 3> ci = face_ijk(d, q);
      if (ci[d] != m || taken[d][q] || !owned_face(d, ci[2])) continue;
      ci[d] = (m == 0) ? 0 : n_[d] - 1;
      if (!open_[cell(ci[0], ci[1], ci[2])]) continue;
      const double r = std::hypot(x[e1] - in.centre[0], x[e2] - in.centre[1]);
      if (r < in.inner_radius || r >= in.outer_radius) continue;
      faces.push_back(q);
    }
    double count = static_cast<double>(faces.size());
    sum_over_ranks(std::span<double>(&count, 1));
    double area = 0.0;
    for (double f = 0.0; f < count; f += 1.0) area += face_area;
    inlet_area_.push_back(area);
    inlet_faces_.push_back(faces);
    if (count == 0.0) {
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
  if (inlet_area_[i] == 0.0) {  // no face on any slab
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
  // Every rank sets every inlet's flow (collective): the ghost copies of a closed inlet.
  if (flow_rate == 0.0) exchange_faces(u_);
}

double FvSolver::inflow() const {
  double q = 0.0;
  for (int d = 0; d < 3; ++d) {
    const int e1 = (d + 1) % 3;
    const int e2 = (d + 2) % 3;
    for (std::size_t f = 0; f < u_[d].size(); ++f) {
      if (inlet_U_[d][f] == 0.0) continue;
      // Into the domain: along +d when the cell on the upper side is the open one.
      const auto up = face_ijk(d, f);
      const bool upper_open = up[d] < n_[d] && open_[cell(up[0], up[1], up[2])] != 0;
      const double sign = upper_open ? 1.0 : -1.0;
      q += sign * inlet_scale_ * inlet_U_[d][f] * h_[e1] * h_[e2];
    }
  }
  sum_over_ranks(std::span<double>(&q, 1));  // each slab's own inlet faces
  return q;
}

void FvSolver::face_eps(const std::vector<double>& eps,
                        std::array<std::vector<double>, 3>& out) const {
  for (int d = 0; d < 3; ++d) {
    out[d].resize(u_[d].size());  // every face written below
    auto& o = out[d];
    for_each_face(
        d,
        [&](std::size_t q, const std::array<int, 3>& f) {
          // The mean over the open cells either side (1 with none).
          const FaceCells fc = face_cells(d, f);
          double sum = 0.0;
          int cnt = 0;
          if (fc.has_m && open_[fc.m]) {
            sum += eps[fc.m];
            ++cnt;
          }
          if (fc.has_p && open_[fc.p]) {
            sum += eps[fc.p];
            ++cnt;
          }
          o[q] = cnt > 0 ? sum / cnt : 1.0;
        },
        true, true);  // every plane held: the ghost faces' gas fraction is read at cuts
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
    auto& u = u_[d];
    for_each_face(
        d,
        [&](std::size_t q, std::array<int, 3> f) {
          if (f[d] != n_[d]) return;
          f[d] = 0;
          u[q] = u[face(d, f)];
        },
        false, true);  // every plane held
  }
}

void FvSolver::set_gas_fraction(const std::vector<double>& eps) {
  if (eps.size() != ncell_) throw std::invalid_argument("fv: gas fraction size != cells");
  for (std::size_t c = 0; c < ncell_; ++c) eps_[c] = open_[c] ? eps[c] : 1.0;
  eps_sc_ = eps_;
  face_eps(eps_, epsf_);
  apply_inlets(eps_);
  exchange_faces(u_);  // the ghost planes' inlet faces
  reset_history();
}

void FvSolver::apply_inlets(const std::vector<double>& eps) {
  std::array<std::vector<double>, 3> ef;
  face_eps(eps, ef);
  apply_inlets_faces(ef);
}

void FvSolver::apply_inlets_faces(const std::array<std::vector<double>, 3>& ef) {
  // The inlets' own faces only (no face is in two inlets; inlet_U_ is 0 on every other).
  for (std::size_t i = 0; i < inlet_faces_.size(); ++i) {
    const auto d = static_cast<std::size_t>(setup_.inlets[i].side / 2);
    for (const auto q : inlet_faces_[i]) {
      if (inlet_U_[d][q] != 0.0) u_[d][q] = inlet_scale_ * inlet_U_[d][q] / ef[d][q];
    }
  }
}

// Faces whose whole momentum stencil lies inside the box (no wrap), with no wall or
// blocked face among the tangential faces that transport across its edges: there every
// branch of momentum_flux_balance takes its interior case, and momentum_flux_regular
// evaluates the same expressions in the same order from precomputed strides (bitwise the
// same result, several times faster), the jets' eddy viscosity included.
// The other solved faces (walls, blocked cells, box sides, outlets near) keep their resolved
// stencil (momentum_stencil), evaluated by the same arithmetic as the general routine.
void FvSolver::build_regular() {
  for (int d = 0; d < 3; ++d) {
    regular_[d].assign(u_[d].size(), 0);
    stencil_of_[d].assign(u_[d].size(), -1);
    stencils_[d].clear();
    for_each_face(
        d,
        [&](std::size_t q, const std::array<int, 3>& f) {
          if (!solved(face_type_[d][q])) return;
          const bool ok = face_type_[d][q] == kFaceUnknown && regular_stencil(d, f);
          regular_[d][q] = ok ? 1 : 0;
          if (ok) return;
          if (face_type_[d][q] == kFaceUnknown && setup_.wall_distance_correction &&
              setup_.blocking) {
            record_wall_fractions(d, q, f);
          }
          stencil_of_[d][q] = static_cast<std::int32_t>(stencils_[d].size());
          stencils_[d].push_back(momentum_stencil(d, f));
        },
        false, true);  // every plane held
  }
}

// True when the stencil of momentum_flux_regular fits the d-face at f: two faces along d
// and two along each tangential direction inside the box, and no fixed face among the
// tangential faces that transport across its four edges.
bool FvSolver::regular_stencil(int d, const std::array<int, 3>& f) const {
  bool ok = f[d] >= 2 && f[d] <= n_[d] - 2;
  for (int e = 0; e < 3 && ok; ++e) {
    if (e == d) continue;
    ok = f[e] >= 2 && f[e] <= n_[e] - 3;
    for (int s = 0; s < 2 && ok; ++s) {
      for (int t = 0; t < 2 && ok; ++t) {
        std::array<int, 3> g = f;
        g[d] = f[d] - 1 + t;
        g[e] = f[e] + s;
        ok = face_type_[e][face(e, g)] != kFaceFixed;
      }
    }
  }
  return ok;
}

// The tangential edges of d-face q (at f) where momentum_flux_balance sees a wall and the
// solid's surface is not on the staircase: the true distance, in wall_frac_.
void FvSolver::record_wall_fractions(int d, std::size_t q, const std::array<int, 3>& f) {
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
        if (face_type_[e][face(e, g)] == kFaceFixed) wall = true;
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

}  // namespace wurster::cfd
