"""One 1.75 mm pellet through the real processes with the fv gas solver (issue 5): settling
in still air, and held in an upflow at its terminal velocity, within 1 % of the terminal
velocity of Schiller-Naumann drag (docs/models/gas.md, terminal velocity, reference computed here by bisection).

The self-induced gas velocity. The pellet's drag goes back into the gas of its own cell, so
the gas velocity the coupler interpolates at the pellet is not the undisturbed one. A
momentum balance of the cell bounds it: the force F = (rho_p - rho) V_p g = 4.1e-5 N,
against the momentum flux rho u h^2 through a cell of width h, disturbs u by at most
du ~ F / (rho u h^2): 4.8e-3 m/s (0.06 % of v_t) for h = 3 cm, 0.5 % for h = 1 cm, 2 % for
h = 5 mm (cell/d = 3). Incompressibility takes most of it up as pressure, so the measured
disturbance is smaller still (bench/run-coupled-verification.sh runs the cell-size sweep).
The cases here:
- still air and upflow in a column of single 0.1 m cells (cell/d = 57): there the
  cross-section has one cell, so continuity fixes the gas velocity to the inflow (0 or the
  inlet velocity) up to the displacement flow of the moving pellet (V_p v / A ~ 2e-5 m/s);
  the drag reaction shows up only as a pressure gradient, whose force on the pellet,
  V_p F / V_cell, is 6e-6 of F. The test checks that the gas velocity stays that small.
- upflow in a 3 x 3 cross-section of 3 cm cells (cell/d = 17), where the gas can move around
  the pellet: run twice, with coupling.feedback two_way and one_way, the difference of the
  gas velocity at the pellet is its self-induced error, measured; it must stay below the
  bound above. Here the no-slip duct walls make the centre-line gas 0.4 % faster than the
  mean, so the reference is the gas velocity at the pellet of the one_way run.

Tolerances: the issue's 1 %. The drag is held over a 2 ms coupling step, which lags but
does not change the steady state; the still-air pellet has settled to 0.01 % by 5 s
(relaxation time v_t / g = 0.8 s, faster near v_t because C_D falls with Re)."""
import math
import os
import sys

import harness as h

import h5py
import numpy as np


def terminal_velocity(d, rho_p, rho, mu, g=9.81):
    def excess(w):
        re = rho * d * w / mu
        cd = 24 / re * (1 + 0.15 * re ** 0.687) if re <= 1000 else 0.44
        return (rho_p - rho) * g * math.pi * d ** 3 / 6 - 0.5 * rho * cd * math.pi * d ** 2 / 4 * w * w
    lo, hi = 1e-6, 100.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


d, rho_p, rho, mu, g = 1.75e-3, 1500.0, 1.2041, 1.813e-5, 9.81
vt = terminal_velocity(d, rho_p, rho, mu)
h.check(abs(vt - 7.95) < 0.005, f"reference terminal velocity {vt:.5f} m/s matches docs/models/gas.md's 7.95")
cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "terminal-velocity-fv.yaml")


def run(label, *sets):
    out = h.tmpdir("tvfv")
    p = h.start_run(cfg, out, *sets)
    log, _ = p.communicate(timeout=600)
    if p.returncode != 0:
        print(log)
    h.check(p.returncode == 0, f"{label}: run exited 0")
    times, counts, offsets, vel, pos = h.read_h5(out)
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        u = f["fields/velocity"][-1]  # [nz, ny, nx, 3]
    return vel[:, 2], pos[:, 2], u


