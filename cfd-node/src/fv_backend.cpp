#include "wurster/cfd/fv_backend.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "wurster/cfd/geometry_blocking.hpp"
#include "wurster/cfd/hypre_pressure.hpp"
#include "wurster/cfd/porous_screen.hpp"
#include "wurster/geometry/vessel_config.hpp"

namespace wurster::cfd {

namespace {

constexpr double kM3PerHour = 1.0 / 3600.0;  // m3/s per m3/h
constexpr double kPi = 3.14159265358979323846;

}  // namespace

DistributorInlets distributor_inlets(const config::Config& cfg, const geometry::VesselParams& vp) {
  DistributorInlets out;
  const auto lo = cfg.get_vec3("grid.lower");
  const auto hi = cfg.get_vec3("grid.upper");
  const auto n = cfg.get_int3("grid.cells");
  const double hx = (hi[0] - lo[0]) / static_cast<double>(n[0]);
  const double hy = (hi[1] - lo[1]) / static_cast<double>(n[1]);
  const double hz = (hi[2] - lo[2]) / static_cast<double>(n[2]);
  // Nozzle: the bottom faces within D_n/2 of the axis; when the orifice is smaller than a
  // cell (5 mm in 7.8 mm cells) no face centre lies inside it, and the faces nearest the
  // axis take it (four around the axis on an even grid): same flow, larger area.
  double r_near = 1e300;
  for (long j = 0; j < n[1]; ++j) {
    for (long i = 0; i < n[0]; ++i) {
      const double x = lo[0] + (static_cast<double>(i) + 0.5) * hx;
      const double y = lo[1] + (static_cast<double>(j) + 0.5) * hy;
      r_near = std::min(r_near, std::hypot(x, y));
    }
  }
  out.nozzle_radius = std::max(0.5 * vp.d_n, r_near * (1.0 + 1e-9));
  const double q_fl = cfg.get_double("cfd.fv.distributor.fluidization_flow") * kM3PerHour;
  const double f_c = cfg.get_double("cfd.fv.distributor.central_fraction");
  const double q_at = cfg.get_double("cfd.fv.distributor.atomization_flow") * kM3PerHour;
  InletPatch noz;
  noz.side = 4;
  noz.flow_rate = q_at;
  noz.outer_radius = out.nozzle_radius;
  InletPatch base;  // the open central base, D_i .. D_b (bowl) / the plate inside D_b (flat)
  base.side = 4;
  base.on_solid_surface = true;
  base.flow_rate = f_c * q_fl;
  base.inner_radius = out.nozzle_radius;
  const bool bowl = vp.distributor == geometry::Distributor::kBowl;
  const double r_b = 0.5 * (bowl ? vp.d_b : vp.d_b > 0.0 ? vp.d_b : vp.d_t);
  base.outer_radius = r_b;
  base.z_max = 0.5 * hz;  // the base is the flat plate at z = 0
  InletPatch ring;        // the orifice ring D_b .. D_c: the bowl's sloped wall or the flat annulus
  ring.side = 4;
  ring.on_solid_surface = true;
  ring.flow_rate = (1.0 - f_c) * q_fl;
  ring.inner_radius = r_b;
  ring.outer_radius = 0.5 * vp.d_c;
  ring.z_max = (bowl ? vp.h_d : 0.0) + 0.5 * hz;
  // A computed split (docs/models/distributor.md) may move any share to either part: both
  // take their faces, starting from the imposed share.
  const bool computed = cfg.get_string("cfd.fv.distributor.split") == "computed";
  if (q_at > 0.0) out.inlets.push_back(noz);
  if (base.flow_rate > 0.0 || computed) {
    out.base_inlet = static_cast<int>(out.inlets.size());
    out.inlets.push_back(base);
  }
  if (ring.flow_rate > 0.0 || computed) {
    out.ring_inlet = static_cast<int>(out.inlets.size());
    out.inlets.push_back(ring);
  }
  const double r_i = 0.5 * vp.d_i;
  out.base_area = kPi * (r_b * r_b - r_i * r_i);
  // True (not staircase) area of the ring: the frustum's lateral area for the bowl.
  const double r_c = 0.5 * vp.d_c;
  out.ring_area =
      bowl ? kPi * (r_b + r_c) * std::hypot(r_c - r_b, vp.h_d) : kPi * (r_c * r_c - r_b * r_b);
  out.ring_flow = ring.flow_rate;
  out.base_flow = base.flow_rate;
  out.screen_radius = r_c;
  return out;
}

FvSetup fv_setup_from_config(const config::Config& cfg, std::shared_ptr<SlabComm> slabs) {
  FvSetup s;
  const auto lo = cfg.get_vec3("grid.lower");
  const auto hi = cfg.get_vec3("grid.upper");
  const auto n = cfg.get_int3("grid.cells");
  for (int d = 0; d < 3; ++d) {
    s.cells[d] = static_cast<int>(n[d]);
    s.lower[d] = lo[d];
    s.upper[d] = hi[d];
  }
  // Bottom: wall opened by the inlets; top: fixed-pressure outlet; sides: no-slip walls.
  s.sides = {SideType::kWall, SideType::kWall, SideType::kWall,
             SideType::kWall, SideType::kWall, SideType::kOutlet};
  s.density = cfg.get_double("gas.density");
  s.viscosity = cfg.get_double("gas.viscosity");
  s.gravity = cfg.get_vec3("gravity");
  s.courant = cfg.get_double("cfd.fv.courant");
  s.diffusion_number = cfg.get_double("cfd.fv.diffusion_number");
  s.convection = cfg.get_string("cfd.fv.convection") == "central" ? ConvectionScheme::kCentral
                                                                  : ConvectionScheme::kLimited;
  const std::string pc = cfg.get_string("cfd.fv.pressure_preconditioner");
  s.preconditioner = pc == "jacobi"                ? PressurePreconditioner::kJacobi
                     : pc == "incomplete_cholesky" ? PressurePreconditioner::kIncompleteCholesky
                                                   : PressurePreconditioner::kMultigrid;
  // On several MPI ranks the pressure is always solved by hypre (docs/parallel-cfd.md).
  if (slabs) {
    s.pressure_solver = make_hypre_pressure_solver(slabs->window());
    s.slabs = std::move(slabs);
  } else if (cfg.get_string("cfd.fv.pressure_solver") == "hypre" || launched_as_ranks()) {
    s.pressure_solver = make_hypre_pressure_solver();
  }
  s.threads = static_cast<int>(cfg.get_int("cfd.fv.threads"));
  s.thread_poll_ns = static_cast<long>(1e9 * cfg.get_double("cfd.fv.thread_poll"));
  s.flux_consistent_drag = cfg.get_string("cfd.fv.drag_face_weighting") == "flux";
  s.pressure_tolerance = cfg.get_double("cfd.fv.pressure_tolerance");
  s.pressure_max_iterations = static_cast<int>(cfg.get_int("cfd.fv.pressure_max_iterations"));
  s.transport_scalars = cfg.get_bool("cfd.fv.transport_scalars");
  s.heat_capacity = cfg.get_double("gas.heat_capacity");
  s.conductivity = cfg.get_double("gas.conductivity");
  s.vapour_diffusivity = cfg.get_double("cfd.fv.vapour_diffusivity");
  s.initial_temperature = cfg.get_double("cfd.fv.temperature");
  s.initial_vapour_fraction = cfg.get_double("cfd.fv.vapour_fraction");
  s.inlet_temperature = cfg.get_double("cfd.fv.inlet_temperature");
  s.inlet_vapour_fraction = cfg.get_double("cfd.fv.inlet_vapour_fraction");
  if (cfg.get_bool("cfd.fv.distributor.enabled")) {
    const auto vp = geometry::vessel_params(cfg);
    if (!vp)
      throw config::ConfigError(
          "cfd.fv.distributor.enabled: needs geometry.vessel strea1 or lab_cc");
    const auto d = distributor_inlets(cfg, *vp);
    s.inlets = d.inlets;
    if (cfg.get_string("cfd.fv.nozzle.model") == "subgrid_jet") {
      // docs/models/atomization-jet.md: the nozzle patch is the first inlet when it has flow.
      SubgridJet jet;
      jet.inlet = 0;
      jet.diameter = vp->d_n;
      jet.spreading_rate = cfg.get_double("cfd.fv.nozzle.spreading_rate");
      jet.virtual_origin = cfg.get_double("cfd.fv.nozzle.virtual_origin") * vp->d_n;
      jet.region_half_widths = cfg.get_double("cfd.fv.nozzle.region_half_widths");
      jet.length = cfg.get_double("cfd.fv.nozzle.jet_length");
      s.jets.push_back(jet);
    }
  }
  for (const char* name : {"inlet_1", "inlet_2", "inlet_3"}) {
    const std::string base = std::string("cfd.fv.") + name + ".";
    const double q = cfg.get_double(base + "flow_rate");
    if (q == 0.0) continue;
    InletPatch in;
    in.side = 4;
    in.flow_rate = q * kM3PerHour;
    in.inner_radius = cfg.get_double(base + "inner_radius");
    in.outer_radius = cfg.get_double(base + "outer_radius");
    s.inlets.push_back(in);
  }
  s.inlet_ramp.up_time = cfg.get_double("cfd.fv.ramp.up_time");
  s.inlet_ramp.hold_time = cfg.get_double("cfd.fv.ramp.hold_time");
  s.inlet_ramp.down_time = cfg.get_double("cfd.fv.ramp.down_time");
  s.inlet_ramp.start_fraction = cfg.get_double("cfd.fv.ramp.start_fraction");
  const double vessel = cfg.get_double("cfd.fv.vessel_radius");
  std::vector<TubeShell> tubes;
  const double rt = cfg.get_double("cfd.fv.tube.radius");
  if (rt > 0.0)
    tubes.push_back({rt, cfg.get_double("cfd.fv.tube.z0"), cfg.get_double("cfd.fv.tube.z1")});
  if (vessel > 0.0 || !tubes.empty()) {
    s.blocking = std::make_shared<CylinderBlocking>(vessel, std::move(tubes));
  }
  // geometry.vessel (libs/geometry): cells outside the vessel solid, faces crossed by a
  // wall (the Wurster tube) blocked; the cylinder keys above still apply on top of it.
  if (auto g = geometry_blocking_from_config(cfg, s.blocking)) s.blocking = std::move(g);
  return s;
}

v1::GasFields FvBackend::init(const config::Config& cfg) {
  if (slabs_) {
    // Parts not divided into slabs yet (docs/parallel-cfd.md): they read whole columns or
    // planes of the grid.
    auto refuse = [](const std::string& key, const std::string& value) {
      throw config::ConfigError(key + ": " + value +
                                " is not divided into slabs over mpirun ranks yet "
                                "(docs/parallel-cfd.md); run it on one process");
    };
    if (cfg.get_bool("cfd.fv.distributor.enabled") &&
        cfg.get_string("cfd.fv.distributor.split") == "computed") {
      refuse("cfd.fv.distributor.split", "computed");
    }
    if (cfg.get_bool("cfd.fv.screen.enabled") &&
        cfg.get_string("cfd.fv.screen.placement") == "grid") {
      refuse("cfd.fv.screen.placement", "grid");
    }
    if (cfg.get_bool("cfd.fv.distributor.enabled") &&
        cfg.get_string("cfd.fv.nozzle.model") == "subgrid_jet") {
      refuse("cfd.fv.nozzle.model", "subgrid_jet");
    }
  }
  try {
    solver_ = std::make_unique<FvSolver>(fv_setup_from_config(cfg, slabs_));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(std::string("cfd.fv: ") + e.what());
  }
  const auto lo = cfg.get_vec3("grid.lower");
  const auto hi = cfg.get_vec3("grid.upper");
  const auto n = cfg.get_int3("grid.cells");
  for (int d = 0; d < 3; ++d) {
    grid_.add_lower(lo[d]);
    grid_.add_upper(hi[d]);
    grid_.add_cells(static_cast<std::uint32_t>(n[d]));
  }
  distributor_ = cfg.get_bool("cfd.fv.distributor.enabled");
  if (distributor_) {
    dist_ = distributor_inlets(cfg, *geometry::vessel_params(cfg));
    plate_open_area_ = cfg.get_double("cfd.fv.distributor.open_area_fraction");
    if (!(plate_open_area_ > 0.0 && plate_open_area_ < 1.0)) {
      throw config::ConfigError("cfd.fv.distributor.open_area_fraction: must be in (0, 1), got " +
                                std::to_string(plate_open_area_));
    }
  }
  if (distributor_) {
    split_ = distributor_split_from_config(cfg, dist_);
    // Start from the imposed share (the first update moves it toward the plenum's).
    if (split_) split_->set_flows(*solver_, {dist_.base_flow, dist_.ring_flow});
  }
  screen_model_ = screen_model(cfg.get_string("cfd.fv.screen.model"));
  if (cfg.get_bool("cfd.fv.screen.enabled") &&
      cfg.get_string("cfd.fv.screen.placement") == "grid") {
    screen_alpha_ = cfg.get_double("cfd.fv.screen.open_area_fraction");
    screen_aperture_ = cfg.get_double("cfd.fv.screen.aperture");
    for (int k = 0; k < solver_->cells(2); ++k) {
      for (int j = 0; j < solver_->cells(1); ++j) {
        for (int i = 0; i < solver_->cells(0); ++i) {
          const std::size_t c = solver_->cell(i, j, k);
          if (!solver_->cell_open(c)) continue;
          if (k > 0 && solver_->cell_open(solver_->cell(i, j, k - 1))) continue;
          const auto x = solver_->cell_centre(c);
          const double r = std::hypot(x[0], x[1]);
          if (r < dist_.nozzle_radius || r >= dist_.screen_radius) continue;
          screen_cells_.push_back(c);
        }
      }
    }
  }
  tube_radius_ = cfg.get_double("cfd.fv.tube.radius");
  tube_z0_ = cfg.get_double("cfd.fv.tube.z0");
  tube_z1_ = cfg.get_double("cfd.fv.tube.z1");
  if (tube_radius_ <= 0.0) {
    // The split report follows the configured coater's tube (external radius D_t/2, from
    // the partition gap H_p to H_p + H_t) when the cylinder keys give none.
    if (const auto vp = geometry::vessel_params(cfg)) {
      tube_radius_ = 0.5 * vp->d_t;
      tube_z0_ = vp->h_p;
      tube_z1_ = vp->h_p + vp->h_t;
    }
  }
  initial_heat_ = solver_->sensible_heat_content();
  initial_vapour_ = solver_->vapour_content();
  return ready_fields();
}

v1::GasFields FvBackend::ready_fields() const {
  v1::GasFields f = fields();
  // The solid cells (outside the vessel's walls): the coupler maps no particle share into
  // them (no gas there to take solid volume, drag, heat or vapour).
  for (std::size_t c = 0; c < solver_->cell_count(); ++c) {
    if (!solver_->cell_open(c)) f.add_solid_cell(static_cast<std::uint32_t>(c));
  }
  // The faces between two gas cells that a wall blocks (the tube): the coupler's coarse
  // mapping puts no share across them. Ascending as 3 c + d (c the cell below the face).
  const int n[3] = {solver_->cells(0), solver_->cells(1), solver_->cells(2)};
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i) {
        const std::size_t c = solver_->cell(i, j, k);
        const int at[3] = {i, j, k};
        for (int d = 0; d < 3; ++d) {
          if (at[d] + 1 >= n[d]) continue;
          int up[3] = {i, j, k};
          ++up[d];
          const std::size_t c2 = solver_->cell(up[0], up[1], up[2]);
          if (!solver_->cell_open(c) || !solver_->cell_open(c2)) continue;
          if (solver_->face_fixed(d, solver_->face(d, up[0], up[1], up[2]))) {
            f.add_wall_face(static_cast<std::uint32_t>(3 * c + static_cast<std::size_t>(d)));
          }
        }
      }
    }
  }
  f.set_transports_scalars(solver_->setup().transport_scalars);
  f.set_inlet_temperature(solver_->setup().inlet_temperature);
  f.set_inlet_vapour_fraction(solver_->setup().inlet_vapour_fraction);
  return f;
}

