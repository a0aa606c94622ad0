#include "wurster/analysis/locator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>

#include "wurster/analysis/errors.hpp"

namespace wurster::analysis {
namespace {

struct Line {
  Eigen::Vector3d a;
  Eigen::Vector3d u;  // unit direction
};

// Least-squares point of a set of lines: sum (I - u u^T) (x - a) = 0.
Eigen::Vector3d closest_point(const std::vector<Line>& lines, const std::vector<std::size_t>& use) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t i : use) {
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - lines[i].u * lines[i].u.transpose();
    m += p;
    rhs += p * lines[i].a;
  }
  return m.ldlt().solve(rhs);
}

double distance(const Line& l, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = x - l.a;
  return (d - d.dot(l.u) * l.u).norm();
}

}  // namespace

std::vector<Location> locate(const std::vector<Lor>& lors, const LocatorParams& params) {
  std::vector<Location> out;
  const auto per_slice = static_cast<std::size_t>(params.events_per_slice);
  std::vector<Line> lines(per_slice);
  std::vector<std::size_t> use(per_slice);
  std::vector<double> dist(per_slice);
  for (std::size_t s = 0; s + per_slice <= lors.size(); s += per_slice) {
    double t_sum = 0.0;
    std::size_t valid = 0;
    for (std::size_t i = 0; i < per_slice; ++i) {
      const Lor& l = lors[s + i];
      const Eigen::Vector3d a(l.a[0], l.a[1], l.a[2]);
      const Eigen::Vector3d b(l.b[0], l.b[1], l.b[2]);
      const double len = (b - a).norm();
      t_sum += l.t;
      if (len <= 0.0) {
        continue;  // a degenerate line carries no direction
      }
      lines[valid] = Line{a, (b - a) / len};
      ++valid;
    }
    if (valid < 3) {
      continue;
    }
    use.resize(valid);
    std::iota(use.begin(), use.end(), std::size_t{0});
    Eigen::Vector3d x = closest_point(lines, use);
    // Keep fraction f_opt^(k / iterations) after iteration k.
    for (int k = 1; k <= params.iterations; ++k) {
      const double keep_fraction =
          std::pow(params.f_opt, static_cast<double>(k) / params.iterations);
      const auto keep = std::max<std::size_t>(
          3, static_cast<std::size_t>(std::lround(keep_fraction * static_cast<double>(valid))));
      for (std::size_t i = 0; i < valid; ++i) {
        dist[i] = distance(lines[i], x);
      }
      use.resize(valid);
      std::iota(use.begin(), use.end(), std::size_t{0});
      std::nth_element(use.begin(), use.begin() + static_cast<std::ptrdiff_t>(keep - 1), use.end(),
                       [&](std::size_t p, std::size_t q) { return dist[p] < dist[q]; });
      use.resize(keep);
      x = closest_point(lines, use);
    }
    double d2 = 0.0;
    for (std::size_t i : use) {
      const double d = distance(lines[i], x);
      d2 += d * d;
    }
    Location loc;
    loc.t = t_sum / static_cast<double>(per_slice);
    loc.x = {x.x(), x.y(), x.z()};
    loc.kept = static_cast<int>(use.size());
    loc.events = static_cast<int>(per_slice);
    loc.error = std::sqrt(d2 / static_cast<double>(use.size())) /
                std::sqrt(static_cast<double>(use.size()));
    out.push_back(loc);
  }
  return out;
}

void write_locations(const std::string& path, const std::vector<Location>& locations) {
  std::ofstream out(path);
  if (!out) {
    throw InputError(path + ": cannot write");
  }
  out << "# t_ms,x_mm,y_mm,z_mm,error_mm,events,kept\n";
  out.precision(10);
  for (const auto& l : locations) {
    out << 1e3 * l.t << ',' << 1e3 * l.x[0] << ',' << 1e3 * l.x[1] << ',' << 1e3 * l.x[2] << ','
        << 1e3 * l.error << ',' << l.events << ',' << l.kept << '\n';
  }
  if (!out) {
    throw InputError(path + ": write failed");
  }
}

}  // namespace wurster::analysis
