// The run loop: the parts (session, exchange step, drying link, output, checkpoints,
// timings) driven by the coupling scheme of run.scheme, one coupling step at a time.
#include "wurster/coupler/coupler.hpp"

#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include "wurster/coupler/cfd_link.hpp"
#include "wurster/coupler/coupler_checkpoint.hpp"
#include "wurster/coupler/coupling_scheme.hpp"
#include "wurster/coupler/dem_link.hpp"
#include "wurster/coupler/drying_link.hpp"
#include "wurster/coupler/exchange_step.hpp"
#include "wurster/coupler/run_failure.hpp"
#include "wurster/coupler/run_output.hpp"
#include "wurster/coupler/session.hpp"
#include "wurster/drag/drag_law.hpp"

namespace wurster::coupler {

namespace {

std::unique_ptr<drag::DragLaw> drag_law_of(const config::Config& cfg) {
  drag::DragRegistry reg;
  drag::register_builtin_drag_laws(reg);
  const std::string model = cfg.get_string("coupling.drag.model");
  drag::Params p;
  if (const auto* e = reg.find(model)) {
    for (const auto& spec : e->params) {
      p[spec.name] = cfg.get_double("coupling.drag." + model + "." + spec.name);
    }
  }
  return reg.create(model, p);
}

std::unique_ptr<CouplingScheme> scheme_of(const config::Config& cfg) {
  SchemeRegistry reg;
  register_builtin_schemes(reg);
  try {
    return reg.create(cfg.get_string("run.scheme"));
  } catch (const std::invalid_argument& e) {
    throw RunFailure{"coupler", 0, e.what(), kFailure};
  }
}

std::string progress_line(std::uint64_t step, double time, double end) {
  std::ostringstream os;
  os.precision(9);
  os << "progress step=" << step << " time=" << time << " end=" << end;
  return os.str();
}

}  // namespace

struct Coupler::Impl {
  const config::Config& cfg;
  std::string run_dir;
  StatusSink status;
  Timings timings;
  Timings timings_at_start;  // as the restart's checkpoint held it (zero without a restart)
  RunSession session;
  DemLink dem{session};     // the DEM's ranks (one or several)
  CfdLink cfd{session};     // the gas solver's ranks (one or several)
  std::string restart_dir;  // checkpoint folder to continue from ("" = fresh run)

  // The run's options (from the config; the gas capabilities from cfd-node's report).
  double dt = 0, end = 0, out_dt = 0;
  std::uint32_t substeps = 1;
  std::uint64_t n_steps = 0, checkpoint_every = 0;
  bool drying_on = false, one_way = false, drag_time_interpolation = false;
  bool implicit_exchange = false;  // drying film model with gas scalars (exchange.hpp)

  // The parts.
  std::unique_ptr<CouplingScheme> scheme;
  std::unique_ptr<ExchangeStep> exchange;
  std::unique_ptr<RunOutput> output;
  HeatExchange heat;
  InletAir inlet;  // the gas solver's (its Ready), passed on to the drying-node

  // The state exchanged at the end of the last step.
  v1::ParticleState particles;
  v1::GasFields gas;
  v1::DryingState drying;
  std::vector<double> gas_fraction;                  // of the last mapping the gas saw, for output
  MomentumExchange third_law;                        // of the last mapping whose sums were computed
  std::vector<double> prev_velocity, prev_gradient;  // gas of the step before (time interp.)
  ParticleTerms terms;                               // reused from step to step

  Clock::time_point run_start = Clock::now();
  double total_before = 0.0;  // wall time of the run before the restart, s

  Impl(const config::Config& c, transport::HubChannel& h, std::string dir, std::string id,
       StatusSink s)
      : cfg(c), run_dir(std::move(dir)), status(std::move(s)), session(c, h, std::move(id)) {}

  void read_options() {
    dt = cfg.get_double("run.coupling_dt");
    end = cfg.get_double("run.end_time");
    substeps = static_cast<std::uint32_t>(cfg.get_int("dem.substeps"));
    out_dt = cfg.get_double("run.output_interval");
    n_steps = static_cast<std::uint64_t>(std::llround(std::ceil(end / dt - 1e-9)));
    checkpoint_every = checkpoint_steps(cfg, dt);
    drying_on = cfg.get_bool("drying.enabled");
    one_way = cfg.get_string("coupling.feedback") == "one_way";
    drag_time_interpolation = cfg.get_bool("coupling.drag_time_interpolation");
  }

  // Whether a frame is written once `after` steps are complete.
  [[nodiscard]] bool frame_due(std::uint64_t after) const {
    const double t_after = static_cast<double>(after) * dt;
    return out_dt <= 0.0 || t_after >= static_cast<double>(output->frames()) * out_dt - 1e-9 * dt ||
           after == n_steps;
  }

  // Restart: the clock, the output marks, the balances and the last exchanged state.
  std::optional<CouplerState> resume() {
    if (restart_dir.empty()) return std::nullopt;
    auto s = read_coupler_state(restart_dir);
    session.set_clock(s.step, s.time);
    total_before = restore_timings(timings, s.timings);
    timings.phases = s.phases;
    timings_at_start = timings;
    timings_at_start.total = total_before;
    drying = s.drying;
    std::cerr << "[coupler] restarting from " << restart_dir << " (step " << s.step
              << ", t = " << s.time << " s)\n";
    return s;
  }

