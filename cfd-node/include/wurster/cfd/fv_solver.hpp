#pragma once
// Finite-volume solver of the volume-averaged incompressible gas equations
// (docs/models/gas.md; "model A": docs/models/drag.md, conventions):
//
//   d(eps)/dt + div(eps u) = 0
//   rho [d(eps u)/dt + div(eps u u)] = -eps grad p + div(eps tau) + eps rho g
//                                      - beta u + f_exp,      tau = mu (grad u + grad u^T)
//
// with beta = sum K_p / V_cell (implicit coefficient) and f_exp = sum K_p v_p / V_cell.
//
// Method (see cfd-node/README.md for why):
//   * staggered (MAC) uniform Cartesian grid: pressure and eps in cells, each velocity
//     component on the faces normal to it; no Rhie-Chow needed, the discrete divergence
//     of the discrete gradient is the compact 7-point operator, and a blocked face is
//     simply a face whose velocity is held at zero;
//   * incremental pressure-correction projection, BDF2 in time (variable step), the
//     convective and viscous terms extrapolated (second order), drag point-implicit and
//     folded into the projection coefficient so stiff drag (dense beds) is stable;
//   * central or TVD (van Leer) convection; full stress tensor, central;
//   * pressure equation div(eps^2/a grad phi) = div(eps u*) + D(eps)/Dt solved with
//     Eigen's ConjugateGradient (incomplete-Cholesky or Jacobi preconditioner).
// Depends on Eigen and std only.

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "wurster/cfd/blocking.hpp"
#include "wurster/cfd/pressure_solver.hpp"
#include "wurster/cfd/slab_comm.hpp"

