#pragma once
// The schema of a Wurster run config: every key of every process, in one place, so the
// launcher validates the whole file before anything starts and `wurster config-reference`
// prints one reference. Each node reads its own section from the same validated Config.

#include <set>
#include <string>
#include <vector>

#include "wurster/config/schema.hpp"

namespace wurster::runconfig {

/// Builds the full run schema (run, gas, grid, dem, cfd, coupling, drying sections).
[[nodiscard]] config::Schema build_run_schema();

/// The schema, built once (thread-safe static).
[[nodiscard]] const config::Schema& run_schema();

/// Checks that depend on several keys (e.g. grid upper > lower, particles inside the grid)
/// and throws config::ConfigError naming the keys involved.
void check_cross_keys(const config::Config& cfg);

/// Makes values that follow from other keys explicit, so the resolved config states what is
/// in force (with a vessel, dem.floor.enabled is false unless the file set it). Call after
/// the --set overrides and before check_cross_keys; load/parse_run_config call it.
void apply_implied_values(config::Config& cfg);

/// What a run needs in memory, from its counts (libs/runconfig/src/memory.cpp).
struct MemoryEstimate {
  double particles = 0;        ///< initial particles (0 when a bed file gives them)
  std::string particles_from;  ///< the keys the count comes from
  double cells = 0;            ///< grid.cells, all three multiplied
  double bytes = 0;            ///< estimated peak of all processes together
  double machine_bytes = 0;    ///< physical memory of this machine (0: unknown)
  /// "memory estimate: N particles (...), M cells (grid.cells): about X GB of the Y GB ..."
  [[nodiscard]] std::string text() const;
};
[[nodiscard]] MemoryEstimate estimate_memory(const config::Config& cfg);

/// Throws config::ConfigError when the estimate exceeds this machine's memory.
void check_memory(const config::Config& cfg);

/// Names run.output.fields may list: the optional arrays of particles.h5 ("particles.<extra>")
/// and gas.h5 ("gas.<field>").
[[nodiscard]] const std::vector<std::string>& optional_output_arrays();

/// The optional arrays run.output.fields selects (all of them for "all"); throws
/// config::ConfigError naming the key, the bad name and the allowed names.
[[nodiscard]] std::set<std::string> output_selection(const config::Config& cfg);

/// Loads a run config file: schema validation, then each override ("KEY=VALUE", the
/// command line's --set, later ones win; errors name the key as libs/config does), then
/// apply_implied_values and check_cross_keys.
[[nodiscard]] config::Config load_run_config(const std::string& path,
                                             const std::vector<std::string>& overrides = {});

/// Parses resolved YAML (as sent in Welcome) against the run schema.
[[nodiscard]] config::Config parse_run_config(const std::string& yaml,
                                              const std::string& source = "<welcome>");

}  // namespace wurster::runconfig