  // The handshake, then the parts built on what the nodes reported.
  void start(const std::atomic<bool>& stop, const std::optional<CouplerState>& saved) {
    ReadyData ready = session.handshake(stop, restart_dir);
    particles = dem.start(std::move(ready.dem_ranks));
    cfd.start(ready);
    gas = std::move(ready.gas);
    scheme = scheme_of(cfg);
    read_options();
    // What cfd-node reported: whether it transports heat and vapour, its solid cells and
    // the faces its walls block.
    const bool scalars = ready.transports_scalars;
    inlet = {ready.inlet_temperature, ready.inlet_vapour_fraction};
    // What drying-node reported: whether its model takes part in the implicit exchange.
    implicit_exchange = drying_on && ready.drying.implicit_exchange() && scalars;
    exchange = std::make_unique<ExchangeStep>(
        gas.grid(), ExchangeOptions::from_config(cfg),
        GasGridReport{std::move(ready.open_cells), std::move(ready.wall_faces)}, drag_law_of(cfg));
    output = std::make_unique<RunOutput>(cfg, run_dir, scalars, ready.drying, status);
    if (saved) {
      // The nodes restored their own state; it must be the one the coupler saved with it.
      if (particles.SerializeAsString() != saved->particles) {
        throw RunFailure{"dem-node", saved->step,
                         "the restored particles differ from those of the coupler's checkpoint "
                         "(checkpoint files from different runs?)",
                         kFailure};
      }
      if (gas.SerializeAsString() != saved->gas) {
        throw RunFailure{"cfd-node", saved->step,
                         "the restored gas fields differ from those of the coupler's checkpoint",
                         kFailure};
      }
      exchange->set_warned_clamp(saved->warned_clamp);
      output->balances().totals() = saved->totals;
    } else {
      // The first particles, whole: after a step the scheme has moved their diameters and
      // densities into the DEM's reply (complete_state, properties_unchanged).
      output->balances().set_start(particles);
    }
    output->open(exchange->grid(), exchange->open_cells(), saved ? &saved->output : nullptr,
                 session.step());
  }

  void write_frame() {
    const auto t0 = Clock::now();
    if (gas_fraction.empty()) {
      gas_fraction = exchange->gas_fraction(view_of(particles));
    }
    output->write_frame(
        {session.time(), session.step(), particles, gas, drying, gas_fraction, third_law});
    timings.output += seconds(Clock::now() - t0);
  }

  void write_checkpoint(const std::atomic<bool>& stop) {
    const auto t0 = Clock::now();
    CouplerState s;
    s.step = session.step();
    s.time = session.time();
    s.output = output->marks();
    s.warned_clamp = exchange->warned_clamp();
    s.totals = output->balances().totals();
    s.particles = particles.SerializeAsString();
    s.gas = gas.SerializeAsString();
    s.drying = drying;
    s.phases = timings.phases;
    s.timings = timings_state(timings, timings.checkpoint + seconds(Clock::now() - t0),
                              seconds(Clock::now() - run_start) + total_before);
    const std::string dir = coupler::write_checkpoint(cfg, run_dir, session, s, stop);
    timings.checkpoint += seconds(Clock::now() - t0);
    status("checkpoint step=" + std::to_string(s.step) + " dir=" + dir);
  }

  // The CfdAdvance for the cells of mapping `m` of particles `pv`.
  v1::Envelope gas_request(const ParticleView& pv, const Mapped& m) {
    v1::Envelope env = session.header();
    auto* ca = env.mutable_cfd_advance();
    ca->set_dt(dt);
    *ca->mutable_grid() = gas.grid();
    HeatCellFields h;
    if (implicit_exchange) {
      h = heat.map(exchange->grid(), pv, m.weights, drying, session.step());
    }
    fill_cfd_advance(*ca, m.cells, implicit_exchange ? &h : nullptr, one_way);
    return env;
  }

