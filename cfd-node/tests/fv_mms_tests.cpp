// Verification of the volume-averaged terms of the fv kernel (issue 4, item 7): a
// manufactured solution with a non-uniform, time-varying gas fraction, an implicit drag
// coefficient and an explicit momentum source, and laminar pipe flow through blocked
// cells. Each test prints what it measured.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <vector>

#include "wurster/cfd/blocking.hpp"
#include "wurster/cfd/fv_solver.hpp"

namespace wc = wurster::cfd;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRho = 1.0;
constexpr double kMu = 0.05;

// ---------------------------------------------------------------------------------------
// Manufactured solution (fields and the derivation: tests/mms_source.py, which printed the
// source terms below). Periodic square [0, 2 pi]^2, one periodic cell in z.
//   eps  = 0.7 + 0.15 cos x cos y (1 + sin(t)/2)
//   eps u = cos(t/2) (sin x cos y, -cos x sin y) - (0.15 g'/2) (sin x cos y, cos x sin y)
//   p = 0.3 sin x cos y (1 + t),  beta = 50 (1 - eps),  f = the source that closes it.
double mms_eps(double x, double y, double t) {
  return 0.7 + 0.15 * std::cos(x) * std::cos(y) * (1.0 + 0.5 * std::sin(t));
}

double mms_u(int d, double x, double y, double t) {
  const double F = std::cos(0.5 * t);
  const double gp = 0.5 * std::cos(t);
  const double U = d == 0 ? (F - 0.075 * gp) * std::sin(x) * std::cos(y)
                          : (-F - 0.075 * gp) * std::cos(x) * std::sin(y);
  return U / mms_eps(x, y, t);
}

