#!/usr/bin/env python3
"""Tube figures of a STREA-1 run directory (bench/run-distributor-split.sh), per output frame:
pellets in the tube (r < D_t/2 = 25 mm, H_p = 15 mm < z < H_p + H_t = 165 mm), the tube's
axial solids flux (sum of m v_z over those pellets / H_t, kg/s), the gas speed on the axis at
mid-tube height (mean |u| of the 4 cells around the axis in the layer holding z = 90 mm) and
the gas flow up through that layer inside and outside r = 25 mm (eps u_z over the cells).
Means over t >= MEAN_FROM (default 0.05 s). Assumes the run-02 grid (32 x 32 x 51 cells over
[-0.125, 0.125]^2 x [0, 0.4] m) and monodisperse 1.749 mm pellets of 1500 kg/m3.
Usage: distributor-split-metrics.py RUN_DIR [MEAN_FROM]"""
import sys

import h5py
import numpy as np

run = sys.argv[1]
mean_from = float(sys.argv[2]) if len(sys.argv) > 2 else 0.05
f = h5py.File(f"{run}/particles.h5", "r", swmr=True)
g = h5py.File(f"{run}/gas.h5", "r", swmr=True)
t = f["frames/time"][:]
off = f["frames/offset"][:]
cnt = f["frames/count"][:]
m = 1500.0 * np.pi / 6 * 1.749e-3**3
rt, z0, z1 = 0.025, 0.015, 0.165
u = g["fields/velocity"]
eps = g["fields/gas_fraction"]
tg = g["frames/time"][:]
h = 0.25 / 32
k = int(0.09 / (0.4 / 51))
xc = -0.125 + (np.arange(32) + 0.5) * h
X, Y = np.meshgrid(xc, xc, indexing="xy")
R = np.hypot(X, Y)
rows = []
for i in range(len(t)):
    p = f["particles/position"][off[i]:off[i] + cnt[i]]
    v = f["particles/velocity"][off[i]:off[i] + cnt[i]]
    r = np.hypot(p[:, 0], p[:, 1])
    inside = (r < rt) & (p[:, 2] > z0) & (p[:, 2] < z1)
    n = int(inside.sum())
    flux = m * v[inside, 2].sum() / (z1 - z0)
    j = int(np.argmin(abs(tg - t[i])))
    speed = np.linalg.norm(u[j, k, 15:17, 15:17, :], axis=-1).mean()
    w = eps[j, k] * u[j, k, :, :, 2]
    qt = w[R < rt].sum() * h * h * 3600
    qa = w[R >= rt].sum() * h * h * 3600
    rows.append((t[i], n, flux, speed, qt, qa))
    print(f"t = {t[i]:.3f} s: {n:6d} pellets in the tube, solids flux {flux * 1e3:8.2f} g/s, "
          f"gas on the axis {speed:.3f} m/s, gas up the tube {qt:.2f} m3/h, outside {qa:.2f} m3/h")
a = np.array(rows)
sel = a[:, 0] >= mean_from - 1e-9
if sel.any():
    print(f"mean over t = {mean_from:.2f}..{a[-1, 0]:.2f} s: {a[sel, 1].mean():.0f} pellets, "
          f"{a[sel, 2].mean() * 1e3:.1f} g/s, {a[sel, 3].mean():.3f} m/s on the axis, "
          f"{a[sel, 4].mean():.2f} m3/h up the tube")
