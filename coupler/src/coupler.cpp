#include "wurster/coupler/coupler.hpp"

#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/sysmacros.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "wurster/cfd/fv_backend.hpp"
#include "wurster/coupler/balance_check.hpp"
#include "wurster/coupler/coating.hpp"
#include "wurster/coupler/exchange.hpp"
#include "wurster/drag/drag_law.hpp"
#include "wurster/io/grid_writer.hpp"
#include "wurster/io/particle_writer.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/node/checkpoint.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wurster::coupler {

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kOk = 0, kFailure = 1, kPeerLost = 3, kInterrupted = 130;

/// A node failed or broke the protocol: carries the process name, its step, the exit code.
struct RunFailure {
  std::string process;
  std::uint64_t step;
  std::string message;
  int code;
};

struct Interrupted {};

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// The file system `dir` lies on, as "SOURCE (mounted on POINT)", from /proc/self/mountinfo
// (proc(5): field 3 is major:minor, field 5 the mount point, the source follows " - TYPE").
std::string device_of(const std::string& dir) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return "the disk of " + dir;
  const std::string id = std::to_string(major(st.st_dev)) + ":" + std::to_string(minor(st.st_dev));
  std::ifstream in("/proc/self/mountinfo");
  std::string found;
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    std::string mount_id, parent, dev, root, point;
    f >> mount_id >> parent >> dev >> root >> point;
    const auto dash = line.find(" - ");
    if (dev != id || dash == std::string::npos) continue;
    std::istringstream tail(line.substr(dash + 3));
    std::string type, source;
    tail >> type >> source;
    found = source + " (" + type + ", mounted on " + point + ")";  // the last mount wins
  }
  return found.empty() ? "the disk of " + dir : found;
}

// The message of a failed output write: the disk, the file, the frame and the step.
std::string output_failure(const std::string& run_dir, const char* file, std::uint64_t frame,
                           double time, std::uint64_t step, const std::string& what) {
  struct statvfs vfs {};
  const bool no_space = what.find(std::strerror(ENOSPC)) != std::string::npos ||
                        (::statvfs(run_dir.c_str(), &vfs) == 0 && vfs.f_bavail == 0);
  std::ostringstream os;
  os << "frame " << frame << " (t = " << time << " s) to " << file;
  const std::string frame_text = os.str();
  os.str("");
  if (no_space) {
    os << "no space left on " << device_of(run_dir) << " while writing " << frame_text
       << " at step " << step << "; the " << frame << " frames before it are readable";
  } else {
    os << "cannot write " << frame_text << " at step " << step << ": " << what;
  }
  return os.str();
}

drag::Params drag_params(const config::Config& cfg, const drag::DragRegistry& reg,
                         const std::string& model) {
  drag::Params p;
  if (const auto* e = reg.find(model)) {
    for (const auto& spec : e->params) {
      p[spec.name] = cfg.get_double("coupling.drag." + model + "." + spec.name);
    }
  }
  return p;
}

}  // namespace

struct Coupler::Impl {
  const config::Config& cfg;
  transport::HubChannel& hub;
  std::string run_dir;
  std::string run_id;
  StatusSink status;
  Timings timings;
  Timings timings_at_start;  // as restored from the checkpoint (zero on a fresh run)

  std::map<v1::Role, std::string> peers;     // role -> routing id
  std::map<std::string, std::string> names;  // routing id -> name (printable), once accepted
  bool handshake_done = false;               // every enabled role has said hello and is ready
  struct Strangers {                         // messages dropped from peers not (yet) accepted
    std::uint64_t dropped = 0;
    Clock::time_point last_log{};
  } strangers;
  std::uint64_t step = 0;
  double time = 0.0;

  v1::ParticleState particles;
  v1::GasFields gas;
  v1::DryingState drying;
  std::unique_ptr<CouplingGrid> grid;
  std::unique_ptr<drag::DragLaw> drag_law;
  std::unique_ptr<io::ParticleWriter> writer;
  std::unique_ptr<io::GridWriter> gas_writer;
  // Indices of the declared particle extras and gas fields that run.output.fields keeps.
  std::vector<std::size_t> extras_kept, gas_kept;
  std::vector<double> last_gas_fraction;  // of the most recent mapping, for output
  std::vector<double> drag_only;          // drag part of the forces of the last exchange
  // The sequential scheme maps the particles after the DEM step (remap_cells); the next
  // step starts from exactly those particles, so its exchange reuses that mapping (weights,
  // gas fraction) instead of computing it again. Valid for the step number it was made for.
  struct Mapping {
    std::int64_t for_step = -1;
    ParticleWeights weights;
    CellFields cells;  // gas fraction, clamp counts; drag terms are rebuilt
  } reusable;
  std::vector<double> step_kp, step_re, step_tg;  // per-particle results of a step
  // complete_state moved the unchanged properties of `particles` into the step's new state.
  bool carried_properties = false;
  MomentumExchange last_exchange;  // third-law sums of the last exchange
  std::unique_ptr<std::ofstream> exchange_csv;
  MappingOptions mapping;
  Coarsening coarsening;                 // coupling.coarsening: coarse coupling grid
  std::unique_ptr<CouplingGrid> coarse;  // null when the coupling grid is the fluid grid
  bool parallel = false;
  // Implicit heat/vapour exchange (drying film model with the fv gas; exchange.hpp): the
  // particles and weights of the last mapping sent to cfd-node, their conductances from the
  // last DryingState, the cell coefficients, and what each particle gave the gas.
  bool implicit_exchange = false;
  std::vector<std::uint64_t> heat_ids;
  ParticleWeights heat_weights;
  std::vector<double> heat_ha, heat_ts, heat_g, heat_ys, heat_e;
  HeatCellFields heat_cells;
  std::map<std::uint64_t, std::pair<double, double>> imposed;  // id -> (W, kg/s) into the gas
  bool one_way = false;  // coupling.feedback = one_way: the gas does not feel the particles
  // coupling.drag_time_interpolation: the gas of the previous coupling step (velocity,
  // pressure gradient), to extrapolate the gas to the end of the step.
  bool drag_time_interpolation = false;
  std::vector<double> prev_velocity, prev_gradient;
  std::size_t warned_clamp = 0;
  std::uint64_t frames = 0;  // output frames written
  std::string restart_dir;   // checkpoint folder to continue from ("" = fresh run)
  struct Saved {             // what coupler.state holds beyond the clock (restart only)
    std::uint64_t particle_frames = 0, gas_frames = 0, exchange_bytes = 0, balances_bytes = 0,
                  coating_bytes = 0;
    std::string particles, gas;
  } saved;

  Impl(const config::Config& c, transport::HubChannel& h, std::string dir, std::string id,
       StatusSink s)
      : cfg(c), hub(h), run_dir(std::move(dir)), run_id(std::move(id)), status(std::move(s)) {}

  [[nodiscard]] std::string name_of(const std::string& peer) const {
    const auto it = names.find(peer);
    return it == names.end() ? "unknown process" : it->second;
  }

  v1::Envelope header() const {
    v1::Envelope env;
    env.set_run_id(run_id);
    env.set_step(step);
    env.set_time(time);
    return env;
  }

  void send(v1::Role role, v1::Envelope env) { hub.send(peers.at(role), std::move(env)); }

  // Tells every connected node to stop now (error) or to finish (shutdown).
  void broadcast_stop(const std::string& reason, bool error) noexcept {
    for (const auto& [role, peer] : peers) {
      try {
        v1::Envelope env = header();
        if (error) {
          env.mutable_error()->set_code(v1::Error::CODE_PEER_LOST);
          env.mutable_error()->set_message(reason);
        } else {
          env.mutable_shutdown()->set_reason(reason);
        }
        hub.send(peer, std::move(env));
      } catch (...) {
        // A peer that is gone cannot be told; its heartbeat loss is already reported.
      }
    }
  }

  // A peer has completed the handshake: the coupler accepted its hello for a role.
  [[nodiscard]] bool accepted(const std::string& peer) const { return names.count(peer) != 0; }

  // A message of a peer that has not completed the handshake (a stranger, or a node that
  // was refused): dropped, the peer forgotten, counted; never fatal, so nobody who can
  // reach the endpoint can stop the run. Logged in full for the first 20, then at most one
  // line per 10 s, so a flood cannot fill the log.
  static constexpr std::uint64_t kStrangersLoggedInFull = 20;
  void drop_stranger(const std::string& peer, const std::string& what) {
    ++strangers.dropped;
    hub.forget(peer);
    const auto now = Clock::now();
    if (strangers.dropped <= kStrangersLoggedInFull || now - strangers.last_log >= 10s) {
      std::cerr << "[coupler] dropped a message from a peer that has not completed the "
                   "handshake: "
                << what << " (" << strangers.dropped << " dropped so far)\n";
      strangers.last_log = now;
    }
  }

  // Tells a peer why it was refused (a node started with the wrong build or key learns it);
  // it may be gone already.
  void tell_refused(const std::string& peer, v1::Error::Code code, const std::string& message,
                    const std::string& field = {}) {
    v1::Envelope env = header();
    env.mutable_error()->set_code(code);
    env.mutable_error()->set_message(message);
    env.mutable_error()->set_field(field);
    try {
      hub.send(peer, std::move(env));
    } catch (...) {
      // Already gone.
    }
  }

