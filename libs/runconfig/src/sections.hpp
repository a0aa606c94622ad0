#pragma once
// One function per config section; each section's keys live in its own file so that the
// work on each process touches only its own file.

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

/// Checks across keys of a section (and the grid), throwing config::ConfigError.
void check_dem(const config::Config& cfg);
void check_cfd(const config::Config& cfg);
void check_coupling(const config::Config& cfg);
void check_drying(const config::Config& cfg);
void check_geometry(const config::Config& cfg);

}  // namespace wurster::runconfig::sections