void mms_source(double x, double y, double t, double& fx_out, double& fy_out) {
  const double rho = kRho;
  const double mu = kMu;
  using std::cos;
  using std::pow;
  using std::sin;
  const double fx =
      (3.0 / 20.0) * mu *
          (2 * (cos((1.0 / 2.0) * t) * cos(x) * cos(y) - 3.0 / 80.0 * cos(t) * cos(x) * cos(y)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 10.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2)) *
          ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) -
      mu * ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) *
          (2 * (-sin(x) * cos((1.0 / 2.0) * t) * cos(y) + (3.0 / 80.0) * sin(x) * cos(t) * cos(y)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 10.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 5.0) *
               (cos((1.0 / 2.0) * t) * cos(x) * cos(y) - 3.0 / 80.0 * cos(t) * cos(x) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (9.0 / 100.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               pow((1.0 / 2.0) * sin(t) + 1, 2) * pow(sin(x), 2) * pow(cos(y), 2) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 3)) -
      mu * ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) *
          ((-sin(x) * cos((1.0 / 2.0) * t) * cos(y) + (3.0 / 80.0) * sin(x) * cos(t) * cos(y)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (sin(x) * cos((1.0 / 2.0) * t) * cos(y) + (3.0 / 80.0) * sin(x) * cos(t) * cos(y)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 10.0) *
               (-sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 20.0) *
               (sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 20.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) -
           3.0 / 20.0 *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * sin(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 20.0) *
               (-cos((1.0 / 2.0) * t) * cos(x) * cos(y) - 3.0 / 80.0 * cos(t) * cos(x) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (9.0 / 200.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               pow((1.0 / 2.0) * sin(t) + 1, 2) * pow(sin(y), 2) * pow(cos(x), 2) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 3) +
           (9.0 / 200.0) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               pow((1.0 / 2.0) * sin(t) + 1, 2) * sin(x) * sin(y) * cos(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 3)) +
      (3.0 / 20.0) * mu * ((1.0 / 2.0) * sin(t) + 1) *
          ((-sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 20.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 20.0) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2)) *
          sin(y) * cos(x) +
      rho * (-1.0 / 2.0 * sin((1.0 / 2.0) * t) * sin(x) * cos(y) +
             (3.0 / 80.0) * sin(t) * sin(x) * cos(y) +
             (-sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) *
                 (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) /
                 ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
             (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
                 (-cos((1.0 / 2.0) * t) * cos(x) * cos(y) - 3.0 / 80.0 * cos(t) * cos(x) * cos(y)) /
                 ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
             (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
                 (2 * cos((1.0 / 2.0) * t) * cos(x) * cos(y) -
                  3.0 / 40.0 * cos(t) * cos(x) * cos(y)) /
                 ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
             (3.0 / 20.0) *
                 pow(sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y),
                     2) *
                 ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
                 pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
             (3.0 / 20.0) *
                 (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
                 (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
                 ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
                 pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2)) +
      (3.0 / 10.0) * (t + 1) *
          ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) * cos(x) *
          cos(y) +
      (-15.0 / 2.0 * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 15) *
          (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) /
          ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0);
  const double fy =
      (3.0 / 20.0) * mu *
          (2 * (-cos((1.0 / 2.0) * t) * cos(x) * cos(y) - 3.0 / 80.0 * cos(t) * cos(x) * cos(y)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 10.0) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2)) *
          ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) -
      mu * ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) *
          (2 * (sin(y) * cos((1.0 / 2.0) * t) * cos(x) + (3.0 / 80.0) * sin(y) * cos(t) * cos(x)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 10.0) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 5.0) *
               (-cos((1.0 / 2.0) * t) * cos(x) * cos(y) - 3.0 / 80.0 * cos(t) * cos(x) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (9.0 / 100.0) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               pow((1.0 / 2.0) * sin(t) + 1, 2) * pow(sin(y), 2) * pow(cos(x), 2) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 3)) -
      mu * ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) *
          ((-sin(y) * cos((1.0 / 2.0) * t) * cos(x) + (3.0 / 80.0) * sin(y) * cos(t) * cos(x)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (sin(y) * cos((1.0 / 2.0) * t) * cos(x) + (3.0 / 80.0) * sin(y) * cos(t) * cos(x)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 20.0) *
               (-sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 10.0) *
               (sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) -
           3.0 / 20.0 *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * sin(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 20.0) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 20.0) *
               (cos((1.0 / 2.0) * t) * cos(x) * cos(y) - 3.0 / 80.0 * cos(t) * cos(x) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (9.0 / 200.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               pow((1.0 / 2.0) * sin(t) + 1, 2) * sin(x) * sin(y) * cos(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 3) +
           (9.0 / 200.0) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               pow((1.0 / 2.0) * sin(t) + 1, 2) * pow(sin(x), 2) * pow(cos(y), 2) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 3)) +
      (3.0 / 20.0) * mu * ((1.0 / 2.0) * sin(t) + 1) *
          ((-sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 20.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 20.0) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2)) *
          sin(x) * cos(y) +
      rho *
          ((1.0 / 2.0) * sin((1.0 / 2.0) * t) * sin(y) * cos(x) +
           (3.0 / 80.0) * sin(t) * sin(y) * cos(x) +
           (sin(x) * sin(y) * cos((1.0 / 2.0) * t) + (3.0 / 80.0) * sin(x) * sin(y) * cos(t)) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               (-2 * cos((1.0 / 2.0) * t) * cos(x) * cos(y) -
                3.0 / 40.0 * cos(t) * cos(x) * cos(y)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               (cos((1.0 / 2.0) * t) * cos(x) * cos(y) - 3.0 / 80.0 * cos(t) * cos(x) * cos(y)) /
               ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) +
           (3.0 / 20.0) *
               (sin(x) * cos((1.0 / 2.0) * t) * cos(y) - 3.0 / 80.0 * sin(x) * cos(t) * cos(y)) *
               (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(x) * cos(y) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2) +
           (3.0 / 20.0) *
               pow(-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x),
                   2) *
               ((1.0 / 2.0) * sin(t) + 1) * sin(y) * cos(x) /
               pow((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0, 2)) -
      3.0 / 10.0 * (t + 1) *
          ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0) * sin(x) *
          sin(y) +
      (-15.0 / 2.0 * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 15) *
          (-sin(y) * cos((1.0 / 2.0) * t) * cos(x) - 3.0 / 80.0 * sin(y) * cos(t) * cos(x)) /
          ((3.0 / 20.0) * ((1.0 / 2.0) * sin(t) + 1) * cos(x) * cos(y) + 7.0 / 10.0);
  fx_out = fx;
  fy_out = fy;
}

struct MmsResult {
  double error = 0.0;  // relative L2 error of u against the exact field at t_end
  std::array<std::vector<double>, 2> u;
};

