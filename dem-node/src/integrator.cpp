#include <omp.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "solver_parts.hpp"
#include "wurster/dem/dem_solver.hpp"

namespace wurster::dem {

/// A barrier for the threads of one OpenMP team that spins for a short while before it
/// sleeps. OpenMP's own barrier under OMP_WAIT_POLICY=passive (which the launcher sets, so
/// that spinning threads do not starve other processes on a loaded machine) sleeps at
/// once: measured on the 2-core VM with 2 threads and nothing else running, ~5 us per
/// empty barrier (a futex wake-up each time) against ~0.3 us for this one, and a step has
/// two. A thread that arrives early polls for up to kSpinNs (longer than the usual
/// imbalance of a step), then waits on the futex (std::atomic::wait), so a thread whose
/// partner was preempted wastes at most kSpinNs per barrier.
class SpinBarrier {
 public:
  void reset(int threads) {
    n_ = static_cast<unsigned>(threads);
    arrived_.store(0, std::memory_order_relaxed);
  }
  void wait() {
    if (n_ <= 1) {
      return;
    }
    const unsigned phase = phase_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) {
      // The last one in: reset the count before the others can leave and arrive again.
      arrived_.store(0, std::memory_order_relaxed);
      phase_.store(phase + 1, std::memory_order_release);
      phase_.notify_all();
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (unsigned k = 1;; ++k) {
      if (phase_.load(std::memory_order_acquire) != phase) {
        return;
      }
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
      if ((k & 127u) == 0 &&
          std::chrono::steady_clock::now() - t0 > std::chrono::nanoseconds(kSpinNs)) {
        break;
      }
    }
    for (unsigned p = phase; p == phase; p = phase_.load(std::memory_order_acquire)) {
      phase_.wait(phase, std::memory_order_acquire);
    }
  }

