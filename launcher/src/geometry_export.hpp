#pragma once
// `wurster geometry export` (geometry_export.cpp): the configured vessel as STL files.

#include <functional>
#include <string>
#include <vector>

#include "wurster/config/schema.hpp"

namespace wurster::launcher {

/// `wurster geometry ARGS...` (ARGS after the word "geometry"): loads the config through
/// `load` (path, --set overrides), writes one STL per wall part and returns the exit code
/// (0 ok, 2 usage). Throws std::invalid_argument on bad options, ConfigError on a bad
/// config, GeometryError on impossible dimensions or an unreadable mesh.
int geometry_command(
    const std::vector<std::string>& args,
    const std::function<config::Config(const std::string&, const std::vector<std::string>&)>& load);

}  // namespace wurster::launcher
