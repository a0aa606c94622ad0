// gaussian: a Gaussian smoothing kernel of standard deviation sigma over the cells whose
// centres lie within 3 sigma of the particle centre, weight exp(-|c - x|^2 / (2 sigma^2)),
// normalised over those cells (so over the cells inside the grid); CFDEM's
// "GaussVoidFraction" model (docs/for-cfdem-users.md). A kernel narrower than a cell puts
// the whole particle in its home cell.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "../mapping_rows.hpp"

namespace wurster::coupler {

namespace {

class Gaussian {
 public:
  Gaussian(const CouplingGrid& grid, const MappingParams& params)
      : grid_(grid), s_(params.at("sigma")) {}

  void operator()(const ParticleView& /*p*/, std::size_t /*i*/, const Eigen::Vector3d& x,
                  std::size_t home, detail::Shares& shares) const {
    const double s = s_;
    const auto& hcell = grid_.spacing();
    const auto& nc = grid_.cells();
    std::size_t lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      const double a = (x[d] - 3 * s - grid_.lower()[d]) / hcell[d];
      const double b = (x[d] + 3 * s - grid_.lower()[d]) / hcell[d];
      lo[d] = static_cast<std::size_t>(std::clamp(std::floor(a), 0.0, double(nc[d] - 1)));
      hi[d] = static_cast<std::size_t>(std::clamp(std::floor(b), 0.0, double(nc[d] - 1)));
    }
    for (std::size_t kz = lo[2]; kz <= hi[2]; ++kz) {
      for (std::size_t ky = lo[1]; ky <= hi[1]; ++ky) {
        for (std::size_t kx = lo[0]; kx <= hi[0]; ++kx) {
          const Eigen::Vector3d c(grid_.lower()[0] + (double(kx) + 0.5) * hcell[0],
                                  grid_.lower()[1] + (double(ky) + 0.5) * hcell[1],
                                  grid_.lower()[2] + (double(kz) + 0.5) * hcell[2]);
          const double q = (c - x).squaredNorm() / (2 * s * s);
          if (q <= 4.5) {  // within 3 sigma
            shares.emplace_back(kx + nc[0] * (ky + nc[1] * kz), std::exp(-q));
          }
        }
      }
    }
    if (shares.empty()) {
      shares.emplace_back(home, 1.0);  // kernel narrower than a cell: all in the home cell
    }
  }

 private:
  const CouplingGrid& grid_;
  double s_;
};

}  // namespace

MappingMethod gaussian_mapping() {
  return {"gaussian",
          "a Gaussian kernel of standard deviation sigma over the cells within 3 sigma",
          {{"sigma", 3.5e-3, "m",
            "Standard deviation of the Gaussian mapping kernel (about 2 particle diameters)", 0.0}},
          &detail::map_range<Gaussian>};
}

}  // namespace wurster::coupler
