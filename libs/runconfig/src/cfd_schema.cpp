// Config keys of the cfd section.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sections.hpp"
#include "wurster/cfd/backend_table.hpp"

namespace wurster::runconfig::sections {

using config::Schema;

namespace {

// cfd.fv.*: the finite-volume backend (cfd-node/include/wurster/cfd/fv_solver.hpp).
void add_cfd_fv(Schema& s, const config::When& fv) {
  auto& courant =
      s.add_double("cfd.fv.courant", 0.5, "",
                   "Courant limit of a substep, sum over x y z of |u| dt / h", 0.0, 1.0);
  courant.min_exclusive = true;
  courant.when = fv;
  auto& diff = s.add_double("cfd.fv.diffusion_number", 0.05, "",
                            "Limit of nu dt / h_min^2 per substep (explicit viscous stress; "
                            "stable below about 0.08)",
                            0.0, 0.08);
  diff.min_exclusive = true;
  diff.when = fv;
  s.add_choice("cfd.fv.convection", "limited", {"limited", "central"},
               "Momentum convection: limited = upwind-biased van Leer TVD, central = 2nd-order "
               "central (for resolved laminar flow)")
      .when = fv;
  s.add_choice("cfd.fv.pressure_preconditioner", "multigrid",
               {"multigrid", "jacobi", "incomplete_cholesky"},
               "Preconditioner of the conjugate-gradient pressure solver: multigrid = one "
               "geometric V-cycle (blocked faces kept on every level), jacobi / "
               "incomplete_cholesky = Eigen's (slower: cfd-node/README.md)")
      .when = fv;
  s.add_choice("cfd.fv.pressure_solver", "cg", {"cg", "hypre"},
               "Pressure solver: cg = the fv kernel's conjugate gradients (preconditioner "
               "cfd.fv.pressure_preconditioner), hypre = hypre's Struct PCG with a PFMG "
               "V-cycle, the grid cut into z-slabs over the MPI ranks; a run under mpirun on "
               "several ranks always uses hypre (docs/parallel-cfd.md)")
      .when = fv;
  s.add_choice("cfd.fv.drag_face_weighting", "flux", {"flux", "arithmetic"},
               "Interphase drag on the staggered grid: flux = a cell's gas velocity is its mean "
               "face flux over its own gas fraction and the faces take beta eps_f / eps_cell "
               "(true interstitial velocity under a bed surface; exact third law); arithmetic = "
               "plain means of face velocities and cell beta (same where eps is uniform)")
      .when = fv;
  s.add_int("cfd.fv.threads", 0, "",
            "Threads of the fv momentum, pressure and scalar loops (0 = all cores); results are "
            "bitwise the same for any count",
            0.0, 1024.0)
      .when = fv;
  s.add_double("cfd.fv.thread_poll", 0.0, "s",
               "How long an idle fv thread polls for the next loop before it sleeps (adapts "
               "down where polling keeps failing; 0 = sleep at once, best on a shared, "
               "loaded machine; try 5e-5 on a quiet one: docs/performance.md); timing only, "
               "results are bitwise the same",
               0.0, 1e-3)
      .when = fv;
  auto& tol = s.add_double("cfd.fv.pressure_tolerance", 1e-8, "",
                           "Pressure-solver residual relative to the face-flux norm", 0.0, 1e-2);
  tol.min_exclusive = true;
  tol.when = fv;
  s.add_int("cfd.fv.pressure_max_iterations", 2000, "", "Iteration cap of the pressure solver", 1.0)
      .when = fv;
  s.add_double("cfd.fv.temperature", 293.15, "K",
               "Initial gas temperature (uniform); transported from there when "
               "cfd.fv.transport_scalars",
               0.0)
      .when = fv;
  s.add_double("cfd.fv.vapour_fraction", 0.0, "",
               "Initial vapour mass fraction of the gas (uniform), kg vapour / kg gas", 0.0, 1.0)
      .when = fv;
  s.add_bool("cfd.fv.transport_scalars", true,
             "Transport gas temperature and vapour fraction (convection, diffusion, the "
             "heat_source / vapour_source of the coupler); false: held at their initial values")
      .when = fv;
  s.add_double("cfd.fv.inlet_temperature", 293.15, "K",
               "Temperature of the gas entering at every inlet", 0.0)
      .when = fv;
  s.add_double("cfd.fv.inlet_vapour_fraction", 0.0, "",
               "Vapour mass fraction of the gas entering at every inlet (humidity)", 0.0, 1.0)
      .when = fv;
  s.add_double("cfd.fv.vapour_diffusivity", 2.6e-5, "m2/s",
               "Binary diffusivity D_AB of the vapour in the gas (water in air at 298 K: "
               "0.26 cm2/s, Cussler, Diffusion, table 5.1-1)",
               0.0)
      .when = fv;
  s.add_double("cfd.fv.vessel_radius", 0.0, "m",
               "Cells whose centre lies further than this from the axis x = y = 0 are solid "
               "(0: no vessel wall inside the grid box)",
               0.0)
      .when = fv;
  s.add_double("cfd.fv.tube.radius", 0.0, "m",
               "Radius of the zero-thickness Wurster tube wall around x = y = 0 (0: no tube)", 0.0)
      .when = fv;
  s.add_double("cfd.fv.tube.z0", 0.015, "m", "Lower edge of the tube (partition gap above z = 0)")
      .when = fv;
  s.add_double("cfd.fv.tube.z1", 0.165, "m", "Upper edge of the tube").when = fv;
  // The distributor of geometry.vessel as inlets (docs/cases.md, Geometry).
  s.add_bool("cfd.fv.distributor.enabled", false,
             "Inlets from the vessel's distributor (geometry.vessel strea1 / lab_cc): nozzle, "
             "open central base D_i..D_b, orifice ring D_b..D_c (on the sloped bowl: the tops "
             "of its blocked-cell staircase); inlet_1..3 must then be unused")
      .when = fv;
  s.add_double("cfd.fv.distributor.fluidization_flow", 73.3, "m3/h",
               "Fluidization air through the distributor (STREA-1 run 2: 73.3)", 0.0)
      .when = fv;
  s.add_double("cfd.fv.distributor.central_fraction", 0.582, "",
               "Fraction of the fluidization air entering through the open central base "
               "(single-phase estimate 0.529-0.635, docs/cases.md, Geometry); with split "
               "computed, the share the run starts from",
               0.0, 1.0)
      .when = fv;
  s.add_double("cfd.fv.distributor.atomization_flow", 3.50, "m3/h",
               "Atomization air through the nozzle orifice D_n at the centre (STREA-1 run 2: 3.50)",
               0.0)
      .when = fv;
  s.add_double("cfd.fv.distributor.open_area_fraction", 0.04, "",
               "Open-area fraction of the orifice ring (~4 %): its loss (ring_loss) sets the "
               "computed split and is reported with an imposed one (the orifices are far below "
               "the cell size, so the ring enters as a uniform superficial velocity)",
               0.0, 1.0)
      .when = fv;
  s.add_choice("cfd.fv.distributor.split", "imposed", {"imposed", "computed"},
               "How the fluidization air divides between the central base and the orifice ring: "
               "imposed = central_fraction; computed = from a common plenum under both, each "
               "part's loss (ring_loss, central_loss_coefficient, the screen with placement "
               "plenum) solved every coupling step against the gas pressure above it "
               "(docs/models/distributor.md)")
      .when = fv;
  s.add_choice("cfd.fv.distributor.ring_loss", "perforated_plate", {"perforated_plate", "orifice"},
               "Loss of the orifice ring in the computed split, per approach velocity over the "
               "ring's true area: perforated_plate = Blevins (1984) thick plate K = [0.5 (1 - a) "
               "+ (1 - a^2)] / a^2; orifice = Kunii & Levenspiel (1991) ch. 3, K = 1 / (C_d^2 a^2) "
               "(a = open_area_fraction)")
      .when = fv;
  {
    auto& cd = s.add_double("cfd.fv.distributor.discharge_coefficient", 0.6, "",
                            "Discharge coefficient C_d of the ring's orifices (ring_loss orifice; "
                            "about 0.6 for a thin plate, toward 0.8 for a plate thicker than the "
                            "orifice diameter, Kunii & Levenspiel 1991 ch. 3)",
                            0.0, 1.0);
    cd.min_exclusive = true;
    cd.when = fv;
  }
  s.add_double("cfd.fv.distributor.central_loss_coefficient", 0.0, "",
               "Loss coefficient of the open central base itself per its approach velocity "
               "(computed split; 0 = fully open, the screen's loss comes on top with "
               "cfd.fv.screen.placement plenum)",
               0.0)
      .when = fv;
  s.add_double(
       "cfd.fv.distributor.relaxation_time", 0.01, "s",
       "Computed split: the inlet flows follow the plenum's solution with the weight "
       "min(1, coupling_dt / relaxation_time) per step (0: the solution whole each step, "
       "which oscillated in the fv tests); damps the feedback of the gas's inertia on "
       "the sampled pressures (0.01 s converged in the STREA-1 runs; estimated stable above "
       "about 4 ms there, "
       "docs/models/distributor.md)",
       0.0)
      .when = fv;
  // The nozzle's atomization air (docs/models/atomization-jet.md).
  s.add_choice("cfd.fv.nozzle.model", "inlet", {"inlet", "subgrid_jet"},
               "Atomization air of the distributor's nozzle: inlet = a plain velocity inlet over "
               "the nozzle's bottom faces (true mass flow; on cells larger than D_n far too little "
               "momentum), subgrid_jet = the same faces plus a momentum source making the "
               "momentum flux rho Q U_J (U_J = Q / (pi D_n^2 / 4)) and the round jet's eddy "
               "viscosity in its cone (needs cfd.fv.distributor.enabled)")
      .when = fv;
  s.add_double("cfd.fv.nozzle.spreading_rate", 0.094, "",
               "subgrid_jet: spreading rate S = d r_1/2 / dx of the round jet, which sets its "
               "eddy viscosity nu_T = 0.1682 S U_J D_n (Hussein, Capp & George 1994: 0.094)",
               0.05, 0.2)
      .when = fv;
  s.add_double("cfd.fv.nozzle.virtual_origin", 4.0, "",
               "subgrid_jet: virtual origin x0 of the far-field jet above the nozzle exit, in "
               "nozzle diameters (Hussein, Capp & George 1994: 4); the eddy viscosity starts "
               "where S (x - x0) reaches the radius of the nozzle's faces",
               -20.0, 20.0)
      .when = fv;
  s.add_double("cfd.fv.nozzle.region_half_widths", 2.5, "",
               "subgrid_jet: radius of the eddy-viscosity region in jet half-widths r_1/2 = "
               "S (x - x0) (at 2.5 the self-similar profile is down to 8 % of the centreline)",
               1.0, 5.0)
      .when = fv;
  s.add_double("cfd.fv.nozzle.jet_length", 0.0, "m",
               "subgrid_jet: height of the eddy-viscosity region above the nozzle exit (0: up to "
               "the top of the grid)",
               0.0)
      .when = fv;
  s.add_bool("cfd.fv.screen.enabled", false,
             "Wire-mesh screen over the distributor as a porous zone: the first open cell layer "
             "above the distributor surface, momentum sink (K/dz) 1/2 rho |U| U "
             "(docs/models/distributor.md, wire-mesh screen)")
      .when = fv;
  s.add_double("cfd.fv.screen.open_area_fraction", 0.36, "",
               "Open-area fraction (porosity) of the screen", 0.05, 0.8)
      .when = fv;
  s.add_double("cfd.fv.screen.aperture", 0.25e-3, "m", "Aperture width of the screen (Re length)",
               0.0)
      .when = fv;
  s.add_choice(
       "cfd.fv.screen.model", "blevins", {"blevins", "perry"},
       "Screen loss K(a, Re), Re = aperture U rho / (a mu): blevins = Blevins (1984) round-wire "
       "screens, K = beta(Re) (1 - a^2) / a^2; perry = Perry's orifice form K = (1 - a^2) / "
       "(C^2 a^2) with the reference study's C = 0.1 sqrt(Re) (docs/models/distributor.md)")
      .when = fv;
  s.add_choice("cfd.fv.screen.placement", "grid", {"grid", "plenum"},
               "Where the screen's loss acts: grid = a porous zone in the first open cell layer "
               "above the distributor; plenum = in each part's loss of the computed split "
               "(cfd.fv.distributor.split computed), 1D through the screen over that part")
      .when = fv;
  s.add_double("cfd.fv.ramp.up_time", 0.0, "s",
               "Inlet ramp: every inlet's flow rises linearly from start_fraction to its "
               "flow_rate over this time (0: no ramp, constant flow)",
               0.0)
      .when = fv;
  s.add_double("cfd.fv.ramp.hold_time", 0.0, "s", "Inlet ramp: time held at full flow", 0.0).when =
      fv;
  s.add_double(
       "cfd.fv.ramp.down_time", 0.0, "s",
       "Inlet ramp: time to fall back to start_fraction after the hold (0: stay at full flow)", 0.0)
      .when = fv;
  s.add_double("cfd.fv.ramp.start_fraction", 0.0, "",
               "Inlet ramp: flow at the start and after the ramp down, as a fraction of flow_rate",
               0.0, 1.0)
      .when = fv;
  for (const char* name : {"inlet_1", "inlet_2", "inlet_3"}) {
    const std::string base = std::string("cfd.fv.") + name + ".";
    s.add_double(base + "flow_rate", 0.0, "m3/h",
                 "Volumetric gas flow entering through this bottom-face region (0: unused)", 0.0)
        .when = fv;
    s.add_double(base + "inner_radius", 0.0, "m",
                 "Bottom-face cells whose centre is at least this far from the axis belong to it",
                 0.0)
        .when = fv;
    s.add_double(base + "outer_radius", 10.0, "m",
                 "... and closer than this (the default covers the whole bottom face); a face "
                 "already in a lower-numbered inlet stays there",
                 0.0)
        .when = fv;
  }
}

// cfd.prescribed.*: the analytic gas field (cfd-node/include/wurster/cfd/backend.hpp).
void add_cfd_prescribed(Schema& s, const config::When& prescribed) {
  s.add_choice("cfd.prescribed.profile", "uniform", {"uniform", "pipe_poiseuille"},
               "Prescribed velocity: uniform, or laminar pipe flow along z around x = y = 0")
      .when = prescribed;
  s.add_vec3("cfd.prescribed.velocity", {0.0, 0.0, 0.0}, "m/s",
             "Gas velocity of the uniform profile")
      .when = prescribed;
  s.add_double("cfd.prescribed.mean_velocity", 1.0, "m/s",
               "Mean axial velocity of the pipe_poiseuille profile (centre: twice this)")
      .when = prescribed;
  s.add_double("cfd.prescribed.pipe_radius", 0.025, "m",
               "Pipe radius of the pipe_poiseuille profile", 0.0)
      .when = prescribed;
  s.add_double("cfd.prescribed.temperature", 293.15, "K", "Gas temperature", 0.0).when = prescribed;
  s.add_double("cfd.prescribed.vapour_fraction", 0.0, "", "Vapour mass fraction of the gas", 0.0,
               1.0)
      .when = prescribed;
}

// The cross-key checks of the fv keys.
void check_cfd_fv(const config::Config& cfg) {
  for (const char* name : {"inlet_1", "inlet_2", "inlet_3"}) {
    const std::string base = std::string("cfd.fv.") + name + ".";
    if (cfg.get_double(base + "outer_radius") <= cfg.get_double(base + "inner_radius")) {
      throw config::ConfigError(base + "outer_radius must exceed " + base + "inner_radius");
    }
  }
  if (cfg.get_bool("cfd.fv.distributor.enabled")) {
    const std::string v = cfg.get_string("geometry.vessel");
    if (v != "strea1" && v != "lab_cc") {
      throw config::ConfigError(
          "cfd.fv.distributor.enabled: needs geometry.vessel strea1 or lab_cc, got '" + v + "'");
    }
    for (const char* name : {"inlet_1", "inlet_2", "inlet_3"}) {
      const std::string key = std::string("cfd.fv.") + name + ".flow_rate";
      if (cfg.get_double(key) != 0.0) {
        throw config::ConfigError(key +
                                  ": must be 0 with cfd.fv.distributor.enabled (the "
                                  "distributor defines the inlets)");
      }
    }
  }
  if (cfg.get_bool("cfd.fv.distributor.enabled") &&
      cfg.get_string("cfd.fv.distributor.split") == "computed") {
    const bool screen_in_plenum = cfg.get_bool("cfd.fv.screen.enabled") &&
                                  cfg.get_string("cfd.fv.screen.placement") == "plenum";
    if (cfg.get_double("cfd.fv.distributor.central_loss_coefficient") == 0.0 && !screen_in_plenum) {
      throw config::ConfigError(
          "cfd.fv.distributor.split: computed needs a loss on the open central base (else it would "
          "take any flow): set cfd.fv.screen.enabled true with cfd.fv.screen.placement plenum, or "
          "cfd.fv.distributor.central_loss_coefficient > 0");
    }
  }
  if (cfg.get_bool("cfd.fv.screen.enabled") &&
      cfg.get_string("cfd.fv.screen.placement") == "plenum" &&
      !(cfg.get_bool("cfd.fv.distributor.enabled") &&
        cfg.get_string("cfd.fv.distributor.split") == "computed")) {
    throw config::ConfigError(
        "cfd.fv.screen.placement: plenum needs cfd.fv.distributor.split computed (with an imposed "
        "split "
        "the plenum's losses are not solved, so the screen would act nowhere); got split '" +
        cfg.get_string("cfd.fv.distributor.split") + "'");
  }
  if (cfg.get_string("cfd.fv.nozzle.model") == "subgrid_jet") {
    if (!cfg.get_bool("cfd.fv.distributor.enabled")) {
      throw config::ConfigError(
          "cfd.fv.nozzle.model: 'subgrid_jet' needs cfd.fv.distributor.enabled "
          "(the jet is the distributor's nozzle; use 'inlet' with inlet_1..3)");
    }
    if (!(cfg.get_double("cfd.fv.distributor.atomization_flow") > 0.0)) {
      throw config::ConfigError(
          "cfd.fv.nozzle.model: 'subgrid_jet' needs "
          "cfd.fv.distributor.atomization_flow > 0, got 0");
    }
  }
  if (cfg.get_bool("cfd.fv.screen.enabled") && !cfg.get_bool("cfd.fv.distributor.enabled")) {
    throw config::ConfigError(
        "cfd.fv.screen.enabled: needs cfd.fv.distributor.enabled (the screen lies on it)");
  }
  if (cfg.get_double("cfd.fv.tube.radius") > 0.0 &&
      cfg.get_double("cfd.fv.tube.z1") <= cfg.get_double("cfd.fv.tube.z0")) {
    throw config::ConfigError("cfd.fv.tube.z1 must exceed cfd.fv.tube.z0");
  }
}

// The parameter block of each backend, found by the prefix its registration names
// (BackendInfo::keys, libs/cfd_backends/include/wurster/cfd/backend_table.hpp), with its cross-key
// checks (none: nullptr).
struct KeyBlock {
  const char* keys;
  void (*add)(Schema&, const config::When&);
  void (*check)(const config::Config&);
};
constexpr KeyBlock kKeyBlocks[] = {
    {"cfd.prescribed", add_cfd_prescribed, nullptr},
    {"cfd.fv", add_cfd_fv, check_cfd_fv},
};

const KeyBlock& key_block(const cfd::BackendInfo& info) {
  for (const auto& b : kKeyBlocks) {
    if (info.keys == b.keys) {
      return b;
    }
  }
  throw std::logic_error("cfd backend '" + info.name + "' names the parameter block '" + info.keys +
                         ".*', which libs/runconfig/src/cfd_schema.cpp does not declare");
}

}  // namespace

void add_cfd(Schema& s) {
  const auto& backends = cfd::backend_infos();
  std::vector<std::string> names;
  std::string doc = "Gas solver backend:";
  for (const auto& b : backends) {
    names.push_back(b.name);
    doc += (names.size() == 1 ? " " : "; ") + b.name + " = " + b.doc;
  }
  s.add_choice("cfd.backend", backends.front().name, names, doc);
  for (const auto& b : backends) {
    key_block(b).add(s, config::When{"cfd.backend", b.name});
  }
  s.add_int("cfd.ranks", 1, "",
            "Processes (MPI ranks) the coupled gas solver runs on: `wurster run` starts "
            "cfd-node with `mpirun -np N` when N > 1 (on this host, or on the hosts of "
            "run.hostfile), each rank owning whole z-planes of the grid (grid.cells z / N, "
            "the first z mod N ranks one more) and exchanging their cells with the coupler "
            "itself; the pressure equation is then solved by hypre over the ranks. fv only, "
            "and at most grid.cells z ranks. Results agree with one rank to the pressure "
            "tolerance, not bitwise (docs/parallel-cfd.md). Without cfd.fv.threads each rank "
            "gets its part of the gas solver's cores. cfd-node --standalone takes mpirun's "
            "count instead",
            1.0, 4096.0);
}

void check_cfd(const config::Config& cfg) {
  const std::int64_t ranks = cfg.get_int("cfd.ranks");
  if (ranks > 1 && cfg.get_string("cfd.backend") != "fv") {
    throw config::ConfigError("cfd.ranks: value " + std::to_string(ranks) + " needs cfd.backend " +
                              "fv (got '" + cfg.get_string("cfd.backend") +
                              "'): only the fv gas solver runs over MPI ranks "
                              "(docs/parallel-cfd.md); set cfd.ranks: 1");
  }
  const std::int64_t planes = cfg.get_int3("grid.cells")[2];
  if (ranks > planes) {
    throw config::ConfigError("cfd.ranks: value " + std::to_string(ranks) + " is more than the " +
                              std::to_string(planes) +
                              " z-planes of grid.cells (each rank owns at least one whole "
                              "z-plane: at most " +
                              std::to_string(planes) + ")");
  }
  const cfd::BackendInfo* info = cfd::find_backend_info(cfg.get_string("cfd.backend"));
  if (info != nullptr && key_block(*info).check != nullptr) {
    key_block(*info).check(cfg);
  }
}

}  // namespace wurster::runconfig::sections
