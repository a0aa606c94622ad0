#include "wurster/dem/insertion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

namespace wurster::dem {

double Rng::uniform() {
  // 53 random mantissa bits: exactly representable, uniform on the grid k 2^-53.
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Rng::normal() {
  // 1 - u is in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

void SizeDistribution::validate() const {
  auto bad = [](const std::string& m) { throw InsertionError("dem.insertion.size: " + m); };
  switch (model) {
    case SizeModel::kMonodisperse:
      if (!(diameter > 0.0)) bad("diameter must be > 0");
      break;
    case SizeModel::kMixture:
    case SizeModel::kTable: {
      if (diameters.empty() || diameters.size() != mass_fractions.size()) {
        bad("need as many mass fractions as diameters (" + std::to_string(mass_fractions.size()) +
            " for " + std::to_string(diameters.size()) + ")");
      }
      double sum = 0.0;
      for (std::size_t k = 0; k < diameters.size(); ++k) {
        if (!(diameters[k] > 0.0) || !(mass_fractions[k] >= 0.0)) {
          bad("diameters must be > 0 and mass fractions >= 0");
        }
        sum += mass_fractions[k];
      }
      if (!(sum > 0.0)) bad("mass fractions sum to 0");
      break;
    }
    case SizeModel::kNormal:
    case SizeModel::kLognormal:
      if (!(mean > 0.0) || !(std >= 0.0) || !(max > min) || !(min > 0.0)) {
        bad("need mean > 0, std >= 0 and 0 < min < max");
      }
      if (model == SizeModel::kLognormal && !(std > 0.0)) bad("lognormal std must be > 0");
      break;
  }
}

double draw_diameter(const SizeDistribution& dist, Rng& rng) {
  switch (dist.model) {
    case SizeModel::kMonodisperse:
      return dist.diameter;
    case SizeModel::kMixture:
    case SizeModel::kTable: {
      // Number weights w_k / d_k^3 (mass fraction over particle mass, up to a constant).
      double total = 0.0;
      for (std::size_t k = 0; k < dist.diameters.size(); ++k) {
        total += dist.mass_fractions[k] / std::pow(dist.diameters[k], 3);
      }
      const double u = rng.uniform() * total;
      double acc = 0.0;
      for (std::size_t k = 0; k < dist.diameters.size(); ++k) {
        acc += dist.mass_fractions[k] / std::pow(dist.diameters[k], 3);
        if (u < acc) return dist.diameters[k];
      }
      // u within rounding of the total: the last class with a non-zero weight.
      for (std::size_t k = dist.diameters.size(); k-- > 0;) {
        if (dist.mass_fractions[k] > 0.0) return dist.diameters[k];
      }
      return dist.diameters.back();
    }
    case SizeModel::kNormal:
    case SizeModel::kLognormal: {
      if (dist.std == 0.0) return dist.mean;
      // Lognormal with the given mean m and std s of d: sigma^2 = ln(1 + s^2/m^2),
      // mu = ln m - sigma^2 / 2 (moments of the lognormal distribution).
      const double s2 = std::log1p(dist.std * dist.std / (dist.mean * dist.mean));
      const double mu = std::log(dist.mean) - 0.5 * s2;
      for (int k = 0; k < 1'000'000; ++k) {
        const double z = rng.normal();
        const double d = dist.model == SizeModel::kNormal ? dist.mean + dist.std * z
                                                          : std::exp(mu + std::sqrt(s2) * z);
        if (d >= dist.min && d <= dist.max) return d;
      }
      throw InsertionError(
          "dem.insertion.size: truncation [min, max] keeps almost nothing "
          "of the distribution (10^6 draws rejected)");
    }
  }
  return dist.diameter;
}

std::vector<double> draw_diameters_for_mass(const SizeDistribution& dist, double rho,
                                            double target_mass, Rng& rng) {
  dist.validate();
  std::vector<double> d;
  double mass = 0.0;
  while (mass < target_mass) {
    d.push_back(draw_diameter(dist, rng));
    mass += rho * std::numbers::pi / 6.0 * std::pow(d.back(), 3);
    if (d.size() > 2'000'000'000u) throw InsertionError("more than 2e9 particles");
  }
  return d;
}

std::vector<double> draw_diameters(const SizeDistribution& dist, std::size_t count, Rng& rng) {
  dist.validate();
  std::vector<double> d(count);
  for (auto& x : d) x = draw_diameter(dist, rng);
  return d;
}

FillRegion box_region(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) {
  FillRegion r;
  r.lower = lower;
  r.upper = upper;
  r.volume = (upper - lower).prod();
  r.name = "box";
  r.fits = [lower, upper](const Eigen::Vector3d& x, double rad) {
    for (int a = 0; a < 3; ++a) {
      if (x[a] - rad < lower[a] || x[a] + rad > upper[a]) return false;
    }
    return true;
  };
  return r;
}

Placement place_random(std::vector<double> diameters, const FillRegion& region, Rng& rng,
                       std::uint64_t max_attempts) {
  Placement out;
  if (diameters.empty()) return out;
  double vol = 0.0;
  for (const double d : diameters) vol += std::numbers::pi / 6.0 * d * d * d;
  const auto n = diameters.size();
  if (vol > kRsaLimit * region.volume) {
    std::ostringstream os;
    os << "dem.insertion.fill: the " << region.name << " region (" << region.volume * 1e6
       << " cm3) cannot hold " << n << " particles of " << vol * 1e6
       << " cm3 solid: that is a solids fraction of " << vol / region.volume << ", above the "
       << kRsaLimit
       << " that random placement without overlaps reaches; enlarge the region or lower "
          "the mass";
    throw InsertionError(os.str());
  }
  // Largest first: the big spheres find room while the region is empty.
  std::stable_sort(diameters.begin(), diameters.end(), std::greater<>());
  const double dmax = diameters.front();
  // Uniform grid of cells no smaller than the largest diameter: a sphere can only overlap
  // spheres whose centres are in the 27 cells around its own.
  const Eigen::Vector3d ext = (region.upper - region.lower).cwiseMax(1e-12);
  double cell = dmax;
  std::array<std::int64_t, 3> nc{};
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      nc[static_cast<std::size_t>(a)] =
          std::max<std::int64_t>(1, static_cast<std::int64_t>(ext[a] / cell));
      total *= static_cast<double>(nc[static_cast<std::size_t>(a)]);
    }
    if (total <= 4.0 * static_cast<double>(n) + 1e5) break;
    cell *= 1.25;
  }
  const std::int64_t nx = nc[0], ny = nc[1], nz = nc[2];
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nx * ny * nz));
  auto coord = [&](const Eigen::Vector3d& x, int a) {
    const auto c = static_cast<std::int64_t>((x[a] - region.lower[a]) / ext[a] *
                                             static_cast<double>(nc[static_cast<std::size_t>(a)]));
    return std::clamp<std::int64_t>(c, 0, nc[static_cast<std::size_t>(a)] - 1);
  };
  out.position.reserve(n);
  out.diameter.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = 0.5 * diameters[i];
    bool placed = false;
    for (std::uint64_t t = 0; t < max_attempts && !placed; ++t) {
      Eigen::Vector3d x;
      for (int a = 0; a < 3; ++a) x[a] = rng.uniform(region.lower[a] + r, region.upper[a] - r);
      if (!region.fits(x, r)) continue;
      const std::int64_t cx = coord(x, 0), cy = coord(x, 1), cz = coord(x, 2);
      bool free = true;
      for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0);
           free && z <= std::min(cz + 1, nz - 1); ++z) {
        for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0);
             free && y <= std::min(cy + 1, ny - 1); ++y) {
          for (std::int64_t xx = std::max<std::int64_t>(cx - 1, 0);
               free && xx <= std::min(cx + 1, nx - 1); ++xx) {
            for (const auto j : cells[static_cast<std::size_t>((z * ny + y) * nx + xx)]) {
              const double reach = r + 0.5 * out.diameter[j];
              if ((out.position[j] - x).squaredNorm() < reach * reach) {
                free = false;
                break;
              }
            }
          }
        }
      }
      if (!free) continue;
      cells[static_cast<std::size_t>((cz * ny + cy) * nx + cx)].push_back(
          static_cast<std::uint32_t>(i));
      out.position.push_back(x);
      out.diameter.push_back(diameters[i]);
      placed = true;
    }
    if (!placed) {
      double placed_vol = 0.0;
      for (const double d : out.diameter) placed_vol += std::numbers::pi / 6.0 * d * d * d;
      std::ostringstream os;
      os << "dem.insertion.fill: the " << region.name << " region is full after " << i << " of "
         << n << " particles (solids fraction " << placed_vol / region.volume << " of "
         << region.volume * 1e6 << " cm3; " << max_attempts << " random positions tried for a "
         << diameters[i] * 1e3 << " mm sphere); enlarge the region, lower the mass or raise "
         << "dem.insertion.fill.max_attempts";
      throw InsertionError(os.str());
    }
  }
  return out;
}

std::vector<double> parse_number_list(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos ||
        !std::isfinite(v)) {
      throw InsertionError(what + ": '" + item + "' is not a number");
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace wurster::dem