namespace wurster::cfd {

/// Kind of one of the six sides of the box.
enum class SideType {
  kWall,      ///< no slip; inlet patches may open parts of it
  kPeriodic,  ///< periodic with the opposite side (both sides must say so)
  kOutlet,    ///< fixed pressure (hydrostatic, zero at the outlet's centre), zero gradient
};

/// Convection scheme of the momentum equation.
enum class ConvectionScheme {
  kCentral,  ///< second-order central (energy-conserving, unbounded at high cell Re)
  kLimited,  ///< upwind-biased with the van Leer limiter (TVD, second order where smooth)
};

/// Pressure-solver preconditioner of the conjugate-gradient solver.
enum class PressurePreconditioner {
  kIncompleteCholesky,  ///< Eigen's incomplete Cholesky
  kJacobi,              ///< diagonal (Eigen)
  kMultigrid,           ///< one geometric-multigrid V-cycle (fv_multigrid.hpp)
};

/// A velocity inlet on part of a side: the faces of `side` whose centre lies at a distance
/// in [inner_radius, outer_radius) from the axis through `centre` (along the side normal).
struct InletPatch {
  int side = 4;                            ///< 0..5 = x-, x+, y-, y+, z-, z+
  double flow_rate = 0.0;                  ///< volumetric gas flow into the box, m3/s (> 0 inwards)
  double inner_radius = 0.0;               ///< m
  double outer_radius = 1e300;             ///< m
  std::array<double, 2> centre{0.0, 0.0};  ///< axis position in the two tangential coords
  /// side 4 only: instead of the grid's bottom face, every upward-facing z-face whose lower
  /// neighbour is solid or outside the box and whose upper cell is open (the top of a
  /// blocked-cell staircase, e.g. a sloped bowl distributor; the box bottom included),
  /// with its centre in the radius range and at most z_max high. Flow enters upwards,
  /// uniform superficial velocity over the selected faces.
  bool on_solid_surface = false;
  double z_max = 1e300;  ///< m, upper limit of the selected faces (on_solid_surface)
};

/// Time-dependent inlet flow (a pressure-drop curve, U_mf by a velocity ramp): every inlet's
/// flow_rate is multiplied by scale(t), which rises linearly from start_fraction at t = 0
/// to 1 at up_time, holds for hold_time, falls linearly back to start_fraction over
/// down_time and stays there. up_time = 0: no ramp (scale 1 throughout).
struct InletRamp {
  double up_time = 0.0;         ///< s
  double hold_time = 0.0;       ///< s
  double down_time = 0.0;       ///< s
  double start_fraction = 0.0;  ///< flow at t = 0 (and after the ramp down) / flow_rate
  [[nodiscard]] double scale(double t) const {
    if (up_time <= 0.0) return 1.0;
    const double f0 = start_fraction;
    if (t < up_time) return f0 + (1.0 - f0) * t / up_time;
    if (t < up_time + hold_time || down_time <= 0.0) return 1.0;
    if (t < up_time + hold_time + down_time) {
      return 1.0 - (1.0 - f0) * (t - up_time - hold_time) / down_time;
    }
    return f0;
  }
};

/// Sub-grid round jet from a nozzle on the bottom wall (docs/models/atomization-jet.md):
/// the nozzle's inlet patch (FvSetup::inlets[inlet], side 4, flat bottom) carries the true
/// volume flow Q; a momentum source on the z-faces just above its faces tops the momentum
/// entering there up to rho Q U_J, U_J = Q / (pi d^2 / 4), whatever the faces' area; and
/// the turbulent spreading of the jet is a uniform eddy viscosity nu_T (the round jet's
/// self-similar, uniform-viscosity solution: Schlichting 1933, ZAMM 13:260-263, with nu
/// replaced by nu_T as in Pope 2000, Turbulent Flows, section 5.4.3) added to the stress in
/// the cells of the jet's cone only, from the height where the true jet has grown to the
/// grid-scale jet's volume flux. Nothing of it is checkpointed: the region is rebuilt from
/// FvSetup and the source recomputed from the fields every substep.
struct SubgridJet {
  std::size_t inlet = 0;          ///< index in FvSetup::inlets of the nozzle's patch
  double diameter = 0.0;          ///< nozzle orifice d, m
  double spreading_rate = 0.094;  ///< S = d r_1/2 / dx (Hussein, Capp & George 1994)
  /// Radius of the eddy-viscosity region in half-widths r_1/2 = S (x - x0) (x above the
  /// exit); never less than the radius of the columns above the nozzle's faces.
  double region_half_widths = 2.5;
  double length = 0.0;  ///< m, height of the region above the exit (0: whole box)
  /// Virtual origin x0 of the far-field jet above the exit, m (Hussein et al. 1994: 4 d).
  /// The eddy viscosity starts where the true jet's volume flux 8 pi nu_T (x - x0) reaches
  /// the flux (Q U_J A)^(1/2) of the grid-scale jet leaving the nozzle's faces (area A).
  double virtual_origin = 0.0;
};

/// nu_T of a round jet with exit velocity U_J (m/s) and diameter d (m) whose
/// uniform-viscosity solution spreads at S: nu_T = S (3/64)^(1/2) U_J d / xi_1/2,
/// xi_1/2 = (4 (2^(1/2) - 1))^(1/2) (docs/models/atomization-jet.md, eq. 4); m2/s.
[[nodiscard]] double subgrid_jet_eddy_viscosity(double exit_velocity, double diameter,
                                                double spreading_rate);

/// Everything that defines a solver instance.
struct FvSetup {
  std::array<int, 3> cells{8, 8, 8};           ///< cells in x, y, z
  std::array<double, 3> lower{0.0, 0.0, 0.0};  ///< lower corner, m
  std::array<double, 3> upper{1.0, 1.0, 1.0};  ///< upper corner, m
  std::array<SideType, 6> sides{SideType::kWall, SideType::kWall, SideType::kWall,
                                SideType::kWall, SideType::kWall, SideType::kOutlet};
  std::vector<InletPatch> inlets;                    ///< velocity inlets on wall sides
  std::vector<SubgridJet> jets;                      ///< sub-grid jets on some of those inlets
  InletRamp inlet_ramp;                              ///< time-dependent scale of every inlet
  std::shared_ptr<const BlockingGeometry> blocking;  ///< solids inside the box (may be null)
  double density = 1.2041;                           ///< kg/m3
  double viscosity = 1.813e-5;                       ///< Pa s
  std::array<double, 3> gravity{0.0, 0.0, -9.81};    ///< body acceleration, m/s2
  double courant = 0.5;                              ///< max sum_d |u_d| dt / h_d per substep
  double diffusion_number = 0.05;                    ///< max nu dt / h_min^2 (explicit stress)
  ConvectionScheme convection = ConvectionScheme::kLimited;  ///< momentum convection
  PressurePreconditioner preconditioner = PressurePreconditioner::kMultigrid;
  /// A pressure solver from outside the kernel (pressure_solver.hpp; hypre over MPI ranks:
  /// docs/parallel-cfd.md) in place of the CG above, which `preconditioner` then no longer
  /// picks; null: the kernel's own CG.
  std::shared_ptr<PressureSolver> pressure_solver;
  /// One slab of a grid cut into z-slabs over ranks (docs/parallel-cfd.md, stage 2): the
  /// solver holds the planes slabs->window() [lo, hi) of the grid of `cells` (its own and
  /// the ghost planes either side; every per-cell and per-face array, input and result is of
  /// those planes, k = 0 the plane lo), runs the substep on them, exchanges the ghost planes
  /// and reduces over the ranks through it. `cells`, `lower` and `upper` stay the whole
  /// grid's. Needs `pressure_solver` (made for the same window), and no periodic z side and
  /// no sub-grid jet. Null: the whole grid in one process.
  std::shared_ptr<SlabComm> slabs;
  /// Tangential velocity of each wall side (0..5 = x-, x+, y-, y+, z-, z+), m/s: a moving
  /// wall (lid-driven cavity). The component normal to the side must be zero, and a moving
  /// side may carry no inlet.
  std::array<std::array<double, 3>, 6> wall_velocity{};
  /// Threads of the momentum, pressure and scalar loops (0: all cores). Results are bitwise
  /// the same for any count.
  int threads = 0;
  /// How long an idle thread of those loops polls for the next one before it sleeps, ns
  /// (the most; less where polling keeps failing); 0: sleeps at once. Timing only.
  long thread_poll_ns = 0;
  /// Loops over fewer cells than this run on one thread (a fork/join costs more than the
  /// work there, much more on a loaded machine); the multigrid applies it per level.
  int parallel_min_cells = 32768;
  /// Use the stride-based interior momentum kernel where a face's stencil allows it
  /// (false: the general routine everywhere; for the test that they agree bitwise).
  bool momentum_fast_path = true;
  /// Viscous stress at a solid cell's wall from the true wall distance
  /// (BlockingGeometry::wall_fraction along the line to the neighbouring velocity point)
  /// instead of the staircase's h/2; that wall term is implicit (any distance is stable).
  bool wall_distance_correction = true;
  /// How the cell drag coefficients (beta = sum K_p / V_cell) act on a face, and which
  /// cell-centred gas velocity the particles see (cell_velocity). true ("flux"): the
  /// velocity of cell c is its mean face flux over its own gas fraction,
  ///   u_c = (eps_f- u_f- + eps_f+ u_f+) / (2 eps_c),
  /// and a face takes b_f = eps_f (beta_a / eps_a + beta_b / eps_b) / 2, so that
  /// sum_f b_f u_f = sum_c beta_c u_c (the gas loses what the particles gain) and a packed
  /// cell under the bed surface sees its true interstitial velocity U / eps_c. false
  /// ("arithmetic"): u_c = (u_f- + u_f+) / 2 and b_f = (beta_a + beta_b) / 2. Both are the
  /// same where eps is uniform.
  bool flux_consistent_drag = true;
  double pressure_tolerance = 1e-10;   ///< relative residual of the pressure CG
  int pressure_max_iterations = 2000;  ///< CG iteration cap
  // Scalar transport (docs/models/gas.md, scalar transport): gas temperature T and
  // vapour mass fraction Y,
  //   d(eps rho c_p T)/dt + div(eps rho c_p u T) = div(eps lambda grad T) + Q      [W/m3]
  //   d(eps rho Y)/dt     + div(eps rho u Y)     = div(eps rho D_AB grad Y) + S    [kg/m3/s]
  // conservative, van Leer-limited convection, SSP-RK2 (Heun) sub-cycled so each stage
  // is bounded; inlets carry the inlet values, outlets zero gradient, walls adiabatic.
  bool transport_scalars = false;        ///< false: T and Y stay at their initial values
  double heat_capacity = 1007.0;         ///< gas c_p, J/(kg K)
  double conductivity = 0.0257;          ///< gas lambda, W/(m K)
  double vapour_diffusivity = 2.6e-5;    ///< D_AB, m2/s
  double initial_temperature = 293.15;   ///< K
  double initial_vapour_fraction = 0.0;  ///< kg/kg
  double inlet_temperature = 293.15;     ///< K, carried in by every inlet
  double inlet_vapour_fraction = 0.0;    ///< kg/kg, carried in by every inlet
  /// T_ref of the sensible enthalpies in ScalarBalance's boundary terms and
  /// sensible_heat_content(), K (0 degC, the drying model's reference).
  double enthalpy_reference_temperature = 273.15;
};

/// Implicit gas-particle exchange per cell (W/m3 and kg m-3 s-1), held until the next call:
///   heat to the gas  q = heat_explicit - heat_implicit T
///   vapour           s = vapour_explicit - vapour_implicit Y
///   sensible enthalpy the vapour brings  e = enthalpy_explicit - enthalpy_implicit Y
/// Each vector is empty (no exchange) or one value per cell. See FvSolver::exchange.
struct ScalarExchange {
  std::vector<double> heat_implicit, heat_explicit;          // W m-3 K-1, W m-3
  std::vector<double> vapour_implicit, vapour_explicit;      // kg m-3 s-1 (per unit Y), kg m-3 s-1
  std::vector<double> enthalpy_implicit, enthalpy_explicit;  // W m-3 (per unit Y), W m-3
};

/// What one FvSolver::advance() or step() takes from the particles, held over its dt.
/// Every vector is empty (zero; for the gas fraction: unchanged) or one value per cell (three
/// per cell, x fastest, for the explicit drag).
struct FvStepInput {
  /// Gas fraction at the end of the step; advance() reaches it linearly over its substeps.
  std::vector<double> gas_fraction{};
  std::vector<double> drag_implicit{};  ///< beta = sum K_p / V_cell, kg m-3 s-1
  std::vector<double> drag_explicit{};  ///< f_exp = sum K_p v_p / V_cell, N/m3, 3 per cell
  // Only with FvSetup::transport_scalars (ignored otherwise):
  std::vector<double> heat_source{};    ///< Q, W/m3
  std::vector<double> vapour_source{};  ///< S, kg m-3 s-1
  ScalarExchange exchange{};            ///< implicit heat and vapour exchange (FvSolver::exchange)
};

/// Running totals of the scalar balances since construction (or reset_scalar_balance()).
struct ScalarBalance {
  double heat_source = 0.0;     ///< integral of Q dV dt, J
  double heat_outflow = 0.0;    ///< net enthalpy rho c_p T U.n A dt leaving through the boundary, J
  double vapour_source = 0.0;   ///< integral of S dV dt, kg
  double vapour_outflow = 0.0;  ///< net vapour leaving through the boundary, kg
  long scalar_substeps = 0;     ///< SSP-RK2 sub-cycles taken
  // Boundary terms split by kind, sensible enthalpy rho c_p (T - T_ref) (T_ref of FvSetup):
  double inlet_heat = 0.0;       ///< J in through inlet faces (net)
  double outlet_heat = 0.0;      ///< J out through outlet faces (net; backflow counts negative)
  double inlet_vapour = 0.0;     ///< kg in through inlet faces
  double outlet_vapour = 0.0;    ///< kg out through outlet faces
  double exchange_heat = 0.0;    ///< J given to the gas by the implicit exchange (q + e)
  double exchange_vapour = 0.0;  ///< kg given to the gas by the implicit exchange
};

/// Statistics of the last step (or of the last advance(): sums and maxima).
struct FvStats {
  int substeps = 0;                 ///< substeps taken
  long pressure_iterations = 0;     ///< CG iterations, summed
  int max_pressure_iterations = 0;  ///< largest CG count of one substep
  double pressure_error = 0.0;      ///< largest relative CG residual
  double mass_residual = 0.0;       ///< largest |D(eps)/Dt V + sum of face fluxes|, m3/s
  double dt = 0.0;                  ///< last substep, s
};

/// The solver. Faces of direction d are indexed over (n_d + 1) x n_e x n_f, x fastest.
class FvSolver {
 public:
  /// Builds the grid, the blocked cells and faces and the inlets; gas at rest, eps = 1,
  /// hydrostatic pressure. Throws std::invalid_argument for an inconsistent setup.
  explicit FvSolver(FvSetup setup);

