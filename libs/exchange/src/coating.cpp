#include "wurster/coupler/coating.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace wurster::coupler {

double coating_thickness(double diameter, double coating_mass, double polymer_density) {
  if (!(coating_mass > 0.0) || !(diameter > 0.0)) return 0.0;
  const double v = coating_mass / polymer_density;
  // (d/2) ((1 + x)^(1/3) - 1), x = 6 V / (pi d^3), without cancellation for thin films.
  return 0.5 * diameter *
         std::expm1(std::log1p(6.0 * v / (std::numbers::pi * diameter * diameter * diameter)) /
                    3.0);
}

std::vector<CoatingClass> coating_classes(std::span<const double> diameter,
                                          std::span<const double> coating_mass,
                                          double polymer_density, std::span<const double> edges) {
  if (diameter.size() != coating_mass.size()) {
    throw std::invalid_argument("coating statistics: " + std::to_string(diameter.size()) +
                                " diameters but " + std::to_string(coating_mass.size()) +
                                " coating masses");
  }
  // Class key of each pellet: index among the edges, or the distinct diameter.
  std::vector<double> distinct;
  if (edges.empty()) {
    distinct.assign(diameter.begin(), diameter.end());
    std::sort(distinct.begin(), distinct.end());
    std::vector<double> merged;
    for (const double d : distinct) {
      if (merged.empty() || d > merged.back() * (1.0 + 1e-9)) merged.push_back(d);
    }
    distinct = std::move(merged);
  }
  auto class_of = [&](double d) -> std::size_t {
    if (!edges.empty()) {
      return static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), d) -
                                      edges.begin());
    }
    const auto it = std::upper_bound(distinct.begin(), distinct.end(), d * (1.0 + 1e-9));
    return static_cast<std::size_t>(it - distinct.begin()) - 1;
  };
  struct Sum {
    double dmin = HUGE_VAL, dmax = 0.0, mass = 0.0, l = 0.0, l2 = 0.0;
    std::size_t n = 0;
  };
  std::map<std::size_t, Sum> sums;
  std::vector<double> thickness(diameter.size());
  for (std::size_t i = 0; i < diameter.size(); ++i) {
    thickness[i] = coating_thickness(diameter[i], coating_mass[i], polymer_density);
    Sum& s = sums[class_of(diameter[i])];
    s.dmin = std::min(s.dmin, diameter[i]);
    s.dmax = std::max(s.dmax, diameter[i]);
    s.mass += coating_mass[i];
    s.l += thickness[i];
    ++s.n;
  }
  // Second pass for the variance about the mean (no cancellation).
  std::map<std::size_t, double> mean;
  for (const auto& [k, s] : sums) mean[k] = s.l / static_cast<double>(s.n);
  for (std::size_t i = 0; i < diameter.size(); ++i) {
    const std::size_t k = class_of(diameter[i]);
    const double dl = thickness[i] - mean[k];
    sums[k].l2 += dl * dl;
  }
  std::vector<CoatingClass> out;
  for (const auto& [k, s] : sums) {
    CoatingClass c;
    c.diameter_min = s.dmin;
    c.diameter_max = s.dmax;
    c.count = s.n;
    const double n = static_cast<double>(s.n);
    c.coating_mass_mean = s.mass / n;
    c.thickness_mean = mean[k];
    c.thickness_std = std::sqrt(s.l2 / n);
    c.thickness_cv = c.thickness_mean > 0.0 ? c.thickness_std / c.thickness_mean : 0.0;
    out.push_back(c);
  }
  return out;
}

}  // namespace wurster::coupler
