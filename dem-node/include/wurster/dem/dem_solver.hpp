#pragma once
// Soft-sphere DEM kernel: spheres with translational and rotational degrees of freedom
// under gravity, an external force per particle (drag and pressure-gradient force from the
// coupler), particle-particle contacts and particle-wall contacts against
// geometry::Surface walls (a rigid floor plane among them).
//
// Contact law: composed of named sub-models (contact_models.hpp, contact_law.hpp) with
// separate particle-particle and particle-wall material pairs.
// Neighbour search: linked cells of size (largest diameter + skin) with a Verlet list of
// pairs closer than R_i + R_j + skin, rebuilt when a particle moved more than skin/2, so
// polydisperse beds are handled exactly. Optionally (SkinModel::kPerParticle) each
// particle gets its own half skin h_i at a build, from its speed: pairs closer than
// R_i + R_j + h_i + h_j are listed and the list is rebuilt when any particle moved more
// than its own h_i (docs/performance.md, neighbour lists in the coupled coater).
// Per-contact state (tangential spring, rolling spring) lives with the pair in the list
// and is carried over to the new list at each rebuild.
// Threads (OpenMP): each pair is computed once by the thread owning its first particle and
// stored with the pair; each particle then sums its own pairs in a fixed order. No atomics,
// so the result is bitwise the same for any thread count. The steps between two list
// builds run in one parallel region, two barriers a step (after the pairs, after the
// particles); the threads' row blocks hold equal numbers of listed pairs.
// Integration: velocity Verlet for translation and rotation, one force evaluation per step.
// Depends on Eigen, OpenMP and the standard library only.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "wurster/dem/cell_grid.hpp"
#include "wurster/dem/contact_law.hpp"
#include "wurster/dem/dem_state.hpp"
#include "wurster/dem/halo.hpp"
#include "wurster/geometry/surface.hpp"

namespace wurster::geometry {
class RevolvedProfile;
}  // namespace wurster::geometry