  /// Advances by `dt` in substeps limited by the Courant and diffusion numbers, with the
  /// inputs `in` (FvStepInput) held over dt. Throws std::invalid_argument for an input of
  /// the wrong size, or exchange coefficients that are negative or in a solid cell.
  FvStats advance(double dt, const FvStepInput& in = {});
  /// One step of exactly dt, in.gas_fraction at its end (same inputs as advance()).
  FvStats step(double dt, const FvStepInput& in = {});
  /// Per cell, the time mean over the last advance() or step() of the T (K) and Y the
  /// exchange used (T-bar, Y-bar of FvSolver::exchange); the cell value where no time has
  /// passed or there was no exchange.
  [[nodiscard]] std::vector<double> exchange_temperature() const;
  [[nodiscard]] std::vector<double> exchange_vapour_fraction() const;
  /// Sensible enthalpy sum eps rho c_p (T - T_ref) V over the open cells, J.
  [[nodiscard]] double sensible_heat_content() const;
  /// Gas mass sum eps rho V over the open cells, kg.
  [[nodiscard]] double gas_mass() const;
  /// Sets T and Y in every cell (empty: unchanged).
  void set_scalars(const std::vector<double>& temperature, const std::vector<double>& vapour);
  /// Cell temperature, K (solid cells: initial value).
  [[nodiscard]] const std::vector<double>& temperature() const { return T_; }
  /// Cell vapour mass fraction, kg/kg.
  [[nodiscard]] const std::vector<double>& vapour_fraction() const { return Y_; }
  /// Enthalpy sum eps rho c_p T V over the open cells, J (eps: the transport's own gas
  /// fraction, advanced by the same face fluxes so constants are preserved exactly).
  [[nodiscard]] double heat_content() const;
  /// Vapour mass sum eps rho Y V over the open cells, kg.
  [[nodiscard]] double vapour_content() const;
  /// Running totals of sources and boundary outflow.
  [[nodiscard]] const ScalarBalance& scalar_balance() const { return balance_; }
  /// Largest stable substep for the current velocity.
  [[nodiscard]] double max_stable_dt() const;
  /// Cumulative wall seconds since construction spent in advance() and step(), by phase:
  /// "momentum" (explicit terms, jet source, predictor), "pressure" (projection: pressure
  /// equation, its solve, correction), "scalars" (T and Y transport and exchange) and
  /// "other" (the rest: substep choice, eps interpolation, history, continuity check), in
  /// that order. Their sum is the time spent in advance() and step().
  [[nodiscard]] std::vector<std::pair<std::string, double>> phase_seconds() const;
  /// Sums (substeps, pressure iterations) and maxima (the others) of every step since
  /// construction; dt is the last substep.
  [[nodiscard]] const FvStats& cumulative_stats() const { return cumulative_; }

