#include "wurster/cfd/porous_screen.hpp"

#include <cmath>
#include <stdexcept>

namespace wurster::cfd {

double screen_beta(double re) {
  // physics.md section 6 (Blevins 1984, round-wire screens).
  static constexpr double kRe[] = {20.0, 30.0, 40.0, 60.0, 80.0, 100.0, 200.0, 400.0};
  static constexpr double kBeta[] = {1.30, 1.10, 0.95, 0.83, 0.75, 0.70, 0.60, 0.52};
  constexpr int n = 8;
  if (!(re > kRe[0])) return kBeta[0];
  if (re >= kRe[n - 1]) return kBeta[n - 1];
  int i = 0;
  while (re > kRe[i + 1]) ++i;
  const double t = (re - kRe[i]) / (kRe[i + 1] - kRe[i]);
  return kBeta[i] + t * (kBeta[i + 1] - kBeta[i]);
}

double screen_loss_coefficient(double u, double a, double d_s, double rho, double mu) {
  if (!(a > 0.0 && a < 1.0)) throw std::invalid_argument("screen: open-area fraction must be in (0, 1)");
  const double re = d_s * std::abs(u) * rho / (a * mu);
  return screen_beta(re) * (1.0 - a * a) / (a * a);
}

double perforated_plate_loss_coefficient(double a) {
  if (!(a > 0.0 && a < 1.0)) throw std::invalid_argument("plate: open-area fraction must be in (0, 1)");
  return (0.5 * (1.0 - a) + (1.0 - a * a)) / (a * a);
}

}  // namespace wurster::cfd
