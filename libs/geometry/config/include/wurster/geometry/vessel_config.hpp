#pragma once
// The vessel of a run config (the geometry.* keys of libs/runconfig): one description for
// dem-node, cfd-node and analysis.

#include <optional>

#include "wurster/config/schema.hpp"
#include "wurster/geometry/vessel.hpp"

namespace wurster::geometry {

/// The spray cone of geometry.spray_cone.* (nozzle, axis, height, half_angle in deg): the one
/// cone of the drying node's spray and of the analysis regions, for every vessel kind.
[[nodiscard]] SprayCone spray_cone(const config::Config& cfg);

/// The dimensions of geometry.vessel = strea1 or lab_cc (m, angles in rad) and the spray cone;
/// nullopt for none and stl.
[[nodiscard]] std::optional<VesselParams> vessel_params(const config::Config& cfg);

/// Builds the configured vessel: none gives an empty Vessel (no walls, contains() is
/// everywhere); stl reads geometry.stl.file. Throws GeometryError (bad STL, impossible
/// dimensions), naming the file or the dimension.
[[nodiscard]] Vessel build_vessel(const config::Config& cfg);

}  // namespace wurster::geometry
