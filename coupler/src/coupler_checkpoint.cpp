#include "wurster/coupler/coupler_checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "wurster/coupler/timings.hpp"
#include "wurster/node/checkpoint.hpp"

namespace wurster::coupler {

std::uint64_t checkpoint_steps(const config::Config& cfg, double dt) {
  const double every = cfg.get_double("run.checkpoint_interval");
  if (every <= 0.0) {
    return 0;
  }
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(every / dt)));
}

namespace {

// The order of the balances' totals in coupler.state: dry_totals, and dry_totals_energy
// (added later, so a state file without it still restarts).
constexpr node::DoubleFields<DryingTotals, 6> kDryTotals = {
    &DryingTotals::sprayed, &DryingTotals::overspray,   &DryingTotals::deposited,
    &DryingTotals::vapour,  &DryingTotals::heat_to_gas, &DryingTotals::initial_liquid};
constexpr node::DoubleFields<DryingTotals, 2> kDryTotalsEnergy = {&DryingTotals::vapour_enthalpy,
                                                                  &DryingTotals::spray_enthalpy};

std::vector<double> packed(const DryingTotals& d, const auto& fields) {
  std::vector<double> v;
  node::pack_fields(d, fields, v);
  return v;
}

void write_state(const std::filesystem::path& file, const CouplerState& s) {
  node::StateWriter w;
  w.add_u64("step", s.step);
  w.add("time", s.time);
  w.add_u64("frames", s.output.frames);
  w.add_u64("particle_frames", s.output.particle_frames);
  w.add_u64("gas_frames", s.output.gas_frames);
  w.add_u64("exchange_bytes", s.output.exchange_bytes);
  w.add_u64("balances_bytes", s.output.balances_bytes);
  w.add_u64("warned_clamp", s.warned_clamp);
  w.add("dry_totals_energy", packed(s.totals, kDryTotalsEnergy));
  w.add_u64("coating_bytes", s.output.coating_bytes);
  std::vector<double> cs;
  for (const auto& [k, v] : s.output.coating_start) {
    cs.insert(cs.end(), {static_cast<double>(k), v.first, v.second});
  }
  w.add("coating_start", cs);
  w.add("dry_totals", packed(s.totals, kDryTotals));
  // The totals, then the breakdown's parts and the step count they cover, so a
  // restarted run's breakdown spans all its segments consistently.
  w.add("timings", s.timings);
  w.add_bytes("phases", encode_phases(s.phases));
  w.add_bytes("particles", s.particles);
  w.add_bytes("gas", s.gas);
  w.add_bytes("drying", s.drying.SerializeAsString());
  w.commit(file);
}

}  // namespace

std::string write_checkpoint(const config::Config& cfg, const std::string& run_dir,
                             RunSession& session, const CouplerState& state,
                             const std::atomic<bool>& stop) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::absolute(node::checkpoint_dir(run_dir, state.step));
  std::vector<node::ManifestEntry> files;
  try {
    std::error_code ec;
    fs::remove_all(dir, ec);  // left by a run that died while writing this step
    fs::create_directories(dir);
    node::fsync_directory(dir.parent_path());
  } catch (const std::exception& e) {
    throw RunFailure{"coupler", state.step,
                     std::string("cannot create checkpoint folder: ") + e.what(), kFailure};
  }
  std::vector<Awaited> want;
  for (const v1::Role role : session.roles()) {
    // Every rank of a role (a DEM over ranks writes one file for all of them; each answers).
    for (std::uint32_t r = 0; r < session.rank_count(role); ++r) {
      v1::Envelope env = session.header();
      env.mutable_checkpoint()->set_directory(dir.string());
      session.send(role, r, std::move(env));
    }
    want.emplace_back(role, v1::Envelope::kCheckpointDone);
  }
  auto done = session.await_ranks(want, stop);
  try {
    for (auto& [role, replies] : done) {
      for (const auto& env : replies) {
        for (const auto& f : env.checkpoint_done().files()) {
          files.push_back(node::describe_file(dir, f));
        }
      }
    }
    write_state(dir / "coupler.state", state);
    files.push_back(node::describe_file(dir, "coupler.state"));
    node::write_manifest(dir, state.step, state.time, files);
    node::prune_checkpoints(run_dir, static_cast<std::size_t>(cfg.get_int("run.checkpoint_keep")));
  } catch (const node::CheckpointError& e) {
    throw RunFailure{"coupler", state.step, std::string("cannot write the checkpoint: ") + e.what(),
                     kFailure};
  }
  return dir.string();
}

CouplerState read_coupler_state(const std::string& dir) {
  CouplerState s;
  try {
    const node::StateReader r(std::filesystem::path(dir) / "coupler.state");
    s.step = r.scalar_u64("step");
    s.time = r.scalar("time");
    s.output.frames = r.scalar_u64("frames");
    s.output.particle_frames = r.scalar_u64("particle_frames");
    s.output.gas_frames = r.scalar_u64("gas_frames");
    s.output.exchange_bytes = r.scalar_u64("exchange_bytes");
    s.output.balances_bytes = r.scalar_u64("balances_bytes");
    s.warned_clamp = static_cast<std::size_t>(r.scalar_u64("warned_clamp"));
    node::unpack_fields(r.f64("dry_totals", kDryTotals.size()), 0, kDryTotals, s.totals);
    if (r.has("dry_totals_energy")) {
      node::unpack_fields(r.f64("dry_totals_energy", kDryTotalsEnergy.size()), 0, kDryTotalsEnergy,
                          s.totals);
      s.output.coating_bytes = r.scalar_u64("coating_bytes");
      const auto cs = r.f64("coating_start");
      for (std::size_t i = 0; i + 2 < cs.size(); i += 3) {
        s.output.coating_start[static_cast<std::size_t>(cs[i])] = {cs[i + 1], cs[i + 2]};
      }
    }
    s.timings = r.f64("timings");
    if (r.has("phases")) {
      try {
        s.phases = decode_phases(r.bytes("phases"));
      } catch (const std::invalid_argument& e) {
        throw node::CheckpointError(e.what());
      }
    }
    s.particles = r.bytes("particles");
    s.gas = r.bytes("gas");
    if (!s.drying.ParseFromString(r.bytes("drying"))) {
      throw node::CheckpointError("coupler.state: drying state does not parse");
    }
  } catch (const node::CheckpointError& e) {
    throw RunFailure{"coupler", s.step, std::string("cannot restart: ") + e.what(), kFailure};
  }
  return s;
}

}  // namespace wurster::coupler
