// pcm: the particle centre method. The whole particle goes to the cell holding its centre
// (CFDEM's "centre" void fraction model; docs/for-cfdem-users.md): one share of weight 1.
#include "../mapping_rows.hpp"

namespace wurster::coupler {

namespace {

class Pcm {
 public:
  Pcm(const CouplingGrid& /*grid*/, const MappingParams& /*params*/) {}
  void operator()(const ParticleView& /*p*/, std::size_t /*i*/, const Eigen::Vector3d& /*x*/,
                  std::size_t home, detail::Shares& shares) const {
    shares.emplace_back(home, 1.0);
  }
};

}  // namespace

MappingMethod pcm_mapping() {
  return {"pcm",
          "the whole particle in the cell holding its centre",
          {},
          &detail::map_range<Pcm>,
          true};
}

}  // namespace wurster::coupler