v1::GasFields FvBackend::fields() const {
  v1::GasFields f;
  *f.mutable_grid() = grid_;
  f.set_density(solver_->setup().density);
  f.set_viscosity(solver_->setup().viscosity);
  const auto u = solver_->cell_velocity();
  const auto gp = solver_->cell_pressure_gradient();
  f.mutable_velocity()->Assign(u.begin(), u.end());
  f.mutable_pressure_gradient()->Assign(gp.begin(), gp.end());
  const auto& T = solver_->temperature();
  const auto& Y = solver_->vapour_fraction();
  f.mutable_temperature()->Assign(T.begin(), T.end());
  f.mutable_vapour_fraction()->Assign(Y.begin(), Y.end());
  if (exchange_on_) {
    const auto te = solver_->exchange_temperature();
    const auto ye = solver_->exchange_vapour_fraction();
    f.mutable_exchange_temperature()->Assign(te.begin(), te.end());
    f.mutable_exchange_vapour_fraction()->Assign(ye.begin(), ye.end());
  }
  if (solver_->setup().transport_scalars) {
    const auto& b = solver_->scalar_balance();
    auto* g = f.mutable_balance();
    g->set_reference_temperature(solver_->setup().enthalpy_reference_temperature);
    g->set_heat_content(solver_->sensible_heat_content());
    g->set_vapour_content(solver_->vapour_content());
    g->set_gas_mass(solver_->gas_mass());
    g->set_inlet_heat(b.inlet_heat);
    g->set_outlet_heat(b.outlet_heat);
    g->set_inlet_vapour(b.inlet_vapour);
    g->set_outlet_vapour(b.outlet_vapour);
    g->set_exchange_heat(b.exchange_heat);
    g->set_exchange_vapour(b.exchange_vapour);
    g->set_source_heat(b.heat_source);
    g->set_source_vapour(b.vapour_source);
    g->set_initial_heat_content(initial_heat_);
    g->set_initial_vapour_content(initial_vapour_);
  }
  return f;
}

