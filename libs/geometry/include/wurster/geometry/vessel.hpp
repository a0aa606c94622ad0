#pragma once
// The Wurster coaters of docs/cases.md, Geometry (STREA-1, LAB CC), built from a plain
// parameter struct whose defaults are the table's. SI units (m) throughout.
//
// Coordinates: z = 0 at the top of the distributor plate (the flat central base of the
// bowl for STREA-1), the bed axis is z, the nozzle orifice is at the origin.
//
// Interpretation of the bowl distributor (STREA-1), the table's symbols:
//   * z = 0 is the top of the FLAT CENTRAL BASE of the bowl: the annulus D_i..D_b
//     (12..52 mm) directly under the tube (D_t = 50 mm < D_b), the "fully open" part.
//     The partition gap H_p is measured from it, to the tube's lower edge.
//   * The central hole D_i holds the nozzle; its orifice D_n is at the origin. For the
//     particles the whole base r < D_b/2 is one flat wall at z = 0 (the nozzle and the
//     screen stop pellets; which parts let air in is the CFD's inlet description).
//   * The bowl wall rises as a straight cone frustum from (r = D_b/2, z = 0) to the
//     distributor's upper diameter (r = D_c/2, z = H_d): the bowl is H_d high. This
//     sloped ring is the outer annulus that carries the orifices (~4 % open).
//   * The connection of height H_0 (measured from the base, like H_d; H_0 >= H_d) is a
//     vertical cylinder of diameter D_c from z = H_d to z = H_0, where the cone starts.
//   * The cone (height H_c) widens from D_c to D_e, then the expansion chamber (H_e, D_e).
//   So the cone + chamber are H_c + H_e = 380 mm ("total height 380 mm, bottom 114 mm")
//   and the vessel top is at H_0 + H_c + H_e = 400 mm above the base.
// Flat distributor (LAB CC): the plate is a disk of diameter D_c at z = 0, with the
// central hole D_i for the nozzle; H_0 (default 0) is an optional vertical connection;
// D_b and H_d are not used.
// Tube: external diameter D_t, wall thickness `tube_wall` (1 mm ASSUMED: the source does
// not give it), lower edge at z = H_p, upper at H_p + H_t.
// Top: closed by a flat wall (the outlet filter, which keeps the pellets in) unless
// closed_top is false.

#include <string>

#include "wurster/geometry/primitives.hpp"
#include "wurster/geometry/spray_cone.hpp"

namespace wurster::geometry {

/// Distributor shape.
enum class Distributor { kFlat, kBowl };

/// Dimensions of a Wurster coater, m (symbols of docs/cases.md, Geometry).
struct VesselParams {
  double d_e = 0.0;  ///< D_e: diameter of the expansion chamber (top)
  double d_t = 0.0;  ///< D_t: external diameter of the Wurster tube
  double d_c = 0.0;  ///< D_c: upper diameter of the distributor plate (bottom of the cone)
  double d_b = 0.0;  ///< D_b: external diameter of the base of the bowl distributor (bowl only)
  double d_i = 0.0;  ///< D_i: internal diameter of the base (central hole for the nozzle)
  double d_n = 0.0;  ///< D_n: nozzle orifice diameter
  double h_e = 0.0;  ///< H_e: height of the expansion chamber
  double h_c = 0.0;  ///< H_c: height of the truncated cone
  double h_t = 0.0;  ///< H_t: Wurster tube length
  double h_0 = 0.0;  ///< H_0: height of the connection between distributor and cone (from z = 0)
  double h_d = 0.0;  ///< H_d: height of the bowl distributor (bowl only)
  double h_p = 0.0;  ///< H_p: partition gap, distributor to the tube's lower edge
  double tube_wall = 1e-3;  ///< tube wall thickness (assumed 1 mm; not in the source)
  Distributor distributor = Distributor::kFlat;  ///< bowl (STREA-1) or flat (LAB CC)
  SprayCone spray_cone;    ///< the spray zone of the regions (geometry.spray_cone.*)
  bool closed_top = true;  ///< close the top with a wall (outlet filter)
};

/// STREA-1 (table defaults: base case, H_t = 150 mm, H_p = 15 mm, bowl distributor).
struct Strea1Params : VesselParams {
  /// The table's STREA-1 column.
  Strea1Params();
};

/// LAB CC (table defaults; flat distributor; D_n not in the source: 5 mm ASSUMED, as STREA-1).
struct LabCcParams : VesselParams {
  /// The table's LAB CC column.
  LabCcParams();
};

/// Throws GeometryError naming the first impossible dimension (e.g. tube wider than the
/// vessel at the gap, bowl rim above the cone).
void validate(const VesselParams& p);
/// Meridian profile (rho, z) of the outer wall from the axis at the base to the top,
/// counter-clockwise (gas on the left), as built into the "vessel_wall" surface.
[[nodiscard]] std::vector<Eigen::Vector2d> wall_profile(const VesselParams& p);
/// Radius of the outer wall at height z (clamped to [0, top]), m.
[[nodiscard]] double wall_radius(const VesselParams& p, double z);
/// Height of the vessel top above z = 0, m.
[[nodiscard]] double vessel_height(const VesselParams& p);

/// A Wurster vessel: surfaces "vessel_wall" (base, bowl, connection, cone, chamber, top as
/// one revolved profile, so contacts at their junctions are not duplicated) and
/// "wurster_tube"; contains() and the analysis regions set. Validates first.
[[nodiscard]] Vessel build_wurster_vessel(const VesselParams& p);
/// The STREA-1 vessel.
[[nodiscard]] Vessel build_strea1(const Strea1Params& p = Strea1Params());
/// The LAB CC vessel.
[[nodiscard]] Vessel build_lab_cc(const LabCcParams& p = LabCcParams());
/// A vessel whose only wall is the mesh in `path` (scaled); contains() is "inside the
/// mesh" when it is closed, else its bounding box. Throws GeometryError.
[[nodiscard]] Vessel build_stl_vessel(const std::string& path, double scale = 1.0);

}  // namespace wurster::geometry
