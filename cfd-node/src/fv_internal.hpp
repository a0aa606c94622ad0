#pragma once
// Helpers shared by the files of FvSolver (fv_solver.cpp, fv_topology.cpp, fv_jet.cpp,
// fv_momentum.cpp, fv_projection.cpp, fv_scalars.cpp, fv_exchange.cpp); not installed.

#include <chrono>
#include <cstddef>

namespace wurster::cfd::fv_detail {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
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

/// van Leer-limited correction to the upwind value (van Leer 1974, J. Comput. Phys. 14:361):
/// phi_f = phi_U + 0.5 psi(r) (phi_D - phi_U), psi = (r + |r|)/(1 + |r|),
/// r = (phi_U - phi_UU)/(phi_D - phi_U); written as the harmonic mean of the two slopes.
inline double van_leer_face(double uu, double u, double d) {
  const double a = u - uu;
  const double b = d - u;
  if (a * b <= 0.0) return u;
  return u + a * b / (a + b);
}

}  // namespace wurster::cfd::fv_detail
