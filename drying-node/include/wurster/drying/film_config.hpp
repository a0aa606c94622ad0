#pragma once
// The film model's kernels built from the run config (drying.film.*, drying.spray.*),
// shared by the coupled model (src/models/film.cpp) and the standalone driver.

#include "wurster/config/schema.hpp"
#include "wurster/drying/film_drying.hpp"
#include "wurster/drying/spray.hpp"

namespace wurster::drying {

/// FilmParameters of drying.film.*, drying.heat_capacity, drying.initial_temperature and
/// the spray's polymer fraction and temperature.
[[nodiscard]] FilmParameters film_parameters(const config::Config& cfg);

/// The spray cone of drying.spray.* (nozzle, axis, height, half-angle, shielding).
[[nodiscard]] SprayModel spray_model(const config::Config& cfg);

/// Spray rate of the config, kg/s of solution (drying.spray.rate is in g/min).
[[nodiscard]] double spray_rate(const config::Config& cfg);

}  // namespace wurster::drying
