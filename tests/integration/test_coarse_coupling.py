"""A coupling grid coarser than the fluid grid, through the real processes with fv (issue 5):
a fixed bed across a zero-thickness tube wall that cuts through coupling cells
(configs/coarse-coupling.yaml). For each mapping and each coarse weighting:
- solid volume: the gas fraction written on the fluid grid (gas.h5) holds exactly the
  pellets' volume, sum (1 - eps) V_cell = N pi d^3 / 6, to round-off (1e-12 relative: sums
  over 4,320 cells and 4,800 pellets in double precision);
- Newton's third law every output frame (exchange.csv): the drag on the pellets equals the
  momentum the gas gives up through the cell terms, to round-off (1e-12 relative);
- uniform weighting: every fluid cell of a coupling cell that no wall cuts has the same gas
  fraction (the coupling cell's), to round-off;
- the coupler reports the coarse grid in its log.
The per-particle rules (no share in a solid cell or across the tube wall, near the walls
and across the tube) are tested in coupler_tests (CoarseConservation), where each weight
can be seen; here the whole chain config -> coupler -> cfd-node -> output is checked."""
import csv
import math
import os

import h5py
import numpy as np

import harness as h

cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "coarse-coupling.yaml")
d, n = 1.75e-3, 20 * 20 * 12
vp_total = n * math.pi * d ** 3 / 6
vcell = (0.042 / 12) ** 2 * (0.105 / 30)
for mapping in ("pcm", "divided"):
    for weighting in ("uniform", "length_scale"):
        label = f"{mapping}, {weighting}"
        out = h.tmpdir("coarse")
        p = h.start_run(cfg, out, f"coupling.mapping={mapping}", f"coupling.coarse_weighting={weighting}")
        log, _ = p.communicate(timeout=300)
        if p.returncode != 0:
            print(log)
        h.check(p.returncode == 0, f"{label}: run exited 0")
        with open(os.path.join(out, "logs", "coupler.log")) as f:
            h.check("coupling grid 4 x 4 x 10 cells" in f.read(), f"{label}: coupler uses the 4 x 4 x 10 coupling grid")
        with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
            eps = f["fields/gas_fraction"][:]  # [T, nz, ny, nx]
        for t in range(eps.shape[0]):
            solid = ((1 - eps[t]) * vcell).sum()
            h.check(abs(solid - vp_total) < 1e-12 * vp_total,
                    f"{label}: frame {t}: solid volume {solid:.15e} = pellets {vp_total:.15e} m3")
        with open(os.path.join(out, "exchange.csv")) as f:
            rows = list(csv.DictReader(f))[1:]  # frame 0 precedes the first exchange
        worst = max(abs(float(r[f"drag_on_particles_{a}_N"]) - float(r[f"from_gas_{a}_N"]))
                    / max(abs(float(r["from_gas_z_N"])), 1e-300) for r in rows for a in "xyz")
        h.check(worst < 1e-12, f"{label}: third law to {worst:.1e} of the axial drag")
        if weighting == "uniform":
            # Coupling cells entirely inside or outside the tube's radius or height: one value.
            e = eps[-1].reshape(10, 3, 4, 3, 4, 3)  # [kz, fz, jy, fy, ix, fx]
            x = -0.021 + (np.arange(12) + 0.5) * 0.0035
            spread = 0.0
            for kz in range(10):
                for jy in range(4):
                    for ix in range(4):
                        r = np.hypot(*np.meshgrid(x[3 * ix:3 * ix + 3], x[3 * jy:3 * jy + 3]))
                        z = (3 * kz + np.arange(3) + 0.5) * 0.0035
                        cut = (r.min() < 0.008 < r.max()) and (z.min() < 0.08 and z.max() > 0.01)
                        if not cut:
                            block = e[kz, :, jy, :, ix, :]
                            spread = max(spread, block.max() - block.min())
            h.check(spread < 1e-12, f"{label}: uncut coupling cells have one gas fraction (spread {spread:.1e})")