  void step_once(const std::atomic<bool>& stop) {
    auto t0 = Clock::now();
    const std::uint64_t step = session.step();
    const auto n = static_cast<std::size_t>(particles.count());
    const ParticleView pv = view_of(particles);
    GasView gv = view_of(gas);
    if (!drying_on) {
      gv.temperature = {};  // only the drying-node needs the gas temperature at a pellet
    }
    // The forces are computed straight into the memory dem-node copies them from (the
    // channel's shared segment on one host): sending them copies nothing.
    v1::Envelope dem_req = session.header();
    auto* da = dem_req.mutable_dem_advance();
    const std::span<double> force = dem.force_room(n);
    terms.resize(n);
    Mapped start = exchange->forces(pv, gv, step, force, terms, scheme->gas_sees_start());
    timings.mapping += start.mapping_s;
    timings.drag += start.drag_s;
    // Drying environment is taken at the start of the step, like the drag.
    v1::Envelope dry_req = session.header();
    if (drying_on) {
      *dry_req.mutable_drying_advance() =
          drying_request(dt, particles, terms, gas, exchange->grid(), start, inlet);
    }
    da->set_dt_dem(dt / substeps);
    da->set_substeps(substeps);
    da->set_count(static_cast<std::uint32_t>(n));
    da->set_ids_as_last_state(true);  // the forces follow `particles`, its last state
    if (drag_time_interpolation) {
      const auto fe = exchange->force_at_end(pv, gv, prev_velocity, prev_gradient, start);
      if (!fe.empty()) {
        da->mutable_force_end()->Assign(fe.begin(), fe.end());
      }
    }
    timings.exchange += seconds(Clock::now() - t0);

    StepIo io{session,
              dem,
              cfd,
              *exchange,
              timings,
              stop,
              step,
              particles,
              pv,
              gv,
              terms,
              frame_due(step + 1),
              [this](const ParticleView& p, const Mapped& m) { return gas_request(p, m); }};
    StepReplies r = scheme->advance(io, std::move(dem_req), std::move(start));
    gas_fraction = r.sent.cells.gas_fraction;
    if (r.sent.third_law) third_law = *r.sent.third_law;

    if (drying_on) {
      t0 = Clock::now();
      if (implicit_exchange) {
        impose_exchange(*dry_req.mutable_drying_advance(),
                        heat.distribute(r.cfd.gas_fields(), step));
      }
      session.send(v1::ROLE_DRYING, std::move(dry_req));
      auto dry_reply = session.await(v1::ROLE_DRYING, v1::Envelope::kDryingState, stop);
      drying = std::move(*dry_reply.mutable_drying_state());
      timings.drying += seconds(Clock::now() - t0);
      timings.drying_busy += dry_reply.busy_seconds();
      add_phases(timings, "drying", dry_reply.phase_seconds());
      output->balances().account(dt, drying);
    }

    ++timings.steps;
    particles = std::move(*r.dem.mutable_particle_state());
    if (drag_time_interpolation) {
      prev_velocity.assign(gas.velocity().begin(), gas.velocity().end());
      prev_gradient.assign(gas.pressure_gradient().begin(), gas.pressure_gradient().end());
    }
    gas = std::move(*r.cfd.mutable_gas_fields());
    session.set_clock(step + 1, static_cast<double>(step + 1) * dt);
  }

  int run(const std::atomic<bool>& stop) {
    run_start = Clock::now();
    try {
      const auto saved = resume();
      start(stop, saved);
      if (saved) {
        status(progress_line(session.step(), session.time(), end));
        status("restarted step=" + std::to_string(session.step()));
      } else {
        write_frame();
        status("progress step=0 time=0 end=" + std::to_string(end));
      }
      while (session.step() < n_steps) {
        step_once(stop);
        const std::uint64_t step = session.step();
        if (frame_due(step)) {
          write_frame();
        }
        if (checkpoint_every > 0 && step % checkpoint_every == 0 && step < n_steps) {
          write_checkpoint(stop);
        }
        status(progress_line(step, session.time(), end));
      }
      output->close();
      std::cerr << cfd.summary();  // the gas ranks' traffic (nothing for one rank)
      session.broadcast_stop("end time reached", false);
      timings.total = seconds(Clock::now() - run_start) + total_before;
      std::ostringstream os;
      os.precision(9);
      os << "done step=" << session.step() << " time=" << session.time();
      status(os.str());
      return kOk;
    } catch (const RunFailure& f) {
      std::ostringstream os;
      os << f.process << " failed at step " << f.step << ": " << f.message;
      std::cerr << "[coupler] error: " << os.str() << "\n";
      status("failed process=" + f.process + " step=" + std::to_string(f.step) +
             " message=" + f.message);
      session.broadcast_stop("run stopped: " + os.str(), true);
      if (output) output->close_quietly();
      timings.total = seconds(Clock::now() - run_start) + total_before;
      return f.code;
    } catch (const Interrupted&) {
      std::cerr << "[coupler] interrupted at step " << session.step() << " (t = " << session.time()
                << " s); shutting down\n";
      session.broadcast_stop("interrupted", false);
      if (output) output->close_quietly();
      status("interrupted step=" + std::to_string(session.step()));
      timings.total = seconds(Clock::now() - run_start) + total_before;
      return kInterrupted;
    }
  }
};

Coupler::Coupler(const config::Config& cfg, transport::HubChannel& hub, std::string run_dir,
                 std::string run_id, StatusSink status)
    : impl_(std::make_unique<Impl>(cfg, hub, std::move(run_dir), std::move(run_id),
                                   std::move(status))) {}

Coupler::~Coupler() = default;

int Coupler::run(const std::atomic<bool>& stop) { return impl_->run(stop); }

void Coupler::set_restart(std::string dir) { impl_->restart_dir = std::move(dir); }

const Timings& Coupler::timings() const { return impl_->timings; }
const Timings& Coupler::timings_at_start() const { return impl_->timings_at_start; }

std::uint64_t Coupler::dropped_messages() const { return impl_->session.dropped(); }

}  // namespace wurster::coupler
