#pragma once
// One function per config section; each section's keys live in its own file so that the
// work on each process touches only its own file.

#include <string>
#include <vector>

#include "wurster/config/schema.hpp"

namespace wurster::runconfig::sections {

void add_run(config::Schema& s);       ///< run.*: clock, endpoint, heartbeats (run_schema.cpp)
void add_gas(config::Schema& s);       ///< gas.*, gravity (run_schema.cpp)
void add_grid(config::Schema& s);      ///< grid.*: the coupling grid (run_schema.cpp)
void add_dem(config::Schema& s);       ///< dem.* (dem_schema.cpp)
void add_cfd(config::Schema& s);       ///< cfd.* (cfd_schema.cpp)
void add_coupling(config::Schema& s);  ///< coupling.* (coupling_schema.cpp)
void add_drying(config::Schema& s);    ///< drying.* (drying_schema.cpp)
void add_geometry(config::Schema& s);  ///< geometry.*: the vessel (geometry_schema.cpp)

/// Gives a key with a unit its physical range and the reason (ranges.cpp); a unit
/// without a range is a bug (std::logic_error).
void bound_physically(config::KeySpec& k);

/// The comma-separated positive numbers of a string key (the mixture and table lists);
/// throws config::ConfigError naming the key (dem_schema.cpp).
std::vector<double> number_list(const config::Config& cfg, const std::string& key);

/// Checks across keys of a section (and the grid), throwing config::ConfigError.
void check_dem(const config::Config& cfg);
void check_cfd(const config::Config& cfg);
void check_coupling(const config::Config& cfg);
void check_drying(const config::Config& cfg);
void check_geometry(const config::Config& cfg);

}  // namespace wurster::runconfig::sections
