"""Pellet energy through the real processes (issue 15 item 1), in both coupling schemes.

The quickstart's half-scale coater (flat distributor, cone wall, fv grid with the cells
outside the vessel solid) with nine pellets resting on the distributor in hot air (60 degC,
a weak flow that moves nothing). Four of them sit where the cone wall meets the
distributor, in grid cells whose centres lie outside the vessel (solid cells): before the
fix their shares went into those cells, where cfd-node solves no gas and reported an
exchange temperature of 0 K, and they cooled as if in 0 K air (the quickstart's dry
pellets at 213 K). The pellets get Nu = Sh = 2 (Ranz-Marshall with coefficient 0, at rest)
and a low core heat capacity, so that they relax within the run.

1. Dry pellets (no liquid, no spray): each pellet's temperature follows the lumped
   capacity solution, C dT/dt = h A (T_g(t) - T), h = 2 k(T_f) / d, with T_g the
   temperature of the gas cell it is mapped to (gas.h5), integrated from frame to frame.
2. Wet pellets (stage 1 water film): no pellet ever goes below the model's wet bulb of the
   gas of its cell by more than 0.5 K, and they get within 1.5 K of it (the test is not
   vacuous: they start 0.6 K above it; without evaporation they would warm by ~9 K).
3. Both runs close their energy balance (balances.csv, global residual).

Usage: test_pellet_energy.py [sequential|parallel ...] (default both)."""
import csv
import math
import os
import sys

import h5py
import numpy as np

import harness as h
from psychro import k_air, wet_bulb

CONFIG = """
run: {{name: pellet-energy, end_time: {end}, coupling_dt: 1.0e-3, output_interval: 0.02,
      scheme: {scheme}}}
gas: {{density: 1.0595, viscosity: 1.999e-5, conductivity: 0.0288, heat_capacity: 1007.0}}
geometry:
  vessel: strea1
  strea1: {{distributor: flat, closed_top: true, d_e: 0.125, d_t: 0.025, d_c: 0.057,
            d_i: 0.006, d_n: 0.003, h_e: 0.0633, h_c: 0.110, h_0: 0.010, h_t: 0.075,
            h_p: 0.015}}
  spray_cone: {{height: 0.025}}
grid: {{lower: [-0.0625, -0.0625, 0.0], upper: [0.0625, 0.0625, 0.1833], cells: [15, 15, 22]}}
dem:
  substeps: 30
  insertion:
    model: lattice
    lattice: {{count: [3, 3, 1], origin: [-0.0224, -0.0138, 0.0016],
              spacing: [0.0224, 0.0138, 0.003]}}
  particle: {{diameter: 3.0e-3, density: 1500.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3}}
cfd:
  backend: fv
  fv:
    temperature: 333.15
    inlet_temperature: 333.15
    inlet_1: {{flow_rate: 0.5, inner_radius: 0.0, outer_radius: 0.0125}}
    inlet_2: {{flow_rate: 1.0, inner_radius: 0.0125, outer_radius: 0.0285}}
coupling: {{drag: {{model: gidaspow}}}}
drying:
  enabled: true
  model: film
  initial_temperature: {t0}
  heat_capacity: {c_core}
  film: {{solvent: water, initial_liquid: {liquid}, transfer: ranz_marshall,
          ranz_marshall: {{coefficient: 0.0}}}}
"""
D, RHO_P = 3.0e-3, 1500.0
C_CORE = 20.0        # J/(kg K): tau = C / (h A) ~ 0.8 s for the dry pellet
C_LIQ = 4186.0       # J/(kg K), water (drying-node's liquid heat capacity)
LO = np.array([-0.0625, -0.0625, 0.0])
H = (np.array([0.0625, 0.0625, 0.1833]) - LO) / np.array([15, 15, 22])
def cells_of(pos):
    idx = np.floor((pos - LO) / H).astype(int)
    return idx[:, 0], idx[:, 1], idx[:, 2]


