// divided: the satellite-point method (CFDEM's "divided" void fraction model;
// docs/for-cfdem-users.md). The particle's bounding cube is cut into k^3 sub-cubes; those
// whose centres lie inside the sphere are equal-volume satellite points, each mapped to its
// own cell. Points past the grid faces are held at the face (their volume stays in the
// boundary cell).
#include <algorithm>
#include <cstddef>
#include <vector>

#include "../mapping_rows.hpp"

namespace wurster::coupler {

namespace {

class Divided {
 public:
  Divided(const CouplingGrid& grid, const MappingParams& params)
      : grid_(grid), k_(static_cast<int>(params.at("resolution"))) {}

  // Each point adds 1 to its cell's entry (counts are exact in a double, so the sums and
  // weights are those of one entry per point, without sorting ~k^3/2 entries). A point's
  // coordinate along an axis depends on its index along that axis only, so the k offsets
  // and cell indices of each axis are found once (3k divisions, not 3 per point); the same
  // values as cell_of(x + off held inside the box).
  void operator()(const ParticleView& p, std::size_t i, const Eigen::Vector3d& x,
                  std::size_t /*home*/, detail::Shares& shares) {
    const double r = 0.5 * p.diameter[i];
    const double h = 2.0 * r / k_;
    const auto uk = static_cast<std::size_t>(k_);
    axis_off_.resize(3 * uk);
    axis_index_.resize(3 * uk);
    for (int d = 0; d < 3; ++d) {
      for (int a = 0; a < k_; ++a) {
        const double o = -r + (a + 0.5) * h;
        const double xc = std::clamp(x[d] + o, grid_.lower()[d], grid_.upper()[d]);
        axis_off_[uk * d + a] = o;
        axis_index_[uk * d + a] = grid_.index_along(d, xc);
      }
    }
    const std::size_t nx = grid_.cells()[0], ny = grid_.cells()[1];
    for (std::size_t a = 0; a < uk; ++a) {
      for (std::size_t b = 0; b < uk; ++b) {
        for (std::size_t c = 0; c < uk; ++c) {
          const Eigen::Vector3d off(axis_off_[a], axis_off_[uk + b], axis_off_[2 * uk + c]);
          if (off.squaredNorm() <= r * r) {
            const std::size_t cell =
                axis_index_[a] + nx * (axis_index_[uk + b] + ny * axis_index_[2 * uk + c]);
            auto e = shares.rbegin();
            while (e != shares.rend() && e->first != cell) ++e;
            if (e != shares.rend()) {
              e->second += 1.0;
            } else {
              shares.emplace_back(cell, 1.0);
            }
          }
        }
      }
    }
  }

 private:
  const CouplingGrid& grid_;
  int k_;
  std::vector<double> axis_off_;         // offsets along x, y, z
  std::vector<std::size_t> axis_index_;  // their cell indices per axis
};

}  // namespace

MappingMethod divided_mapping() {
  return {"divided",
          "equal-volume satellite points (the sub-cube centres of k^3 inside the sphere), "
          "each in its own cell",
          {{"resolution", 5, "",
            "Sub-cubes per direction of the divided mapping (satellite points: those of k^3 "
            "inside the sphere)",
            2.0, 20.0, true}},
          &detail::map_range<Divided>};
}

}  // namespace wurster::coupler