namespace wurster::dem {

/// Tsuji damping coefficient alpha for a restitution coefficient e in (0, 1]
/// (docs/models/contact.md, damping: alpha = sqrt(5) |ln e| / sqrt(ln^2 e + pi^2), the algebraic
/// identity of Tsuji et al. 1992 with the Hertz-Mindlin damping of LIGGGHTS).
[[nodiscard]] double tsuji_alpha(double restitution);

/// Damping ratio zeta = |ln e| / sqrt(ln^2 e + pi^2) of a linear spring-dashpot with
/// restitution e (exact solution of the damped oscillator); eta = 2 zeta sqrt(m k).
[[nodiscard]] double linear_damping_ratio(double restitution);

/// Rayleigh time step of a sphere of radius r (docs/models/contact.md, time step).
[[nodiscard]] double rayleigh_time(double radius, double density, double youngs_modulus,
                                   double poisson_ratio);

/// Hertz contact duration of an elastic impact at relative speed v (docs/models/contact.md, elastic
/// head-on impact): t_c = 2.86827 (m*^2 / (R* E*^2 v))^(1/5).
[[nodiscard]] double hertz_contact_time(double m_eff, double r_eff, double e_eff, double v);

/// A horizontal rigid plane z = height, particles above it. With amplitude A > 0 it
/// oscillates vertically, z(t) = height + A sin(2 pi f t) at the solver time t (a
/// vibrating floor; the same motion as LIGGGHTS' move/mesh wiggle started at t = 0).
struct Floor {
  bool enabled = false;    ///< no floor when false
  double height = 0.0;     ///< m
  double amplitude = 0.0;  ///< A, m (>= 0; 0: a fixed floor)
  double frequency = 0.0;  ///< f, Hz (> 0 when amplitude > 0)
};

/// A vertical rigid cylinder wall of radius `radius` about the vertical axis through
/// (center.x, center.y), particles inside it (LIGGGHTS' zcylinder primitive).
struct Cylinder {
  bool enabled = false;                              ///< no cylinder wall when false
  double radius = 0.057;                             ///< m
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< m (z unused)
};

/// Four vertical side walls x = lower.x, upper.x and y = lower.y, upper.y (a box with the
/// floor as its bottom).
struct Box {
  bool enabled = false;                             ///< no side walls when false
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();  ///< m (z unused)
  Eigen::Vector3d upper = Eigen::Vector3d::Ones();  ///< m (z unused)
};

/// How the Verlet skin is chosen (DemSettings::skin_model).
enum class SkinModel {
  kUniform,     ///< every particle: half skin skin/2
  kPerParticle  ///< particle i: half skin clamp(|v_i| skin_steps dt, skin/2, skin_max_half)
};

/// The speed u_i of a per-particle half skin h_i = clamp(u_i T dt, ...) (DemSettings::skin_speed).
enum class SkinSpeed {
  kOwn,      ///< u_i = |v_i|
  kRelative  ///< u_i = max(|v_i|, |v_i - v_j| over i's partners in the last build's list)
};

/// Material, contact-law, field and numerical settings.
struct DemSettings {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};             ///< m/s2
  Material particle{1e7, 0.3, false};                   ///< pellet material
  Material wall{0.0, 0.3, true};                        ///< wall material (rigid by default)
  PairCoefficients particle_particle{0.85, 0.38, 0.0};  ///< e, mu_s, mu_r between particles
  PairCoefficients particle_wall{0.6, 0.6, 0.0};        ///< e, mu_s, mu_r particle-wall
  ContactLawSettings law;                               ///< sub-models and linear-spring parameters
  Floor floor;                                          ///< optional floor plane (a wall)
  Box box;                                              ///< optional side walls
  Cylinder cylinder;                                    ///< optional vertical cylinder wall
  double skin = 2.5e-4;                                 ///< Verlet skin, m (>= 0)
  /// Per-particle skins: at each list build particle i gets the half skin
  /// h_i = clamp(|v_i| skin_steps dt, skin/2, skin_max_half) (its speed then lets it keep
  /// the list for about skin_steps steps); pairs closer than R_i + R_j + h_i + h_j are
  /// listed and the list is rebuilt when a particle moved more than its h_i. The contacts
  /// and forces are those of the uniform list (a pair that can touch is in both lists).
  SkinModel skin_model = SkinModel::kUniform;
  double skin_steps = 50.0;         ///< T, steps (> 0; kPerParticle only)
  double skin_max_half = 1.375e-3;  ///< largest h_i, m (>= skin/2; kPerParticle only)
  /// Smallest h_i as a fraction of skin/2, in (0, 1] (kPerParticle only; 1: skin/2).
  double skin_min_fraction = 1.0;
  /// The speed of h_i (kPerParticle only; kRelative only without a halo, else kOwn).
  SkinSpeed skin_speed = SkinSpeed::kOwn;
  /// Reorder the particles by neighbour cell every this many neighbour builds (0: never),
  /// so neighbours lie close in memory. Storage order (ids(), positions(), ...) then changes;
  /// the result differs from an unsorted run only by the summation order of the forces.
  int sort_interval = 0;  // (the run config, dem.neighbor.sort_interval, defaults to 20)
  int threads = 1;        ///< OpenMP threads; 0 = all cores
};

/// Result of the time-step check against the Rayleigh and Hertz times (docs/models/contact.md, time
/// step).
struct TimeStepCheck {
  double dt = 0.0;            ///< the step checked, s
  double rayleigh = 0.0;      ///< smallest Rayleigh time, s
  double hertz = 0.0;         ///< shortest Hertz contact time at the given speed, s
  double impact_speed = 0.0;  ///< relative impact speed used for the Hertz time, m/s
  bool refuse = false;        ///< dt > 0.5 Rayleigh or fewer than 5 steps per contact
  bool warn = false;          ///< dt > 0.2 Rayleigh or fewer than 20 steps per contact
  std::string message;        ///< the numbers, for a warning or an error
};

class OscillatingFloor;  // src/solver_parts.hpp
class SpinBarrier;       // src/integrator.cpp

/// Particle arrays (structure of arrays), walls, contacts and the integrator.
class DemSolver {
 public:
  /// Builds an empty system; throws std::invalid_argument for bad material coefficients.
  explicit DemSolver(DemSettings settings);

  /// Adds a particle; ids must be unique (std::invalid_argument otherwise).
  void add_particle(std::uint64_t id, const Eigen::Vector3d& position,
                    const Eigen::Vector3d& velocity, double diameter, double density,
                    const Eigen::Vector3d& angular_velocity = Eigen::Vector3d::Zero());

