// FvSolver, projection: the pressure equation and its solvers (geometric multigrid or
// Eigen CG), and the continuity residual.
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>

#include "fv_internal.hpp"
#include "wurster/cfd/fv_multigrid.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wurster::cfd {

using namespace fv_detail;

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

double FvSolver::continuity_residual(const std::vector<double>& deps_dt) const {
  // max over cells of |V D(eps)/Dt + sum_f A eps_f u_f . n|, with the current face eps.
  const double vol = h_[0] * h_[1] * h_[2];
  double worst = max_over_cells([&](std::size_t c, const std::array<int, 3>& f) {
    if (!open_[c] || !owned_plane(f[2])) return 0.0;
    double r = vol * deps_dt[c];
    for (int d = 0; d < 3; ++d) {
      const std::size_t qa = face(d, f);
      const std::size_t qb = qa + static_cast<std::size_t>(fstride_[d][d]);
      r += vol / h_[d] * (epsf_[d][qb] * u_[d][qb] - epsf_[d][qa] * u_[d][qa]);
    }
    return std::abs(r);
  });
  max_over_ranks(std::span<double>(&worst, 1));
  return worst;
}

void FvSolver::solve_pressure(const std::vector<double>& rhs,
                              const std::array<std::vector<double>, 3>& k, std::vector<double>& phi,
                              FvStats& stats) {
  // Made on first use (its type is complete in this file only).
  if (!pcache_) pcache_ = std::make_shared<PressureCache>();
  auto& pc = *pcache_;
  // The matrix (or hierarchy) is rebuilt only when the coefficients changed: compared with
  // those it was built from and copied over them in one threaded pass (exact: any thread
  // count finds the same).
  const std::size_t nk = k[0].size() + k[1].size() + k[2].size();
  bool changed = !pc.ready || pc.k.size() != nk;
  pc.k.resize(nk);
  const std::size_t n0 = k[0].size();
  const std::size_t n01 = n0 + k[1].size();
  const double* src[3] = {k[0].data(), k[1].data(), k[2].data()};
  double* kept = pc.k.data();
  const bool differ = any_index(nk, threads_, parallel_, [&](std::size_t q) {
    const double v = q < n0 ? src[0][q] : (q < n01 ? src[1][q - n0] : src[2][q - n01]);
    const bool d = kept[q] != v;
    kept[q] = v;
    return d;
  });
  changed = changed || differ;
  if (setup_.slabs) {  // a rebuild is collective (the outside solver's set_operator)
    double any = changed ? 1.0 : 0.0;
    max_over_ranks(std::span<double>(&any, 1));
    changed = any != 0.0;
  }
  PressureSolver* const outside = setup_.pressure_solver.get();
  const bool multigrid =
      outside == nullptr && setup_.preconditioner == PressurePreconditioner::kMultigrid;
  if (changed) {
    if (outside != nullptr) {
      outside->set_operator(n_, h_, periodic_, k, pinned_diagonal(k), open_);
    } else if (multigrid && pc.ready) {
      pc.mg.update(k, pinned_diagonal(k));  // same grid and solid cells: only the values
    } else if (multigrid) {
      pc.mg.setup(n_, periodic_, k, pinned_diagonal(k), open_, threads_,
                  static_cast<std::size_t>(std::max(0, setup_.parallel_min_cells)));
    } else {
      assemble_pressure_matrix(pc, k);
    }
    pc.ready = true;
  }
  if (multigrid || outside != nullptr) {
    solve_pressure_multigrid(pc, rhs, phi, stats);
  } else {
    solve_pressure_eigen(pc, rhs, phi, stats);
  }
}

// The multigrid's extra diagonal: without an outlet (pure Neumann/periodic) the first open
// cell is pinned with its own diagonal, as assemble_pressure_matrix does; else none.
std::vector<double> FvSolver::pinned_diagonal(const std::array<std::vector<double>, 3>& k) const {
  std::vector<double> extra(ncell_, 0.0);
  if (has_outlet_) return extra;
  // The grid's first open cell: on slabs, the least over the ranks of each one's first open
  // cell of its own planes, in grid numbering (exact in a double below 2^53 cells).
  const std::size_t plane = static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]);
  const std::size_t end = static_cast<std::size_t>(own_hi_) * plane;
  std::size_t c = static_cast<std::size_t>(own_lo_) * plane;
  while (c < end && !open_[c]) ++c;
  const std::size_t offset = static_cast<std::size_t>(window_.lo) * plane;
  double pinned = c < end ? static_cast<double>(c + offset) : 1e300;
  if (setup_.slabs) setup_.slabs->min(std::span<double>(&pinned, 1));
  if (c == end || static_cast<double>(c + offset) != pinned) return extra;
  double dsum = 0.0;
  for (int d = 0; d < 3; ++d) {
    std::array<int, 3> f = cell_ijk(c);
    dsum += k[d][face(d, f)];
    f[d] += 1;
    if (periodic_[d] && f[d] == n_[d]) f[d] = 0;
    dsum += k[d][face(d, f)];
  }
  extra[c] = dsum > 0.0 ? dsum : 1.0;
  return extra;
}