MmsResult run_mms(int n, double dt, double t_end) {
  wc::FvSetup s;
  s.cells = {n, n, 1};
  s.lower = {0.0, 0.0, 0.0};
  s.upper = {2.0 * kPi, 2.0 * kPi, 2.0 * kPi / n};
  s.sides.fill(wc::SideType::kPeriodic);
  s.density = kRho;
  s.viscosity = kMu;
  s.gravity = {0.0, 0.0, 0.0};
  s.convection = wc::ConvectionScheme::kCentral;
  s.pressure_tolerance = 1e-13;
  s.threads = 1;
  wc::FvSolver solver(s);
  const std::size_t nc = solver.cell_count();
  std::vector<double> eps(nc), beta(nc), f(3 * nc, 0.0);
  auto fill = [&](double t) {
    for (std::size_t c = 0; c < nc; ++c) {
      const auto x = solver.cell_centre(c);
      eps[c] = mms_eps(x[0], x[1], t);
      beta[c] = 50.0 * (1.0 - eps[c]);
      mms_source(x[0], x[1], t, f[3 * c], f[3 * c + 1]);
    }
  };
  fill(0.0);
  solver.set_gas_fraction(eps);
  solver.set_velocity(
      [](const wc::Point3& x, int d) { return d < 2 ? mms_u(d, x[0], x[1], 0.0) : 0.0; });
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 1; k <= steps; ++k) {
    fill(k * dt);  // eps, beta and f at the new time level (BDF2 is implicit in them)
    solver.step(dt, {.gas_fraction = eps, .drag_implicit = beta, .drag_explicit = f});
  }
  MmsResult r;
  double num = 0.0, den = 0.0;
  for (int d = 0; d < 2; ++d) {
    r.u[d] = solver.face_velocity(d);
    for (std::size_t q = 0; q < r.u[d].size(); ++q) {
      const auto x = solver.face_centre(d, q);
      if (x[d] > 2.0 * kPi - 1e-12) continue;  // the periodic copy of face 0
      const double ex = mms_u(d, x[0], x[1], steps * dt);
      num += (r.u[d][q] - ex) * (r.u[d][q] - ex);
      den += ex * ex;
    }
  }
  r.error = std::sqrt(num / den);
  return r;
}

}  // namespace

TEST(FvManufactured, VariableGasFractionSecondOrderInSpace) {
  // dt proportional to h (dt = 0.1 h, max |u| ~ 2.3 m/s: Courant ~ 0.4): the error is
  // O(h^2 + dt^2) = O(h^2). nu dt / h^2 = 0.05 x 0.1 / h <= 0.04 (explicit stress stable).
  const int grids[3] = {12, 24, 48};
  double e[3];
  for (int g = 0; g < 3; ++g) {
    const double h = 2.0 * kPi / grids[g];
    const double t_end = 0.6;
    const int steps = static_cast<int>(std::ceil(t_end / (0.1 * h)));
    e[g] = run_mms(grids[g], t_end / steps, t_end).error;
  }
  const double p1 = std::log2(e[0] / e[1]);
  const double p2 = std::log2(e[1] / e[2]);
  std::printf(
      "manufactured eps(x, t), drag, source: rel. L2 error N=12 %.3e N=24 %.3e N=48 %.3e; "
      "order in space %.3f %.3f\n",
      e[0], e[1], e[2], p1, p2);
  EXPECT_GE(p2, 1.9);  // issue 4 item 7
  EXPECT_GE(p1, 1.8);  // coarsest pair: 12 cells per period, not yet asymptotic
}

TEST(FvManufactured, VariableGasFractionSecondOrderInTime) {
  // Fixed grid, dt halved: the differences between successive solutions (self-
  // convergence, the spatial error cancels) shrink as dt^2.
  const int n = 32;
  const double t_end = 0.64;
  const double dts[4] = {0.08, 0.04, 0.02, 0.01};
  MmsResult r[4];
  for (int k = 0; k < 4; ++k) r[k] = run_mms(n, dts[k], t_end);
  double diff[3];
  for (int k = 0; k < 3; ++k) {
    double num = 0.0;
    for (int d = 0; d < 2; ++d) {
      for (std::size_t q = 0; q < r[k].u[d].size(); ++q) {
        num += (r[k].u[d][q] - r[k + 1].u[d][q]) * (r[k].u[d][q] - r[k + 1].u[d][q]);
      }
    }
    diff[k] = std::sqrt(num / static_cast<double>(r[k].u[0].size() + r[k].u[1].size()));
  }
  const double p1 = std::log2(diff[0] / diff[1]);
  const double p2 = std::log2(diff[1] / diff[2]);
  std::printf(
      "manufactured eps(x, t), time self-convergence (dt 0.08 .. 0.01): rms |du| %.3e %.3e %.3e; "
      "order in time %.3f %.3f (errors vs exact %.3e .. %.3e)\n",
      diff[0], diff[1], diff[2], p1, p2, r[0].error, r[3].error);
  EXPECT_GE(p2, 1.9);  // issue 4 item 7 (BDF2, first step BDF1 with an O(dt^2) local error)
  EXPECT_GE(p1, 1.8);
}