  // Receives one message; translates transport and protocol failures into RunFailure.
  // Whatever comes from a peer that has not completed the handshake is dropped (see
  // drop_stranger), except a hello during the handshake, which handshake() judges.
  std::optional<transport::Incoming> recv_checked(const std::atomic<bool>& stop) {
    if (stop.load()) {
      throw Interrupted{};
    }
    try {
      auto in = hub.recv(100ms);
      if (!in) {
        return in;
      }
      if (!accepted(in->peer)) {
        if (in->env.has_hello() && !handshake_done) {
          return in;
        }
        std::string what = "sent " + messages::payload_name(in->env);
        if (in->env.has_hello()) {
          what += " for " + messages::role_name(in->env.hello().role()) +
                  " after every node of the run had connected";
          tell_refused(in->peer, v1::Error::CODE_ROLE_REFUSED,
                       "coupler refused the hello: every node of the run has connected");
        } else {
          what += " before a hello";
          if (in->env.has_error()) {
            what += ": " + messages::printable(in->env.error().message());
          }
        }
        drop_stranger(in->peer, what);
        return std::nullopt;
      }
      if (in->env.has_error()) {
        throw RunFailure{name_of(in->peer), in->env.step(),
                         messages::printable(in->env.error().message()), kFailure};
      }
      return in;
    } catch (const transport::PeerLost& e) {
      if (!accepted(e.peer_id())) {
        hub.forget(e.peer_id());  // a stranger that went quiet: nothing to stop
        return std::nullopt;
      }
      throw RunFailure{name_of(e.peer_id()), e.last_step(), e.what(), kPeerLost};
    } catch (const messages::ProtocolError& e) {
      const std::string bad = hub.last_bad_peer();
      const auto code = e.field() == "envelope.protocol_version" ? v1::Error::CODE_VERSION_MISMATCH
                                                                 : v1::Error::CODE_BAD_MESSAGE;
      const std::string refused = std::string("coupler refused the message: ") + e.what();
      if (!accepted(bad)) {
        if (!bad.empty()) {
          tell_refused(bad, code, refused, e.field());
        }
        drop_stranger(bad, std::string("refused: ") + e.what());
        return std::nullopt;
      }
      tell_refused(bad, code, refused, e.field());
      throw RunFailure{names.at(bad), step, std::string("message refused: ") + e.what(), kFailure};
    }
  }

  // A ParticleState with properties_unchanged gets id, diameter and density from the
  // previous state of the dem-node (`particles`, always the last one it sent).
  // The properties are moved (swapped), not copied, out of `particles` (a 48k bed: 1.15 MB a
  // step saved); `particles` is reassigned from this state at the end of the step, and until
  // then nothing reads its id, diameter or density: carried_properties tells the step that
  // the particles are the same ones.
  void complete_state(v1::ParticleState& s, std::uint64_t at_step) {
    if (!s.properties_unchanged()) {
      return;
    }
    if (particles.count() != s.count() || particles.id_size() != static_cast<int>(s.count())) {
      throw RunFailure{"dem-node", at_step,
                       "particle_state.properties_unchanged is set for " +
                           std::to_string(s.count()) + " particles, but its previous state had " +
                           std::to_string(particles.count()),
                       kFailure};
    }
    s.mutable_id()->Swap(particles.mutable_id());
    s.mutable_diameter()->Swap(particles.mutable_diameter());
    s.mutable_density()->Swap(particles.mutable_density());
    s.clear_properties_unchanged();
    carried_properties = true;
  }

  // Waits for a reply of `role` with the given payload.
  v1::Envelope await(v1::Role role, v1::Envelope::PayloadCase expected,
                     const std::atomic<bool>& stop) {
    return std::move(await_all({{role, expected}}, stop)[role]);
  }

