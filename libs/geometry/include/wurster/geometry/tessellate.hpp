#pragma once
// Triangle meshes of the analytic walls (for other codes that need a mesh, e.g. LIGGGHTS'
// fix mesh/surface, and for viewing). A revolved profile is cut into N equal angular
// sectors and each profile segment into rows along the meridian; every mesh vertex lies
// on the analytic surface (up to rounding), and the mesh deviates from it by at most the
// chordal tolerance (the sagitta of one sector at the largest radius).

#include <string>
#include <vector>

#include "wurster/geometry/mesh.hpp"
#include "wurster/geometry/primitives.hpp"
#include "wurster/geometry/vessel.hpp"

namespace wurster::geometry {

/// How finely to mesh.
struct TessellationOptions {
  /// Largest distance between the mesh and the analytic surface, m (> 0): sets the number
  /// of angular sectors N from the largest radius r of the profile, r (1 - cos(pi/N)) <= tol.
  double chordal_tolerance = 1e-5;
  /// Largest triangle edge along the meridian, m; 0: one row per segment (long thin
  /// triangles on long segments). Also raises N until the arc edge at the largest
  /// radius is at most this long.
  double max_edge = 0.0;
};

/// Number of angular sectors for a profile whose largest radius is `rho_max` (m).
/// Throws GeometryError for a tolerance <= 0 or not finite, or max_edge < 0.
[[nodiscard]] int angular_sectors(double rho_max, const TessellationOptions& o);

/// The triangles of each segment of `profile` (world coordinates at its current pose),
/// one vector per segment. All segments share the same N sectors, so the parts together
/// are watertight wherever the profile is closed (or starts and ends on the axis). Each
/// triangle's vertex order gives (right-hand rule) the normal on the LEFT of the profile
/// direction: the gas side of a vessel wall listed counter-clockwise, the outside of a
/// solid listed clockwise (the tube).
[[nodiscard]] std::vector<std::vector<Triangle>> tessellate_segments(const RevolvedProfile& profile,
                                                                     const TessellationOptions& o);

/// One wall part as a mesh: its name (a file stem) and triangles.
struct MeshPart {
  std::string name;
  std::vector<Triangle> triangles;
};

/// Names of the segments of wall_profile(p), bottom to top, e.g. for STREA-1
/// base, bowl, connection, cone, chamber, top.
[[nodiscard]] std::vector<std::string> wall_part_names(const VesselParams& p);

/// The walls of build_wurster_vessel(p) as meshes: one part per outer-wall segment
/// (wall_part_names) and "wurster_tube" (closed: inner face, outer face, both rims).
[[nodiscard]] std::vector<MeshPart> tessellate_vessel(const VesselParams& p,
                                                      const TessellationOptions& o);

}  // namespace wurster::geometry
