// Checkpoint state of the gas backends. The fv state is everything FvSolver::step reads
// from the previous step, bit for bit: face velocities and gas fractions, the BDF2
// history (superficial velocity and explicit terms at n-1, the previous step and gas
// fraction), pressure, cell gas fraction, the scalars and their own gas fraction, the
// balances and the clock (the sources and exchange coefficients are inputs of each step). The
// pressure-matrix cache is not saved: it is a pure function of the face coefficients and is rebuilt
// identically, and every CG solve starts from zero.
#include <stdexcept>

#include "wurster/cfd/fv_backend.hpp"
#include "wurster/node/checkpoint.hpp"

namespace wurster::cfd {

struct FvStateAccess {
  static void save(const FvSolver& s, node::StateWriter& w) {
    for (int d = 0; d < 3; ++d) {
      const std::string k = std::to_string(d);
      w.add("u" + k, s.u_[d]);
      w.add("epsf" + k, s.epsf_[d]);
      w.add("U_old" + k, s.U_old_[d]);
      w.add("N_old" + k, s.N_old_[d]);
    }
    w.add("p", s.p_);
    w.add("eps", s.eps_);
    w.add("eps_old", s.eps_old_);
    w.add("dt_old", s.dt_old_);
    w.add_u64("have_history", s.have_history_ ? 1 : 0);
    w.add("time", s.time_);
    w.add("T", s.T_);
    w.add("Y", s.Y_);
    w.add("eps_sc", s.eps_sc_);
    const auto& b = s.balance_;
    w.add("balance",
          std::vector<double>{b.heat_source, b.heat_outflow, b.vapour_source, b.vapour_outflow});
    w.add_u64("scalar_substeps", static_cast<std::uint64_t>(b.scalar_substeps));
    // Boundary/exchange terms of the balance and the exchange's time means (drying).
    w.add("balance_exchange",
          std::vector<double>{b.inlet_heat, b.outlet_heat, b.inlet_vapour, b.outlet_vapour,
                              b.exchange_heat, b.exchange_vapour, s.exch_time_});
    w.add("exchange_T_sum", s.exch_T_sum_);
    w.add("exchange_Y_sum", s.exch_Y_sum_);
  }

