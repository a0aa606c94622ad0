// Checkpoint state of the gas backends. The fv state is everything FvSolver::step reads
// from the previous step, bit for bit: face velocities and gas fractions, the BDF2
// history (superficial velocity and explicit terms at n-1, the previous step and gas
// fraction), pressure, cell gas fraction, the scalars and their own gas fraction, the
// balances and the clock (the sources and exchange coefficients are inputs of each step). The
// pressure-matrix cache is not saved: it is a pure function of the face coefficients and is rebuilt
// identically, and every CG solve starts from zero.
//
// On slabs (docs/parallel-cfd.md) the file is the same whole-grid cfd.state one process
// writes: rank 0 gathers every array's own planes of the ranks (a z-face array also the top
// face plane, which the last rank holds) and writes it; on a restart each rank reads its
// window of planes back from it, so a checkpoint continues on any rank count.
#include <algorithm>
#include <functional>
#include <span>
#include <stdexcept>

#include "wurster/cfd/fv_backend.hpp"
#include "wurster/node/checkpoint.hpp"

namespace wurster::cfd {

// An array laid out in planes between the planes held and the whole grid; `top` is 1 for a
// z-face array (a face plane more than cell planes), 0 otherwise.
using PlaneCut = std::function<std::vector<double>(const std::vector<double>&, int top)>;

struct FvStateAccess {
  static void save(const FvSolver& s, node::StateWriter& w, const PlaneCut& whole) {
    for (int d = 0; d < 3; ++d) {
      const std::string k = std::to_string(d);
      const int top = d == 2 ? 1 : 0;
      w.add("u" + k, whole(s.u_[d], top));
      w.add("epsf" + k, whole(s.epsf_[d], top));
      w.add("U_old" + k, whole(s.U_old_[d], top));
      w.add("N_old" + k, whole(s.N_old_[d], top));
    }
    w.add("p", whole(s.p_, 0));
    w.add("eps", whole(s.eps_, 0));
    w.add("eps_old", whole(s.eps_old_, 0));
    w.add("dt_old", s.dt_old_);
    w.add_u64("have_history", s.have_history_ ? 1 : 0);
    w.add("time", s.time_);
    w.add("T", whole(s.T_, 0));
    w.add("Y", whole(s.Y_, 0));
    w.add("eps_sc", whole(s.eps_sc_, 0));
    const auto& b = s.balance_;
    w.add("balance",
          std::vector<double>{b.heat_source, b.heat_outflow, b.vapour_source, b.vapour_outflow});
    w.add_u64("scalar_substeps", static_cast<std::uint64_t>(b.scalar_substeps));
    // Boundary/exchange terms of the balance and the exchange's time means (drying).
    w.add("balance_exchange",
          std::vector<double>{b.inlet_heat, b.outlet_heat, b.inlet_vapour, b.outlet_vapour,
                              b.exchange_heat, b.exchange_vapour, s.exch_time_});
    w.add("exchange_T_sum", whole(s.exch_T_sum_, 0));
    w.add("exchange_Y_sum", whole(s.exch_Y_sum_, 0));
  }

