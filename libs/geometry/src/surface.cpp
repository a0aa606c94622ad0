// Vessel: region test, lookup, motion and the merged contact list.
#include "wurster/geometry/surface.hpp"

namespace wurster::geometry {

bool Vessel::contains(const Eigen::Vector3d& x) const {
  if (inside_) return inside_(x);
  return (x.array() >= lower.array()).all() && (x.array() <= upper.array()).all();
}

const Surface* Vessel::find(const std::string& name) const {
  for (const auto& s : surfaces_) {
    if (s->name() == name) return s.get();
  }
  return nullptr;
}

void Vessel::advance(double dt) {
  for (auto& s : surfaces_) s->advance(dt);
}

std::size_t Vessel::contacts(const Eigen::Vector3d& x, double max_distance,
                             std::vector<SurfaceContact>& out) const {
  // Two walls meeting along a rim both report a sphere on the rim; 1e-10 m (far below any
  // pellet scale, far above the rounding of metre-sized coordinates) says "same point".
  constexpr double kSame2 = 1e-20;
  const std::size_t first = out.size();
  std::vector<SurfaceContact> mine;
  for (const auto& s : surfaces_) {
    mine.clear();
    s->contacts(x, max_distance, mine);
    for (const auto& c : mine) {
      bool dup = false;
      for (std::size_t i = first; i < out.size(); ++i) {
        if ((out[i].point - c.point).squaredNorm() <= kSame2) {
          dup = true;
          break;
        }
      }
      if (!dup) out.push_back(c);
    }
  }
  return out.size() - first;
}

}  // namespace wurster::geometry
