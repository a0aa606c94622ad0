#pragma once
// What a DemSolver that holds one rank's part of a decomposed system asks of the others
// (docs/parallel-dem.md). The kernel calls it at three points of advance(); how the data
// travels (MPI, or nothing for one rank) is the implementation's (dem-node/src/parallel),
// so the kernel never sees a transport.

namespace wurster::dem {

class DemSolver;

class Halo {
 public:
  Halo() = default;
  Halo(const Halo&) = delete;
  Halo& operator=(const Halo&) = delete;
  virtual ~Halo() = default;
  /// Before each neighbour-list build, on every rank at the same step: the particles that
  /// left this rank's domain go to their new owners with their contact springs, and the
  /// ghosts are chosen anew; the result is given to the solver with DemSolver::adopt.
  virtual void redistribute(DemSolver& solver) = 0;
  /// After each drift, before the next force evaluation: every ghost gets its owner's
  /// position, velocity and angular velocity (DemSolver::set_motion). Returns true on every
  /// rank when `moved` (a particle of this rank moved more than its half skin) is true on
  /// any: the rebuild decision, so that all ranks rebuild at the same step.
  virtual bool refresh(DemSolver& solver, bool moved) = 0;
};

}  // namespace wurster::dem
