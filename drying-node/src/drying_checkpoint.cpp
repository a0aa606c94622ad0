#include "wurster/drying/drying_checkpoint.hpp"

#include <algorithm>

#include "wurster/node/checkpoint.hpp"

namespace wurster::drying {

namespace {

// The columns of a pellet's row in "pellets" and the order of "totals" in drying.state
// (exchange_vapour_enthalpy and clamped_solvent, added later, are entries of their own).
constexpr node::DoubleFields<PelletState, 6> kPelletColumns = {
    &PelletState::temperature, &PelletState::solvent_mass, &PelletState::polymer_mass,
    &PelletState::core_mass,   &PelletState::diameter,     &PelletState::substep};
constexpr node::DoubleFields<FilmTotals, 9> kFilmTotals = {
    &FilmTotals::sprayed_solvent, &FilmTotals::sprayed_polymer, &FilmTotals::spray_enthalpy,
    &FilmTotals::vapour,          &FilmTotals::vapour_enthalpy, &FilmTotals::heat_to_gas,
    &FilmTotals::initial_solvent, &FilmTotals::initial_polymer, &FilmTotals::initial_enthalpy};
constexpr std::size_t kColumns = kPelletColumns.size();

}  // namespace

struct DryingStateAccess {
  static void save(const FilmDrying& m, node::StateWriter& w) {
    std::vector<std::uint64_t> ids;
    ids.reserve(m.states_.size());
    for (const auto& kv : m.states_) {
      ids.push_back(kv.first);
    }
    std::sort(ids.begin(), ids.end());
    std::vector<double> cols;
    cols.reserve(kColumns * ids.size());
    for (const auto id : ids) node::pack_fields(m.states_.at(id), kPelletColumns, cols);
    w.add_bytes("model", "film");
    w.add("id", ids);
    w.add("pellets", cols);
    const FilmTotals& t = m.totals_;
    std::vector<double> totals;
    node::pack_fields(t, kFilmTotals, totals);
    w.add("totals", totals);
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
    const auto cols = r.f64("pellets", kColumns * ids.size());
    const auto t = r.f64("totals", kFilmTotals.size());
    m.states_.clear();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      PelletState s;
      node::unpack_fields(cols, kColumns * i, kPelletColumns, s);
      m.states_.emplace(ids[i], s);
    }
    FilmTotals& tt = m.totals_;
    node::unpack_fields(t, 0, kFilmTotals, tt);
    tt.capped_steps = r.scalar_u64("capped_steps");
    if (r.has("exchange_vapour_enthalpy")) {
      const auto hv = r.f64("exchange_vapour_enthalpy", ids.size());
      const auto cl = r.f64("clamped_solvent", 1);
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
    const auto temp = r.f64("temperature", ids.size());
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