def exchange_cells(pos, is_open):
    """The gas cell each pellet exchanges with (pcm): its own cell, or for a pellet in a
    solid cell the open cell with the centre nearest to it within two cells (the coupler's
    redirect_solid_shares). `is_open`: gas.h5's /blocked == 0."""
    i, j, k = cells_of(pos)
    out = []
    for n in range(len(pos)):
        if is_open[k[n], j[n], i[n]]:
            out.append((i[n], j[n], k[n]))
            continue
        best = None
        for dk in range(-2, 3):
            for dj in range(-2, 3):
                for di in range(-2, 3):
                    c = (i[n] + di, j[n] + dj, k[n] + dk)
                    if min(c) < 0 or c[0] >= 15 or c[1] >= 15 or c[2] >= 22:
                        continue
                    if not is_open[c[2], c[1], c[0]]:
                        continue
                    centre = LO + (np.array(c) + 0.5) * H
                    d2 = float(np.sum((centre - pos[n]) ** 2))
                    if best is None or d2 < best[0]:
                        best = (d2, c)
        h.check(best is not None, f"pellet {n}: an open cell near its solid cell")
        out.append(best[1])
    return out


def write_case(scheme, end, t0, liquid):
    tmp = h.tmpdir(f"pellet-energy-{scheme}")
    cfg = os.path.join(tmp, "case.yaml")
    with open(cfg, "w") as f:
        f.write(CONFIG.format(scheme=scheme, end=end, t0=t0, c_core=C_CORE, liquid=liquid))
    return cfg, os.path.join(tmp, "run")


def run(scheme, end, t0, liquid):
    cfg, out = write_case(scheme, end, t0, liquid)
    p = h.start_run(cfg, out)
    log, _ = p.communicate(timeout=600)
    if p.returncode != 0:
        print(log[-3000:])
    h.check(p.returncode == 0, f"{scheme} run (liquid {liquid}) exited 0")
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        t = f["frames/time"][:]
        off, cnt = f["frames/offset"][:], f["frames/count"][:]
        ids = [f["particles/id"][o:o + c] for o, c in zip(off, cnt)]
        pos = [f["particles/position"][o:o + c] for o, c in zip(off, cnt)]
        temp = [f["particles/temperature"][o:o + c] for o, c in zip(off, cnt)]
        liq = [f["particles/liquid_mass"][o:o + c] for o, c in zip(off, cnt)]
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        tg = f["fields/temperature"][:]
        yg = f["fields/vapour_fraction"][:]
        is_open = f["blocked"][:] == 0
    for k in range(len(t)):
        order = np.argsort(ids[k])
        ids[k], pos[k], temp[k], liq[k] = ids[k][order], pos[k][order], temp[k][order], liq[k][order]
    with open(os.path.join(out, "balances.csv")) as f:
        last = list(csv.DictReader(f))[-1]
    return t, pos, temp, liq, tg, yg, is_open, last


def check_balance(last, what):
    res = float(last["global_energy_residual_J"])
    scale = abs(float(last["pellet_enthalpy_J"]) - float(last["pellet_initial_enthalpy_J"])) + abs(
        float(last["gas_exchange_heat_J"]))
    # The exchange is exactly conservative (the particles' amounts sum to the cells', see
    # HeatExchange.ParticleAmountsSumToTheCellAmounts): round-off of the sums, 1e-9 relative.
    h.check(abs(res) <= 1e-9 * max(scale, 1e-12) + 1e-12,
            f"{what}: energy residual {res:.3e} J against {scale:.3e} J exchanged")