std::vector<std::pair<std::string, double>> FvBackend::phase_seconds() const {
  return solver_ ? solver_->phase_seconds() : std::vector<std::pair<std::string, double>>{};
}

v1::GasFields FvBackend::advance(const v1::CfdAdvance& request) {
  const std::size_t nc = solver_->cell_count();
  auto check = [](const char* name, int size, std::size_t want) {
    if (size != 0 && static_cast<std::size_t>(size) != want) {
      throw std::invalid_argument(std::string("cfd_advance.") + name + ": " + std::to_string(size) +
                                  " values, expected " + std::to_string(want));
    }
  };
  check("gas_fraction", request.gas_fraction_size(), nc);
  check("drag_implicit", request.drag_implicit_size(), nc);
  check("drag_explicit", request.drag_explicit_size(), 3 * nc);
  check("heat_source", request.heat_source_size(), nc);
  check("vapour_source", request.vapour_source_size(), nc);
  check("heat_implicit", request.heat_implicit_size(), nc);
  check("heat_explicit", request.heat_explicit_size(), nc);
  check("vapour_implicit", request.vapour_implicit_size(), nc);
  check("vapour_explicit", request.vapour_explicit_size(), nc);
  check("vapour_enthalpy_implicit", request.vapour_enthalpy_implicit_size(), nc);
  check("vapour_enthalpy_explicit", request.vapour_enthalpy_explicit_size(), nc);
  auto vec = [](const google::protobuf::RepeatedField<double>& r) {
    return std::vector<double>(r.begin(), r.end());
  };
  FvStepInput in;
  // Implicit exchange (FvSolver::exchange), solved exactly in every substep; the time
  // means of T and Y it used go back in GasFields.exchange_*.
  ScalarExchange& x = in.exchange;
  x.heat_implicit = vec(request.heat_implicit());
  x.heat_explicit = vec(request.heat_explicit());
  x.vapour_implicit = vec(request.vapour_implicit());
  x.vapour_explicit = vec(request.vapour_explicit());
  x.enthalpy_implicit = vec(request.vapour_enthalpy_implicit());
  x.enthalpy_explicit = vec(request.vapour_enthalpy_explicit());
  exchange_on_ = !x.heat_implicit.empty() || !x.vapour_implicit.empty();
  if (exchange_on_ && !solver_->setup().transport_scalars) {
    throw std::invalid_argument(
        "cfd_advance: implicit heat/vapour exchange needs cfd.fv.transport_scalars = true");
  }
  // Sources in W/m3 and kg m-3 s-1 per cell, held over the step; the kernel adds them to
  // the open cells and counts them in its balance (scalar_balance()).
  in.heat_source = vec(request.heat_source());
  in.vapour_source = vec(request.vapour_source());
  std::vector<double>& eps = in.gas_fraction;
  eps = vec(request.gas_fraction());
  // A mapped gas fraction of (near) zero would make the face coefficients singular; the
  // densest random packing has eps ~ 0.36, so the floor only guards against mapping noise.
  for (auto& e : eps) e = std::clamp(e, 0.05, 1.0);
  std::vector<double>& beta = in.drag_implicit;
  beta = vec(request.drag_implicit());
  if (!screen_cells_.empty()) {
    // Screen as a porous zone one cell high (docs/models/distributor.md): sink
    // (K/dz) 1/2 rho |U| U on the superficial velocity U = eps u, i.e. an implicit
    // coefficient beta = (dp(U) / U) eps / dz on u (screen_resistance: (K/2) rho |U|), with
    // |U| and K(Re) from the current field (lagged by one coupling step; constant over its
    // substeps).
    if (beta.empty()) beta.assign(nc, 0.0);
    const auto u = solver_->cell_velocity();
    const auto& e = solver_->gas_fraction();
    const auto& st = solver_->setup();
    const double dz = solver_->spacing(2);
    for (const auto c : screen_cells_) {
      const double U = e[c] * std::sqrt(u[3 * c] * u[3 * c] + u[3 * c + 1] * u[3 * c + 1] +
                                        u[3 * c + 2] * u[3 * c + 2]);
      beta[c] += screen_resistance(screen_model_, U, screen_alpha_, screen_aperture_, st.density,
                                   st.viscosity) /
                 dz * e[c];
    }
  }
  in.drag_explicit = vec(request.drag_explicit());
  if (first_advance_ && !eps.empty()) {
    // The first mapped packing is the initial state, not a change of eps over one step.
    solver_->set_gas_fraction(eps);
    // The balance starts from the contents with this packing (set_gas_fraction changes the
    // gas volume without any flux).
    initial_heat_ = solver_->sensible_heat_content();
    initial_vapour_ = solver_->vapour_content();
  }
  first_advance_ = false;
  // Computed distributor split: the plenum against the pressure above each part now.
  if (split_) split_->update(*solver_, request.dt());
  const auto t0 = std::chrono::steady_clock::now();
  const FvStats st = solver_->advance(request.dt(), in);
  solve_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  substeps_ += st.substeps;
  cg_iterations_ += st.pressure_iterations;
  max_cg_iterations_ = std::max(max_cg_iterations_, st.max_pressure_iterations);
  max_mass_residual_ = std::max(max_mass_residual_, st.mass_residual);
  return fields();
}

