#pragma once
// `wurster geometry export` (geometry_export.cpp): the configured vessel as STL files.

namespace wurster::launcher {

// The command is add_geometry_command (commands.hpp): `wurster geometry export CONFIG
// --output DIR ...` loads the config (with --set) and writes one STL per wall part; exit 0,
// or 2 for bad options (std::invalid_argument), a bad config (ConfigError) or impossible
// dimensions or an unreadable mesh (GeometryError).

}  // namespace wurster::launcher