  void handshake(const std::atomic<bool>& stop) {
    std::set<v1::Role> expected{v1::ROLE_DEM, v1::ROLE_CFD};
    if (cfg.get_bool("drying.enabled")) {
      expected.insert(v1::ROLE_DRYING);
    }
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(cfg.get_double("run.connect_timeout")));
    // Hellos and readies interleave: a fast node may be ready before a slow one says hello.
    std::set<v1::Role> ready;
    while (ready.size() < expected.size()) {
      if (Clock::now() > deadline) {
        std::string missing;
        for (auto r : expected) {
          if (ready.count(r) == 0) {
            missing += (missing.empty() ? "" : ", ") + messages::role_name(r);
          }
        }
        throw RunFailure{missing, 0,
                         "did not connect and get ready within run.connect_timeout = " +
                             std::to_string(cfg.get_double("run.connect_timeout")) + " s",
                         kPeerLost};
      }
      auto in = recv_checked(stop);
      if (!in) {
        continue;
      }
      if (in->env.has_ready()) {
        const auto it = std::find_if(peers.begin(), peers.end(),
                                     [&](const auto& kv) { return kv.second == in->peer; });
        if (it == peers.end()) {  // (recv_checked passes nothing else of peers not accepted)
          throw RunFailure{name_of(in->peer), 0, "sent ready before hello", kFailure};
        }
        accept_ready(it->first, in->env);
        ready.insert(it->first);
        continue;
      }
      if (!in->env.has_hello()) {
        throw RunFailure{name_of(in->peer), 0,
                         "sent " + messages::payload_name(in->env) + " during the handshake",
                         kFailure};
      }
      if (accepted(in->peer)) {
        throw RunFailure{name_of(in->peer), 0, "said hello twice", kFailure};
      }
      const v1::Role role = in->env.hello().role();
      const std::string name = messages::role_name(role);
      v1::Envelope reply = header();
      // A role is taken by the first hello for it; with keys (tcp), only by the peer whose
      // key is bound to it. A hello for a taken role is refused, never a take-over.
      std::string why;
      if (expected.count(role) == 0) {
        why = name + " is not enabled in this run";
      } else if (peers.count(role) != 0) {
        why = "a " + name + " is already connected";
      } else if (in->key_role != v1::ROLE_UNSPECIFIED && in->key_role != role) {
        why = "its key is the key of " + messages::role_name(in->key_role);
      }
      if (!why.empty()) {
        tell_refused(in->peer, v1::Error::CODE_ROLE_REFUSED,
                     "coupler refused " + name + ": " + why);
        drop_stranger(in->peer, "hello for " + name + " (pid " +
                                    std::to_string(in->env.hello().pid()) + ") refused: " + why);
        continue;
      }
      peers[role] = in->peer;
      names[in->peer] =
          in->env.sender_name().empty() ? name : messages::printable(in->env.sender_name(), 64);
      std::cerr << "[coupler] " << names[in->peer] << " connected (pid " << in->env.hello().pid()
                << " on " << messages::printable(in->env.hello().host(), 256)
                << (in->key_role != v1::ROLE_UNSPECIFIED ? ", with its key" : "") << ")\n";
      auto* w = reply.mutable_welcome();
      w->set_config_yaml(cfg.to_yaml());
      w->set_heartbeat_interval(cfg.get_double("run.heartbeat_interval"));
      w->set_heartbeat_timeout(cfg.get_double("run.heartbeat_timeout"));
      if (!restart_dir.empty()) {
        w->set_restart_directory(restart_dir);
      }
      hub.send(in->peer, std::move(reply));
    }
    handshake_done = true;
    const auto& g = gas.grid();
    grid = std::make_unique<CouplingGrid>(
        Eigen::Vector3d(g.lower(0), g.lower(1), g.lower(2)),
        Eigen::Vector3d(g.upper(0), g.upper(1), g.upper(2)),
        std::array<std::uint32_t, 3>{g.cells(0), g.cells(1), g.cells(2)});
  }

  // Particles -> weights -> gas fraction and drag terms per cell, forces per particle.
  // Without cell_terms (the sequential scheme's start of a step, whose cells are mapped
  // again after the DEM step before cfd-node sees them) only the forces are computed: no
  // drag terms in the cells, no third-law sums.
  void exchange(const ParticleView& pv, const GasView& gv, double min_eps, ParticleWeights& w,
                CellFields& cells, std::span<double> force, std::span<double> kp,
                std::span<double> re, std::span<double> tg, bool cell_terms = true) {
    const auto t_map = Clock::now();
    auto t_drag = t_map;
    try {
      if (reusable.for_step == static_cast<std::int64_t>(step) &&
          reusable.cells.gas_fraction.size() == grid->size() &&
          reusable.weights.offset.size() == pv.size() + 1) {
        w = std::move(reusable.weights);
        cells = std::move(reusable.cells);
        cells.drag_implicit.assign(grid->size(), 0.0);
        cells.drag_explicit.assign(3 * grid->size(), 0.0);
      } else {
        weights_into(pv, w);
        map_gas_fraction(*grid, pv, w, min_eps, cells);
      }
      reusable.for_step = -1;
      t_drag = Clock::now();
      timings.mapping += seconds(t_drag - t_map);
      drag_only.resize(cell_terms ? force.size() : 0);  // (no zero-filling of unused room)
      // With a coarse coupling grid, trilinear interpolation of the gas runs on the gas
      // averaged over each coarse cell (the fluid cells can be smaller than a particle).
      std::vector<double> cu, cgp, ct;
      GasView coarse_gas = gv;
      const bool on_coarse = coarse && !mapping.interpolate_with_weights;
      if (on_coarse) {
        restrict_to_coarse(*grid, *coarse, coarsening, gv.velocity, 3, cu);
        restrict_to_coarse(*grid, *coarse, coarsening, gv.pressure_gradient, 3, cgp);
        if (!gv.temperature.empty()) {
          restrict_to_coarse(*grid, *coarse, coarsening, gv.temperature, 1, ct);
        }
        coarse_gas.velocity = cu;
        coarse_gas.pressure_gradient = cgp;
        coarse_gas.temperature = ct;
      }
      compute_forces(*grid, pv, w, gv, *drag_law, cells, force, kp, re, tg,
                     mapping.interpolate_with_weights, drag_only,
                     on_coarse ? coarse.get() : nullptr, on_coarse ? &coarse_gas : nullptr,
                     cell_terms);
    } catch (const std::exception& e) {
      throw RunFailure{"coupler", step, e.what(), kFailure};
    }
    last_gas_fraction = cells.gas_fraction;
    if (cell_terms) {
      last_exchange = momentum_exchange(*grid, gv, cells, drag_only);
    }
    timings.drag += seconds(Clock::now() - t_drag);
    // Without cell_terms remap_cells maps the heat, with the weights sent to cfd-node.
    if (implicit_exchange && cell_terms) {
      map_heat(pv, w);
    }
    if (cells.clamped_cells > warned_clamp) {
      warned_clamp = cells.clamped_cells;
      std::cerr << "[coupler] step " << step << ": " << cells.clamped_cells
                << " cells had gas fraction below coupling.min_gas_fraction (lowest "
                << cells.min_gas_fraction << ") and were raised to it\n";
    }
  }

  // Conductances of the particles of this mapping (by id from the last DryingState; zero
  // for a particle the drying-node has not reported yet) -> cell coefficients.
  void map_heat(const ParticleView& pv, const ParticleWeights& w) {
    std::map<std::uint64_t, int> row;
    if (drying.heat_conductance_size() == drying.id_size()) {
      for (int i = 0; i < drying.id_size(); ++i) row[drying.id(i)] = i;
    }
    const std::size_t n = pv.size();
    heat_ids.assign(pv.id.begin(), pv.id.end());
    heat_weights = w;
    for (auto* v : {&heat_ha, &heat_ts, &heat_g, &heat_ys, &heat_e}) v->assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const auto it = row.find(pv.id[i]);
      if (it == row.end()) continue;
      heat_ha[i] = drying.heat_conductance(it->second);
      heat_ts[i] = drying.surface_temperature(it->second);
      heat_g[i] = drying.mass_conductance(it->second);
      heat_ys[i] = drying.surface_vapour_fraction(it->second);
      heat_e[i] = drying.vapour_enthalpy(it->second);
    }
    try {
      map_heat_exchange(*grid, w, {heat_ha, heat_ts, heat_g, heat_ys, heat_e}, heat_cells);
    } catch (const std::exception& e) {
      throw RunFailure{"coupler", step, e.what(), kFailure};
    }
  }

  // After cfd-node solved the exchange: what each particle gave the gas, keyed by id.
  void distribute_heat(const v1::GasFields& g) {
    const std::size_t n = heat_ids.size();
    std::vector<double> q(n), m(n);
    try {
      distribute_heat_exchange(heat_weights, {heat_ha, heat_ts, heat_g, heat_ys, heat_e},
                               {g.exchange_temperature().data(),
                                static_cast<std::size_t>(g.exchange_temperature_size())},
                               {g.exchange_vapour_fraction().data(),
                                static_cast<std::size_t>(g.exchange_vapour_fraction_size())},
                               q, m);
    } catch (const std::exception& e) {
      throw RunFailure{"cfd-node", step, e.what(), kFailure};
    }
    imposed.clear();
    for (std::size_t i = 0; i < n; ++i) imposed[heat_ids[i]] = {q[i], m[i]};
  }

  void impose_exchange(v1::DryingAdvance& a) const {
    a.set_exchange_imposed(true);
    for (int i = 0; i < a.id_size(); ++i) {
      const auto it = imposed.find(a.id(i));
      a.add_heat_exchanged(it == imposed.end() ? 0.0 : it->second.first);
      a.add_vapour_exchanged(it == imposed.end() ? 0.0 : it->second.second);
    }
  }

  // Sequential scheme, after the DEM step: the particles mapped again where they are now,
  // with the K_p each felt during the step (its coefficient at the start of the step: the
  // gas then takes back exactly the coefficient the particles saw) and its new velocity.
  // Saves the second drag-law evaluation and interpolation of every step.
  // third_law_due: an output frame follows this step, and its exchange.csv row needs the
  // third-law sums of this mapping.
  void remap_cells(const ParticleView& pv, const GasView& gv, double min_eps,
                   std::span<const double> kp, ParticleWeights& w, CellFields& cells,
                   bool third_law_due) {
    const auto t_map = Clock::now();
    auto t_drag = t_map;
    try {
      reusable.for_step = -1;
      weights_into(pv, w);  // w holds the step's first mapping: its storage is reused
      map_gas_fraction(*grid, pv, w, min_eps, cells);
      reusable.cells.gas_fraction = cells.gas_fraction;
      reusable.cells.clamped_cells = cells.clamped_cells;
      reusable.cells.min_gas_fraction = cells.min_gas_fraction;
      reusable.for_step = static_cast<std::int64_t>(step) + 1;
      t_drag = Clock::now();
      timings.mapping += seconds(t_drag - t_map);
      // The third-law sums (drag_only: the gas interpolated at every particle) are only
      // written with an output frame (exchange.csv): computed when one follows this step.
      drag_only.resize(third_law_due ? 3 * pv.size() : 0);
      std::vector<double> cu;
      GasView coarse_gas = gv;
      const bool on_coarse = coarse && !mapping.interpolate_with_weights && third_law_due;
      if (on_coarse) {
        restrict_to_coarse(*grid, *coarse, coarsening, gv.velocity, 3, cu);
        coarse_gas.velocity = cu;
      }
      add_cell_terms(*grid, pv, w, kp, gv, cells, mapping.interpolate_with_weights, drag_only,
                     on_coarse ? coarse.get() : nullptr, on_coarse ? &coarse_gas : nullptr);
    } catch (const std::exception& e) {
      throw RunFailure{"coupler", step, e.what(), kFailure};
    }
    last_gas_fraction = cells.gas_fraction;
    if (third_law_due) {
      last_exchange = momentum_exchange(*grid, gv, cells, drag_only);
    }
    timings.drag += seconds(Clock::now() - t_drag);
    if (implicit_exchange) {
      map_heat(pv, w);  // the heat exchange uses the weights sent to cfd-node
    }
    // The next step's start takes them over (the caller does not read w after this).
    reusable.weights = std::move(w);
    if (cells.clamped_cells > warned_clamp) {
      warned_clamp = cells.clamped_cells;
      std::cerr << "[coupler] step " << step << ": " << cells.clamped_cells
                << " cells had gas fraction below coupling.min_gas_fraction (lowest "
                << cells.min_gas_fraction << ") and were raised to it\n";
    }
  }

  // coupling.drag_time_interpolation: the gas-to-particle force at the end of the coming
  // step, from the gas extrapolated linearly in time from the last two coupling steps,
  // u(t + dt) = 2 u(t) - u(t - dt) (the same for grad p), with the particles where they are
  // now; dem-node interpolates linearly between force and force_end over its substeps.
  // Empty on the first step (one gas field only): then the force is held.
  std::vector<double> force_at_end(const ParticleView& pv, const GasView& gv,
                                   const CellFields& cells, const ParticleWeights& w) {
    if (prev_velocity.size() != gv.velocity.size()) {
      return {};
    }
    std::vector<double> u(gv.velocity.size()), gp(gv.pressure_gradient.size());
    for (std::size_t k = 0; k < u.size(); ++k) {
      u[k] = 2.0 * gv.velocity[k] - prev_velocity[k];
      gp[k] = 2.0 * gv.pressure_gradient[k] - prev_gradient[k];
    }
    GasView ext = gv;
    ext.velocity = u;
    ext.pressure_gradient = gp;
    ext.temperature = {};
    CellFields scratch;  // the cell terms of this evaluation are not sent
    scratch.gas_fraction = cells.gas_fraction;
    scratch.drag_implicit.assign(cells.drag_implicit.size(), 0.0);
    scratch.drag_explicit.assign(cells.drag_explicit.size(), 0.0);
    const std::size_t n = pv.size();
    std::vector<double> f(3 * n), kp(n), re(n), tg(n);
    std::vector<double> cu, cgp;
    GasView coarse_gas = ext;
    const bool on_coarse = coarse && !mapping.interpolate_with_weights;
    if (on_coarse) {
      restrict_to_coarse(*grid, *coarse, coarsening, ext.velocity, 3, cu);
      restrict_to_coarse(*grid, *coarse, coarsening, ext.pressure_gradient, 3, cgp);
      coarse_gas.velocity = cu;
      coarse_gas.pressure_gradient = cgp;
    }
    compute_forces(*grid, pv, w, ext, *drag_law, scratch, f, kp, re, tg,
                   mapping.interpolate_with_weights, {}, on_coarse ? coarse.get() : nullptr,
                   on_coarse ? &coarse_gas : nullptr);
    return f;
  }

  // Fluid-grid weights of the particles into w (its storage reused where the mapping can):
  // the mapping on the coupling grid, spread over the fluid cells when the coupling grid is
  // coarser (coupling.coarsening).
  void weights_into(const ParticleView& pv, ParticleWeights& w) const {
    if (coarse) {
      w = map_particles_coarse(*grid, *coarse, pv, mapping, coarsening);
    } else {
      map_particles(*grid, pv, mapping, w);
      redirect_solid_shares(*grid, open_cells, pv, w);
    }
  }
  ParticleWeights weights_of(const ParticleView& pv) const {
    ParticleWeights w;
    weights_into(pv, w);
    return w;
  }

  // coupling.coarsening: the coarse coupling grid, and the fluid cells and walls of the
  // fv solver (the same blocking code as cfd-node) so no share lands in a solid cell or
  // across the tube wall.
  void setup_coarsening() {
    const auto f = cfg.get_int3("coupling.coarsening");
    coarsening.factor = {static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[1]),
                         static_cast<std::uint32_t>(f[2])};
    if (!coarsening.active()) {
      return;
    }
    try {
      coarse = std::make_unique<CouplingGrid>(coarsen(*grid, coarsening.factor));
    } catch (const std::invalid_argument& e) {
      throw RunFailure{"coupler", 0, e.what(), kFailure};
    }
    coarsening.weighting = cfg.get_string("coupling.coarse_weighting") == "length_scale"
                               ? Coarsening::Weighting::kLengthScale
                               : Coarsening::Weighting::kUniform;
    if (cfg.get_string("cfd.backend") != "fv") {
      return;  // no walls inside the gas box
    }
    const auto blocking = cfd::fv_setup_from_config(cfg).blocking;
    if (!blocking) {
      return;
    }
    coarsening.open.assign(grid->size(), 1);
    const auto& n = grid->cells();
    for (std::size_t c = 0; c < grid->size(); ++c) {
      const std::size_t idx[3] = {c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])};
      cfd::Point3 x{};
      for (int d = 0; d < 3; ++d) {
        x[d] = grid->lower()[d] + (static_cast<double>(idx[d]) + 0.5) * grid->spacing()[d];
      }
      coarsening.open[c] = blocking->blocks_cell(x) ? 0 : 1;
    }
    coarsening.wall_between = [blocking](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return blocking->blocks_segment({a[0], a[1], a[2]}, {b[0], b[1], b[2]});
    };
    std::cerr << "[coupler] coupling grid " << coarse->cells()[0] << " x " << coarse->cells()[1]
              << " x " << coarse->cells()[2] << " cells (fluid grid coarsened by "
              << coarsening.factor[0] << " x " << coarsening.factor[1] << " x "
              << coarsening.factor[2] << ")\n";
  }

  v1::Envelope cfd_request(const CellFields& cells, double dt) const {
    v1::Envelope env = header();
    auto* ca = env.mutable_cfd_advance();
    ca->set_dt(dt);
    *ca->mutable_grid() = gas.grid();
    if (one_way) {
      // One-way coupling: the gas sees no particles (eps = 1, no drag).
      const auto nc = static_cast<int>(cells.gas_fraction.size());
      ca->mutable_gas_fraction()->Resize(nc, 1.0);
      ca->mutable_drag_implicit()->Resize(nc, 0.0);
      ca->mutable_drag_explicit()->Resize(3 * nc, 0.0);
      return env;
    }
    ca->mutable_gas_fraction()->Assign(cells.gas_fraction.begin(), cells.gas_fraction.end());
    ca->mutable_drag_implicit()->Assign(cells.drag_implicit.begin(), cells.drag_implicit.end());
    ca->mutable_drag_explicit()->Assign(cells.drag_explicit.begin(), cells.drag_explicit.end());
    if (implicit_exchange) {
      const auto& h = heat_cells;
      ca->mutable_heat_implicit()->Assign(h.heat_implicit.begin(), h.heat_implicit.end());
      ca->mutable_heat_explicit()->Assign(h.heat_explicit.begin(), h.heat_explicit.end());
      ca->mutable_vapour_implicit()->Assign(h.vapour_implicit.begin(), h.vapour_implicit.end());
      ca->mutable_vapour_explicit()->Assign(h.vapour_explicit.begin(), h.vapour_explicit.end());
      ca->mutable_vapour_enthalpy_implicit()->Assign(h.enthalpy_implicit.begin(),
                                                     h.enthalpy_implicit.end());
      ca->mutable_vapour_enthalpy_explicit()->Assign(h.enthalpy_explicit.begin(),
                                                     h.enthalpy_explicit.end());
    }
    return env;
  }

  // Waits for one reply from each listed role, in whatever order they come.
  std::map<v1::Role, v1::Envelope> await_all(
      const std::vector<std::pair<v1::Role, v1::Envelope::PayloadCase>>& want,
      const std::atomic<bool>& stop) {
    std::map<v1::Role, v1::Envelope> got;
    while (got.size() < want.size()) {
      auto in = recv_checked(stop);
      if (!in) {
        continue;
      }
      bool matched = false;
      for (const auto& [role, payload] : want) {
        if (peers.at(role) == in->peer && in->env.payload_case() == payload &&
            got.count(role) == 0) {
          got[role] = std::move(in->env);
          if (payload == v1::Envelope::kParticleState) {
            complete_state(*got[role].mutable_particle_state(), got[role].step());
          }
          matched = true;
          break;
        }
      }
      if (!matched) {
        std::string waiting;
        for (const auto& [role, payload] : want) {
          waiting += (waiting.empty() ? "" : " and ") + messages::role_name(role);
        }
        throw RunFailure{name_of(in->peer), in->env.step(),
                         "unexpected " + messages::payload_name(in->env) +
                             " message while waiting for " + waiting,
                         kFailure};
      }
    }
    return got;
  }

  void accept_ready(v1::Role role, const v1::Envelope& env) {
    if (role == v1::ROLE_DEM) {
      if (!env.ready().has_particles()) {
        throw RunFailure{"dem-node", 0, "ready without initial particles", kFailure};
      }
      particles = env.ready().particles();
    } else if (role == v1::ROLE_CFD) {
      if (!env.ready().has_gas()) {
        throw RunFailure{"cfd-node", 0, "ready without initial gas fields", kFailure};
      }
      gas = env.ready().gas();
      // Solid cells as cfd-node reports them: no particle share is mapped into them.
      open_cells.clear();
      if (gas.solid_cell_size() > 0) {
        open_cells.assign(messages::cell_count(gas.grid()), 1);
        for (const std::uint32_t c : gas.solid_cell()) open_cells[c] = 0;
      }
      gas.clear_solid_cell();  // the rest is what every step's GasFields holds
    }
  }
  std::vector<std::uint8_t> open_cells;  // [cells] 1 = gas; empty = no solid cells

  // Running totals of what the drying-node reports, so that the run's solvent balance can
  // be checked from outside: solvent sprayed onto pellets + initial liquid = liquid now +
  // vapour released. Written to balances.csv with every output frame.
  struct DryingTotals {
    double sprayed = 0, overspray = 0, deposited = 0, vapour = 0, heat_to_gas = 0;
    double vapour_enthalpy = 0, spray_enthalpy = 0;
    double initial_liquid = -1;  // < 0 until computed from the first particles
  } dry_totals;
  std::unique_ptr<std::ofstream> balances;
  bool with_gas_balance = false;  // cfd-node reports a GasBalance (fv with scalars)
  void set_gas_balance_columns() {
    with_gas_balance =
        cfg.get_string("cfd.backend") == "fv" && cfg.get_bool("cfd.fv.transport_scalars");
  }

  void account_drying(double dt) {
    if (dry_totals.initial_liquid < 0) {
      const double x0 = cfg.get_string("drying.model") == "film"
                            ? cfg.get_double("drying.film.initial_liquid")
                            : 0.0;
      dry_totals.initial_liquid = 0;
      for (int i = 0; i < particles.diameter_size(); ++i) {
        const double d = particles.diameter(i);
        dry_totals.initial_liquid += x0 * particles.density(i) * std::numbers::pi * d * d * d / 6;
      }
    }
    for (int i = 0; i < drying.spray_received_size(); ++i) {
      dry_totals.deposited += drying.spray_received(i) * dt;
    }
    for (int i = 0; i < drying.vapour_to_gas_size(); ++i) {
      dry_totals.vapour += drying.vapour_to_gas(i) * dt;
      dry_totals.heat_to_gas += drying.heat_to_gas(i) * dt;
    }
    for (int i = 0; i < drying.vapour_enthalpy_to_gas_size(); ++i) {
      dry_totals.vapour_enthalpy += drying.vapour_enthalpy_to_gas(i) * dt;
    }
    dry_totals.spray_enthalpy += drying.spray_enthalpy() * dt;
    dry_totals.overspray += drying.overspray() * dt;
    dry_totals.sprayed = dry_totals.deposited + dry_totals.overspray;
  }

  void write_balances() {
    if (!cfg.get_bool("drying.enabled")) {
      return;
    }
    if (!balances) {
      balances = std::make_unique<std::ofstream>(std::filesystem::path(run_dir) / "balances.csv");
      *balances << "time_s,solution_sprayed_kg,overspray_kg,solution_deposited_kg,"
                   "solvent_deposited_kg,initial_liquid_kg,liquid_on_pellets_kg,"
                   "coating_on_pellets_kg,vapour_released_kg,heat_to_gas_J,"
                   "solvent_residual_kg";
      if (with_gas_balance) {
        // Global balances with the gas (fv with scalars): the gas side from cfd-node's
        // GasBalance, as changes since the start; vapour in the gas counted at the
        // drying-node's vapour_reference_enthalpy h_r per kg. Solvent:
        //   initial liquid + solvent deposited + vapour in through the inlets
        //     = liquid on pellets + (gas vapour - initial) + vapour out through the outlets
        // Energy (J, reference 0 degC liquid / T_ref gas):
        //   pellets' initial enthalpy + spray enthalpy + inlet enthalpy
        //     = pellets' enthalpy + gas enthalpy change + outlet enthalpy
        // with inlet/outlet enthalpy = sensible + h_r x vapour.
        *balances << ",gas_vapour_change_kg,inlet_vapour_kg,outlet_vapour_kg,"
                     "gas_exchange_vapour_kg,global_solvent_residual_kg,"
                     "pellet_initial_enthalpy_J,pellet_enthalpy_J,spray_enthalpy_J,"
                     "vapour_enthalpy_released_J,gas_sensible_change_J,gas_latent_change_J,"
                     "inlet_enthalpy_J,outlet_enthalpy_J,gas_exchange_heat_J,"
                     "vapour_reference_enthalpy_J_kg,global_energy_residual_J";
      }
      *balances << "\n";
      balances->precision(17);
    }
    double liquid = 0, coating = 0;
    for (int i = 0; i < drying.liquid_mass_size(); ++i) {
      liquid += drying.liquid_mass(i);
      coating += drying.coating_mass(i);
    }
    const double w = cfg.get_string("drying.model") == "film"
                         ? cfg.get_double("drying.spray.polymer_fraction")
                         : 0.0;
    const double solvent_in = dry_totals.deposited * (1 - w);
    const double init = std::max(dry_totals.initial_liquid, 0.0);
    const double residual = (init + solvent_in) - (liquid + dry_totals.vapour);
    *balances << time << ',' << dry_totals.sprayed << ',' << dry_totals.overspray << ','
              << dry_totals.deposited << ',' << solvent_in << ',' << init << ',' << liquid << ','
              << coating << ',' << dry_totals.vapour << ',' << dry_totals.heat_to_gas << ','
              << residual;
    // What each balance has seen pass (balance_check.hpp): the magnitudes of its terms.
    std::vector<Balance> checks;
    checks.push_back({"solvent (pellets)", "kg", residual,
                      init + solvent_in + liquid + std::abs(dry_totals.vapour)});
    if (cfg.get_string("drying.model") == "film") {
      // The pellets' own energy: initial + spray - heat and vapour enthalpy given = now.
      const double e_res = drying.initial_enthalpy() + dry_totals.spray_enthalpy -
                           dry_totals.heat_to_gas - dry_totals.vapour_enthalpy -
                           drying.pellet_enthalpy();
      checks.push_back({"energy (pellets)", "J", e_res,
                        std::abs(drying.initial_enthalpy()) + std::abs(dry_totals.spray_enthalpy) +
                            std::abs(dry_totals.heat_to_gas) +
                            std::abs(dry_totals.vapour_enthalpy) +
                            std::abs(drying.pellet_enthalpy())});
    }
    if (with_gas_balance) {
      const auto& g = gas.balance();
      const double hr = drying.vapour_reference_enthalpy();
      const double dvap = g.vapour_content() - g.initial_vapour_content();
      const double inlet_v = g.inlet_vapour();
      const double outlet_v = g.outlet_vapour();
      const double solvent_residual = (init + solvent_in + inlet_v) - (liquid + dvap + outlet_v);
      const double dsens = g.heat_content() - g.initial_heat_content();
      const double inlet_h = g.inlet_heat() + hr * inlet_v;
      const double outlet_h = g.outlet_heat() + hr * outlet_v;
      const double e_in = drying.initial_enthalpy() + dry_totals.spray_enthalpy + inlet_h;
      const double e_now = drying.pellet_enthalpy() + dsens + hr * dvap + outlet_h;
      *balances << ',' << dvap << ',' << inlet_v << ',' << outlet_v << ',' << g.exchange_vapour()
                << ',' << solvent_residual << ',' << drying.initial_enthalpy() << ','
                << drying.pellet_enthalpy() << ',' << dry_totals.spray_enthalpy << ','
                << dry_totals.vapour_enthalpy << ',' << dsens << ',' << hr * dvap << ',' << inlet_h
                << ',' << outlet_h << ',' << g.exchange_heat() << ',' << hr << ',' << e_in - e_now;
      checks.push_back({"solvent (pellets + gas)", "kg", solvent_residual,
                        init + solvent_in + inlet_v + liquid + std::abs(dvap) + outlet_v +
                            std::abs(g.vapour_content())});
      checks.push_back({"energy (pellets + gas)", "J", e_in - e_now,
                        std::abs(drying.initial_enthalpy()) + std::abs(dry_totals.spray_enthalpy) +
                            std::abs(inlet_h) + std::abs(drying.pellet_enthalpy()) +
                            std::abs(dsens) + std::abs(hr * dvap) + std::abs(outlet_h) +
                            std::abs(g.heat_content()) + std::abs(g.initial_heat_content())});
    }
    *balances << '\n';
    balances->flush();
    if (!balance_watch) {
      balance_watch.emplace(cfg.get_double("run.balance_tolerance"));
    }
    std::vector<std::string> failing;
    for (const auto& m : balance_watch->check(checks, {frames_written, step, time}, &failing)) {
      std::cerr << "[coupler] warning: " << m << "\n";
      status("warning message=" + m);
    }
    if (!failing.empty() && cfg.get_bool("run.strict_balances")) {
      balance_failure = failing.front() + " (run.strict_balances)";
    }
  }
  std::optional<BalanceWatch> balance_watch;
  std::string balance_failure;  // set by write_balances in strict mode; thrown after the frame
  std::uint64_t frames_written = 0;

  // Coating per size class (coating.hpp) at every output frame: coating.csv. Growth rate of
  // the mean dry thickness since the first frame and its ratio to the smallest class's.
  std::unique_ptr<std::ofstream> coating_csv;
  std::map<std::size_t, std::pair<double, double>> coating_start;  // class -> (time, mean l)
  void write_coating() {
    if (!cfg.get_bool("drying.enabled") || cfg.get_string("drying.model") != "film") return;
    if (!coating_csv) {
      coating_csv = std::make_unique<std::ofstream>(std::filesystem::path(run_dir) / "coating.csv");
      *coating_csv << "time_s,class,diameter_min_m,diameter_max_m,count,coating_mass_mean_kg,"
                      "thickness_mean_m,thickness_std_m,thickness_cv,growth_rate_m_s,"
                      "growth_rate_ratio\n";
      coating_csv->precision(10);
    }
    // Coating by particle id from the last DryingState (zero before the first).
    std::map<std::uint64_t, double> by_id;
    for (int i = 0; i < drying.id_size() && i < drying.coating_mass_size(); ++i) {
      by_id[drying.id(i)] = drying.coating_mass(i);
    }
    const auto n = static_cast<std::size_t>(particles.count());
    std::vector<double> d(n), mc(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      d[i] = particles.diameter(static_cast<int>(i));
      const auto it = by_id.find(particles.id(static_cast<int>(i)));
      if (it != by_id.end()) mc[i] = it->second;
    }
    if (n == 0 || drying.id_size() == 0) return;  // no drying state before the first step
    const double threshold = cfg.get_double("drying.coating.size_threshold");
    std::vector<double> edges;
    if (threshold > 0.0) edges.push_back(threshold);
    const auto cls = coating_classes(d, mc, cfg.get_double("drying.film.polymer_density"), edges);
    std::vector<double> rate(cls.size(), 0.0);
    for (std::size_t k = 0; k < cls.size(); ++k) {
      auto [it, fresh] = coating_start.try_emplace(k, time, cls[k].thickness_mean);
      if (!fresh && time > it->second.first) {
        rate[k] = (cls[k].thickness_mean - it->second.second) / (time - it->second.first);
      }
    }
    for (std::size_t k = 0; k < cls.size(); ++k) {
      const auto& c = cls[k];
      *coating_csv << time << ',' << k << ',' << c.diameter_min << ',' << c.diameter_max << ','
                   << c.count << ',' << c.coating_mass_mean << ',' << c.thickness_mean << ','
                   << c.thickness_std << ',' << c.thickness_cv << ',' << rate[k] << ','
                   << (rate[0] != 0.0 ? rate[k] / rate[0] : 0.0) << '\n';
    }
    coating_csv->flush();
  }

  // Gas fields on the coupling grid, as the cfd-node reported them, plus the gas fraction
  // the coupler mapped: gas.h5 + gas.xmf beside the particles.
  // run.output.fields: indices of the declared arrays ("<prefix><name>") it selects. A
  // declared name that runconfig does not list is a programming error.
  template <class T, class Name>
  std::vector<std::size_t> kept_outputs(const std::string& prefix, const std::vector<T>& declared,
                                        Name name) const {
    const auto& known = runconfig::optional_output_arrays();
    const std::set<std::string> chosen = runconfig::output_selection(cfg);
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < declared.size(); ++i) {
      const std::string full = prefix + name(declared[i]);
      if (std::find(known.begin(), known.end(), full) == known.end()) {
        throw std::logic_error("coupler: output array " + full +
                               " is missing from runconfig::optional_output_arrays");
      }
      if (chosen.count(full) != 0) {
        kept.push_back(i);
      }
    }
    return kept;
  }
  template <class T>
  static std::vector<T> select(const std::vector<T>& all, const std::vector<std::size_t>& kept) {
    std::vector<T> out;
    for (const std::size_t i : kept) {
      out.push_back(all[i]);
    }
    return out;
  }

  void write_gas_frame() {
    if (last_gas_fraction.empty()) {
      const auto n = static_cast<std::size_t>(particles.count());
      const ParticleView pv{{particles.id().data(), n},
                            {particles.position().data(), 3 * n},
                            {particles.velocity().data(), 3 * n},
                            {particles.diameter().data(), n}};
      CellFields cells;
      map_gas_fraction(*grid, pv, weights_of(pv), cfg.get_double("coupling.min_gas_fraction"),
                       cells);
      last_gas_fraction = cells.gas_fraction;
    }
    auto span_of = [](const google::protobuf::RepeatedField<double>& f) {
      return std::span<const double>(f.data(), static_cast<std::size_t>(f.size()));
    };
    const std::vector<std::span<const double>> all{
        span_of(gas.velocity()), span_of(gas.pressure_gradient()),
        std::span<const double>(last_gas_fraction), span_of(gas.temperature()),
        span_of(gas.vapour_fraction())};
    gas_writer->write(time, step, select(all, gas_kept));
  }

  // Newton's third law, per output frame: drag on the particles against the momentum the
  // gas gives up through the cell terms (equal to round-off with coupling.interpolation =
  // mapping; trilinear interpolation of u makes them differ by the interpolation error).
  void write_exchange() {
    if (!exchange_csv) {
      exchange_csv =
          std::make_unique<std::ofstream>(std::filesystem::path(run_dir) / "exchange.csv");
      *exchange_csv << "time_s,drag_on_particles_x_N,drag_on_particles_y_N,"
                       "drag_on_particles_z_N,from_gas_x_N,from_gas_y_N,from_gas_z_N\n";
      exchange_csv->precision(17);
    }
    const auto& m = last_exchange;
    *exchange_csv << time << ',' << m.on_particles[0] << ',' << m.on_particles[1] << ','
                  << m.on_particles[2] << ',' << m.from_gas[0] << ',' << m.from_gas[1] << ','
                  << m.from_gas[2] << '\n';
    exchange_csv->flush();
  }

  // One output frame, every file of it; a file that cannot be written stops the run with a
  // message naming the file, the frame and the step (the disk's name when it is full), not
  // an HDF5 error stack. Frames written before stay readable: each was flushed, the .xmf
  // lists only those, and the launcher clears the .h5 write marks after the run stops.
  void write_frame() {
    const char* file = "balances.csv";
    try {
      // An ofstream only sets its failbit; errno still holds the write's error.
      auto check = [&](const std::ofstream* csv) {
        if (csv != nullptr && !*csv) {
          throw std::runtime_error(std::string("cannot write ") + file + ": " +
                                   std::strerror(errno));
        }
      };
      write_balances();
      check(balances.get());
      file = "coating.csv";
      write_coating();
      check(coating_csv.get());
      file = "exchange.csv";
      write_exchange();
      check(exchange_csv.get());
      write_frame_files(file);
    } catch (const std::exception& e) {
      throw RunFailure{"coupler", step, output_failure(run_dir, file, frames, time, step, e.what()),
                       kFailure};
    }
  }

  void write_frame_files(const char*& file) {
    file = "particles.h5";
    const auto t0 = Clock::now();
    io::ParticleFrame f;
    f.time = time;
    f.step = step;
    const auto n = static_cast<std::size_t>(particles.count());
    f.id = {particles.id().data(), n};
    f.position = {particles.position().data(), 3 * n};
    f.velocity = {particles.velocity().data(), 3 * n};
    f.diameter = {particles.diameter().data(), n};
    std::vector<std::vector<double>> columns;
    if (cfg.get_bool("drying.enabled")) {
      // Drying state is keyed by id; align it with the particle order. Before the first
      // drying step (frame 0) the columns hold the initial temperature and zeros.
      std::map<std::uint64_t, int> row_of;
      for (int i = 0; i < drying.id_size(); ++i) {
        row_of[drying.id(i)] = i;
      }
      const double t_init = cfg.get_double("drying.initial_temperature");
      const google::protobuf::RepeatedField<double>* src[] = {
          &drying.temperature(), &drying.liquid_mass(), &drying.coating_mass(),
          &drying.film_thickness()};
      columns.assign(4, std::vector<double>(n, 0.0));
      for (std::size_t i = 0; i < n; ++i) {
        const auto it = row_of.find(particles.id(static_cast<int>(i)));
        for (std::size_t c = 0; c < 4; ++c) {
          const bool have = it != row_of.end() && src[c]->size() > it->second;
          columns[c][i] = have ? src[c]->Get(it->second) : (c == 0 ? t_init : 0.0);
        }
      }
      for (const std::size_t c : extras_kept) {
        f.extras.emplace_back(columns[c]);
      }
    }
    writer->write(f);
    file = "gas.h5";
    write_gas_frame();
    timings.output += seconds(Clock::now() - t0);
    ++frames_written;
    if (!balance_failure.empty()) {
      // After the frame: the run stops with this frame and its balances.csv row on disk.
      throw RunFailure{"coupler", step, balance_failure, kFailure};
    }
  }

  // After a failure: close what can be closed; a close that fails too (the disk is still
  // full) is reported, not thrown over the failure that matters.
  void close_output_quietly() {
    for (const auto& close : {std::function<void()>([&] {
                                if (writer) writer->close();
                              }),
                              std::function<void()>([&] {
                                if (gas_writer) gas_writer->close();
                              })}) {
      try {
        close();
      } catch (const std::exception& e) {
        std::cerr << "[coupler] closing the output after the failure: " << e.what() << "\n";
      }
    }
  }

  // --- checkpoints (node/checkpoint.hpp) ------------------------------------------------

  // Coupling steps between checkpoints (0: none), from run.checkpoint_interval.
  std::uint64_t checkpoint_steps(double dt) const {
    const double every = cfg.get_double("run.checkpoint_interval");
    if (every <= 0.0) {
      return 0;
    }
    return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(every / dt)));
  }

  static std::uint64_t file_bytes(const std::filesystem::path& p) {
    std::error_code ec;
    const auto n = std::filesystem::file_size(p, ec);
    return ec ? 0 : static_cast<std::uint64_t>(n);
  }

  // Every node writes its state into the folder, then the coupler writes its own and the
  // manifest, last: the checkpoint exists only once all of it does.
  void write_checkpoint(const std::atomic<bool>& stop) {
    const auto t0 = Clock::now();
    namespace fs = std::filesystem;
    const fs::path dir = fs::absolute(node::checkpoint_dir(run_dir, step));
    std::vector<node::ManifestEntry> files;
    try {
      std::error_code ec;
      fs::remove_all(dir, ec);  // left by a run that died while writing this step
      fs::create_directories(dir);
      node::fsync_directory(dir.parent_path());
    } catch (const std::exception& e) {
      throw RunFailure{"coupler", step, std::string("cannot create checkpoint folder: ") + e.what(),
                       kFailure};
    }
    std::vector<std::pair<v1::Role, v1::Envelope::PayloadCase>> want;
    for (const auto& [role, peer] : peers) {
      v1::Envelope env = header();
      env.mutable_checkpoint()->set_directory(dir.string());
      send(role, std::move(env));
      want.emplace_back(role, v1::Envelope::kCheckpointDone);
    }
    auto done = await_all(want, stop);
    try {
      for (auto& [role, env] : done) {
        for (const auto& f : env.checkpoint_done().files()) {
          files.push_back(node::describe_file(dir, f));
        }
      }
      node::StateWriter w;
      w.add_u64("step", step);
      w.add("time", time);
      w.add_u64("frames", frames);
      w.add_u64("particle_frames", writer->frames());
      w.add_u64("gas_frames", gas_writer->frames());
      w.add_u64("exchange_bytes", file_bytes(fs::path(run_dir) / "exchange.csv"));
      w.add_u64("balances_bytes", balances ? file_bytes(fs::path(run_dir) / "balances.csv") : 0);
      w.add_u64("warned_clamp", warned_clamp);
      w.add("dry_totals_energy",
            std::vector<double>{dry_totals.vapour_enthalpy, dry_totals.spray_enthalpy});
      w.add_u64("coating_bytes", coating_csv ? file_bytes(fs::path(run_dir) / "coating.csv") : 0);
      {
        std::vector<double> cs;
        for (const auto& [k, v] : coating_start) {
          cs.insert(cs.end(), {static_cast<double>(k), v.first, v.second});
        }
        w.add("coating_start", cs);
      }
      const auto& d = dry_totals;
      w.add("dry_totals", std::vector<double>{d.sprayed, d.overspray, d.deposited, d.vapour,
                                              d.heat_to_gas, d.initial_liquid});
      // The totals, then the breakdown's parts and the step count they cover, so a
      // restarted run's breakdown spans all its segments consistently.
      w.add("timings", std::vector<double>{
                           timings.dem, timings.cfd, timings.drying, timings.exchange,
                           timings.output, timings.checkpoint + seconds(Clock::now() - t0),
                           seconds(Clock::now() - run_start_) + total_before_, timings.mapping,
                           timings.drag, timings.dem_busy, timings.cfd_busy, timings.drying_busy,
                           static_cast<double>(timings.steps), timings.side_by_side});
      w.add_bytes("phases", encode_phases(timings.phases));
      w.add_bytes("particles", particles.SerializeAsString());
      w.add_bytes("gas", gas.SerializeAsString());
      w.add_bytes("drying", drying.SerializeAsString());
      w.commit(dir / "coupler.state");
      files.push_back(node::describe_file(dir, "coupler.state"));
      node::write_manifest(dir, step, time, files);
      node::prune_checkpoints(run_dir,
                              static_cast<std::size_t>(cfg.get_int("run.checkpoint_keep")));
    } catch (const node::CheckpointError& e) {
      throw RunFailure{"coupler", step, std::string("cannot write the checkpoint: ") + e.what(),
                       kFailure};
    }
    timings.checkpoint += seconds(Clock::now() - t0);
    status("checkpoint step=" + std::to_string(step) + " dir=" + dir.string());
  }

  // Restart: the clock, the output bookkeeping and the last exchanged state.
  void read_coupler_state() {
    try {
      const node::StateReader r(std::filesystem::path(restart_dir) / "coupler.state");
      step = r.scalar_u64("step");
      time = r.scalar("time");
      frames = r.scalar_u64("frames");
      saved.particle_frames = r.scalar_u64("particle_frames");
      saved.gas_frames = r.scalar_u64("gas_frames");
      saved.exchange_bytes = r.scalar_u64("exchange_bytes");
      saved.balances_bytes = r.scalar_u64("balances_bytes");
      warned_clamp = static_cast<std::size_t>(r.scalar_u64("warned_clamp"));
      const auto d = r.f64("dry_totals");
      if (d.size() != 6) {
        throw node::CheckpointError("coupler.state: dry_totals has " + std::to_string(d.size()) +
                                    " values, expected 6");
      }
      dry_totals.sprayed = d[0];
      dry_totals.overspray = d[1];
      dry_totals.deposited = d[2];
      dry_totals.vapour = d[3];
      dry_totals.heat_to_gas = d[4];
      dry_totals.initial_liquid = d[5];
      if (r.has("dry_totals_energy")) {
        const auto e = r.f64("dry_totals_energy");
        if (e.size() != 2) {
          throw node::CheckpointError("coupler.state: dry_totals_energy has " +
                                      std::to_string(e.size()) + " values, expected 2");
        }
        dry_totals.vapour_enthalpy = e[0];
        dry_totals.spray_enthalpy = e[1];
        saved.coating_bytes = r.scalar_u64("coating_bytes");
        const auto cs = r.f64("coating_start");
        for (std::size_t i = 0; i + 2 < cs.size(); i += 3) {
          coating_start[static_cast<std::size_t>(cs[i])] = {cs[i + 1], cs[i + 2]};
        }
      }
      const auto t = r.f64("timings");
      if (t.size() == 13 || t.size() == 14) {
        // (14: with side_by_side; a checkpoint of 13 predates it and its dem_busy held the
        // side-by-side time of the parallel scheme.)
        timings.side_by_side = t.size() == 14 ? t[13] : 0.0;
        timings.mapping = t[7];
        timings.drag = t[8];
        timings.dem_busy = t[9];
        timings.cfd_busy = t[10];
        timings.drying_busy = t[11];
        timings.steps = static_cast<std::uint64_t>(t[12]);
        timings.dem = t[0];
        timings.cfd = t[1];
        timings.drying = t[2];
        timings.exchange = t[3];
      }
      if (t.size() == 7 || t.size() == 13 || t.size() == 14) {
        // (A checkpoint of 7 values predates the breakdown's parts: the round trips then
        // count from the restart, like the breakdown; output, checkpoints and the total
        // span the whole run.)
        timings.output = t[4];
        timings.checkpoint = t[5];
        total_before_ = t[6];
      }
      if (r.has("phases")) {
        timings.phases = decode_phases(r.bytes("phases"));
      }
      timings_at_start = timings;
      timings_at_start.total = total_before_;
      saved.particles = r.bytes("particles");
      saved.gas = r.bytes("gas");
      if (!drying.ParseFromString(r.bytes("drying"))) {
        throw node::CheckpointError("coupler.state: drying state does not parse");
      }
      hub.set_last_step(step);
      std::cerr << "[coupler] restarting from " << restart_dir << " (step " << step
                << ", t = " << time << " s)\n";
    } catch (const node::CheckpointError& e) {
      throw RunFailure{"coupler", step, std::string("cannot restart: ") + e.what(), kFailure};
    }
  }

  // The nodes restored their own state; it must be the one the coupler saved with it.
  void check_restored_state() {
    if (particles.SerializeAsString() != saved.particles) {
      throw RunFailure{"dem-node", step,
                       "the restored particles differ from those of the coupler's checkpoint "
                       "(checkpoint files from different runs?)",
                       kFailure};
    }
    if (gas.SerializeAsString() != saved.gas) {
      throw RunFailure{"cfd-node", step,
                       "the restored gas fields differ from those of the coupler's checkpoint",
                       kFailure};
    }
  }

  // CSV outputs back to their length at the checkpoint; later rows belong to steps that
  // will be computed again.
  void cut_csv_files() {
    namespace fs = std::filesystem;
    auto cut = [&](const char* name, std::uint64_t bytes, std::unique_ptr<std::ofstream>& out) {
      const fs::path p = fs::path(run_dir) / name;
      if (bytes == 0) {
        std::error_code ec;
        fs::remove(p, ec);  // created after the checkpoint: written afresh
        return;
      }
      if (file_bytes(p) < bytes) {
        throw RunFailure{
            "coupler", step,
            std::string("cannot restart: ") + p.string() + " is shorter than at the checkpoint",
            kFailure};
      }
      fs::resize_file(p, bytes);
      out = std::make_unique<std::ofstream>(p, std::ios::app);
      out->precision(17);
    };
    cut("exchange.csv", saved.exchange_bytes, exchange_csv);
    cut("balances.csv", saved.balances_bytes, balances);
    cut("coating.csv", saved.coating_bytes, coating_csv);
    if (coating_csv) coating_csv->precision(10);
  }

  Clock::time_point run_start_ = Clock::now();
  double total_before_ = 0.0;  // wall time of the run before the restart, s

  int run(const std::atomic<bool>& stop) {
    const auto run_start = Clock::now();
    run_start_ = run_start;
    try {
      if (!restart_dir.empty()) {
        read_coupler_state();
      }
      handshake(stop);
      drag::DragRegistry reg;
      drag::register_builtin_drag_laws(reg);
      const std::string model = cfg.get_string("coupling.drag.model");
      drag_law = reg.create(model, drag_params(cfg, reg, model));
      mapping.kind = mapping_kind(cfg.get_string("coupling.mapping"));
      mapping.divided_k = static_cast<int>(cfg.get_int("coupling.divided.resolution"));
      mapping.sigma = cfg.get_double("coupling.gaussian.sigma");
      mapping.interpolate_with_weights = cfg.get_string("coupling.interpolation") == "mapping";
      parallel = cfg.get_string("run.scheme") == "parallel";
      set_gas_balance_columns();
      implicit_exchange =
          cfg.get_bool("drying.enabled") && cfg.get_string("drying.model") == "film" &&
          cfg.get_string("cfd.backend") == "fv" && cfg.get_bool("cfd.fv.transport_scalars");
      one_way = cfg.get_string("coupling.feedback") == "one_way";
      drag_time_interpolation = cfg.get_bool("coupling.drag_time_interpolation");
      setup_coarsening();
      std::vector<io::ExtraField> extras;
      const bool drying_on = cfg.get_bool("drying.enabled");
      if (drying_on) {
        extras.push_back({"temperature", "K", "pellet temperature (drying-node)"});
        extras.push_back({"liquid_mass", "kg", "solvent on the pellet (drying-node)"});
        extras.push_back({"coating_mass", "kg", "deposited polymer, the coating (drying-node)"});
        extras.push_back(
            {"film_thickness", "m", "film (solvent + polymer) thickness (drying-node)"});
      }
      extras_kept =
          kept_outputs("particles.", extras, [](const io::ExtraField& e) { return e.name; });
      extras = select(extras, extras_kept);
      const bool resume = !restart_dir.empty();
      if (resume) {
        check_restored_state();
        cut_csv_files();
      }
      const io::OutputOptions storage{cfg.get_string("run.output.precision") == "single",
                                      static_cast<int>(cfg.get_int("run.output.compression"))};
      writer = resume ? std::make_unique<io::ParticleWriter>(
                            run_dir, "particles", extras,
                            io::ParticleWriter::Resume{saved.particle_frames})
                      : std::make_unique<io::ParticleWriter>(run_dir, "particles", extras, storage);
      const auto& n3 = grid->cells();
      const std::array<std::size_t, 3> gas_cells{n3[0], n3[1], n3[2]};
      const std::array<double, 3> gas_lower{grid->lower()[0], grid->lower()[1], grid->lower()[2]};
      const std::array<double, 3> gas_h{grid->spacing()[0], grid->spacing()[1], grid->spacing()[2]};
      std::vector<io::GridField> gas_fields{
          {"velocity", "m/s", "interstitial gas velocity (cfd-node)", 3},
          {"pressure_gradient", "Pa/m", "gas pressure gradient (cfd-node)", 3},
          {"gas_fraction", "", "gas volume fraction mapped from the particles (coupler)", 1},
          {"temperature", "K", "gas temperature (cfd-node)", 1},
          {"vapour_fraction", "", "vapour mass fraction of the gas (cfd-node)", 1}};
      gas_kept = kept_outputs("gas.", gas_fields, [](const io::GridField& g) { return g.name; });
      gas_fields = select(gas_fields, gas_kept);
      // cfd-node's solid cells (its Ready fields), marked in the gas output.
      std::vector<std::uint8_t> blocked(open_cells.size());
      for (std::size_t c = 0; c < open_cells.size(); ++c) blocked[c] = open_cells[c] ? 0 : 1;
      gas_writer =
          resume ? std::make_unique<io::GridWriter>(run_dir, "gas", gas_cells, gas_lower, gas_h,
                                                    std::move(gas_fields),
                                                    io::GridWriter::Resume{saved.gas_frames})
                 : std::make_unique<io::GridWriter>(run_dir, "gas", gas_cells, gas_lower, gas_h,
                                                    std::move(gas_fields), blocked, storage);

      const double dt = cfg.get_double("run.coupling_dt");
      const double end = cfg.get_double("run.end_time");
      const auto substeps = static_cast<std::uint32_t>(cfg.get_int("dem.substeps"));
      const double out_dt = cfg.get_double("run.output_interval");
      const double min_eps = cfg.get_double("coupling.min_gas_fraction");
      const auto n_steps = static_cast<std::uint64_t>(std::llround(std::ceil(end / dt - 1e-9)));
      const std::uint64_t checkpoint_every = checkpoint_steps(dt);
      if (resume) {
        std::ostringstream os;
        os.precision(9);
        os << "progress step=" << step << " time=" << time << " end=" << end;
        status(os.str());
        status("restarted step=" + std::to_string(step));
      } else {
        write_frame();
        ++frames;
        status("progress step=0 time=0 end=" + std::to_string(end));
      }
      // Whether a frame is written once `after` steps are complete.
      const auto frame_due = [&](std::uint64_t after) {
        const double t_after = static_cast<double>(after) * dt;
        return out_dt <= 0.0 || t_after >= static_cast<double>(frames) * out_dt - 1e-9 * dt ||
               after == n_steps;
      };
      while (step < n_steps) {
        auto t0 = Clock::now();
        const auto n = static_cast<std::size_t>(particles.count());
        ParticleView pv{{particles.id().data(), n},
                        {particles.position().data(), 3 * n},
                        {particles.velocity().data(), 3 * n},
                        {particles.diameter().data(), n}};
        GasView gv{{gas.velocity().data(), static_cast<std::size_t>(gas.velocity_size())},
                   {gas.pressure_gradient().data(),
                    static_cast<std::size_t>(gas.pressure_gradient_size())},
                   {gas.temperature().data(), static_cast<std::size_t>(gas.temperature_size())},
                   gas.density(),
                   gas.viscosity()};
        if (!drying_on) {
          gv.temperature = {};  // only the drying-node needs the gas temperature at a pellet
        }
        CellFields cells;
        // The forces are computed straight into the memory dem-node copies them from (the
        // channel's shared segment on one host): sending them copies nothing.
        v1::Envelope dem_req = header();
        auto* da = dem_req.mutable_dem_advance();
        const std::span<double> force =
            hub.place(peers.at(v1::ROLE_DEM), "dem_advance.force", 3 * n);
        // Reused from step to step (every entry is written by the exchange).
        auto& kp = step_kp;
        auto& re = step_re;
        auto& tg = step_tg;
        kp.resize(n);
        re.resize(n);
        tg.resize(n);
        ParticleWeights weights;
        exchange(pv, gv, min_eps, weights, cells, force, kp, re, tg, /*cell_terms=*/parallel);
        // Drying environment is taken at the start of the step, like the drag.
        v1::Envelope dry_req = header();
        if (drying_on) {
          auto* a = dry_req.mutable_drying_advance();
          a->set_dt(dt);
          a->set_count(static_cast<std::uint32_t>(n));
          a->mutable_id()->CopyFrom(particles.id());
          a->mutable_diameter()->CopyFrom(particles.diameter());
          a->mutable_density()->CopyFrom(particles.density());
          a->mutable_position()->CopyFrom(particles.position());
          a->mutable_gas_temperature()->Assign(tg.begin(), tg.end());
          a->mutable_reynolds()->Assign(re.begin(), re.end());
          a->mutable_vapour_fraction()->Resize(static_cast<int>(n), 0.0);
          if (gas.vapour_fraction_size() == static_cast<int>(grid->size())) {
            // Interpolated like the temperature (compute_forces).
            const std::span<const double> y(gas.vapour_fraction().data(), grid->size());
            for (std::size_t i = 0; i < n; ++i) {
              const Eigen::Vector3d x(pv.position[3 * i], pv.position[3 * i + 1],
                                      pv.position[3 * i + 2]);
              grid->interpolate(y, 1, x, {a->mutable_vapour_fraction()->mutable_data() + i, 1});
            }
          }
          a->mutable_spray_flux()->Resize(static_cast<int>(n), 0.0);
          for (std::size_t i = 0; i < n; ++i) {
            double eps = 0.0;  // the same weighted cell average the drag law saw
            for (std::size_t k = weights.offset[i]; k < weights.offset[i + 1]; ++k) {
              eps += weights.weight[k] * cells.gas_fraction[weights.cell[k]];
            }
            a->add_gas_fraction(eps);
          }
        }
        timings.exchange += seconds(Clock::now() - t0);

        // 1. DEM (and in the parallel scheme, CFD at the same time on the same data)
        t0 = Clock::now();
        da->set_dt_dem(dt / substeps);
        da->set_substeps(substeps);
        da->set_count(static_cast<std::uint32_t>(n));
        da->set_ids_as_last_state(true);  // the forces follow `particles`, its last state
        carried_properties = false;
        if (drag_time_interpolation) {
          const auto t_end = Clock::now();
          const auto fe = force_at_end(pv, gv, cells, weights);
          if (!fe.empty()) {
            da->mutable_force_end()->Assign(fe.begin(), fe.end());
          }
          timings.exchange += seconds(Clock::now() - t_end);
        }
        send(v1::ROLE_DEM, std::move(dem_req));
        v1::Envelope dem_reply, cfd_reply;
        if (parallel) {
          send(v1::ROLE_CFD, cfd_request(cells, dt));
          auto both = await_all({{v1::ROLE_DEM, v1::Envelope::kParticleState},
                                 {v1::ROLE_CFD, v1::Envelope::kGasFields}},
                                stop);
          dem_reply = std::move(both[v1::ROLE_DEM]);
          cfd_reply = std::move(both[v1::ROLE_CFD]);
          timings.dem += seconds(Clock::now() - t0);
          // Both computed at once: the round trip covers the slower of the two; each side's
          // own busy time is kept too (the breakdown shows both and their overlap).
          timings.dem_busy += dem_reply.busy_seconds();
          timings.cfd_busy += cfd_reply.busy_seconds();
          timings.side_by_side += std::max(dem_reply.busy_seconds(), cfd_reply.busy_seconds());
        } else {
          dem_reply = await(v1::ROLE_DEM, v1::Envelope::kParticleState, stop);
          timings.dem += seconds(Clock::now() - t0);
          timings.dem_busy += dem_reply.busy_seconds();
          // 2. CFD sees the particles after this step's DEM advance (sequential scheme).
          t0 = Clock::now();
          const auto& np = dem_reply.particle_state();
          const auto m = static_cast<std::size_t>(np.count());
          ParticleView after{{np.id().data(), m},
                             {np.position().data(), 3 * m},
                             {np.velocity().data(), 3 * m},
                             {np.diameter().data(), m}};
          const bool same_particles =
              carried_properties ||
              (m == n && std::equal(np.id().begin(), np.id().end(), particles.id().begin()));
          if (same_particles) {
            remap_cells(after, gv, min_eps, kp, weights, cells, frame_due(step + 1));
          } else {
            std::vector<double> f2(3 * m), kp2(m), re2(m), tg2(m);
            exchange(after, gv, min_eps, weights, cells, f2, kp2, re2, tg2);
          }
          timings.exchange += seconds(Clock::now() - t0);
          t0 = Clock::now();
          send(v1::ROLE_CFD, cfd_request(cells, dt));
          cfd_reply = await(v1::ROLE_CFD, v1::Envelope::kGasFields, stop);
          timings.cfd += seconds(Clock::now() - t0);
          timings.cfd_busy += cfd_reply.busy_seconds();
        }

        // 3. Drying
        if (drying_on) {
          t0 = Clock::now();
          if (implicit_exchange) {
            distribute_heat(cfd_reply.gas_fields());
            impose_exchange(*dry_req.mutable_drying_advance());
          }
          send(v1::ROLE_DRYING, std::move(dry_req));
          auto dry_reply = await(v1::ROLE_DRYING, v1::Envelope::kDryingState, stop);
          drying = std::move(*dry_reply.mutable_drying_state());
          timings.drying += seconds(Clock::now() - t0);
          timings.drying_busy += dry_reply.busy_seconds();
          add_phases(timings, "drying", dry_reply.phase_seconds());
          account_drying(dt);
        }

        ++timings.steps;
        add_phases(timings, "dem", dem_reply.phase_seconds());
        add_phases(timings, "cfd", cfd_reply.phase_seconds());
        particles = std::move(*dem_reply.mutable_particle_state());
        if (drag_time_interpolation) {
          prev_velocity.assign(gas.velocity().begin(), gas.velocity().end());
          prev_gradient.assign(gas.pressure_gradient().begin(), gas.pressure_gradient().end());
        }
        gas = std::move(*cfd_reply.mutable_gas_fields());
        ++step;
        time = static_cast<double>(step) * dt;
        hub.set_last_step(step);
        if (frame_due(step)) {
          write_frame();
          ++frames;
        }
        if (checkpoint_every > 0 && step % checkpoint_every == 0 && step < n_steps) {
          write_checkpoint(stop);
        }
        std::ostringstream os;
        os.precision(9);
        os << "progress step=" << step << " time=" << time << " end=" << end;
        status(os.str());
      }
      writer->close();
      gas_writer->close();
      broadcast_stop("end time reached", false);
      timings.total = seconds(Clock::now() - run_start) + total_before_;
      std::ostringstream os;
      os.precision(9);
      os << "done step=" << step << " time=" << time;
      status(os.str());
      return kOk;
    } catch (const RunFailure& f) {
      std::ostringstream os;
      os << f.process << " failed at step " << f.step << ": " << f.message;
      std::cerr << "[coupler] error: " << os.str() << "\n";
      status("failed process=" + f.process + " step=" + std::to_string(f.step) +
             " message=" + f.message);
      broadcast_stop("run stopped: " + os.str(), true);
      close_output_quietly();
      timings.total = seconds(Clock::now() - run_start) + total_before_;
      return f.code;
    } catch (const Interrupted&) {
      std::cerr << "[coupler] interrupted at step " << step << " (t = " << time
                << " s); shutting down\n";
      broadcast_stop("interrupted", false);
      close_output_quietly();
      status("interrupted step=" + std::to_string(step));
      timings.total = seconds(Clock::now() - run_start) + total_before_;
      return kInterrupted;
    }
  }
};

