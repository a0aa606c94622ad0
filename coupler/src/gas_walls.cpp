#include "wurster/coupler/gas_walls.hpp"

#include "wurster/cfd/fv_backend.hpp"

namespace wurster::coupler {

GasCapabilities gas_capabilities(const config::Config& cfg) {
  return {cfg.get_string("cfd.backend") == "fv" && cfg.get_bool("cfd.fv.transport_scalars")};
}

// The fluid cells and walls of the fv solver (the same blocking code as cfd-node), so no
// share lands in a solid cell or across the tube wall.
GasGridReport gas_walls(const config::Config& cfg, const v1::GridDescriptor& g) {
  GasGridReport out;
  if (cfg.get_string("cfd.backend") != "fv") {
    return out;  // no walls inside the gas box
  }
  const auto blocking = cfd::fv_setup_from_config(cfg).blocking;
  if (!blocking) {
    return out;
  }
  const CouplingGrid grid(Eigen::Vector3d(g.lower(0), g.lower(1), g.lower(2)),
                          Eigen::Vector3d(g.upper(0), g.upper(1), g.upper(2)),
                          std::array<std::uint32_t, 3>{g.cells(0), g.cells(1), g.cells(2)});
  out.wall_open.assign(grid.size(), 1);
  const auto& n = grid.cells();
  for (std::size_t c = 0; c < grid.size(); ++c) {
    const std::size_t idx[3] = {c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])};
    cfd::Point3 x{};
    for (int d = 0; d < 3; ++d) {
      x[d] = grid.lower()[d] + (static_cast<double>(idx[d]) + 0.5) * grid.spacing()[d];
    }
    out.wall_open[c] = blocking->blocks_cell(x) ? 0 : 1;
  }
  out.wall_between = [blocking](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return blocking->blocks_segment({a[0], a[1], a[2]}, {b[0], b[1], b[2]});
  };
  return out;
}

}  // namespace wurster::coupler