  /// Sets the gas fraction now (no d(eps)/dt contribution: history reset to it).
  void set_gas_fraction(const std::vector<double>& eps);
  /// Sets face velocities (interstitial) from a function of position and component; the
  /// history is reset (the next step starts first order). Blocked faces stay zero.
  template <class F>
  void set_velocity(F&& f) {
    for (int d = 0; d < 3; ++d) {
      for (std::size_t q = 0; q < u_[d].size(); ++q) {
        if (face_type_[d][q] == kFaceFixed) continue;
        u_[d][q] = f(face_centre(d, q), d);
      }
    }
    sync_periodic_faces();
    reset_history();
  }

  /// Number of cells.
  [[nodiscard]] std::size_t cell_count() const { return ncell_; }
  /// Number of faces normal to d.
  [[nodiscard]] std::size_t face_count(int d) const { return u_[d].size(); }
  /// Cell index of (i, j, k).
  [[nodiscard]] std::size_t cell(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n_[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(n_[1]) * k);
  }
  /// Face index of the d-face at (i, j, k) (index along d from 0 to n_d).
  [[nodiscard]] std::size_t face(int d, int i, int j, int k) const {
    const std::size_t nx = static_cast<std::size_t>(n_[0]) + (d == 0 ? 1U : 0U);
    const std::size_t ny = static_cast<std::size_t>(n_[1]) + (d == 1 ? 1U : 0U);
    return static_cast<std::size_t>(i) + nx * (static_cast<std::size_t>(j) + ny * k);
  }
  /// Centre of cell c, m.
  [[nodiscard]] Point3 cell_centre(std::size_t c) const;
  /// Centre of d-face q, m.
  [[nodiscard]] Point3 face_centre(int d, std::size_t q) const;
  /// Cell size along d, m.
  [[nodiscard]] double spacing(int d) const { return h_[d]; }
  /// Cells along d (along z: the planes this solver holds, FvSetup::slabs).
  [[nodiscard]] int cells(int d) const { return n_[d]; }
  /// The planes of the grid this solver holds and owns (the whole grid without slabs).
  [[nodiscard]] const SlabWindow& window() const { return window_; }
  /// True when plane k of this solver (0: window().lo) is one it owns.
  [[nodiscard]] bool owned_plane(int k) const { return k >= own_lo_ && k < own_hi_; }
  /// True when d-faces of plane index k belong to this solver: those of its own planes,
  /// and the grid's top z-faces on the slab at the top.
  [[nodiscard]] bool owned_face(int d, int k) const {
    return owned_plane(k) || (d == 2 && k == n_[2] && top_of_grid_);
  }
  /// The sum of `values` over the ranks of the slabs, in place (nothing without slabs).
  void sum_over_ranks(std::span<double> values) const {
    if (setup_.slabs) setup_.slabs->sum(values);
  }
  /// True when cell c holds gas.
  [[nodiscard]] bool cell_open(std::size_t c) const { return open_[c] != 0; }
  /// True when d-face q carries a prescribed velocity (wall, blocked or inlet).
  [[nodiscard]] bool face_fixed(int d, std::size_t q) const {
    return face_type_[d][q] == kFaceFixed;
  }

