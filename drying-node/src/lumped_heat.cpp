#include "wurster/drying/lumped_heat.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace wurster::drying {

LumpedHeat::LumpedHeat(GasProperties gas, double heat_capacity, double initial_temperature)
    : gas_(gas), cp_(heat_capacity), t0_(initial_temperature) {}

void LumpedHeat::advance(double dt, std::span<const std::uint64_t> ids,
                         std::span<const double> diameter, std::span<const double> density,
                         std::span<const double> gas_temperature, std::span<const double> reynolds,
                         std::span<double> heat_to_gas) {
  const std::size_t n = ids.size();
  if (diameter.size() != n || density.size() != n || gas_temperature.size() != n ||
      reynolds.size() != n || heat_to_gas.size() != n) {
    throw std::invalid_argument("drying arrays differ in length from the id count");
  }
  const double pr = gas_.heat_capacity * gas_.viscosity / gas_.conductivity;
  for (std::size_t i = 0; i < n; ++i) {
    auto [it, fresh] = temperature_.try_emplace(ids[i], t0_);
    const double d = diameter[i];
    const double m = density[i] * std::numbers::pi * d * d * d / 6.0;
    const double area = std::numbers::pi * d * d;
    const double h = nusselt_ranz_marshall(reynolds[i], pr) * gas_.conductivity / d;
    const double t_old = it->second;
    const double t_new =
        gas_temperature[i] + (t_old - gas_temperature[i]) * std::exp(-h * area * dt / (m * cp_));
    it->second = t_new;
    heat_to_gas[i] = m * cp_ * (t_old - t_new) / dt;
  }
}

double LumpedHeat::temperature(std::uint64_t id) const {
  const auto it = temperature_.find(id);
  return it == temperature_.end() ? t0_ : it->second;
}

}  // namespace wurster::drying