std::string FvBackend::split_summary() const {
  std::ostringstream os;
  const auto& q = split_->flows();
  const auto& t = split_->target();
  const auto& pa = split_->p_above();
  const auto& s = solver_->setup();
  const double tot = split_->total_flow();
  const auto mean = split_->mean_fraction();
  const char* name[] = {"central base", "orifice ring"};
  os << "fv: distributor split computed (plenum, docs/models/distributor.md) at t = "
     << solver_->time() << " s: central fraction " << (tot > 0.0 ? q[0] / tot : 0.0)
     << " (plenum solution " << (tot > 0.0 ? t[0] / tot : 0.0) << ", time mean " << mean[0]
     << " over " << split_->updates() << " steps), plenum pressure " << split_->plenum_pressure()
     << " Pa\n";
  for (std::size_t k = 0; k < q.size(); ++k) {
    const auto& b = split_->parts()[k].branch;
    os << "fv:   " << name[k] << ": " << q[k] * 3600.0 << " m3/h over " << b.area * 1e6
       << " mm2 (U " << q[k] / b.area << " m/s), K " << b.loss_coefficient
       << (b.screen ? " + screen" : "") << ", loss "
       << branch_pressure_loss(b, q[k], s.density, s.viscosity) << " Pa, gas pressure above "
       << pa[k] << " Pa\n";
  }
  return os.str();
}