  /// Interstitial face velocity of direction d, m/s.
  [[nodiscard]] const std::vector<double>& face_velocity(int d) const { return u_[d]; }
  /// Superficial face velocity eps_f u of direction d, m/s.
  [[nodiscard]] std::vector<double> superficial_velocity(int d) const;
  /// Cell pressure, Pa (includes the hydrostatic part; zero at the outlet centre).
  [[nodiscard]] const std::vector<double>& pressure() const { return p_; }
  /// Gas fraction in the cells (at the current time).
  [[nodiscard]] const std::vector<double>& gas_fraction() const { return eps_; }
  /// Cell-centred interstitial velocity, 3 per cell (x fastest); zero in solid cells.
  [[nodiscard]] std::vector<double> cell_velocity() const;
  /// Cell-centred pressure gradient, 3 per cell, Pa/m.
  [[nodiscard]] std::vector<double> cell_pressure_gradient() const;
  /// Simulated time, s.
  [[nodiscard]] double time() const { return time_; }
  /// Volumetric gas flow through all inlets, m3/s.
  [[nodiscard]] double inflow() const;
  /// Area of the faces that inlet i (FvSetup::inlets order) took, m2 (0: none).
  [[nodiscard]] double inlet_area(std::size_t i) const {
    return i < inlet_area_.size() ? inlet_area_[i] : 0.0;
  }
  /// Faces (of direction inlet_direction(i)) that inlet i took, in index order.
  [[nodiscard]] const std::vector<std::size_t>& inlet_faces(std::size_t i) const {
    return inlet_faces_.at(i);
  }
  [[nodiscard]] int inlet_direction(std::size_t i) const { return setup_.inlets.at(i).side / 2; }
  /// Sets inlet i's flow rate (m3/s, > 0 inwards; before the ramp's scale), spread uniformly
  /// over its faces as at construction; the next advance applies it. A distributor whose
  /// split follows its plenum (docs/models/distributor.md) changes it every coupling step.
  void set_inlet_flow_rate(std::size_t i, double flow_rate);
  /// The setup in force.
  [[nodiscard]] const FvSetup& setup() const { return setup_; }
  /// Eddy viscosity of the sub-grid jets per cell, Pa s (empty: no jet).
  [[nodiscard]] const std::vector<double>& eddy_viscosity() const { return mu_t_; }
  /// Momentum source of the sub-grid jets of the last step per z-face, N/m3 (empty: no jet).
  [[nodiscard]] const std::vector<double>& jet_force() const { return jet_force_; }
  /// Exit velocity U_J = Q / (pi d^2 / 4) of jet i at full flow, m/s.
  [[nodiscard]] double jet_exit_velocity(std::size_t i) const;

