#pragma once
// What the finite-volume gas solver needs to know about solid walls inside its box:
// which cells are solid and which faces between two fluid cells a zero-thickness wall
// crosses. Kept behind this small interface so that libs/geometry (exact surfaces,
// Surface::crosses) can replace the minimal cylinder description below without touching
// the solver. Eigen and std only.

#include <array>
#include <vector>

namespace wurster::cfd {

/// A point in m.
using Point3 = std::array<double, 3>;

/// Solid regions and thin walls seen by the gas solver.
class BlockingGeometry {
 public:
  virtual ~BlockingGeometry() = default;
  /// True when the cell whose centre is `centre` is solid (no gas).
  [[nodiscard]] virtual bool blocks_cell(const Point3& centre) const = 0;
  /// True when a thin wall crosses the segment between the centres of two adjacent cells,
  /// so the face between them carries no flow.
  [[nodiscard]] virtual bool blocks_segment(const Point3& a, const Point3& b) const = 0;
  /// Where the surface of the solid region crosses the segment from a (in the gas) to b,
  /// as a fraction of its length in (0, 1]; 0.5 (the staircase value: the wall on the
  /// face between the cells) when b is not in the solid or the shape does not say.
  [[nodiscard]] virtual double wall_fraction(const Point3& a, const Point3& b) const {
    (void)a;
    (void)b;
    return 0.5;
  }
};

/// A zero-thickness vertical cylindrical shell r = radius (axis x = y = 0), z0 <= z <= z1.
struct TubeShell {
  double radius = 0.0;  ///< m
  double z0 = 0.0;      ///< lower edge, m
  double z1 = 0.0;      ///< upper edge, m
};

/// Minimal coater description: cells outside a vertical cylinder r > vessel_radius are
/// solid (vessel_radius <= 0: none), and each tube shell blocks the faces it crosses.
class CylinderBlocking final : public BlockingGeometry {
 public:
  /// vessel_radius <= 0 means no vessel wall inside the box.
  CylinderBlocking(double vessel_radius, std::vector<TubeShell> tubes);
  [[nodiscard]] bool blocks_cell(const Point3& centre) const override;
  [[nodiscard]] bool blocks_segment(const Point3& a, const Point3& b) const override;
  /// Exact crossing of the cylinder r = vessel_radius.
  [[nodiscard]] double wall_fraction(const Point3& a, const Point3& b) const override;

 private:
  double vessel_radius_;
  std::vector<TubeShell> tubes_;
};

}  // namespace wurster::cfd