// Relative tolerance of the pressure solve for a right-hand side of norm bn, against the
// flux scale, so that a nearly converged flow (tiny rhs) is not solved to round-off every
// step: |r| <= tol * (|flux| + |V deps|).
double FvSolver::pressure_tolerance(double bn) const {
  double scale = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double area = h_[0] * h_[1] * h_[2] / h_[d];
    const std::size_t plane = u_[d].size() / static_cast<std::size_t>(n_[2] + (d == 2 ? 1 : 0));
    for (std::size_t q = 0; q < u_[d].size(); ++q) {
      if (!owned_face(d, static_cast<int>(q / plane))) continue;  // each face once over the ranks
      scale += (area * u_[d][q]) * (area * u_[d][q]);
    }
  }
  sum_over_ranks(std::span<double>(&scale, 1));
  scale = std::sqrt(scale);
  return std::min(0.1, std::max(setup_.pressure_tolerance, setup_.pressure_tolerance * scale / bn));
}

// The multigrid's path, also that of an outside solver (FvSetup::pressure_solver): the same
// right-hand side (closed cells zero, the mean removed without an outlet) and tolerance.
void FvSolver::solve_pressure_multigrid(PressureCache& pc, const std::vector<double>& rhs,
                                        std::vector<double>& phi, FvStats& stats) const {
  auto& b = pc.mg_b;
  auto& x = pc.mg_x;
  b.resize(ncell_);
  x.resize(ncell_);
  for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
    b[c] = open_[c] ? rhs[c] : 0.0;
    x[c] = 0.0;
  });
  // The mean over the open cells and the norm: over the own planes, summed over the ranks
  // (another order than one process's: round-off).
  const std::size_t plane = static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]);
  const std::size_t first = static_cast<std::size_t>(own_lo_) * plane;
  const std::size_t end = static_cast<std::size_t>(own_hi_) * plane;
  double mean = 0.0;
  double nopen = 0.0;
  for (std::size_t c = first; c < end && !has_outlet_; ++c) {
    if (!open_[c]) continue;
    mean += rhs[c];
    nopen += 1.0;
  }
  if (!has_outlet_ && setup_.slabs) {
    double both[2] = {mean, nopen};
    sum_over_ranks(both);
    mean = both[0];
    nopen = both[1];
  }
  if (!has_outlet_ && nopen > 0) {
    mean /= nopen;
    for (std::size_t c = 0; c < ncell_; ++c) {
      if (open_[c]) b[c] -= mean;
    }
  }
  double bn = 0.0;
  for (std::size_t c = first; c < end; ++c) bn += b[c] * b[c];
  sum_over_ranks(std::span<double>(&bn, 1));
  bn = std::sqrt(bn);
  stats.pressure_iterations = 0;
  stats.pressure_error = 0.0;
  if (bn > 0.0) {
    const double tol = pressure_tolerance(bn);
    if (setup_.pressure_solver) {
      const auto st = setup_.pressure_solver->solve(b, x, tol, setup_.pressure_max_iterations);
      stats.pressure_iterations = st.iterations;
      stats.pressure_error = st.relative_residual;
    } else {
      const auto st = pc.mg.solve(b, x, tol, setup_.pressure_max_iterations);
      stats.pressure_iterations = st.iterations;
      stats.pressure_error = st.relative_residual;
    }
  }
  stats.max_pressure_iterations = static_cast<int>(stats.pressure_iterations);
  for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
    if (open_[c]) phi[c] = x[c];
  });
}

// The pressure matrix of the open cells for Eigen's CG (7-point, symmetric), and its
// preconditioner.
void FvSolver::assemble_pressure_matrix(PressureCache& pc,
                                        const std::array<std::vector<double>, 3>& k) const {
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
    for_each_face(
        d,
        [&](std::size_t q, const std::array<int, 3>& f) {
          const double kv = k[d][q];
          if (kv == 0.0) return;
          const FaceCells fc = face_cells(d, f);
          const long rm = fc.has_m ? pc.row_of_cell[fc.m] : -1;
          const long rp = fc.has_p ? pc.row_of_cell[fc.p] : -1;
          if (rm >= 0 && rp >= 0) {
            if (rm == rp) return;  // periodic with one cell: no coupling
            diag[static_cast<std::size_t>(rm)] += kv;
            diag[static_cast<std::size_t>(rp)] += kv;
            trip.emplace_back(rm, rp, -kv);
            trip.emplace_back(rp, rm, -kv);
          } else {
            diag[static_cast<std::size_t>(rm >= 0 ? rm : rp)] += kv;  // outlet: phi = 0 outside
          }
        },
        false);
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
  if (setup_.preconditioner == PressurePreconditioner::kIncompleteCholesky) {
    pc.cg_ic.compute(pc.a);
  } else {
    pc.cg_jacobi.compute(pc.a);
  }
}