 private:
  friend struct FvStateAccess;  // checkpoint save/restore (cfd-node/src/fv_checkpoint.cpp)
  enum FaceType : std::uint8_t {
    kFaceUnknown = 0,
    kFaceFixed = 1,
    kFaceOutlet = 2,
    kFaceAlias = 3
  };

  // Loops over the d-faces (body(q, f), f = (i, j, k) of face q, f[d] from 0 to n_d) and
  // over the cells (body(c, f)); threaded over k-planes (cfd-node/src/fv_internal.hpp).
  // own planes only on a slab (fv_internal.hpp), every plane held with `held`.
  template <class Body>
  void for_each_face(int d, Body&& body, bool threaded = true, bool held = false) const;
  template <class Body>
  void for_each_cell(Body&& body) const;
  template <class Body>
  [[nodiscard]] double max_over_cells(Body&& body) const;
  /// The cells either side of a d-face along d (none beyond a box side; wrapped if periodic).
  struct FaceCells {
    bool has_m = false, has_p = false;  // a cell below / above the face
    std::size_t m = 0, p = 0;           // their indices
  };
  [[nodiscard]] FaceCells face_cells(int d, std::array<int, 3> f) const;
  /// A face whose velocity is solved for (not a wall, blocked, inlet or periodic alias).
  [[nodiscard]] static bool solved(std::uint8_t type) {
    return type == kFaceUnknown || type == kFaceOutlet;
  }
  /// (i, j, k) of d-face q and of cell c.
  [[nodiscard]] std::array<int, 3> face_ijk(int d, std::size_t q) const {
    const auto nx = static_cast<std::size_t>(n_[0]) + (d == 0 ? 1U : 0U);
    const auto ny = static_cast<std::size_t>(n_[1]) + (d == 1 ? 1U : 0U);
    return {static_cast<int>(q % nx), static_cast<int>((q / nx) % ny),
            static_cast<int>(q / (nx * ny))};
  }
  [[nodiscard]] std::array<int, 3> cell_ijk(std::size_t c) const {
    const auto nx = static_cast<std::size_t>(n_[0]);
    const auto ny = static_cast<std::size_t>(n_[1]);
    return {static_cast<int>(c % nx), static_cast<int>((c / nx) % ny),
            static_cast<int>(c / (nx * ny))};
  }
  /// Index of the d-face at f.
  [[nodiscard]] std::size_t face(int d, const std::array<int, 3>& f) const {
    return face(d, f[0], f[1], f[2]);
  }

