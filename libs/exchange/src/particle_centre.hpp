#pragma once
// The centre of particle i of a view (exchange.cpp and mapping.cpp).
#include <Eigen/Core>

#include "wurster/coupler/exchange.hpp"

namespace wurster::coupler::detail {

inline Eigen::Vector3d centre(const ParticleView& p, std::size_t i) {
  return {p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]};
}

}  // namespace wurster::coupler::detail