  /// Adds a wall (particle-wall material pair); the solver advances moving walls.
  /// `is_static`: the wall never moves (its advance() does nothing), so only particles
  /// near it at a neighbour build are checked against it until the next build.
  void add_wall(std::shared_ptr<geometry::Surface> wall, bool is_static = false);

  /// Sets the external force of each listed particle (N), held until the next call.
  /// Throws std::invalid_argument naming the first unknown id. Particles not listed keep
  /// a zero external force. `force_end`, if not empty, is the force at the end of the
  /// next advance() interval: the force then varies linearly across the substeps.
  void set_external_forces(std::span<const std::uint64_t> ids, std::span<const double> force,
                           std::span<const double> force_end = {});

  /// The external forces of the last set_external_forces, per particle in storage order, N
  /// (empty: none set); the forces at the end of the interval likewise (empty: held).
  [[nodiscard]] const std::vector<Eigen::Vector3d>& external_forces() const { return f_ext_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& external_forces_end() const {
    return f_ext_end_;
  }

  /// Advances `substeps` steps of `dt` each.
  void advance(double dt, std::uint32_t substeps);

  /// Number of particles.
  [[nodiscard]] std::size_t size() const { return id_.size(); }
  /// Particle ids, in storage order.
  [[nodiscard]] const std::vector<std::uint64_t>& ids() const { return id_; }
  /// Centre positions, m.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& positions() const { return x_; }
  /// Velocities, m/s.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& velocities() const { return v_; }
  /// Angular velocities, rad/s.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& angular_velocities() const { return w_; }
  /// Diameters, m.
  [[nodiscard]] const std::vector<double>& diameters() const { return d_; }
  /// Densities, kg/m3.
  [[nodiscard]] const std::vector<double>& densities() const { return rho_; }
  /// Masses, kg.
  [[nodiscard]] const std::vector<double>& masses() const { return m_; }
  /// Simulated time advanced so far, s.
  [[nodiscard]] double time() const { return time_; }
  /// Largest stable-ish DEM step: 0.2 of the smallest Rayleigh time (docs/models/contact.md, time
  /// step practice).
  [[nodiscard]] double recommended_dt() const;
  /// Checks dt against the Rayleigh time and the Hertz time at `impact_speed` (m/s).
  [[nodiscard]] TimeStepCheck check_time_step(double dt, double impact_speed) const;
  /// Wall contact force on particle i at the last force evaluation, N.
  [[nodiscard]] Eigen::Vector3d wall_force(std::size_t i) const;
  /// Kept for older callers: the wall force (the floor is a wall).
  [[nodiscard]] Eigen::Vector3d floor_force(std::size_t i) const { return wall_force(i); }
  /// Total contact force (particles and walls) on particle i at the last evaluation, N.
  [[nodiscard]] Eigen::Vector3d contact_force(std::size_t i) const { return fc_[i]; }
  /// Total contact torque on particle i at the last evaluation, N m.
  [[nodiscard]] Eigen::Vector3d contact_torque(std::size_t i) const { return tc_[i]; }
  /// Particle pairs overlapping at the last force evaluation.
  [[nodiscard]] std::size_t particle_contacts() const { return contacts_; }
  /// Pairs in the Verlet list.
  [[nodiscard]] std::size_t neighbour_pairs() const { return pair_j_.size(); }
  /// Neighbour-list builds so far.
  [[nodiscard]] std::uint64_t neighbour_builds() const { return builds_; }
  /// Builds the neighbour list and the wall candidates now, from the present positions, as
  /// advance() does when a particle has moved too far (springs carried over). For the
  /// build benchmark (dem-node/bench/neighbour_build_bench.cpp) and tests: the contacts and
  /// forces of later steps do not change (every pair and wall that can touch is listed
  /// either way), except through the reordering of a build that sort_interval selects.
  void rebuild_neighbours();
  /// The Verlet list as (id of i, id of j) in list order: rows by storage index i, each
  /// sorted by the storage index j > i.
  [[nodiscard]] std::vector<std::pair<std::uint64_t, std::uint64_t>> listed_pairs() const;
  /// First rows of the pair pass's row blocks (one block per thread, then the row count).
  [[nodiscard]] const std::vector<std::uint32_t>& pair_blocks() const { return block_start_; }
  /// Threads used by the force loop.
  [[nodiscard]] int threads() const { return threads_; }
  /// Settings in force.
  [[nodiscard]] const DemSettings& settings() const { return s_; }
  /// Cumulative wall-clock seconds of advance() since construction, by phase, in this
  /// order: "neighbor" (list builds), "pairs" (particle-particle contacts), "walls"
  /// (particle-wall contacts, with the sums of what each particle gets as j), "integrate"
  /// (the kicks and drifts), "other" (the rest of advance(): the first half kick, moving the
  /// walls, thread start-up). The phases add up to the time spent in advance(). Measured on
  /// the first thread with one clock reading per phase and step; the particle pass is one
  /// sweep, split into "walls" and "integrate" in the proportion of every 16th step, which
  /// that thread runs as two sweeps with the clock read between them. A phase that ends at
  /// a barrier includes the wait for the slower thread.
  [[nodiscard]] std::vector<std::pair<std::string, double>> phase_seconds() const;
  /// Cumulative CPU seconds each thread spent in its pair passes (without the wait at the
  /// barrier after them), index = OpenMP thread number: their spread is the load imbalance
  /// of the pair pass (dem-node/bench/step_bench.cpp).
  [[nodiscard]] const std::vector<double>& pair_busy_seconds() const { return pair_busy_; }

  /// The complete state (dem_state.hpp): particles, forces of the last evaluation, springs
  /// of every contact. Its `step` is 0 (the caller's counter; save_bed_file sets it).
  [[nodiscard]] DemState state() const;
  /// Restores a state into a solver that has its walls (the same, by name, if the state
  /// has wall contacts), replacing its particles: the run then continues as if it had not
  /// stopped, bitwise (the list is rebuilt from the positions at the saved last build). The law and
  /// materials are this solver's; a state without forces gets them evaluated at the first advance.
  /// Throws std::invalid_argument naming what does not fit.
  void restore(const DemState& state);

  /// Decomposed runs (docs/parallel-dem.md): the halo that moves particles between the
  /// ranks before every neighbour build and refreshes the ghosts after every drift; nullptr
  /// (the default) when this solver holds the whole system. Not owned.
  void set_halo(Halo* halo) { halo_ = halo; }
  /// Replaces the particles by those of `local` (its order kept; increasing id gives the
  /// summation order of an undivided run in id order) with ghost[i] != 0 for the ghosts:
  /// copies of other ranks' particles that take part in this rank's pairs but are neither
  /// integrated nor checked against walls, and whose pairs with each other are not listed.
  /// The forces of `local` (if any) are kept; its springs (pairs, walls) go into the list
  /// at the next build, which adopt makes due. Throws std::invalid_argument as restore().
  void adopt(const DemState& local, std::vector<char> ghost);
  /// Per particle: 1 for a ghost; empty when there are none.
  [[nodiscard]] const std::vector<char>& ghosts() const { return ghost_; }
  /// Sets the motion of particle i (a ghost, from its owner).
  void set_motion(std::size_t i, const Eigen::Vector3d& x, const Eigen::Vector3d& v,
                  const Eigen::Vector3d& w) {
    x_[i] = x;
    v_[i] = v;
    w_[i] = w;
    if (i < xr_.size()) {
      xr_[i] = Sphere{x.x(), x.y(), x.z(), xr_[i].r};
    }
  }

 private:
  void add_settings_walls();  // the floor, box and cylinder of the settings
  // The neighbour list (neighbour_list.cpp): cells, pairs with their springs carried over,
  // the threads' row blocks and the pairs' out_ slots, the wall candidates.
  void build_neighbours();
  // The storage order sorted by cell (the reordering of sort_interval).
  [[nodiscard]] std::vector<std::uint32_t> sort_order() const;
  void list_pairs();
  // The row of particle i (list_pairs): its j > i within the cutoff, unsorted, in row[0, count).
  std::size_t search_row(std::size_t i, const std::vector<char>& fast,
                         const std::vector<std::uint32_t>& extra_start,
                         const std::vector<std::uint32_t>& extra_j,
                         std::vector<std::uint32_t>& row) const;
  // Per-particle skins: which particles are fast (h_i > skin/2) and every pair with one
  // of them (CSR by the smaller index, rows sorted); nothing for the uniform skin.
  void list_fast_pairs(std::vector<char>& fast, std::vector<std::uint32_t>& extra_start,
                       std::vector<std::uint32_t>& extra_j) const;
  void assign_pair_blocks();
  // The estimated work of each row in the pair pass (assign_pair_blocks).
  [[nodiscard]] std::vector<double> row_work() const;
  void list_wall_candidates();
  // Per-particle skins: h_i from the velocities at this build (half_skin_).
  void choose_skins();
  // Per-particle skins with a floor below skin/2 (skin_min_fraction < 1): the slow
  // particles' half skins differ, so the slow pairs' reach is R_i + R_j + h_i + h_j.
  [[nodiscard]] bool slow_skins_vary() const {
    return s_.skin_model == SkinModel::kPerParticle && s_.skin_min_fraction < 1.0 &&
           !half_skin_.empty();
  }
  // Steps k, k + 1, ... of an advance() of `substeps` steps of dt, in one parallel region,
  // until a particle moved more than skin/2 or the last step; returns the next k.
  // evaluate_only: one force evaluation without advancing anything (springs included).
  std::uint32_t steps(double dt, std::uint32_t k, std::uint32_t substeps, bool evaluate_only);
  template <class N, class R>
  std::uint32_t steps_impl(double dt, std::uint32_t k, std::uint32_t substeps, bool evaluate_only);
  // xr_ from x_ and d_ (steps_impl: called by every thread of its parallel region).
  void pack_spheres();
  // The pair pass of row block `blk`, and the particle pass of particles [begin, end):
  // wall_pass (the particles with wall candidates: what they get as j, then their walls)
  // and integrate_pass (the others' sums as j, integration of all), either as two sweeps
  // or run by run in one (particle_pass). Each particle's operations are those of one loop
  // over it, in the same order.
  // N, R: the normal and rolling sub-model types (contact_model_list.hpp).
  template <class N, class R>
  void pair_pass(std::size_t blk, double dt_history, std::size_t& contacts);
  // The pair passes of thread tid of nth (blocks tid, tid + nth, ...); returns its CPU
  // seconds in them.
  template <class N, class R>
  double pair_passes(std::size_t tid, std::size_t nth, double dt_history, std::size_t& contacts);
  // pair_pass: the springs (and out_ entries) of the listed pairs apart[0, count) reset.
  void end_contacts(const std::uint32_t* apart, std::uint32_t count, bool rolling);
  template <class N, class R>
  void wall_pass(std::uint32_t begin, std::uint32_t end, double dt_history,
                 std::vector<geometry::SurfaceContact>& hits);
  // Instantiate the two passes for every (normal, rolling) of the type lists, in the files
  // that define them (pair_contacts.cpp, walls.cpp); return how many.
  using PairPassFn = void (DemSolver::*)(std::size_t, double, std::size_t&);
  using WallPassFn = void (DemSolver::*)(std::uint32_t, std::uint32_t, double,
                                         std::vector<geometry::SurfaceContact>&);
  static std::size_t instantiate_pair_passes(std::vector<PairPassFn>& out);
  static std::size_t instantiate_wall_passes(std::vector<WallPassFn>& out);
  void integrate_pass(std::uint32_t begin, std::uint32_t end, double kick, bool drift,
                      double fraction, int& moved);
  void integrate_one(std::uint32_t i, double kick, bool drift, double fraction, double half_skin2,
                     int& moved);
  // The particle pass of [begin, end) in one sweep: walls and integration run by run.
  template <class N, class R>
  void particle_pass(std::uint32_t begin, std::uint32_t end, double dt_history, double kick,
                     bool drift, double fraction, int& moved,
                     std::vector<geometry::SurfaceContact>& hits);
  // What particle i gets as j added to its own sums of the pair pass, into f and t (its
  // accumulators reset for the next step).
  void pair_sums(std::uint32_t i, Eigen::Vector3d& f, Eigen::Vector3d& t);
  // Moves the walls by dt and sets the vibrating floor to the time of the next evaluation.
  void advance_walls(double dt);
  [[nodiscard]] std::size_t find_index(std::uint64_t id) const;  // npos if unknown
  void insert_index(std::uint64_t id, std::size_t index);
  void reorder(const std::vector<std::uint32_t>& order);
  // restore() in parts (state_io.cpp): the state's sizes and walls against this solver
  // (throws std::invalid_argument), and its springs into the rebuilt list.
  void check_restorable(const DemState& state) const;
  void restore_springs(const DemState& state);
  void clear_particles();  // every particle, pair and wall candidate gone

  // Decomposed runs, in the step loop: ghosts refreshed, the rebuild decision of all ranks.
  bool halo_step(bool moved, bool first_thread, SpinBarrier& barrier);
  // Decomposed runs: both particles are ghosts (their pair is not listed).
  [[nodiscard]] bool both_ghosts(std::size_t i, std::size_t j) const {
    return !ghost_.empty() && (ghost_[i] & ghost_[j]) != 0;
  }
  Halo* halo_ = nullptr;
  bool halo_moved_ = false;  // halo_step's decision, for all threads
  std::vector<char> ghost_;  // per particle: 1 for a ghost (empty: none)
  DemState pending_;         // adopt(): springs for the next build (pairs, walls)

  DemSettings s_;
  MaterialPair pp_, pw_;
  int threads_ = 1;
  bool parallel_ = false;  // threads_ > 1 and enough particles to be worth it
  double time_ = 0.0;
  std::vector<std::shared_ptr<geometry::Surface>> walls_;
  std::vector<char> wall_static_;  // per wall: shape and pose never change
  // Per wall: extra distance of the candidate test at a build. A "static" wall that moves
  // within a known range (the oscillating floor, 2 A) is a candidate of every particle
  // within R + skin + margin of where it is at the build.
  std::vector<double> wall_margin_;
  OscillatingFloor* floor_ = nullptr;  // the vibrating floor (owned by walls_), if any
  // Per wall: the wall as an analytic surface of revolution (the vessel walls, the tube), or
  // nullptr. Their contacts are evaluated directly (no virtual call) on the profile
  // segments each candidate had within reach at the build (WallCandidate::segments).
  std::vector<const geometry::RevolvedProfile*> wall_profile_;
  // Cumulative seconds of the phases of phase_seconds(): neighbor, pairs, walls, integrate,
  // and the whole of advance().
  // kSampledWalls and kSampledIntegrate: the sampled two-sweep particle passes; kFused: the
  // one-sweep passes not yet split. kWalls and kIntegrate (which also has every barrier wait
  // after a particle pass) are what phase_seconds reports; the end of each advance() adds
  // kFused to them in the sampled proportion (fold_fused_phases), so both only grow and a
  // node's per-step differences are never negative.
  enum Phase {
    kNeighbor,
    kPairs,
    kWalls,
    kIntegrate,
    kSampledWalls,
    kSampledIntegrate,
    kFused,
    kAdvance,
    kPhases
  };
  double phase_[kPhases] = {};
  std::vector<double> pair_busy_;  // pair_busy_seconds()
  // Splits kFused into kWalls and kIntegrate as the sampled passes were split.
  void fold_fused_phases();
  // Per particle. External forces are allocated by the first set_external_forces.
  std::vector<std::uint64_t> id_;
  std::vector<Eigen::Vector3d> x_, v_, w_, fc_, tc_, fw_, f_ext_, f_ext_end_;
  std::vector<Eigen::Vector3d> x_built_;  // positions at the last neighbour build
  // The centres and radii (x_, d_ / 2) in one array, 32 bytes per particle: the pair pass's
  // distance test reads one cache line per partner instead of two. Copied from x_ at the
  // start of every block of steps (steps_impl) and kept up to date by every move within it
  // (the drift, set_motion); read only by the pair pass.
  struct alignas(32) Sphere {
    double x, y, z, r;
  };
  std::vector<Sphere> xr_;
  std::vector<double> d_, rho_, m_, inertia_;
  // id -> index: open addressing, power-of-two table of indices (kEmpty = free), load <= 1/2.
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  std::vector<std::uint32_t> id_table_;
  bool interpolate_ = false;
  bool forces_valid_ = false;
  bool rebuild_needed_ = true;
  double max_diameter_ = 0.0;
  std::uint64_t builds_ = 0;
  std::size_t contacts_ = 0;  // touching pairs at the last force evaluation
  bool moved_ = false;        // a particle moved more than skin/2 since the last build
  // SkinModel::kPerParticle: per particle its half skin h_i of the last build (empty for
  // kUniform); the rebuild trigger (integrator.cpp) compares the displacement with it.
  std::vector<double> half_skin_;
  double skin_dt_ = 0.0;     // dt of the current advance(), for h_i (0: none yet, h_i = skin/2)
  bool keep_skins_ = false;  // restore(): build with the saved half_skin_
  // Verlet list of pairs (i, j > i), rows by i sorted by j (CSR), with the springs of each
  // pair (rolling only for epsd). Threads own fixed blocks of rows (block_start_). What a
  // pair gives j is added at once to j's accumulator (gf_, gt_) when j is in the same block
  // as every row that names it; otherwise ("mixed" j, near a block boundary) it is stored
  // in out_ at pair_slot_ and j sums its stored entries in increasing i. Either way j's
  // accumulator is the same sequence of additions in increasing i, so the result does not
  // depend on the thread count.
  struct PairOut {
    Eigen::Vector3d force;     // on i (j gets -force)
    Eigen::Vector3d torque_j;  // on j
  };
  static constexpr std::uint32_t kDirect = 0xffffffffu;
  std::vector<std::uint32_t> row_start_;
  std::vector<std::uint32_t> pair_i_;  // first particle of each pair (row of the CSR)
  std::vector<std::uint32_t> pair_j_;
  std::vector<Eigen::Vector3d> pair_shear_, pair_rolling_;
  std::vector<std::uint32_t> pair_slot_;  // kDirect or index in out_
  // Per pair: 0 when its springs and its out_ entry (if any) are zero, as they are for a
  // pair that did not touch at the last evaluation; 1 (touching then, or listed since the
  // last build) when they may not be. The pair pass resets only live pairs that do not touch.
  std::vector<char> pair_live_;
  std::vector<std::uint32_t> out_start_;  // per particle: its stored entries in out_
  std::vector<PairOut> out_;
  std::vector<Eigen::Vector3d> gf_, gt_;    // per particle: sum of what it gets as j
  std::vector<std::uint32_t> block_start_;  // row blocks of the pair pass, one per thread
  // Work of a touching listed pair in the pair pass, in units of one that does not touch
  // (assign_pair_blocks). Set so that the two threads' CPU times in the pass are equal on
  // the circulating coater bed (dem-node/bench/step_bench.cpp: 69.8 and 68.8 ns per
  // particle-step with 6, 68.6 and 56.2 with 0; docs/performance.md).
  static constexpr double kTouchWeight = 6.0;
  std::vector<std::uint32_t> part_start_;  // particle ranges of the particle pass, one per thread
  // Walls each particle may touch until the next build: static walls within R + skin at
  // the build (it moves less than skin/2 in between), every moving wall. Each candidate
  // keeps up to kWallSlots contact histories, keyed by SurfaceContact::part, so a sphere
  // touching two faces of one mesh keeps two. CSR by particle, sorted by wall.
  struct WallSlot {
    std::int32_t part = -1;
    bool used = false;
    ContactHistory history;
  };
  static constexpr std::size_t kWallSlots = 4;
  struct WallCandidate {
    std::int32_t wall = -1;  // index in walls_
    // For a RevolvedProfile wall: its segments within R + skin (+ margin) at the build; a
    // segment left out stays farther than R until the next build (moves < skin/2).
    std::uint64_t segments = 0;
    // Distance the particle was from touching the wall at the build (surface distance - R -
    // the wall's margin; -inf for a moving wall or a centre inside a solid): while it has
    // moved less than that since, it cannot touch the wall (triangle inequality) and the
    // contact query is skipped.
    double gap = 0.0;
    // A std::array, not a C array: for a C array member clang writes the implicit copy as
    // a loop over a variable named __i0, which bugprone-reserved-identifier reports.
    std::array<WallSlot, kWallSlots> slot;
  };
  std::vector<std::uint32_t> wall_start_;
  std::vector<WallCandidate> wall_cand_;
  CellGrid grid_;  // the search cells of the last build (buffers reused)
};

}  // namespace wurster::dem