std::vector<Diagnostic> FvBackend::diagnostics() const {
  std::vector<Diagnostic> out;
  std::ostringstream os;
  // Ends the section written so far as one Diagnostic of `topic` (none when it is empty).
  auto cut = [&](Diagnostic::Topic topic) {
    if (!os.str().empty()) out.push_back({topic, os.str()});
    os.str("");
  };
  const auto& s = solver_->setup();
  const double q_in = solver_->inflow();
  // The whole grid's cells (a slab holds some of them).
  const double cells =
      static_cast<double>(solver_->cells(0)) * solver_->cells(1) * solver_->window().n_z;
  os << "fv: t = " << solver_->time() << " s, " << substeps_ << " substeps, " << cells << " cells";
  if (substeps_ > 0 && solve_seconds_ > 0.0) {
    os << ", " << static_cast<double>(substeps_) * cells / solve_seconds_ << " cell-steps/s, "
       << static_cast<double>(cg_iterations_) / static_cast<double>(substeps_)
       << " CG iterations/substep (max " << max_cg_iterations_ << ")";
  }
  os << "\nfv: inflow " << q_in * 3600.0 << " m3/h, max continuity residual " << max_mass_residual_
     << " m3/s\n";
  cut(Diagnostic::Topic::kSolver);
  if (s.transport_scalars) {
    const auto& b = solver_->scalar_balance();
    os << "fv: scalars: heat content " << solver_->heat_content() << " J, sources " << b.heat_source
       << " J, outflow " << b.heat_outflow << " J; vapour content " << solver_->vapour_content()
       << " kg, sources " << b.vapour_source << " kg, outflow " << b.vapour_outflow << " kg\n";
  }
  cut(Diagnostic::Topic::kScalars);
  // Pressure drop: mean pressure of the lowest open cells minus the outlet pressure, less
  // the hydrostatic head, rho g (z_out - z).
  const auto& p = solver_->pressure();
  double sum = 0.0;
  double cnt = 0.0;
  const double z_out = s.upper[2];
  for (int j = 0; j < solver_->cells(1) && solver_->window().lo == 0; ++j) {  // the grid's plane 0
    for (int i = 0; i < solver_->cells(0); ++i) {
      const std::size_t c = solver_->cell(i, j, 0);
      if (!solver_->cell_open(c)) continue;
      const double z = solver_->cell_centre(c)[2];
      sum += p[c] - s.density * s.gravity[2] * (z - z_out);
      cnt += 1.0;
    }
  }
  if (slabs_) {
    double both[2] = {sum, cnt};
    solver_->sum_over_ranks(both);
    sum = both[0];
    cnt = both[1];
  }
  if (cnt > 0)
    os << "fv: pressure drop bottom-to-outlet (hydrostatic removed) " << sum / cnt << " Pa\n";
  cut(Diagnostic::Topic::kPressureDrop);
  if (distributor_) {
    const double rho = s.density;
    const double K_plate = perforated_plate_loss_coefficient(plate_open_area_);
    const double q_base = split_ ? split_->flows()[0] : dist_.base_flow;
    const double q_ring = split_ ? split_->flows()[1] : dist_.ring_flow;
    const double U_ring = q_ring / dist_.ring_area;
    os << "fv: distributor: central base " << q_base * 3600.0 << " m3/h, orifice ring "
       << q_ring * 3600.0 << " m3/h (true area " << dist_.ring_area * 1e6 << " mm2, approach "
       << U_ring << " m/s); nozzle faces within r = " << dist_.nozzle_radius * 1e3 << " mm\n";
    os << "fv: inlet faces (area, mm2):";
    for (std::size_t i = 0; i < s.inlets.size(); ++i) {
      const auto& in = s.inlets[i];
      os << " [" << in.inner_radius * 1e3 << ", " << std::min(in.outer_radius, 1e3) * 1e3 << ") mm "
         << (in.on_solid_surface ? "surface " : "bottom ") << solver_->inlet_area(i) * 1e6;
    }
    os << "\n";
    if (split_) {
      cut(Diagnostic::Topic::kDistributor);
      os << split_summary();  // the ring's loss is part of the plenum's solve
      cut(Diagnostic::Topic::kDistributorSplit);
    } else {
      os << "fv: orifice-plate loss of the ring (Blevins perforated plate, open area "
         << plate_open_area_ << ", K = " << K_plate
         << "): " << K_plate * 0.5 * rho * U_ring * U_ring
         << " Pa, to add below the ring (the orifices are not resolved)\n";
      cut(Diagnostic::Topic::kDistributor);
    }
  }
  if (!screen_cells_.empty()) {
    os << screen_summary();
    cut(Diagnostic::Topic::kScreen);
  }
  if (tube_radius_ > 0.0) {
    os << tube_flow_summary();
    cut(Diagnostic::Topic::kTubeFlow);
  }
  if (!s.jets.empty()) {
    // The sub-grid jet (docs/models/atomization-jet.md): its momentum source now against
    // rho Q U_J, and where its eddy viscosity starts.
    const double u_j = solver_->jet_exit_velocity(0);
    const double q = s.inlets[s.jets[0].inlet].flow_rate;
    double force = 0.0, z_start = 1e300;
    const double vol = solver_->spacing(0) * solver_->spacing(1) * solver_->spacing(2);
    for (const double f : solver_->jet_force()) force += f * vol;
    for (std::size_t c = 0; c < solver_->cell_count(); ++c) {
      if (solver_->eddy_viscosity()[c] > 0.0)
        z_start = std::min(z_start, solver_->cell_centre(c)[2]);
    }
    os << "fv: nozzle jet: U_J " << u_j << " m/s, rho Q U_J " << s.density * q * u_j
       << " N (source now " << force << " N), nu_T "
       << subgrid_jet_eddy_viscosity(u_j, s.jets[0].diameter, s.jets[0].spreading_rate)
       << " m2/s from z = " << z_start << " m\n";
    cut(Diagnostic::Topic::kJet);
  }
  return out;
}