namespace {

// ---------------------------------------------------------------------------------------
// Laminar pipe flow: cells whose centre is further than R from the axis are solid
// (CylinderBlocking), periodic along z, driven by a body force G: u(r) = G (R^2 - r^2) / (4 nu).
struct PipeResult {
  double max_error = 0.0;   // max |u - exact| over the open cells / u_max
  double flow_error = 0.0;  // (Q - Q_exact) / Q_exact, Q_exact = pi G R^4 / (8 nu)
  double area_error = 0.0;  // (open cell area - pi R^2) / (pi R^2)
};

PipeResult run_pipe(int n) {
  const double R = 0.5, nu = 1.0, G = 16.0;  // u_max = G R^2 / (4 nu) = 1
  wc::FvSetup s;
  s.cells = {n, n, 1};
  s.lower = {-0.5, -0.5, 0.0};
  s.upper = {0.5, 0.5, 1.0 / n};
  s.sides = {wc::SideType::kWall, wc::SideType::kWall,     wc::SideType::kWall,
             wc::SideType::kWall, wc::SideType::kPeriodic, wc::SideType::kPeriodic};
  s.blocking = std::make_shared<wc::CylinderBlocking>(R, std::vector<wc::TubeShell>{});
  s.density = 1.0;
  s.viscosity = nu;
  s.gravity = {0.0, 0.0, G};
  s.convection = wc::ConvectionScheme::kCentral;
  s.threads = 1;
  wc::FvSolver solver(s);
  auto exact = [&](const wc::Point3& x) {
    return G * (R * R - x[0] * x[0] - x[1] * x[1]) / (4.0 * nu);
  };
  // Start from the exact profile: what remains to decay is the discretisation error, whose
  // slowest mode (rate 5.78 nu / R^2 = 23 1/s) falls below 1e-6 of it by t = 0.6 s.
  solver.set_velocity([&](const wc::Point3& x, int d) { return d == 2 ? exact(x) : 0.0; });
  while (solver.time() < 0.6) solver.advance(0.05);
  PipeResult r;
  const auto& w = solver.face_velocity(2);
  const double h = 1.0 / n;
  double q = 0.0, area = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (!solver.cell_open(solver.cell(i, j, 0))) continue;
      const std::size_t f = solver.face(2, i, j, 0);
      const auto x = solver.face_centre(2, f);
      r.max_error = std::max(r.max_error, std::abs(w[f] - exact(x)));
      q += w[f] * h * h;
      area += h * h;
    }
  }
  const double q_exact = kPi * G * R * R * R * R / (8.0 * nu);
  r.flow_error = (q - q_exact) / q_exact;
  r.area_error = (area - kPi * R * R) / (kPi * R * R);
  return r;
}

}  // namespace

TEST(FvPoiseuille, PipeThroughBlockedCells) {
  // A cell is solid when its centre is outside R. Where the no-slip stress meets the wall,
  // the true wall distance along the line to the neighbouring velocity point
  // (FvSetup::wall_distance_correction, BlockingGeometry::wall_fraction; also where the
  // circle comes before the box side) replaces the staircase's h/2, with that wall term
  // implicit. Measured max |u - exact| / u_max: 8 cells across 1.44 %, 16 cells 0.35 %
  // (second order); the plain staircase gave 7.6 % and 5.4 % (first order).
  const int grids[2] = {8, 16};
  PipeResult r[2];
  for (int g = 0; g < 2; ++g) {
    r[g] = run_pipe(grids[g]);
    std::printf(
        "pipe Poiseuille (staircase + wall distance), %2d cells across: max |u - exact| / u_max "
        "%.3e, flow rate error %+.3e, open area error %+.3e\n",
        grids[g], r[g].max_error, r[g].flow_error, r[g].area_error);
  }
  const double order = std::log2(r[0].max_error / r[1].max_error);
  std::printf("pipe Poiseuille: observed order %.2f\n", order);
  EXPECT_LT(r[1].max_error, 0.01);  // issue 4 item 7: within 1 % at modest resolution
  EXPECT_GE(order, 1.8);            // second order (the staircase alone: ~0.5-1)
}

TEST(FvPoiseuille, DISABLED_PipeResolutionStudy) {
  // Slow (64 cells: ~10 min): --gtest_also_run_disabled_tests --gtest_filter='*PipeResolution*'.
  for (const int n : {16, 32, 64}) {
    const auto r = run_pipe(n);
    std::printf(
        "pipe Poiseuille (staircase + wall distance), %2d cells across: max |u - exact| / u_max "
        "%.3e, flow rate "
        "error %+.3e, open area error %+.3e\n",
        n, r.max_error, r.flow_error, r.area_error);
  }
}