void log_breakdown(const Timings& t, std::ostream& os) {
  // The coupling steps' wall time: the round trips plus the coupler's exchange work
  // (output and checkpoints are outside the step and listed apart).
  const double step = t.dem + t.cfd + t.drying + t.exchange;
  if (step <= 0.0 || t.steps == 0) {
    return;
  }
  const bool parallel = t.side_by_side > 0.0;
  // Parallel scheme: `dem` is the round trip of both solvers, covering their side-by-side time.
  const double transport =
      (parallel ? std::max(0.0, t.dem - t.side_by_side)
                : std::max(0.0, t.dem - t.dem_busy) + std::max(0.0, t.cfd - t.cfd_busy)) +
      std::max(0.0, t.drying - t.drying_busy);
  const double packing = std::max(0.0, t.exchange - t.mapping - t.drag);
  const double coupler = t.exchange + transport;
  auto part = [&](const char* name, double v) {
    std::ostringstream p;
    p.precision(4);
    p << name << ' ' << v << " s (" << 100.0 * v / step << " %)";
    return p.str();
  };
  os << "[coupler] breakdown of " << t.steps << " coupling steps, " << step << " s ("
     << 1e3 * step / static_cast<double>(t.steps) << " ms/step): " << part("DEM", t.dem_busy)
     << ", " << part("CFD", t.cfd_busy);
  if (parallel) {
    // The two overlap: what the step waited for is the longer of them each step.
    os << " (side by side: " << part("DEM and CFD together", t.side_by_side) << ", overlap "
       << std::max(0.0, t.dem_busy + t.cfd_busy - t.side_by_side) << " s)";
  }
  os << ", " << part("drying", t.drying_busy) << ", " << part("mapping", t.mapping) << ", "
     << part("drag", t.drag) << ", " << part("message packing", packing) << ", "
     << part("transport", transport) << "; output " << t.output << " s and checkpoints "
     << t.checkpoint << " s outside the steps\n";
  os << "[coupler] coupler work + exchanges (mapping, drag, packing, transport): "
     << 100.0 * coupler / step << " % of the coupling steps' wall time\n";
}

Coupler::Coupler(const config::Config& cfg, transport::HubChannel& hub, std::string run_dir,
                 std::string run_id, StatusSink status)
    : impl_(std::make_unique<Impl>(cfg, hub, std::move(run_dir), std::move(run_id),
                                   std::move(status))) {}

Coupler::~Coupler() = default;

int Coupler::run(const std::atomic<bool>& stop) { return impl_->run(stop); }

void Coupler::set_restart(std::string dir) { impl_->restart_dir = std::move(dir); }

const Timings& Coupler::timings() const { return impl_->timings; }

const Timings& Coupler::timings_at_start() const { return impl_->timings_at_start; }

std::uint64_t Coupler::dropped_messages() const { return impl_->strangers.dropped; }

}  // namespace wurster::coupler