  // The slab halo (fv_slabs.cpp): the ghost planes of the face velocities (all three) and
  // of cell fields from their owners; max and min over the ranks; no-ops without slabs.
  void exchange_faces(std::array<std::vector<double>, 3>& u) const;
  void exchange_cells(std::initializer_list<std::vector<double>*> fields) const;
  void max_over_ranks(std::span<double> values) const;
  /// The own planes' cells [owned_begin(), owned_end()) (all cells without slabs).
  [[nodiscard]] std::size_t owned_begin() const {
    return static_cast<std::size_t>(own_lo_) * static_cast<std::size_t>(n_[0]) *
           static_cast<std::size_t>(n_[1]);
  }
  [[nodiscard]] std::size_t owned_end() const {
    return static_cast<std::size_t>(own_hi_) * static_cast<std::size_t>(n_[0]) *
           static_cast<std::size_t>(n_[1]);
  }
  void set_window();
  void build_topology();
  void build_regular();
  [[nodiscard]] bool regular_stencil(int d, const std::array<int, 3>& f) const;
  void record_wall_fractions(int d, std::size_t q, const std::array<int, 3>& f);
  void build_inlets();
  void build_jets();
  void update_jet_force();
  void reset_history();
  void sync_periodic_faces();
  void apply_inlets(const std::vector<double>& eps);
  void apply_inlets_faces(const std::array<std::vector<double>, 3>& ef);
  void face_eps(const std::vector<double>& eps, std::array<std::vector<double>, 3>& out) const;
  void explicit_terms(std::array<std::vector<double>, 3>& out,
                      std::array<std::vector<double>, 3>* wall_implicit = nullptr) const;
  double momentum_flux_balance(int d, const std::array<int, 3>& f,
                               double* wall_implicit = nullptr) const;
  double momentum_flux_regular(int d, const std::array<int, 3>& f) const;
  /// The momentum stencil of one face of momentum_flux_balance, its indices resolved once
  /// (wrapped where periodic; -1: absent): built by momentum_stencil from the grid's
  /// topology, evaluated by stencil_flux_balance on the current fields. Faces off the
  /// interior kernel keep theirs (stencils_), so a step looks nothing up.
  struct StencilSide {                  // normal direction, the cell on one side of the face
    std::int32_t ua = -1, ub = -1;      // the cell's lower / upper d-face velocity (-1: no cell)
    std::int32_t qa = -1, qb = -1;      // their face gas fractions (qb unwrapped: an alias face)
    std::int32_t uu_a = -1, uu_b = -1;  // the d-faces beyond ua / ub (upwind values)
    std::int32_t ic = -1;               // the cell
  };
  enum EdgeKind : std::uint8_t { kEdgeInterior = 0, kEdgeWall = 1, kEdgeOutlet = 2 };
  struct StencilEdge {                        // one tangential edge (direction e, side s)
    std::int32_t qe[2] = {-1, -1};            // the e-faces transporting across it
    std::int32_t cell[4] = {-1, -1, -1, -1};  // the open cells around it, in summation order
    std::int32_t un = -1;                     // the neighbouring d-face along e
    std::int32_t up = -1, down = -1;          // the d-faces beyond the face / beyond un along e
    std::uint8_t ncell = 0;
    std::uint8_t kind = kEdgeInterior;  // a fixed e-face among qe / no neighbour (outlet)
    bool implicit = false;              // wall term of the face's own velocity implicit
    double uw = 0.0;                    // wall velocity (kEdgeWall)
    double dist = 0.0;                  // distance to the wall, m (kEdgeWall)
  };
  struct MomentumStencil {
    std::int32_t q = 0;   // the face
    StencilSide side[2];  // s = -1, +1
    StencilEdge edge[4];  // tangential e in order, s = -1, +1 each
  };
  [[nodiscard]] MomentumStencil momentum_stencil(int d, const std::array<int, 3>& f) const;
  double stencil_flux_balance(int d, const MomentumStencil& st, double* wall_implicit) const;
  // Inline: the loops of every part call them (fv_*.cpp).
  [[nodiscard]] long wrap(int d, long i) const {
    const long n = n_[d];
    return ((i % n) + n) % n;
  }
  [[nodiscard]] bool in_cells(int d, long i) const { return periodic_[d] || (i >= 0 && i < n_[d]); }
  /// Index of the d-face at f, wrapped where periodic; -1 outside the box.
  [[nodiscard]] long face_at(int d, std::array<long, 3> f) const;
  /// Variable-step BDF2 coefficients of a step (FvSolver::step; the defaults: BDF1).
  struct Bdf2 {
    double a0 = 1.0, a1 = -1.0, a2 = 0.0;  // d y/dt ~ (a0 y^{n+1} + a1 y^n + a2 y^{n-1}) / dt
    double x0 = 1.0, x1 = 0.0;             // explicit terms: x0 N^n + x1 N^{n-1}
  };
  /// Face fields of one step, from the predictor to the projection and the history.
  struct StepFaces {
    std::array<std::vector<double>, 3> ef1;   // face gas fraction at the new time
    std::array<std::vector<double>, 3> N;     // explicit terms at n
    std::array<std::vector<double>, 3> wimp;  // implicit wall-stress coefficients (wall distance)
    std::array<std::vector<double>, 3> U_n;   // superficial velocity at n
    std::array<std::vector<double>, 3> coef;  // eps_f / a_f: u = u* - coef grad(phi)
  };
  void predict_momentum(double dt, const Bdf2& bdf, const std::vector<double>& eps1,
                        const FvStepInput& in, StepFaces& sf);
  const std::vector<double>& project(double dt, const Bdf2& bdf, const std::vector<double>& eps1,
                                     const StepFaces& sf, FvStats& stats);
  [[nodiscard]] double outlet_pressure(const Point3& x) const;
  void solve_pressure(const std::vector<double>& rhs, const std::array<std::vector<double>, 3>& k,
                      std::vector<double>& phi, FvStats& stats);
  struct PressureCache;
  [[nodiscard]] std::vector<double> pinned_diagonal(
      const std::array<std::vector<double>, 3>& k) const;
  [[nodiscard]] double pressure_tolerance(double bn) const;
  void solve_pressure_multigrid(PressureCache& pc, const std::vector<double>& rhs,
                                std::vector<double>& phi, FvStats& stats) const;
  void assemble_pressure_matrix(PressureCache& pc,
                                const std::array<std::vector<double>, 3>& k) const;
  void solve_pressure_eigen(PressureCache& pc, const std::vector<double>& rhs,
                            std::vector<double>& phi, FvStats& stats) const;
  double continuity_residual(const std::vector<double>& deps_dt) const;
  void check_step_input(const FvStepInput& in) const;
  FvStats step_once(double dt, const std::vector<double>& eps_new, const FvStepInput& in);
  void reset_exchange_means();
  void transport(double dt, const FvStepInput& in);
  void exchange(double dt, const ScalarExchange& x);
  /// Boundary fluxes of one evaluation of scalar_rates (phi m3/s; heat relative to T_ref).
  struct BoundaryFlux {
    double out_T = 0.0, out_Y = 0.0;        // net, all boundary faces, absolute T
    double inlet_T = 0.0, inlet_Y = 0.0;    // into the domain through inlet faces
    double outlet_T = 0.0, outlet_Y = 0.0;  // out through the other boundary faces
  };
  /// Work arrays of scalar_rates: face fluxes of T and Y, the boundary faces with flow.
  struct ScalarScratch {
    std::array<std::vector<double>, 3> fT, fY;
    std::vector<std::pair<int, std::size_t>> boundary;
  };
  void scalar_face_fluxes(int d, const std::vector<double>& T, const std::vector<double>& Y,
                          const std::array<std::vector<double>, 3>& F,
                          ScalarScratch& scratch) const;
  void scalar_boundary_fluxes(const std::vector<double>& T, const std::vector<double>& Y,
                              const std::array<std::vector<double>, 3>& F, BoundaryFlux& out,
                              ScalarScratch& scratch) const;
  void scalar_cell_rates(const std::array<std::vector<double>, 3>& F, const ScalarScratch& scratch,
                         const FvStepInput& in, std::vector<double>& rT,
                         std::vector<double>& rY) const;
  [[nodiscard]] double scalar_cycles_needed(double dt, const std::array<std::vector<double>, 3>& F,
                                            std::vector<double>& div) const;
  void scalar_rates(const std::vector<double>& T, const std::vector<double>& Y,
                    const std::array<std::vector<double>, 3>& F, std::vector<double>& rT,
                    std::vector<double>& rY, BoundaryFlux& out, ScalarScratch& scratch,
                    const FvStepInput& in) const;