void FvSolver::solve_pressure_eigen(PressureCache& pc, const std::vector<double>& rhs,
                                    std::vector<double>& phi, FvStats& stats) const {
  const bool ic = setup_.preconditioner == PressurePreconditioner::kIncompleteCholesky;
  const auto nrow = static_cast<Eigen::Index>(pc.cell_of_row.size());
  Eigen::VectorXd b(nrow);
  for (Eigen::Index r = 0; r < nrow; ++r) b[r] = rhs[pc.cell_of_row[static_cast<std::size_t>(r)]];
  if (!has_outlet_ && nrow > 0) b.array() -= b.mean();  // compatibility of the Neumann problem
  const double bn = b.norm();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nrow);
  if (bn > 0.0) {
    const double tol = pressure_tolerance(bn);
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

// The projection of FvSolver::step: the pressure equation
//   sum_f k_f (phi_P - phi_N) = -(V D(eps)/Dt + sum_f A eps_f u*.n)
// solved, the face velocities corrected and the pressure updated. Returns D(eps)/Dt.
const std::vector<double>& FvSolver::project(double dt, const Bdf2& bdf,
                                             const std::vector<double>& eps1, const StepFaces& sf,
                                             FvStats& stats) {
  const double vol = h_[0] * h_[1] * h_[2];
  const auto& ef1 = sf.ef1;
  const auto& coef = sf.coef;
  std::vector<double>& deps = deps_;
  deps.resize(ncell_);
  std::vector<double>& phi = phi_;
  phi.resize(ncell_);
  for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) {
    deps[c] = (bdf.a0 * eps1[c] + bdf.a1 * eps_[c] + bdf.a2 * eps_old_[c]) / dt;
    phi[c] = 0.0;
  });
  auto& kf = kf_;
  for (int d = 0; d < 3; ++d) {
    kf[d].resize(u_[d].size());
    const double fac = vol / (h_[d] * h_[d]);
    for_each_index(u_[d].size(), threads_, parallel_, [&](std::size_t q) {
      const auto t = face_type_[d][q];
      double k = 0.0;
      if (t == kFaceUnknown) k = fac * ef1[d][q] * coef[d][q];
      if (t == kFaceOutlet) k = 2.0 * fac * ef1[d][q] * coef[d][q];
      kf[d][q] = k;
    });
  }
  // Right-hand side: minus the continuity residual of the predicted velocity (per cell the
  // x, y and z fluxes, then the change of eps, in this order).
  std::vector<double>& rhs = rhs_;
  rhs.resize(ncell_);
  for_each_cell([&](std::size_t c, const std::array<int, 3>& f) {
    rhs[c] = 0.0;
    if (!open_[c]) return;
    for (int d = 0; d < 3; ++d) {
      const std::size_t qa = face(d, f);
      const std::size_t qb = qa + static_cast<std::size_t>(fstride_[d][d]);
      rhs[c] -= vol / h_[d] * (ef1[d][qb] * u_[d][qb] - ef1[d][qa] * u_[d][qa]);
    }
    rhs[c] -= vol * deps[c];
  });
  solve_pressure(rhs, kf, phi, stats);
  exchange_cells({&phi});  // the correction of a cut's z-faces reads the cell beyond
  // Correction.
  for (int d = 0; d < 3; ++d) {
    auto& u = u_[d];
    for_each_face(d, [&](std::size_t q, const std::array<int, 3>& f) {
      if (!solved(face_type_[d][q])) return;
      const FaceCells fc = face_cells(d, f);
      double g = 0.0;
      if (fc.has_m && fc.has_p) {
        g = (phi[fc.p] - phi[fc.m]) / h_[d];
      } else if (fc.has_m) {
        g = (0.0 - phi[fc.m]) / (0.5 * h_[d]);
      } else {
        g = (phi[fc.p] - 0.0) / (0.5 * h_[d]);
      }
      u[q] -= coef[d][q] * g;
    });
  }
  sync_periodic_faces();
  exchange_faces(u_);  // the next substep's convection reads two planes across a cut
  for_each_index(ncell_, threads_, parallel_, [&](std::size_t c) { p_[c] += phi[c]; });
  return deps;
}

}  // namespace wurster::cfd