def dry(scheme):
    t0 = 293.15
    t, pos, temp, _, tg, _, is_open, last = run(scheme, 1.0, t0, 0.0)
    n = len(temp[0])
    h.check(n == 9, f"9 pellets ({n})")
    m = RHO_P * math.pi * D ** 3 / 6
    cap = m * C_CORE
    area = math.pi * D * D
    cells = [exchange_cells(pos[k], is_open) for k in range(len(t))]
    solid_start = sum(1 for n in range(9) if not is_open[tuple(np.array(cells_of(pos[0][n:n + 1]))[::-1, 0])])
    h.check(solid_start == 4, f"4 pellets start in solid cells ({solid_start})")
    worst = 0.0
    for i in range(n):
        tp = t0
        for k in range(1, len(t)):
            # The gas of the pellet's cell over the frame interval (trapezoid of the two
            # frames); the exact solution of the linear ODE over the interval with h at the
            # film temperature of its start.
            ci, cj = cells[k - 1][i], cells[k][i]
            g = 0.5 * (tg[k - 1][ci[2], ci[1], ci[0]] + tg[k][cj[2], cj[1], cj[0]])
            hh = 2.0 * k_air(0.5 * (tp + g)) / D
            tau = cap / (hh * area)
            tp = g + (tp - g) * math.exp(-(t[k] - t[k - 1]) / tau)
        got = temp[-1][i]
        # Relative to the change (T - T0 ~ 30 K): the frame-interval trapezoid of T_g and the
        # frozen film temperature over 20 ms are good to ~1e-3 of it; 1 % leaves margin.
        err = abs(got - tp) / abs(tp - t0)
        worst = max(worst, err)
        h.check(err < 0.01, f"{scheme}: dry pellet {i} at {pos[-1][i]} ends at {got:.3f} K, "
                f"lumped solution {tp:.3f} K (error {100 * err:.2f} % of the change)")
    h.check(temp[-1].max() <= 333.15 + 1e-9, f"{scheme}: no dry pellet above the gas temperature")
    check_balance(last, f"{scheme} dry")
    print(f"{scheme}: dry pellets follow the lumped solution within {100 * worst:.3f} % "
          f"(T from {t0} to {temp[-1].min():.2f}-{temp[-1].max():.2f} K)")


def wet(scheme):
    wb0 = wet_bulb(333.15, 0.0)
    t0 = round(wb0 + 0.6, 2)
    t, pos, temp, liq, tg, yg, is_open, last = run(scheme, 0.6, t0, 0.01)
    worst = 1e9
    for k in range(len(t)):
        cells = exchange_cells(pos[k], is_open)
        for i in range(len(temp[k])):
            if liq[k][i] <= 0:
                continue
            c = cells[i]
            wb = wet_bulb(tg[k][c[2], c[1], c[0]], yg[k][c[2], c[1], c[0]])
            worst = min(worst, temp[k][i] - wb)
            h.check(temp[k][i] >= wb - 0.5, f"{scheme}: wet pellet {i} at t = {t[k]:.2f} s: "
                    f"{temp[k][i]:.3f} K, wet bulb of its gas {wb:.3f} K")
    h.check(np.all(liq[-1] > 0), f"{scheme}: the pellets are still wet at the end")
    gap = temp[-1] - wb0
    h.check(gap.max() < 1.5, f"{scheme}: wet pellets approach the wet bulb {wb0:.2f} K "
            f"(end {temp[-1].min():.2f}-{temp[-1].max():.2f} K)")
    check_balance(last, f"{scheme} wet")
    print(f"{scheme}: wet pellets stay above the wet bulb (closest {worst:+.3f} K), end "
          f"{temp[-1].min():.2f}-{temp[-1].max():.2f} K, wet bulb {wb0:.2f} K")


def strictness():
    """The run-time check itself: with a tolerance below round-off (1e-15 of the throughput)
    the balances' round-off residuals fail it. Strict: the run stops with an error naming
    the balance and the frame. Not strict: the run finishes and run.log has the warning."""
    cfg, out = write_case("sequential", 0.1, 293.15, 0.01)
    p = h.start_run(cfg, out, "run.balance_tolerance=1e-15")
    log, _ = p.communicate(timeout=300)
    h.check(p.returncode == 1, f"strict: a balance beyond its tolerance fails the run ({p.returncode})")
    with open(os.path.join(out, "run.log")) as f:
        text = f.read()
    h.check("balance does not close at frame" in text and "run.strict_balances" in text,
            "strict: run.log names the balance and the frame:\n" + text[-600:])
    p = h.start_run(cfg, out, "run.balance_tolerance=1e-15", "run.strict_balances=false")
    log, _ = p.communicate(timeout=300)
    h.check(p.returncode == 0, f"not strict: the run finishes ({p.returncode})")
    with open(os.path.join(out, "run.log")) as f:
        text = f.read()
    h.check("warning: " in text and "balance does not close at frame" in text,
            "not strict: run.log has the warning")


schemes = sys.argv[1:] or ["sequential", "parallel"]
for s in schemes:
    dry(s)
    wet(s)
if not sys.argv[1:]:
    strictness()
