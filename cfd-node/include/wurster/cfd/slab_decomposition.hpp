#pragma once
// The cut of the gas grid into z-slabs over MPI ranks (docs/parallel-cfd.md, "Decomposition:
// slabs along z"): the one rule every part uses (the pressure solve, the slab solver, the
// coupler's per-rank cells). std only, header-only.

#include <algorithm>
#include <stdexcept>
#include <string>

namespace wurster::cfd {

/// The z-planes [z0, z1) of the grid that one rank owns.
struct SlabPlanes {
  int z0 = 0;
  int z1 = 0;
  [[nodiscard]] int planes() const { return z1 - z0; }
};

/// Rank `rank` of `ranks` owns n_z / ranks planes of the n_z, the first n_z % ranks ranks one
/// more, in rank order from z = 0. Throws std::invalid_argument when a rank would own no
/// plane (n_z < ranks) or the arguments are out of range.
[[nodiscard]] inline SlabPlanes slab_planes(int n_z, int ranks, int rank) {
  if (ranks < 1 || rank < 0 || rank >= ranks) {
    throw std::invalid_argument("slab decomposition: rank " + std::to_string(rank) + " of " +
                                std::to_string(ranks));
  }
  if (n_z < ranks) {
    throw std::invalid_argument("slab decomposition: " + std::to_string(n_z) + " z-cells for " +
                                std::to_string(ranks) +
                                " ranks (each rank needs at least one z-plane)");
  }
  const int q = n_z / ranks;
  const int extra = n_z % ranks;
  const int z0 = rank * q + std::min(rank, extra);
  return {z0, z0 + q + (rank < extra ? 1 : 0)};
}

/// What one rank holds: its own planes and up to `ghosts` planes more on each side (fewer
/// at the grid's bottom and top), [lo, hi) of the grid's n_z planes.
struct SlabWindow {
  int n_z = 0;     ///< planes of the whole grid
  SlabPlanes own;  ///< the planes this rank owns
  int lo = 0;      ///< first plane held (own.z0 - ghosts, at least 0)
  int hi = 0;      ///< one past the last plane held (own.z1 + ghosts, at most n_z)
  [[nodiscard]] int planes() const { return hi - lo; }
  /// The whole grid on one process.
  [[nodiscard]] bool whole() const { return lo == 0 && hi == n_z && own.z0 == 0 && own.z1 == n_z; }
};

[[nodiscard]] inline SlabWindow slab_window(int n_z, int ranks, int rank, int ghosts) {
  SlabWindow w;
  w.n_z = n_z;
  w.own = slab_planes(n_z, ranks, rank);
  w.lo = std::max(0, w.own.z0 - ghosts);
  w.hi = std::min(n_z, w.own.z1 + ghosts);
  return w;
}

}  // namespace wurster::cfd
