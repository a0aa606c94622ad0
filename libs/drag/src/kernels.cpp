// Drag kernels of docs/models/drag.md, each as k = K_p / V_p = beta / phi.
#include "wurster/drag/kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "format.hpp"

namespace wurster::drag {

namespace {

[[noreturn]] void throw_domain(const char* input, double value, const char* domain) {
  throw std::invalid_argument(std::string("drag input ") + input + " = " +
                              detail::format_double(value) + " is outside its domain " + domain);
}

double sq(double x) { return x * x; }

/// phi ln(phi), with its limit 0 at phi = 0 (Koch-Hill F0, HKL F0/F2).
double phi_ln_phi(double phi) { return phi > 0.0 ? phi * std::log(phi) : 0.0; }

}  // namespace

void validate(const DragInput& in) {
  // Written as !(in range) so that NaN is refused too.
  if (!(in.gas_fraction > 0.0 && in.gas_fraction <= 1.0)) {
    throw_domain("gas_fraction", in.gas_fraction, "(0, 1]");
  }
  if (!(in.diameter > 0.0 && std::isfinite(in.diameter))) {
    throw_domain("diameter", in.diameter, "(0, inf) m");
  }
  if (!(in.gas_density > 0.0 && std::isfinite(in.gas_density))) {
    throw_domain("gas_density", in.gas_density, "(0, inf) kg/m3");
  }
  if (!(in.gas_viscosity > 0.0 && std::isfinite(in.gas_viscosity))) {
    throw_domain("gas_viscosity", in.gas_viscosity, "(0, inf) Pa s");
  }
  if (!(in.slip_speed >= 0.0 && std::isfinite(in.slip_speed))) {
    throw_domain("slip_speed", in.slip_speed, "[0, inf) m/s");
  }
}

void validate(std::span<const DragInput> in) {
  // The same conditions as validate(const DragInput&), combined without branches (a value
  // that is not finite fails `x < inf`, as NaN fails every comparison); the first failing
  // input then throws its own message.
  constexpr double inf = std::numeric_limits<double>::infinity();
  bool ok = true;
  for (const DragInput& x : in) {
    ok &= (x.gas_fraction > 0.0) & (x.gas_fraction <= 1.0) & (x.diameter > 0.0) &
          (x.diameter < inf) & (x.gas_density > 0.0) & (x.gas_density < inf) &
          (x.gas_viscosity > 0.0) & (x.gas_viscosity < inf) & (x.slip_speed >= 0.0) &
          (x.slip_speed < inf);
  }
  if (!ok) {
    for (const DragInput& x : in) validate(x);
  }
}

double reynolds_interstitial(const DragInput& in) {
  return in.gas_density * in.diameter * in.slip_speed / in.gas_viscosity;
}

double reynolds_superficial(const DragInput& in) {
  return in.gas_fraction * reynolds_interstitial(in);
}

double cd_schiller_naumann(double re) {
  if (!(re > 0.0 && std::isfinite(re))) {
    throw std::invalid_argument("cd_schiller_naumann: Re = " + detail::format_double(re) +
                                " is outside its domain (0, inf)");
  }
  return 24.0 * kernel::schiller_naumann_cd_re_over_24(re) / re;
}

namespace kernel {

// docs/models/drag.md, single-sphere drag coefficients, Schiller-Naumann: C_D = 24/Re (1 + 0.15
// Re^0.687), Re <= 1000; 0.44 above.
double schiller_naumann_cd_re_over_24(double re) {
  return re <= 1000.0 ? 1.0 + 0.15 * std::pow(re, 0.687) : 0.44 * re / 24.0;
}

// docs/models/drag.md, single-sphere drag coefficients, Dallavalle: C_D Re = (0.63 sqrt(Re)
// + 4.8)^2.
double dallavalle_cd_re(double re) { return sq(0.63 * std::sqrt(re) + 4.8); }

double cd_re(SingleSphereCd law, double re) {
  return law == SingleSphereCd::dallavalle ? dallavalle_cd_re(re)
                                           : 24.0 * schiller_naumann_cd_re_over_24(re);
}

// docs/models/drag.md, single-sphere drag coefficients: K_p = 3 pi mu d (C_D Re_i / 24), so K_p /
// V_p = 18 mu / d^2 (C_D Re_i / 24).
double schiller_naumann(const DragInput& in) {
  return 18.0 * in.gas_viscosity / sq(in.diameter) *
         schiller_naumann_cd_re_over_24(reynolds_interstitial(in));
}

// docs/models/drag.md, Ergun (Ergun 1952): K_p / V_p = 150 phi mu / (eps d^2) + 1.75 rho w / d, d
// -> psi d.
double ergun(const DragInput& in, double sphericity) {
  const double eps = in.gas_fraction;
  const double phi = 1.0 - eps;
  const double d = sphericity * in.diameter;
  return 150.0 * phi * in.gas_viscosity / (eps * d * d) + 1.75 * in.gas_density * in.slip_speed / d;
}

// docs/models/drag.md, Wen-Yu (Wen & Yu 1966): beta = 3/4 C_D(Re_s) phi eps rho w eps^-2.65 / d.
// With C_D w = 24 mu (C_D Re_s / 24) / (eps rho d): beta / phi = 18 mu / d^2 (C_D Re_s / 24)
// eps^-2.65.
double wen_yu(const DragInput& in) {
  return 18.0 * in.gas_viscosity / sq(in.diameter) *
         schiller_naumann_cd_re_over_24(reynolds_superficial(in)) *
         std::pow(in.gas_fraction, -2.65);
}

// docs/models/drag.md, Gidaspow, MFiX DRAG_GIDASPOW_BLEND: psi = arctan(262.5 (eps - 0.8)) / pi +
// 0.5.
double gidaspow_blend_weight(double gas_fraction, double switch_gas_fraction) {
  return std::atan(262.5 * (gas_fraction - switch_gas_fraction)) / std::numbers::pi + 0.5;
}

// docs/models/drag.md, Gidaspow (Gidaspow 1994): Ergun if eps <= eps_sw, Wen-Yu otherwise, or the
// blend.
double gidaspow(const DragInput& in, double switch_gas_fraction, bool blend, double sphericity) {
  if (blend) {
    const double psi = gidaspow_blend_weight(in.gas_fraction, switch_gas_fraction);
    return (1.0 - psi) * ergun(in, sphericity) + psi * wen_yu(in);
  }
  return in.gas_fraction <= switch_gas_fraction ? ergun(in, sphericity) : wen_yu(in);
}

// docs/models/drag.md, Min: beta = min(beta_Er, beta_WY); both carry the same phi, so min of beta /
// phi.
double min_ergun_wen_yu(const DragInput& in) { return std::min(ergun(in), wen_yu(in)); }

// docs/models/drag.md, Syamlal-O'Brien: V_r = [A - 0.06 Re + sqrt((0.06 Re)^2 + 0.12 Re (2B - A) +
// A^2)] / 2. With x = 0.06 Re the radicand is (x - A)^2 + 4 x B; for x > A the difference A - x + S
// is rationalised to 4 x B / (S + x - A), which avoids cancellation at large Re.
double syamlal_obrien_vr(double gas_fraction, double re_i, double c1, double d1) {
  const double eps = gas_fraction;
  const double a = std::pow(eps, 4.14);
  const double b = eps <= 0.85 ? c1 * std::pow(eps, 1.28) : std::pow(eps, d1);
  const double x = 0.06 * re_i;
  const double s = std::sqrt(sq(x - a) + 4.0 * x * b);
  if (x <= a) {
    return 0.5 * (a - x + s);
  }
  return 2.0 * x * b / (s + x - a);
}

// docs/models/drag.md, Syamlal-O'Brien (Syamlal & O'Brien): beta = 3/4 phi eps rho w / (V_r^2 d)
// (0.63 + 4.8 sqrt(V_r / Re_i))^2. Using rho w / d = Re_i mu / d^2 and multiplying the square by
// Re_i: beta / phi = 3/4 eps mu / (V_r^2 d^2) (0.63 sqrt(Re_i) + 4.8 sqrt(V_r))^2, finite at w = 0.
double syamlal_obrien(const DragInput& in, double c1, double d1) {
  const double re_i = reynolds_interstitial(in);
  const double vr = syamlal_obrien_vr(in.gas_fraction, re_i, c1, d1);
  return 0.75 * in.gas_fraction * in.gas_viscosity / (vr * vr * sq(in.diameter)) *
         sq(0.63 * std::sqrt(re_i) + 4.8 * std::sqrt(vr));
}

// docs/models/drag.md, Di Felice (Di Felice 1994): chi = 3.7 - 0.65 exp[-(1.5 - log10 Re_s)^2 / 2].
double di_felice_chi(double re_s) {
  if (!(re_s > 0.0)) {
    return 3.7;  // limit Re_s -> 0: log10 -> -inf, the exponential -> 0
  }
  return 3.7 - 0.65 * std::exp(-0.5 * sq(1.5 - std::log10(re_s)));
}

// docs/models/drag.md, Di Felice: beta / phi = 3/4 C_D rho w eps^(2 - chi) / d = 3/4 (C_D Re_s) mu
// eps^(1-chi) / d^2.
double di_felice_with_chi(const DragInput& in, double chi, SingleSphereCd cd) {
  return 0.75 * cd_re(cd, reynolds_superficial(in)) * in.gas_viscosity *
         std::pow(in.gas_fraction, 1.0 - chi) / sq(in.diameter);
}

double di_felice(const DragInput& in, SingleSphereCd cd) {
  return di_felice_with_chi(in, di_felice_chi(reynolds_superficial(in)), cd);
}

// docs/models/drag.md, Koch-Hill (Koch & Hill 2001, CFDEM KochHillDrag): F = F0 + F3 Re_s / 2.
double koch_hill_f(double phi, double re_s) {
  const double eps = 1.0 - phi;
  double f0 = 0.0;
  if (phi < 0.4) {
    f0 = (1.0 + 3.0 * std::sqrt(phi / 2.0) + 135.0 / 64.0 * phi_ln_phi(phi) + 16.14 * phi) /
         (1.0 + 0.681 * phi - 8.48 * phi * phi + 8.16 * phi * phi * phi);
  } else {
    f0 = 10.0 * phi / (eps * eps * eps);
  }
  const double f3 = 0.0673 + 0.212 * phi + 0.0232 / std::pow(eps, 5);
  return f0 + 0.5 * f3 * re_s;
}

// docs/models/drag.md, Koch-Hill: beta = 18 mu eps^2 phi F / d^2.
double koch_hill(const DragInput& in) {
  const double eps = in.gas_fraction;
  return 18.0 * in.gas_viscosity * eps * eps / sq(in.diameter) *
         koch_hill_f(1.0 - eps, reynolds_superficial(in));
}

// docs/models/drag.md, Hill-Koch-Ladd (Benyahia et al. 2006, MFiX DRAG_KOCH_HILL), piecewise in phi
// and Re.
double hill_koch_ladd_f(double phi, double re_radius) {
  const double eps = 1.0 - phi;
  const double re = re_radius;
  const double dense = 10.0 * phi / (eps * eps * eps);
  const double f3 =
      phi < 0.0953 ? 0.9351 * phi + 0.03667 : 0.0673 + 0.212 * phi + 0.0232 / std::pow(eps, 5);
  double f0 = dense;
  double f2 = dense;
  if (phi < 0.4) {
    // omega -> 0 as phi -> 0 (exponent -> -inf); guarded so phi = 0 does not divide by 0.
    const double omega = phi > 0.0 ? std::exp(-10.0 * (0.4 - phi) / phi) : 0.0;
    const double common = 1.0 + 3.0 * std::sqrt(phi / 2.0) + 135.0 / 64.0 * phi_ln_phi(phi);
    f0 = (1.0 - omega) * (common + 17.14 * phi) /
             (1.0 + 0.681 * phi - 8.48 * phi * phi + 8.16 * phi * phi * phi) +
         omega * dense;
    f2 = (1.0 - omega) * (common + 17.89 * phi) /
             (1.0 + 0.681 * phi - 11.03 * phi * phi + 15.41 * phi * phi * phi) +
         omega * dense;
  }
  if (phi <= 0.01) {
    const double re_t1 = (f2 - 1.0) / (3.0 / 8.0 - f3);
    return re <= re_t1 ? 1.0 + 3.0 / 8.0 * re : f2 + f3 * re;
  }
  const double f1 = phi <= 0.1 ? std::sqrt(2.0 / phi) / 40.0 : 0.11 + 5.1e-4 * std::exp(11.6 * phi);
  const double disc = f3 * f3 - 4.0 * f1 * (f0 - f2);
  const double re_t2 = (f3 + std::sqrt(std::max(disc, 0.0))) / (2.0 * f1);
  return re <= re_t2 ? f0 + f1 * re * re : f2 + f3 * re;
}

// docs/models/drag.md, Hill-Koch-Ladd: beta = 18 mu eps^2 phi F / d^2, Re = eps rho d w / (2 mu).
double hill_koch_ladd(const DragInput& in) {
  const double eps = in.gas_fraction;
  return 18.0 * in.gas_viscosity * eps * eps / sq(in.diameter) *
         hill_koch_ladd_f(1.0 - eps, 0.5 * reynolds_superficial(in));
}

// docs/models/drag.md, Beetstra (Beetstra, van der Hoef & Kuipers 2007):
// F = 10 phi / eps^2 + eps^2 (1 + 1.5 sqrt(phi))
//     + 0.413 Re / (24 eps^2) (1/eps + 3 eps phi + 8.4 Re^-0.343) / (1 + 10^(3 phi) Re^-a),
// a = (1 + 4 phi) / 2. Numerator and denominator of the last term are multiplied by Re^a so
// that only positive powers of Re remain: the term is exactly 0 at Re = 0.
double beetstra_f(double phi, double re_s) {
  const double eps = 1.0 - phi;
  const double a = 0.5 * (1.0 + 4.0 * phi);
  const double stokes = 10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi));
  const double re_a = std::pow(re_s, a);
  const double numerator =
      (1.0 / eps + 3.0 * eps * phi) * re_s * re_a + 8.4 * std::pow(re_s, 0.657 + a);
  const double inertial =
      0.413 / (24.0 * eps * eps) * numerator / (re_a + std::pow(10.0, 3.0 * phi));
  return stokes + inertial;
}

