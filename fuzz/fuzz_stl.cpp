// Fuzz target: STL bytes (binary or ASCII) through the geometry library's reader and the
// triangle mesh built from them (welding, edges, AABB tree), then one nearest-point and one
// segment-crossing query, as dem-node does with a vessel's STL walls. A bad input must end
// in geometry::GeometryError.

#include <cstdint>
#include <string>

#include "wurster/geometry/mesh.hpp"
#include "wurster/geometry/surface.hpp"

namespace wg = wurster::geometry;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const auto triangles = wg::parse_stl(bytes, "<fuzz>");
    wg::TriangleMesh mesh("fuzz", triangles);
    const Eigen::Vector3d centre = 0.5 * (mesh.box_lower() + mesh.box_upper());
    const double reach = (mesh.box_upper() - mesh.box_lower()).norm();
    (void)mesh.nearest(centre, reach);
    std::vector<wg::SurfaceContact> contacts;
    (void)mesh.contacts(centre, reach, contacts);
    (void)mesh.crosses(mesh.box_lower(), mesh.box_upper());
    if (mesh.closed()) (void)mesh.encloses(centre);
  } catch (const wg::GeometryError&) {
  }
  return 0;
}