// The screen layer (docs/models/distributor.md): its loss and the pressure change across it.
std::string FvBackend::screen_summary() const {
  std::ostringstream os;
  const auto& s = solver_->setup();
  const auto& p = solver_->pressure();
  // Mean pressure change across the screen layer: cell below-layer (the inlet face) is a
  // boundary, so report K 1/2 rho U^2 at the layer's mean superficial speed, and the
  // measured mean dp between the screen cells and the cells just above them.
  const auto u = solver_->cell_velocity();
  const auto& e = solver_->gas_fraction();
  double usum = 0.0, dpsum = 0.0;
  int cnt2 = 0;
  const int nx = solver_->cells(0), ny = solver_->cells(1);
  for (const auto c : screen_cells_) {
    const double U = e[c] * std::sqrt(u[3 * c] * u[3 * c] + u[3 * c + 1] * u[3 * c + 1] +
                                      u[3 * c + 2] * u[3 * c + 2]);
    usum += U;
    const std::size_t above = c + static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    if (above < solver_->cell_count() && solver_->cell_open(above)) {
      dpsum += p[c] - p[above] + s.density * s.gravity[2] * solver_->spacing(2);
      ++cnt2;
    }
  }
  const double Um = usum / static_cast<double>(screen_cells_.size());
  const double K = screen_loss_coefficient(screen_model_, Um, screen_alpha_, screen_aperture_,
                                           s.density, s.viscosity);
  os << "fv: screen: " << screen_cells_.size() << " cells, mean |U| " << Um << " m/s, K(Re) " << K
     << ", K 1/2 rho U^2 = " << K * 0.5 * s.density * Um * Um
     << " Pa; mean p(screen cell) - p(above) "
     << "(hydrostatic removed) " << (cnt2 > 0 ? dpsum / cnt2 : 0.0) << " Pa\n";
  return os.str();
}

