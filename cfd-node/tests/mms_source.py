#!/usr/bin/env python3
"""Generates the momentum source of the manufactured solution in fv_mms_tests.cpp.

Volume-averaged equations (docs/models/gas.md, fv_solver.hpp):
  d(eps)/dt + div(eps u) = 0
  rho [d(eps u)/dt + div(eps u u)] = -eps grad p + div(eps tau) - beta u + f,
  tau = mu (grad u + grad u^T)
Manufactured fields on the periodic square [0, 2 pi]^2 (2D, u_z = 0):
  eps = 0.7 + A cos x cos y g(t),  g = 1 + sin(t)/2,  A = 0.15 (0.475 .. 0.925)
  U = eps u = F(t) (sin x cos y, -cos x sin y) - (A g'/2) (sin x cos y, cos x sin y),
      F = cos(t/2); the second part is the potential flow that carries d(eps)/dt:
      div U = -A g' cos x cos y = -d(eps)/dt.
  p = 0.3 sin x cos y (1 + t),  beta = B (1 - eps),  B = 50
f is whatever closes the momentum equation. Run: python3 mms_source.py (needs sympy).
"""
import sympy as sp

x, y, t, rho, mu = sp.symbols("x y t rho mu")
A, B = sp.Rational(15, 100), 50
g = 1 + sp.sin(t) / 2
eps = sp.Rational(7, 10) + A * sp.cos(x) * sp.cos(y) * g
F = sp.cos(t / 2)
gp = sp.diff(g, t)
U = [F * sp.sin(x) * sp.cos(y) - A * gp / 2 * sp.sin(x) * sp.cos(y),
     -F * sp.cos(x) * sp.sin(y) - A * gp / 2 * sp.cos(x) * sp.sin(y)]
assert sp.simplify(sp.diff(eps, t) + sp.diff(U[0], x) + sp.diff(U[1], y)) == 0
u = [U[0] / eps, U[1] / eps]
p = sp.Rational(3, 10) * sp.sin(x) * sp.cos(y) * (1 + t)
beta = B * (1 - eps)
X = [x, y]
f = []
for i in range(2):
    conv = sp.diff(U[i], t) + sum(sp.diff(U[j] * u[i], X[j]) for j in range(2))
    tau = [mu * (sp.diff(u[i], X[j]) + sp.diff(u[j], X[i])) for j in range(2)]
    visc = sum(sp.diff(eps * tau[j], X[j]) for j in range(2))
    f.append(rho * conv + eps * sp.diff(p, X[i]) - visc + beta * u[i])
for name, e in (("fx", f[0]), ("fy", f[1])):
    print(f"  const double {name} = {sp.ccode(e)};")