  FvSetup setup_;
  std::array<int, 3> n_{};
  SlabWindow window_;  // the planes held (whole grid without slabs)
  int own_lo_ = 0;     // own planes [own_lo_, own_hi_) in this solver's k
  int own_hi_ = 0;
  bool top_of_grid_ = true;  // the planes held reach the grid's top (window_.hi == n_z)
  std::array<double, 3> h_{};
  std::array<bool, 3> periodic_{};
  std::size_t ncell_ = 0;
  std::vector<std::uint8_t> open_;
  std::array<std::vector<std::uint8_t>, 3> face_type_;
  // 1 where the momentum stencil of a face lies inside the box, away from walls and
  // blocked faces (momentum_flux_regular: same arithmetic as the general routine).
  std::array<std::vector<std::uint8_t>, 3> regular_;
  // The other solved faces' stencils (momentum_stencil), and each face's entry (-1: none).
  std::array<std::vector<MomentumStencil>, 3> stencils_;
  std::array<std::vector<std::int32_t>, 3> stencil_of_;
  std::array<std::array<long, 3>, 3> fstride_{};  // face-array stride along e of d-faces
  std::array<long, 3> cstride_{};                 // cell-array stride along e
  int threads_ = 1;
  bool parallel_ = false;
  // Wall distance / (h_e) at the tangential edges of faces next to a curved solid wall,
  // key 4 q + 2 (rank of e among the tangential directions) + (s > 0); absent: 0.5.
  std::array<std::unordered_map<std::size_t, double>, 3> wall_frac_;
  std::array<std::vector<double>, 3> u_;               // interstitial, current
  std::array<std::vector<double>, 3> epsf_;            // face gas fraction, current
  std::array<std::vector<double>, 3> U_old_;           // superficial eps_f u at n-1
  std::array<std::vector<double>, 3> N_old_;           // explicit terms at n-1
  std::array<std::vector<double>, 3> inlet_U_;         // superficial inlet velocity (inward sign)
  std::vector<double> inlet_area_;                     // area taken by each inlet, m2
  std::vector<std::vector<std::size_t>> inlet_faces_;  // faces of each inlet
  std::vector<double> mu_t_;                           // jets' eddy viscosity per cell, Pa s
  std::vector<double> jet_force_;                      // jets' momentum source per z-face, N/m3
  struct JetData {
    std::vector<std::size_t> inlet_faces;  // the nozzle's z-faces at the bottom
    std::vector<std::size_t> faces;        // the solved z-face above each
    std::vector<std::size_t> zone;         // bottom-layer cells whose momentum inflow is balanced
    std::vector<std::size_t> ambient;      // bottom-layer cells giving the ambient pressure
    double exit_velocity = 0.0;            // U_J at full flow, m/s
    double flow_rate = 0.0;                // Q at full flow, m3/s
  };
  std::vector<JetData> jet_data_;
  double inlet_scale_ = 1.0;  // setup_.inlet_ramp at the current step
  std::vector<double> p_;
  std::vector<double> eps_, eps_old_;
  double dt_old_ = 0.0;
  bool have_history_ = false;
  double time_ = 0.0;
  Point3 outlet_ref_{};
  bool has_outlet_ = false;

  std::vector<double> T_, Y_;   // cell temperature and vapour fraction
  std::vector<double> eps_sc_;  // gas fraction of the scalar transport (see heat_content)
  std::vector<double> exch_T_sum_, exch_Y_sum_;  // sum over exchange steps of dt T-bar, dt Y-bar
  double exch_time_ = 0.0;                       // sum of those dt
  ScalarBalance balance_;

  std::shared_ptr<PressureCache> pcache_;
  // Work arrays of step_once (no state: their values do not outlive a step).
  StepFaces scratch_;
  std::vector<double> eps1_, deps_, rhs_, phi_;
  std::array<std::vector<double>, 3> kf_;

  // Wall seconds by phase (phase_seconds(): momentum, pressure, scalars, other) and the
  // running statistics of every step (cumulative_stats()).
  std::array<double, 4> phase_s_{};
  FvStats cumulative_;
};

}  // namespace wurster::cfd
