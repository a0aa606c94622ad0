#pragma once
// The LIGGGHTS 3.8 backend of dem-node (docs/dem-backends.md), built only when
// libliggghts-dev is found (WURSTER_HAVE_LIGGGHTS). Its .cpp is the only file that includes
// LIGGGHTS headers.

#include <memory>

#include "wurster/config/schema.hpp"
#include "wurster/dem/dem_backend.hpp"

namespace wurster::dem {

/// LIGGGHTS run as a library on this process (one MPI rank): the particles of our insertion
/// (make_solver), the walls and contact law of liggghts_commands. ConfigError for what
/// check_liggghts_config refuses.
[[nodiscard]] std::unique_ptr<DemBackend> make_liggghts_backend(const config::Config& cfg);

}  // namespace wurster::dem