def gas_at(u, z, z0, hz):
    """w of the centre column at height z, linear between cell centres like the coupler."""
    col = u[:, u.shape[1] // 2, u.shape[2] // 2, 2]
    s = min(max((z - z0) / hz - 0.5, 0.0), len(col) - 1.0)
    k = min(int(s), len(col) - 2)
    return col[k] + (s - k) * (col[k + 1] - col[k])


def upflow_self_error(n, hz, height, z_pellet, end):
    """Two-way and one-way runs of the pellet in an upflow at v_t, cross-section n x n cells
    of width hz; returns (gas at the pellet two-way, one-way, pellet v_z two-way)."""
    side = n * hz
    sets = [f"grid.lower=[{-side / 2}, {-side / 2}, 0.0]", f"grid.upper=[{side / 2}, {side / 2}, {height}]",
            f"grid.cells=[{n}, {n}, {round(height / hz)}]",
            f"dem.insertion.lattice.origin=[0, 0, {z_pellet}]", f"run.end_time={end}",
            f"cfd.fv.inlet_1.flow_rate={vt * side * side * 3600}"]
    res = {}
    for fb in ("two_way", "one_way"):
        res[fb] = run(f"upflow {n}x{n} of {1000 * hz:g} mm, {fb}", *sets, f"coupling.feedback={fb}")
    vz2, z2, u2 = res["two_way"]
    _, _, u1 = res["one_way"]
    # Both gas fields at the two-way pellet's position.
    return gas_at(u2, z2[-1], 0.0, hz), gas_at(u1, z2[-1], 0.0, hz), vz2[-1]


def bound_of(hz):
    return (rho_p - rho) * math.pi * d ** 3 / 6 * g / (rho * vt * hz * hz) / vt


if len(sys.argv) > 1 and sys.argv[1] == "sweep":
    # Benchmark (bench/run-coupled-verification.sh): the self-induced error against the cell
    # size, the pellet at a cell centre, 0.3 s (the gas around the pellet is steady after
    # ~0.1 s; the pellet moves < 5 mm).
    rows = []
    for n, hz in ((3, 0.03), (5, 0.015), (9, 0.01), (11, 0.0075), (17, 0.005)):
        u2, u1, _ = upflow_self_error(n, hz, 0.6, (round(0.3 / hz) + 0.5) * hz, 0.3)
        rows.append((hz, hz / d, (u2 - u1) / vt, bound_of(hz)))
    print("cell h (mm), h/d, self-induced error (% of v_t), bound F/(rho u h^2) (% of v_t)")
    for hz, r, e, b in rows:
        print(f"{1000 * hz:.1f}, {r:.1f}, {100 * e:+.4f}, {100 * b:.3f}")
    sys.exit(0)

# 1. Still air: the pellet falls from rest.
vz, z, u = run("still air")
err = abs(-vz[-1] - vt) / vt
print(f"still air: v_z = {vz[-1]:.5f} m/s after {-z[-1] - 0.25:.1f} m, v_t = {vt:.5f}, "
      f"error {100 * err:.4f} %, largest gas speed {abs(u).max():.2e} m/s")
h.check(err < 0.01, "still air: settling velocity within 1 % of Schiller-Naumann")
h.check(abs(vz[-1] - vz[-11]) < 1e-3 * vt, "still air: settled (change < 0.1 % over 0.5 s)")
h.check(abs(u).max() < 1e-4 * vt, "still air: gas velocity stays at the displacement-flow level")

# 2. Upflow at v_t in the single-cell column: the pellet hovers.
area = 0.1 * 0.1
up = ["grid.lower=[-0.05, -0.05, 0.0]", "grid.upper=[0.05, 0.05, 2.0]", "grid.cells=[1, 1, 40]",
      "dem.insertion.lattice.origin=[0, 0, 1.0]", "run.end_time=3.0",
      f"cfd.fv.inlet_1.flow_rate={vt * area * 3600}"]
vz, z, u = run("upflow, one cell across", *up)
slip = gas_at(u, z[-1], 0.0, 0.05) - vz[-1]
print(f"upflow 1x1: pellet v_z = {vz[-1]:.2e} m/s at z = {z[-1]:.4f} m, slip {slip:.5f} m/s, "
      f"error {100 * abs(slip - vt) / vt:.4f} %")
h.check(abs(vz[-1]) < 0.01 * vt, "upflow 1x1: the pellet hovers (|v| < 1 % of v_t)")
h.check(abs(slip - vt) < 0.01 * vt, "upflow 1x1: slip within 1 % of Schiller-Naumann")

# 3. Upflow in a 3 x 3 cross-section of 3 cm cells, two-way against one-way coupling.
hz = 0.03
u2, u1, v2 = upflow_self_error(3, hz, 1.5, 0.765, 2.0)
self_err = (u2 - u1) / vt
bound = bound_of(hz)
slip = u2 - v2
print(f"upflow 3x3: gas at the pellet {u2:.5f} (two-way) vs {u1:.5f} m/s (one-way): self-induced "
      f"error {100 * self_err:+.4f} % of v_t (bound {100 * bound:.3f} %); pellet v_z {v2:+.5f}, "
      f"slip {slip:.5f}, error {100 * abs(slip - vt) / vt:.4f} %; against the one-way gas "
      f"{100 * abs(u1 - v2 - vt) / vt:.4f} %")
h.check(abs(self_err) < bound, "upflow 3x3: self-induced gas velocity error below its bound")
h.check(abs(u1 - v2 - vt) < 0.01 * vt,
        "upflow 3x3: slip against the undisturbed (one-way) gas within 1 % of Schiller-Naumann")