  static void load(FvSolver& s, const node::StateReader& r, const PlaneCut& window) {
    auto f64 = [&](const std::string& key, int top) { return window(r.f64(key), top); };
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
      const int top = d == 2 ? 1 : 0;
      s.u_[d] = same(s.u_[d], f64("u" + k, top), "face velocity");
      s.epsf_[d] = same(s.epsf_[d], f64("epsf" + k, top), "face gas fraction");
      s.U_old_[d] = f64("U_old" + k, top);
      s.N_old_[d] = f64("N_old" + k, top);
    }
    s.p_ = same(s.p_, f64("p", 0), "pressure");
    s.eps_ = same(s.eps_, f64("eps", 0), "gas fraction");
    s.eps_old_ = f64("eps_old", 0);
    s.dt_old_ = r.scalar("dt_old");
    s.have_history_ = r.scalar_u64("have_history") != 0;
    s.time_ = r.scalar("time");
    s.T_ = f64("T", 0);
    s.Y_ = f64("Y", 0);
    s.eps_sc_ = f64("eps_sc", 0);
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
      s.exch_T_sum_ = f64("exchange_T_sum", 0);
      s.exch_Y_sum_ = f64("exchange_Y_sum", 0);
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

namespace {

// The whole grid's array from the planes this rank holds (on rank 0; empty elsewhere):
// every rank's own planes, and for a z-face array the grid's top face plane from the rank
// that holds it. Collective.
std::vector<double> gather_planes(SlabComm& slabs, const std::vector<double>& v, int top) {
  const SlabWindow& w = slabs.window();
  double size = static_cast<double>(v.size());
  slabs.max(std::span<double>(&size, 1));
  if (size == 0.0) return {};  // empty on every rank (a history not started)
  const std::size_t per_plane = v.size() / static_cast<std::size_t>(w.planes() + top);
  std::vector<double> whole = slabs.gather(v.data(), per_plane);
  if (top == 0) return whole;
  // The top face plane: the sum of -0.0 from every other rank and the holder's values,
  // which is bitwise the holder's (x + -0.0 == x for every x, in any order).
  const bool holder = w.hi == w.n_z;
  std::vector<double> face(per_plane, -0.0);
  if (holder) {
    std::copy_n(v.end() - static_cast<std::ptrdiff_t>(per_plane), per_plane, face.begin());
  }
  slabs.sum(face);
  if (slabs.rank() == 0) whole.insert(whole.end(), face.begin(), face.end());
  return whole;
}

// This rank's window of planes of a whole grid's array (empty stays empty).
std::vector<double> window_planes(const SlabWindow& w, const std::vector<double>& v, int top) {
  // Empty, or not of this grid's planes: as it is (the size check of load names it).
  if (v.empty() || v.size() % static_cast<std::size_t>(w.n_z + top) != 0) return v;
  const std::size_t per_plane = v.size() / static_cast<std::size_t>(w.n_z + top);
  return {
      v.begin() + static_cast<std::ptrdiff_t>(per_plane * static_cast<std::size_t>(w.lo)),
      v.begin() + static_cast<std::ptrdiff_t>(per_plane * static_cast<std::size_t>(w.hi + top))};
}

std::vector<double> as_is(const std::vector<double>& v, int /*top*/) { return v; }

}  // namespace

void FvBackend::save_state(const std::string& file) const {
  node::StateWriter w;
  w.add_bytes("backend", "fv");
  if (slabs_) {
    SlabComm& slabs = *slabs_;
    FvStateAccess::save(*solver_, w, [&](const std::vector<double>& v, int top) {
      return gather_planes(slabs, v, top);
    });
  } else {
    FvStateAccess::save(*solver_, w, as_is);
  }
  w.add_u64("first_advance", first_advance_ ? 1 : 0);
  w.add_u64("exchange_on", exchange_on_ ? 1 : 0);
  w.add("initial_contents", std::vector<double>{initial_heat_, initial_vapour_});
  w.add("counters",
        std::vector<double>{static_cast<double>(substeps_), static_cast<double>(cg_iterations_),
                            static_cast<double>(max_cg_iterations_), max_mass_residual_,
                            solve_seconds_});
  if (split_) w.add("distributor_split", split_->flows());
  if (slabs_) {
    // The contents of the balance as the last reply had them (sums over the ranks, in
    // another order than one process sums them): a restart on another rank count reports
    // these, so that its Ready is bitwise the gas the coupler saved.
    const double heat = solver_->sensible_heat_content();
    const double vapour = solver_->vapour_content();
    const double mass = solver_->gas_mass();
    w.add("balance_contents", std::vector<double>{heat, vapour, mass});
    if (slabs_->rank() != 0) return;  // rank 0 writes the whole grid's
  }                                   // rank 0 writes the whole grid's
  w.commit(file);
}

v1::GasFields FvBackend::load_state(const std::string& file) {
  const node::StateReader r(file);
  if (r.bytes("backend") != "fv") {
    throw node::CheckpointError("'" + file + "' holds the state of backend '" + r.bytes("backend") +
                                "', not 'fv'");
  }
  if (slabs_) {
    const SlabWindow win = slabs_->window();
    FvStateAccess::load(*solver_, r, [&](const std::vector<double>& v, int top) {
      return window_planes(win, v, top);
    });
  } else {
    FvStateAccess::load(*solver_, r, as_is);
  }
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
  v1::GasFields ready = ready_fields();
  if (r.has("balance_contents") && ready.has_balance()) {
    const auto x = r.f64("balance_contents");
    if (x.size() != 3) {
      throw node::CheckpointError("fv state '" + r.path() + "': balance_contents has " +
                                  std::to_string(x.size()) + " values, expected 3");
    }
    ready.mutable_balance()->set_heat_content(x[0]);
    ready.mutable_balance()->set_vapour_content(x[1]);
    ready.mutable_balance()->set_gas_mass(x[2]);
  }
  return ready;
}

}  // namespace wurster::cfd
