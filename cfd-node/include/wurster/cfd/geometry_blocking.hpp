#pragma once
// BlockingGeometry from libs/geometry (backend layer; the kernel stays Eigen + std only):
// a cell is solid when its centre is outside Vessel::contains, and a face between two
// open cells is blocked when any wall of the vessel crosses the segment between their
// centres (Surface::crosses): the thin Wurster tube, and any wall thinner than a cell.

#include <memory>
#include <vector>

#include "wurster/cfd/blocking.hpp"
#include "wurster/config/schema.hpp"
#include "wurster/geometry/surface.hpp"

namespace wurster::cfd {

/// The vessel of libs/geometry seen by the gas solver; `extra` (may be null) blocks too
/// (the cfd.fv.vessel_radius / cfd.fv.tube.* cylinder, kept working alongside).
class GeometryBlocking final : public BlockingGeometry {
 public:
  GeometryBlocking(std::shared_ptr<const geometry::Vessel> vessel,
                   std::shared_ptr<const BlockingGeometry> extra = nullptr);
  [[nodiscard]] bool blocks_cell(const Point3& centre) const override;
  [[nodiscard]] bool blocks_segment(const Point3& a, const Point3& b) const override;
  /// Crossing of the boundary of Vessel::contains by bisection (to 1e-6 of the segment).
  [[nodiscard]] double wall_fraction(const Point3& a, const Point3& b) const override;
  [[nodiscard]] const geometry::Vessel& vessel() const { return *vessel_; }

 private:
  std::shared_ptr<const geometry::Vessel> vessel_;
  std::shared_ptr<const BlockingGeometry> extra_;
};

/// The configured vessel (geometry.vessel != none) as blocking, combined with `extra`;
/// nullptr when geometry.vessel = none.
[[nodiscard]] std::shared_ptr<const BlockingGeometry> geometry_blocking_from_config(
    const config::Config& cfg, std::shared_ptr<const BlockingGeometry> extra);

}  // namespace wurster::cfd
