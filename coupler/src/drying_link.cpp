#include "wurster/coupler/drying_link.hpp"

#include "wurster/coupler/run_failure.hpp"

namespace wurster::coupler {

v1::DryingAdvance drying_request(double dt, const v1::ParticleState& particles,
                                 const ParticleTerms& terms, const v1::GasFields& gas,
                                 const CouplingGrid& grid, const Mapped& mapping,
                                 const InletAir& inlet) {
  const auto n = static_cast<std::size_t>(particles.count());
  v1::DryingAdvance a;
  a.set_dt(dt);
  a.set_inlet_temperature(inlet.temperature);
  a.set_inlet_vapour_fraction(inlet.vapour_fraction);
  a.set_count(static_cast<std::uint32_t>(n));
  a.mutable_id()->CopyFrom(particles.id());
  a.mutable_diameter()->CopyFrom(particles.diameter());
  a.mutable_density()->CopyFrom(particles.density());
  a.mutable_position()->CopyFrom(particles.position());
  a.mutable_gas_temperature()->Assign(terms.gas_temperature.begin(), terms.gas_temperature.end());
  a.mutable_reynolds()->Assign(terms.reynolds.begin(), terms.reynolds.end());
  a.mutable_vapour_fraction()->Resize(static_cast<int>(n), 0.0);
  if (gas.vapour_fraction_size() == static_cast<int>(grid.size())) {
    // Interpolated like the temperature (compute_forces).
    const std::span<const double> y(gas.vapour_fraction().data(), grid.size());
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = static_cast<int>(3 * i);
      const Eigen::Vector3d x(particles.position(k), particles.position(k + 1),
                              particles.position(k + 2));
      grid.interpolate(y, 1, x, {a.mutable_vapour_fraction()->mutable_data() + i, 1});
    }
  }
  a.mutable_spray_flux()->Resize(static_cast<int>(n), 0.0);
  const auto& w = mapping.weights;
  for (std::size_t i = 0; i < n; ++i) {
    double eps = 0.0;  // the same weighted cell average the drag law saw
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      eps += w.weight[k] * mapping.cells.gas_fraction[w.cell[k]];
    }
    a.add_gas_fraction(eps);
  }
  return a;
}

HeatCellFields HeatExchange::map(const CouplingGrid& grid, const ParticleView& pv,
                                 const ParticleWeights& w, const v1::DryingState& drying,
                                 std::uint64_t step) {
  std::map<std::uint64_t, int> row;
  if (drying.heat_conductance_size() == drying.id_size()) {
    for (int i = 0; i < drying.id_size(); ++i) row[drying.id(i)] = i;
  }
  const std::size_t n = pv.size();
  ids_.assign(pv.id.begin(), pv.id.end());
  weights_ = w;
  for (auto* v : {&ha_, &ts_, &g_, &ys_, &e_}) v->assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto it = row.find(pv.id[i]);
    if (it == row.end()) continue;
    ha_[i] = drying.heat_conductance(it->second);
    ts_[i] = drying.surface_temperature(it->second);
    g_[i] = drying.mass_conductance(it->second);
    ys_[i] = drying.surface_vapour_fraction(it->second);
    e_[i] = drying.vapour_enthalpy(it->second);
  }
  HeatCellFields cells;
  try {
    map_heat_exchange(grid, w, {ha_, ts_, g_, ys_, e_}, cells);
  } catch (const std::exception& e) {
    throw RunFailure{"coupler", step, e.what(), kFailure};
  }
  return cells;
}

std::map<std::uint64_t, std::pair<double, double>> HeatExchange::distribute(
    const v1::GasFields& g, std::uint64_t step) const {
  const std::size_t n = ids_.size();
  std::vector<double> q(n), m(n);
  try {
    distribute_heat_exchange(
        weights_, {ha_, ts_, g_, ys_, e_},
        {g.exchange_temperature().data(), static_cast<std::size_t>(g.exchange_temperature_size())},
        {g.exchange_vapour_fraction().data(),
         static_cast<std::size_t>(g.exchange_vapour_fraction_size())},
        q, m);
  } catch (const std::exception& e) {
    throw RunFailure{"cfd-node", step, e.what(), kFailure};
  }
  std::map<std::uint64_t, std::pair<double, double>> imposed;
  for (std::size_t i = 0; i < n; ++i) imposed[ids_[i]] = {q[i], m[i]};
  return imposed;
}

void impose_exchange(v1::DryingAdvance& a,
                     const std::map<std::uint64_t, std::pair<double, double>>& imposed) {
  a.set_exchange_imposed(true);
  for (int i = 0; i < a.id_size(); ++i) {
    const auto it = imposed.find(a.id(i));
    a.add_heat_exchanged(it == imposed.end() ? 0.0 : it->second.first);
    a.add_vapour_exchanged(it == imposed.end() ? 0.0 : it->second.second);
  }
}

void fill_cfd_advance(v1::CfdAdvance& ca, const CellFields& cells, const HeatCellFields* heat,
                      bool one_way) {
  if (one_way) {
    const auto nc = static_cast<int>(cells.gas_fraction.size());
    ca.mutable_gas_fraction()->Resize(nc, 1.0);
    ca.mutable_drag_implicit()->Resize(nc, 0.0);
    ca.mutable_drag_explicit()->Resize(3 * nc, 0.0);
    return;
  }
  ca.mutable_gas_fraction()->Assign(cells.gas_fraction.begin(), cells.gas_fraction.end());
  ca.mutable_drag_implicit()->Assign(cells.drag_implicit.begin(), cells.drag_implicit.end());
  ca.mutable_drag_explicit()->Assign(cells.drag_explicit.begin(), cells.drag_explicit.end());
  if (heat != nullptr) {
    const auto& h = *heat;
    ca.mutable_heat_implicit()->Assign(h.heat_implicit.begin(), h.heat_implicit.end());
    ca.mutable_heat_explicit()->Assign(h.heat_explicit.begin(), h.heat_explicit.end());
    ca.mutable_vapour_implicit()->Assign(h.vapour_implicit.begin(), h.vapour_implicit.end());
    ca.mutable_vapour_explicit()->Assign(h.vapour_explicit.begin(), h.vapour_explicit.end());
    ca.mutable_vapour_enthalpy_implicit()->Assign(h.enthalpy_implicit.begin(),
                                                  h.enthalpy_implicit.end());
    ca.mutable_vapour_enthalpy_explicit()->Assign(h.enthalpy_explicit.begin(),
                                                  h.enthalpy_explicit.end());
  }
}

}  // namespace wurster::coupler
