#pragma once
// The regions of docs/cases.md, Regions and cycles, as point tests on particle centres.
//
// The four base regions partition the vessel (every point is in exactly one):
//   tube:                 r < D_t/2 and H_p < z <= H_p + H_t
//   fountain:             z > H_p + H_t
//   downbed:              r >= D_t/2 and bed_surface <= z <= H_p + H_t
//   horizontal transport: the annular bed r >= D_t/2, z < bed_surface, and the partition
//                         gap r < D_t/2, z <= H_p
// The spray zone (libs/geometry's SprayCone, the cone the drying node sprays: apex at the
// nozzle, docs/models/spray-cone.md) overlaps the gap and the lower tube; it is tracked
// separately, so base-region residence includes the time spent in the spray zone. r is
// measured from the vessel axis (x = y = 0).

#include <cstdint>
#include <string_view>

#include "wurster/analysis/params.hpp"
#include "wurster/geometry/spray_cone.hpp"

namespace wurster::analysis {

/// Base region of a point.
enum class Region : std::uint8_t { kTube = 0, kFountain = 1, kDownbed = 2, kHorizontal = 3 };

/// Number of base regions.
inline constexpr int kRegionCount = 4;

/// Short name of a region ("tube", "fountain", "downbed", "horizontal_transport").
std::string_view region_name(Region region);

/// The spray cone of the analysis parameters; throws InputError naming the bad parameter.
[[nodiscard]] geometry::SprayCone spray_cone(const GeometryParams& geometry);

/// Point tests for the regions of one geometry.
class RegionMap {
 public:
  /// Builds the tests; bed_surface is the downbed / horizontal-transport boundary, m.
  RegionMap(const GeometryParams& geometry, double bed_surface);

  /// The base region the point (m) lies in.
  [[nodiscard]] Region classify(double x, double y, double z) const {
    if (z > top_) return Region::kFountain;
    const double r2 = x * x + y * y;
    if (r2 < radius2_) return z > gap_ ? Region::kTube : Region::kHorizontal;
    return z >= bed_ ? Region::kDownbed : Region::kHorizontal;
  }

  /// True if the point lies in `region` grown by `margin` (m) on every side.
  [[nodiscard]] bool contains(Region region, double x, double y, double z, double margin) const;

  /// True if the point lies in the spray cone grown by `margin` (m; 0: the cone itself).
  [[nodiscard]] bool in_spray(double x, double y, double z, double margin) const {
    return spray_.contains(Eigen::Vector3d(x, y, z), margin);
  }

  /// Distance from the nozzle, m.
  [[nodiscard]] double nozzle_distance(double x, double y, double z) const {
    return spray_.distance_from_apex(Eigen::Vector3d(x, y, z));
  }

  /// The spray cone.
  [[nodiscard]] const geometry::SprayCone& spray_cone() const { return spray_; }

  /// Tube radius, m.
  [[nodiscard]] double tube_radius() const { return radius_; }
  /// Tube bottom edge height H_p, m.
  [[nodiscard]] double tube_bottom() const { return gap_; }
  /// Tube top height H_p + H_t, m.
  [[nodiscard]] double tube_top() const { return top_; }
  /// Bed-surface height, m.
  [[nodiscard]] double bed_surface() const { return bed_; }

 private:
  double radius_;
  double radius2_;
  double gap_;
  double top_;
  double bed_;
  geometry::SprayCone spray_;
};

}  // namespace wurster::analysis
