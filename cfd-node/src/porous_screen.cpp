#include "wurster/cfd/porous_screen.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace wurster::cfd {

namespace {

void check_open_area(double a, const char* what) {
  if (!(a > 0.0 && a < 1.0)) {
    throw std::invalid_argument(std::string(what) + ": open-area fraction must be in (0, 1), got " +
                                std::to_string(a));
  }
}

constexpr std::array<ScreenModelInfo, 2> kScreenModels{{
    {"blevins", ScreenModel::kBlevins,
     "Blevins (1984) round-wire screens: K = beta(Re) (1 - a^2) / a^2, beta tabulated for Re "
     "20..400"},
    {"perry", ScreenModel::kPerry,
     "Perry's orifice form K = (1 - a^2) / (C^2 a^2) with the reference study's C = 0.1 sqrt(Re)"},
}};

}  // namespace

double screen_beta(double re) {
  // Blevins (1984), Applied Fluid Dynamics Handbook, loss of round-wire screens.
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

double screen_perry_discharge(double re) { return 0.1 * std::sqrt(std::max(re, 0.0)); }

double screen_reynolds(double u, double a, double d_s, double rho, double mu) {
  return d_s * std::abs(u) * rho / (a * mu);
}

std::span<const ScreenModelInfo> screen_models() { return kScreenModels; }

ScreenModel screen_model(const std::string& name) {
  std::string all;
  for (const auto& m : kScreenModels) {
    if (name == m.name) return m.model;
    all += (all.empty() ? "" : ", ") + std::string(m.name);
  }
  throw std::invalid_argument("screen model '" + name + "' is not one of: " + all);
}

double screen_loss_coefficient(ScreenModel m, double u, double a, double d_s, double rho,
                               double mu) {
  check_open_area(a, "screen");
  const double re = screen_reynolds(u, a, d_s, rho, mu);
  const double geom = (1.0 - a * a) / (a * a);
  if (m == ScreenModel::kPerry) {
    const double c = screen_perry_discharge(re);
    return geom / (c * c);  // +inf at u = 0
  }
  return screen_beta(re) * geom;
}

double screen_loss_coefficient(double u, double a, double d_s, double rho, double mu) {
  return screen_loss_coefficient(ScreenModel::kBlevins, u, a, d_s, rho, mu);
}

double screen_pressure_loss(ScreenModel m, double u, double a, double d_s, double rho, double mu) {
  check_open_area(a, "screen");
  const double geom = (1.0 - a * a) / (a * a);
  if (m == ScreenModel::kPerry) {
    // K U^2 = geom U^2 / (0.01 Re) = geom 100 a mu |U| / (D_s rho): linear in U (a viscous
    // loss), finite at U = 0.
    if (!(d_s > 0.0)) throw std::invalid_argument("screen: aperture must be > 0");
    return 0.5 * rho * geom * 100.0 * a * mu * u / (d_s * rho);
  }
  return screen_beta(screen_reynolds(u, a, d_s, rho, mu)) * geom * 0.5 * rho * u * std::abs(u);
}

double screen_resistance(ScreenModel m, double u, double a, double d_s, double rho, double mu) {
  const double U = std::abs(u);
  if (U > 0.0) return screen_pressure_loss(m, U, a, d_s, rho, mu) / U;
  return m == ScreenModel::kPerry ? screen_pressure_loss(m, 1.0, a, d_s, rho, mu) : 0.0;
}

double perforated_plate_loss_coefficient(double a) {
  check_open_area(a, "plate");
  return (0.5 * (1.0 - a) + (1.0 - a * a)) / (a * a);
}

double orifice_plate_loss_coefficient(double a, double c_d) {
  check_open_area(a, "orifice plate");
  if (!(c_d > 0.0 && c_d <= 1.0)) {
    throw std::invalid_argument("orifice plate: discharge coefficient must be in (0, 1], got " +
                                std::to_string(c_d));
  }
  return 1.0 / (c_d * c_d * a * a);
}

}  // namespace wurster::cfd