// docs/models/drag.md, Beetstra: beta = 18 mu eps phi F / d^2.
double beetstra(const DragInput& in) {
  const double eps = in.gas_fraction;
  return 18.0 * in.gas_viscosity * eps / sq(in.diameter) *
         beetstra_f(1.0 - eps, reynolds_superficial(in));
}

// docs/models/drag.md, Tang (Tang et al. 2015): F = 10 phi / eps^2 + eps^2 (1 + 1.5 sqrt(phi))
//   + Re [0.11 phi (1 + phi) - 0.00456 / eps^4 + (0.169 eps + 0.0644 / eps^4) Re^-0.343],
// with Re Re^-0.343 written as Re^0.657 (exact at Re = 0).
double tang_f(double phi, double re_s) {
  const double eps = 1.0 - phi;
  const double eps4 = std::pow(eps, 4);
  const double stokes = 10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi));
  return stokes + re_s * (0.11 * phi * (1.0 + phi) - 0.00456 / eps4) +
         (0.169 * eps + 0.0644 / eps4) * std::pow(re_s, 0.657);
}

// docs/models/drag.md, Tang: beta = 18 mu eps phi F / d^2.
double tang(const DragInput& in) {
  const double eps = in.gas_fraction;
  return 18.0 * in.gas_viscosity * eps / sq(in.diameter) *
         tang_f(1.0 - eps, reynolds_superficial(in));
}

}  // namespace kernel
}  // namespace wurster::drag
