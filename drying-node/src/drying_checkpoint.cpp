#include "wurster/drying/drying_checkpoint.hpp"

#include <algorithm>

#include "wurster/node/checkpoint.hpp"

namespace wurster::drying {

struct DryingStateAccess {
  static void save(const FilmDrying& m, node::StateWriter& w) {
    std::vector<std::uint64_t> ids;
    ids.reserve(m.states_.size());
    for (const auto& kv : m.states_) {
      ids.push_back(kv.first);
    }
    std::sort(ids.begin(), ids.end());
    std::vector<double> cols(6 * ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const PelletState& s = m.states_.at(ids[i]);
      const double v[6] = {s.temperature, s.solvent_mass, s.polymer_mass,
                           s.core_mass,   s.diameter,     s.substep};
      std::copy(v, v + 6, cols.begin() + static_cast<std::ptrdiff_t>(6 * i));
    }
    w.add_bytes("model", "film");
    w.add("id", ids);
    w.add("pellets", cols);
    const FilmTotals& t = m.totals_;
    w.add("totals", std::vector<double>{t.sprayed_solvent, t.sprayed_polymer, t.spray_enthalpy,
                                        t.vapour, t.vapour_enthalpy, t.heat_to_gas,
                                        t.initial_solvent, t.initial_polymer, t.initial_enthalpy});
    w.add_u64("capped_steps", t.capped_steps);
    // Implicit exchange: the vapour enthalpy each pellet handed out with its coefficients.
    std::vector<double> hv(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i)
      hv[i] = m.states_.at(ids[i]).exchange_vapour_enthalpy;
    w.add("exchange_vapour_enthalpy", hv);
    w.add("clamped_solvent", std::vector<double>{t.clamped_solvent});
  }

  static void load(FilmDrying& m, const node::StateReader& r) {
    if (r.bytes("model") != "film") {
      throw node::CheckpointError("'" + r.path() + "' holds drying model '" + r.bytes("model") +
                                  "', the config says 'film'");
    }
    const auto ids = r.u64("id");
    const auto cols = r.f64("pellets");
    const auto t = r.f64("totals");
    if (cols.size() != 6 * ids.size() || t.size() != 9) {
      throw node::CheckpointError("drying state '" + r.path() + "' has arrays of wrong length");
    }
    m.states_.clear();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      PelletState s;
      s.temperature = cols[6 * i];
      s.solvent_mass = cols[6 * i + 1];
      s.polymer_mass = cols[6 * i + 2];
      s.core_mass = cols[6 * i + 3];
      s.diameter = cols[6 * i + 4];
      s.substep = cols[6 * i + 5];
      m.states_.emplace(ids[i], s);
    }
    FilmTotals& tt = m.totals_;
    tt.sprayed_solvent = t[0];
    tt.sprayed_polymer = t[1];
    tt.spray_enthalpy = t[2];
    tt.vapour = t[3];
    tt.vapour_enthalpy = t[4];
    tt.heat_to_gas = t[5];
    tt.initial_solvent = t[6];
    tt.initial_polymer = t[7];
    tt.initial_enthalpy = t[8];
    tt.capped_steps = r.scalar_u64("capped_steps");
    if (r.has("exchange_vapour_enthalpy")) {
      const auto hv = r.f64("exchange_vapour_enthalpy");
      const auto cl = r.f64("clamped_solvent");
      if (hv.size() != ids.size() || cl.size() != 1) {
        throw node::CheckpointError("drying state '" + r.path() +
                                    "': exchange arrays of wrong length");
      }
      for (std::size_t i = 0; i < ids.size(); ++i)
        m.states_.at(ids[i]).exchange_vapour_enthalpy = hv[i];
      tt.clamped_solvent = cl[0];
    }
  }

  static void save(const LumpedHeat& m, node::StateWriter& w) {
    std::vector<std::uint64_t> ids;
    for (const auto& kv : m.temperature_) {
      ids.push_back(kv.first);
    }
    std::sort(ids.begin(), ids.end());
    std::vector<double> temp(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      temp[i] = m.temperature_.at(ids[i]);
    }
    w.add_bytes("model", "lumped_heat");
    w.add("id", ids);
    w.add("temperature", temp);
  }

  static void load(LumpedHeat& m, const node::StateReader& r) {
    if (r.bytes("model") != "lumped_heat") {
      throw node::CheckpointError("'" + r.path() + "' holds drying model '" + r.bytes("model") +
                                  "', the config says 'lumped_heat'");
    }
    const auto ids = r.u64("id");
    const auto temp = r.f64("temperature");
    if (temp.size() != ids.size()) {
      throw node::CheckpointError("drying state '" + r.path() + "' has arrays of wrong length");
    }
    m.temperature_.clear();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      m.temperature_.emplace(ids[i], temp[i]);
    }
  }
};

void save_film_state(const FilmDrying& model, const std::string& file) {
  node::StateWriter w;
  DryingStateAccess::save(model, w);
  w.commit(file);
}

void save_lumped_state(const LumpedHeat& model, const std::string& file) {
  node::StateWriter w;
  DryingStateAccess::save(model, w);
  w.commit(file);
}

void load_film_state(FilmDrying& model, const std::string& file) {
  DryingStateAccess::load(model, node::StateReader(file));
}

void load_lumped_state(LumpedHeat& model, const std::string& file) {
  DryingStateAccess::load(model, node::StateReader(file));
}

}  // namespace wurster::drying