 private:
  static constexpr long kSpinNs = 100'000;
  unsigned n_ = 1;
  alignas(64) std::atomic<unsigned> arrived_{0};
  alignas(64) std::atomic<unsigned> phase_{0};
};

namespace {
// CPU time of the calling thread, s (not the wall time: time the thread was preempted on a
// loaded machine does not count).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

bool DemSolver::halo_step(bool moved, bool first_thread, SpinBarrier& barrier) {
  // The first thread refreshes the ghosts and learns the decision of all ranks; the others
  // wait for it at the barrier (the next pair pass reads the ghosts).
  if (first_thread) {
    halo_moved_ = halo_->refresh(*this, moved);
  }
  barrier.wait();
  return halo_moved_;
}

[[gnu::always_inline]] inline void DemSolver::integrate_one(std::uint32_t i, double kick,
                                                            bool drift, double fraction,
                                                            double half_skin2, int& moved) {
  // A particle without walls adds what it gets as j (wall_pass did it for the others);
  // then, when asked, the closing half kick of this step and the opening half kick and
  // drift of the next (velocity Verlet), so the particles are swept once per step.
  if (wall_start_[i + 1] == wall_start_[i]) {
    Eigen::Vector3d f, t;
    pair_sums(i, f, t);
    const Eigen::Vector3d fw = Eigen::Vector3d::Zero();
    fw_[i] = fw;
    fc_[i] = f + fw;  // as with walls (+0 turns a -0 component into +0)
    tc_[i] = t;
  }
  // A ghost (decomposed runs) is moved by its owner (Halo::refresh), not here.
  if (kick > 0.0 && (ghost_.empty() || ghost_[i] == 0)) {
    Eigen::Vector3d fi = fc_[i];
    if (!f_ext_.empty()) {
      fi = f_ext_[i] + fc_[i];
      if (interpolate_) {
        fi += fraction * (f_ext_end_[i] - f_ext_[i]);
      }
    }
    // One division each for 1/m and 1/I, then products (a vector divided by a scalar
    // is a division per component).
    const Eigen::Vector3d a = s_.gravity + fi * (1.0 / m_[i]);
    const Eigen::Vector3d alpha = tc_[i] * (1.0 / inertia_[i]);
    v_[i] += kick * a;
    w_[i] += kick * alpha;
    if (drift) {
      v_[i] += kick * a;
      w_[i] += kick * alpha;
      x_[i] += (2.0 * kick) * v_[i];
      xr_[i].x = x_[i].x();
      xr_[i].y = x_[i].y();
      xr_[i].z = x_[i].z();
      // Per-particle skins: its own h_i (list rebuild trigger).
      const double h2 = half_skin_.empty() ? half_skin2 : half_skin_[i] * half_skin_[i];
      if ((x_[i] - x_built_[i]).squaredNorm() > h2) {
        moved = 1;
      }
    }
  }
}

void DemSolver::integrate_pass(std::uint32_t begin, std::uint32_t end, double kick, bool drift,
                               double fraction, int& moved) {
  const double half_skin2 = 0.25 * s_.skin * s_.skin;
  for (std::uint32_t i = begin; i < end; ++i) {
    integrate_one(i, kick, drift, fraction, half_skin2, moved);
  }
}

template <class N, class R>
void DemSolver::particle_pass(std::uint32_t begin, std::uint32_t end, double dt_history,
                              double kick, bool drift, double fraction, int& moved,
                              std::vector<geometry::SurfaceContact>& hits) {
  // One sweep: each run of consecutive particles with wall candidates gets its walls, then
  // the particles up to the next such run are integrated, so a particle's data is in cache
  // for both (no second sweep over the range, no clock reading between them).
  const double half_skin2 = 0.25 * s_.skin * s_.skin;
  for (std::uint32_t i = begin; i < end;) {
    std::uint32_t j = i;
    while (j < end && wall_start_[j + 1] != wall_start_[j]) {
      ++j;
    }
    if (j > i) {
      wall_pass<N, R>(i, j, dt_history, hits);
    }
    while (j < end && wall_start_[j + 1] == wall_start_[j]) {
      ++j;
    }
    for (; i < j; ++i) {
      integrate_one(i, kick, drift, fraction, half_skin2, moved);
    }
  }
}

template <class N, class R>
double DemSolver::pair_passes(std::size_t tid, std::size_t nth, double dt_history,
                              std::size_t& contacts) {
  // The pair passes of this thread's blocks; its CPU time in them (pair_busy_seconds).
  const double t0 = thread_cpu_seconds();
  for (std::size_t blk = tid; blk + 1 < block_start_.size(); blk += nth) {
    pair_pass<N, R>(blk, dt_history, contacts);
  }
  return thread_cpu_seconds() - t0;
}

void DemSolver::pack_spheres() {
  // The packed centres and radii of the pair pass (xr_) from x_ and d_ as they are now. Run
  // by every thread of the step region (orphaned worksharing): the implicit barriers of
  // the single and of the loop order the resize, the copy and the first pair pass.
#pragma omp single
  xr_.resize(x_.size());
#pragma omp for schedule(static)
  for (std::int64_t si = 0; si < static_cast<std::int64_t>(x_.size()); ++si) {
    const auto i = static_cast<std::size_t>(si);
    xr_[i] = Sphere{x_[i].x(), x_[i].y(), x_[i].z(), 0.5 * d_[i]};
  }
}

template <class N, class R>
std::uint32_t DemSolver::steps_impl(double dt, std::uint32_t k, std::uint32_t substeps,
                                    bool evaluate_only) {
  // One parallel region for all the steps until the next list build: per step a barrier
  // between the pair pass and the particle pass, and one after it, instead of a region
  // (fork and join) per step. Step s: forces at the current positions, the closing half
  // kick, and unless s is the last, the opening half kick and drift of step s + 1.
  const double dt_history = evaluate_only ? 0.0 : dt;
  const double kick = evaluate_only ? 0.0 : 0.5 * dt;
  const std::size_t nb = block_start_.size() - 1;
  struct alignas(64) Tally {
    std::size_t contacts = 0;
    int moved = 0;
  };
  std::vector<Tally> tally(static_cast<std::size_t>(std::max(threads_, 1)));
  SpinBarrier barrier;
  std::uint32_t next = k;
#pragma omp parallel num_threads(threads_) if (parallel_)
  {
#pragma omp single
    barrier.reset(omp_get_num_threads());
    pack_spheres();  // xr_ from x_ and d_, before the first pair pass
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
    const auto nth = static_cast<std::size_t>(omp_get_num_threads());
    std::vector<geometry::SurfaceContact> hits;
    // Phase clock of the first thread: one reading per phase and step.
    using Clock = std::chrono::steady_clock;
    const bool timer = tid == 0;
    Clock::time_point c0, c1, c2;
    double t_pairs = 0.0, t_walls = 0.0, t_integrate = 0.0, t_fused = 0.0, t_wait = 0.0;
    double t_busy = 0.0;
    if (timer) {
      c0 = Clock::now();
    }
    for (std::uint32_t s = k;; ++s) {
      const bool last = evaluate_only || s + 1 == substeps;
      std::size_t contacts = 0;
      int moved = 0;
      t_busy += pair_passes<N, R>(tid, nth, dt_history, contacts);
      barrier.wait();
      if (timer) {
        c1 = Clock::now();
        t_pairs += std::chrono::duration<double>(c1 - c0).count();
      }
      const double fraction = evaluate_only ? 0.0 : static_cast<double>(s + 1) / substeps;
      // The particle pass in one sweep (particle_pass), but on the first thread every
      // kSampleEvery-th step in two (all walls of a chunk, then its integration) with the
      // clock read between them: that sample splits the sweep's time into walls and
      // integration (phase_seconds). Either way each particle's operations are the same.
      constexpr std::uint32_t kChunk = 1024;
      constexpr std::uint32_t kSampleEvery = 16;
      const bool sample = timer && s % kSampleEvery == 0;
      for (std::size_t part = tid; part < nb; part += nth) {
        const std::uint32_t b0 = part_start_[part], e0 = part_start_[part + 1];
        if (!sample) {
          particle_pass<N, R>(b0, e0, dt_history, kick, !last, fraction, moved, hits);
          continue;
        }
        for (std::uint32_t b = b0; b < e0; b += kChunk) {
          const std::uint32_t e = std::min(b + kChunk, e0);
          wall_pass<N, R>(b, e, dt_history, hits);
          c2 = Clock::now();
          t_walls += std::chrono::duration<double>(c2 - c1).count();
          integrate_pass(b, e, kick, !last, fraction, moved);
          c1 = Clock::now();
          t_integrate += std::chrono::duration<double>(c1 - c2).count();
        }
      }
      if (timer && !sample) {
        c2 = Clock::now();
        t_fused += std::chrono::duration<double>(c2 - c1).count();
        c1 = c2;
      }
      tally[tid] = Tally{contacts, moved};
      barrier.wait();
      if (timer) {
        // The wait at the barrier counts to the integration.
        const Clock::time_point c3 = Clock::now();
        t_wait += std::chrono::duration<double>(c3 - c1).count();
        c0 = c3;
      }
      // Every thread reads the same tallies, so all leave at the same step.
      bool any_moved = false;
      for (std::size_t t = 0; t < nth; ++t) {
        any_moved = any_moved || tally[t].moved != 0;
      }
      if (halo_ != nullptr && !last) {
        any_moved = halo_step(any_moved, tid == 0, barrier);  // decomposed: ghosts follow
      }
      if (tid == 0) {
        std::size_t total = 0;
        for (std::size_t t = 0; t < nth; ++t) {
          total += tally[t].contacts;
        }
        contacts_ = total;
        moved_ = any_moved;
        if (!evaluate_only) {
          time_ += dt;
          if (!last) {
            // The walls of step s + 1 (read by the particle pass, after the next barrier).
            advance_walls(dt);
          }
        }
        next = s + 1;
      }
      if (last || any_moved) {
        break;
      }
    }
    pair_busy_[tid] += t_busy;
    if (timer) {
      phase_[kPairs] += t_pairs;
      phase_[kWalls] += t_walls;
      phase_[kSampledWalls] += t_walls;
      phase_[kIntegrate] += t_integrate + t_wait;
      phase_[kSampledIntegrate] += t_integrate;
      phase_[kFused] += t_fused;
    }
  }
  return next;
}

std::uint32_t DemSolver::steps(double dt, std::uint32_t k, std::uint32_t substeps,
                               bool evaluate_only) {
  // The pass instantiation of the configured (normal, rolling) sub-models, chosen once per
  // block of steps from the type lists (contact_model_list.hpp).
  std::uint32_t next = k;
  dispatch_normal_rolling(s_.law.models.normal, s_.law.models.rolling, [&]<class N, class R>() {
    next = steps_impl<N, R>(dt, k, substeps, evaluate_only);
  });
  forces_valid_ = true;
  return next;
}

void DemSolver::advance(double dt, std::uint32_t substeps) {
  if (substeps == 0) {
    return;
  }
  const auto clock0 = std::chrono::steady_clock::now();
  phase_[kFused] = 0.0;  // not advance()'s: a force evaluation since the last one
  skin_dt_ = dt;         // for the per-particle skins of the builds below
  auto timed_build = [&] {
    const auto b0 = std::chrono::steady_clock::now();
    if (halo_ != nullptr) {
      halo_->redistribute(*this);  // migration and new ghosts (adopt)
    }
    build_neighbours();
    phase_[kNeighbor] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count();
  };
  if (floor_ != nullptr) {
    floor_->set_time(time_);
  }
  if (!forces_valid_ || rebuild_needed_) {
    // Particles adopted with the forces of their last evaluation (a restored state dealt
    // to ranks) get their list only: evaluating again would see the closed step's
    // velocities, not the half-step ones the saved forces were computed with.
    const bool evaluate = !forces_valid_;
    if (rebuild_needed_) {
      timed_build();
    }
    if (evaluate) {
      // Forces of the current state without advancing the springs (no time has passed).
      steps(0.0, 0, 1, true);
    }
  }
  const auto sn = static_cast<std::int64_t>(id_.size());
  const double half_skin2 = 0.25 * s_.skin * s_.skin;
  const double h = 0.5 * dt;
  const bool external = !f_ext_.empty();
  // Velocity Verlet: half kick, drift; damping and the tangential springs then see the
  // half-step velocities. The opening half kick and drift of the first step are done here,
  // those of later steps together with the closing half kick of the step before.
  int moved = 0;
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel_) reduction(max \
                                                                                         : moved)
  for (std::int64_t si = 0; si < sn; ++si) {
    const auto i = static_cast<std::size_t>(si);
    if (!ghost_.empty() && ghost_[i] != 0) {
      continue;  // moved by its owner (Halo::refresh below)
    }
    Eigen::Vector3d fi = fc_[i];
    if (external) {
      fi = f_ext_[i] + fc_[i];  // fraction 0: the interpolated force starts at f_ext
    }
    v_[i] += h * (s_.gravity + fi * (1.0 / m_[i]));  // as in integrate_pass
    w_[i] += h * (tc_[i] * (1.0 / inertia_[i]));
    x_[i] += dt * v_[i];
    const double h2 = half_skin_.empty() ? half_skin2 : half_skin_[i] * half_skin_[i];
    if ((x_[i] - x_built_[i]).squaredNorm() > h2) {
      moved = 1;
    }
  }
  moved_ = moved != 0;
  if (halo_ != nullptr) {
    moved_ = halo_->refresh(*this, moved_);
  }
  advance_walls(dt);
  for (std::uint32_t k = 0; k < substeps;) {
    if (moved_) {
      timed_build();
    }
    k = steps(dt, k, substeps, false);
  }
  fold_fused_phases();
  phase_[kAdvance] +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
}

void DemSolver::fold_fused_phases() {
  // The one-sweep particle passes are split into walls and integration as the sampled
  // two-sweep passes were (integrate_pass's time there, without the barrier waits).
  const double sampled = phase_[kSampledWalls] + phase_[kSampledIntegrate];
  const double wall_share = sampled > 0.0 ? phase_[kSampledWalls] / sampled : 0.0;
  phase_[kWalls] += wall_share * phase_[kFused];
  phase_[kIntegrate] += (1.0 - wall_share) * phase_[kFused];
  phase_[kFused] = 0.0;
}

std::vector<std::pair<std::string, double>> DemSolver::phase_seconds() const {
  // Only what advance() does counts (not the build of a restore): the phases add up to it.
  // Every advance() has split its one-sweep passes already (fold_fused_phases); what kFused
  // holds now was timed outside advance() and is left out.
  const double walls = phase_[kWalls];
  const double integrate = phase_[kIntegrate];
  const double named = phase_[kNeighbor] + phase_[kPairs] + walls + integrate;
  return {{"neighbor", phase_[kNeighbor]},
          {"pairs", phase_[kPairs]},
          {"walls", walls},
          {"integrate", integrate},
          {"other", std::max(phase_[kAdvance] - named, 0.0)}};
}

}  // namespace wurster::dem
