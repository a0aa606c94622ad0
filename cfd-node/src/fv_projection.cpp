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
  // Made on first use (its type is complete in this file only).
  if (!pcache_) pcache_ = std::make_shared<PressureCache>();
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

}  // namespace wurster::cfd