  static void load(FvSolver& s, const node::StateReader& r) {
    auto same = [&](const std::vector<double>& now, std::vector<double> saved, const char* what) {
      if (saved.size() != now.size()) {
        throw node::CheckpointError("fv state '" + r.path() + "': " + what + " has " +
                                    std::to_string(saved.size()) + " values, the grid gives " +
                                    std::to_string(now.size()) + " (was the grid changed?)");
      }
      return saved;
    };
    for (int d = 0; d < 3; ++d) {
      const std::string k = std::to_string(d);
      s.u_[d] = same(s.u_[d], r.f64("u" + k), "face velocity");
      s.epsf_[d] = same(s.epsf_[d], r.f64("epsf" + k), "face gas fraction");
      s.U_old_[d] = r.f64("U_old" + k);
      s.N_old_[d] = r.f64("N_old" + k);
    }
    s.p_ = same(s.p_, r.f64("p"), "pressure");
    s.eps_ = same(s.eps_, r.f64("eps"), "gas fraction");
    s.eps_old_ = r.f64("eps_old");
    s.dt_old_ = r.scalar("dt_old");
    s.have_history_ = r.scalar_u64("have_history") != 0;
    s.time_ = r.scalar("time");
    s.T_ = r.f64("T");
    s.Y_ = r.f64("Y");
    s.eps_sc_ = r.f64("eps_sc");
    // "heat_src" / "vap_src" of older checkpoints: the sources are inputs of every advance
    // now (FvStepInput), not state.
    const auto b = r.f64("balance");
    if (b.size() != 4) {
      throw node::CheckpointError("fv state '" + r.path() + "': balance has " +
                                  std::to_string(b.size()) + " values, expected 4");
    }
    s.balance_.heat_source = b[0];
    s.balance_.heat_outflow = b[1];
    s.balance_.vapour_source = b[2];
    s.balance_.vapour_outflow = b[3];
    s.balance_.scalar_substeps = static_cast<long>(r.scalar_u64("scalar_substeps"));
    if (r.has("balance_exchange")) {
      const auto x = r.f64("balance_exchange");
      if (x.size() != 7) {
        throw node::CheckpointError("fv state '" + r.path() + "': balance_exchange has " +
                                    std::to_string(x.size()) + " values, expected 7");
      }
      s.balance_.inlet_heat = x[0];
      s.balance_.outlet_heat = x[1];
      s.balance_.inlet_vapour = x[2];
      s.balance_.outlet_vapour = x[3];
      s.balance_.exchange_heat = x[4];
      s.balance_.exchange_vapour = x[5];
      s.exch_time_ = x[6];
      s.exch_T_sum_ = r.f64("exchange_T_sum");
      s.exch_Y_sum_ = r.f64("exchange_Y_sum");
    }
  }
};

void Backend::save_state(const std::string& /*file*/) const {
  throw std::logic_error("this gas backend cannot write checkpoints");
}

v1::GasFields Backend::load_state(const std::string& /*file*/) {
  throw std::logic_error("this gas backend cannot restore checkpoints");
}

void PrescribedBackend::save_state(const std::string& file) const {
  node::StateWriter w;
  w.add_bytes("backend", "prescribed");
  w.commit(file);
}

v1::GasFields PrescribedBackend::load_state(const std::string& file) {
  const node::StateReader r(file);
  if (r.bytes("backend") != "prescribed") {
    throw node::CheckpointError("'" + file + "' holds the state of backend '" + r.bytes("backend") +
                                "', not 'prescribed'");
  }
  return fields_;
}

void FvBackend::save_state(const std::string& file) const {
  if (slabs_) {
    throw std::logic_error(
        "fv: checkpoints of a grid divided into slabs are not built yet "
        "(docs/parallel-cfd.md)");
  }
  node::StateWriter w;
  w.add_bytes("backend", "fv");
  FvStateAccess::save(*solver_, w);
  w.add_u64("first_advance", first_advance_ ? 1 : 0);
  w.add_u64("exchange_on", exchange_on_ ? 1 : 0);
  w.add("initial_contents", std::vector<double>{initial_heat_, initial_vapour_});
  w.add("counters",
        std::vector<double>{static_cast<double>(substeps_), static_cast<double>(cg_iterations_),
                            static_cast<double>(max_cg_iterations_), max_mass_residual_,
                            solve_seconds_});
  if (split_) w.add("distributor_split", split_->flows());
  w.commit(file);
}

v1::GasFields FvBackend::load_state(const std::string& file) {
  if (slabs_) {
    throw std::logic_error(
        "fv: restarts of a grid divided into slabs are not built yet "
        "(docs/parallel-cfd.md)");
  }
  const node::StateReader r(file);
  if (r.bytes("backend") != "fv") {
    throw node::CheckpointError("'" + file + "' holds the state of backend '" + r.bytes("backend") +
                                "', not 'fv'");
  }
  FvStateAccess::load(*solver_, r);
  first_advance_ = r.scalar_u64("first_advance") != 0;
  if (r.has("exchange_on")) {
    exchange_on_ = r.scalar_u64("exchange_on") != 0;
    const auto c0 = r.f64("initial_contents");
    if (c0.size() == 2) {
      initial_heat_ = c0[0];
      initial_vapour_ = c0[1];
    }
  }
  if (split_) {
    // The flows of a computed split are state (the plenum relaxes toward its solution); a
    // checkpoint from an imposed-split run starts from the imposed share, as a new run does.
    if (r.has("distributor_split")) split_->set_flows(*solver_, r.f64("distributor_split"));
  }
  const auto c = r.f64("counters");
  if (c.size() == 5) {
    substeps_ = static_cast<long>(c[0]);
    cg_iterations_ = static_cast<long>(c[1]);
    max_cg_iterations_ = static_cast<int>(c[2]);
    max_mass_residual_ = c[3];
    solve_seconds_ = c[4];
  }
  return ready_fields();
}

}  // namespace wurster::cfd