// The gas up the tube and through the annulus at mid-tube height, and on the axis there.
std::string FvBackend::tube_flow_summary() const {
  std::ostringstream os;
  const auto& s = solver_->setup();
  // Upward flow through a horizontal plane at mid-tube height, inside and outside the tube.
  const double zm = 0.5 * (tube_z0_ + tube_z1_);
  // The grid's face plane kg; on slabs, the rank that owns it sums it (kl: its plane here).
  const int kg = std::clamp(static_cast<int>(std::lround((zm - s.lower[2]) / solver_->spacing(2))),
                            0, solver_->window().n_z);
  const int kl = kg - solver_->window().lo;
  const bool here = kl >= 0 && kl <= solver_->cells(2) && solver_->owned_face(2, kl);
  const int k = here ? kl : 0;
  const auto W = solver_->superficial_velocity(2);
  const double area = solver_->spacing(0) * solver_->spacing(1);
  double q_tube = 0.0, q_out = 0.0;
  for (int j = 0; j < solver_->cells(1) && here; ++j) {
    for (int i = 0; i < solver_->cells(0); ++i) {
      const std::size_t q = solver_->face(2, i, j, k);
      const auto x = solver_->face_centre(2, q);
      const double flow = W[q] * area;
      (std::hypot(x[0], x[1]) < tube_radius_ ? q_tube : q_out) += flow;
    }
  }
  // The axis speed below: the faces nearest the axis (the same columns on every plane).
  double r_min = 1e300, w_sum = 0.0, w_n = 0.0;
  const auto& w = solver_->face_velocity(2);
  for (int pass = 0; pass < 2; ++pass) {
    for (int j = 0; j < solver_->cells(1); ++j) {
      for (int i = 0; i < solver_->cells(0); ++i) {
        const std::size_t q = solver_->face(2, i, j, k);
        const auto x = solver_->face_centre(2, q);
        const double r = std::hypot(x[0], x[1]);
        if (pass == 0) r_min = std::min(r_min, r);
        if (pass == 1 && here && r <= r_min * (1.0 + 1e-9) + 1e-12) {
          w_sum += w[q];
          w_n += 1.0;
        }
      }
    }
  }
  if (slabs_) {
    double sums[4] = {q_tube, q_out, w_sum, w_n};
    solver_->sum_over_ranks(sums);
    q_tube = sums[0];
    q_out = sums[1];
    w_sum = sums[2];
    w_n = sums[3];
  }
  const double tot = q_tube + q_out;
  os << "fv: at z = " << s.lower[2] + kg * solver_->spacing(2) << " m: up the tube "
     << q_tube * 3600.0 << " m3/h, annulus " << q_out * 3600.0 << " m3/h";
  if (tot != 0.0) os << " (tube fraction " << q_tube / tot << ")";
  // Gas speed on the axis there: the mean z-velocity of the faces nearest it.
  os << "; axis gas velocity " << w_sum / std::max(1.0, w_n) << " m/s\n";
  return os.str();
}

std::unique_ptr<Backend> create_backend(const FvBackend* /*tag*/) {
  return std::make_unique<FvBackend>();
}

}  // namespace wurster::cfd
