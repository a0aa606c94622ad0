#pragma once
// Synthetic trajectories for the tests and the benchmark: piecewise-linear paths through
// waypoints in the vertical plane (x = r cos(phi), y = r sin(phi)), in mm and s.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace wurster::analysis::testing {

/// A waypoint: time (s), radius (mm), height (mm).
struct Waypoint {
  double t;
  double r;
  double z;
};

/// A path through waypoints, optionally repeated with a period.
struct Path {
  std::vector<Waypoint> points;  ///< ascending time
  double period = 0.0;           ///< repeat every period s (0: hold the last point)
  double phi = 0.0;              ///< azimuth, rad

  /// Position in m at time t.
  [[nodiscard]] std::array<double, 3> at(double t) const {
    double shift = 0.0;
    if (period > 0.0 && t >= points.back().t) {
      const double k = std::floor((t - points.front().t) / period);
      shift = k * period;
    }
    const double tl = t - shift;
    std::size_t i = 0;
    while (i + 2 < points.size() && points[i + 1].t <= tl) ++i;
    const Waypoint& a = points[i];
    const Waypoint& b = points[i + 1];
    const double f = std::clamp((tl - a.t) / (b.t - a.t), 0.0, 1.0);
    const double r = a.r + f * (b.r - a.r);
    const double z = a.z + f * (b.z - a.z);
    return {1e-3 * r * std::cos(phi), 1e-3 * r * std::sin(phi), 1e-3 * z};
  }
};

/// The ideal 1 s loop used by several tests (see analysis_tests.cpp for its crossings).
inline Path ideal_loop() {
  Path p;
  p.points = {{0.0, 30, 5},   {0.1, 5, 5},   {0.2, 5, 35},  {0.4, 5, 185},
              {0.5, 60, 185}, {0.7, 60, 85}, {0.9, 60, 45}, {1.0, 30, 5}};
  p.period = 1.0;
  return p;
}

}  // namespace wurster::analysis::testing
