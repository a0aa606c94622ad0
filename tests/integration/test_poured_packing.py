"""A poured monodisperse bed settles to a random packing (issue 3 item 7: solids fraction
0.58-0.64, between random loose packing of frictional spheres, about 0.55-0.60, and random
close packing, 0.64; Scott & Kilgour 1969, Onoda & Liniger 1990).
tests/integration/configs/poured-bed.yaml: 3,500 spheres of 2 mm poured into a 32 mm box and
settled by dem-node --standalone (0.5 s). The solids fraction is measured as the occupied
share of a fine point lattice (D/20 spacing, 2.6 million points) over the interior: 3
diameters from the side walls, the floor and the bed surface, where the wall layering has
decayed (the first layers against a flat wall order and would bias the fraction).
Measured: 0.608 (centre counting gives 0.605). The bed must also be at rest: the fastest
pellet below 1 cm/s (it would still be compacting otherwise)."""
import os
import subprocess

import h5py
import numpy as np

import harness as h

out = h.tmpdir("packing")
p = subprocess.run([h.exe("dem-node"), "--standalone", h.test_config("poured-bed.yaml"),
                    "--output", out], capture_output=True, text=True, timeout=600)
print(p.stdout[-1500:], p.stderr[-1500:])
h.check(p.returncode == 0, "dem-node --standalone exited 0")
with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
    off, cnt = f["frames/offset"][-1], f["frames/count"][-1]
    pos = f["particles/position"][off:off + cnt]
    vel = f["particles/velocity"][off:off + cnt]
    dia = f["particles/diameter"][off:off + cnt]
h.check(cnt == 3500, f"all 3500 pellets in the last frame (got {cnt})")
vmax = float(np.sqrt((vel ** 2).sum(axis=1)).max())
h.check(vmax < 0.01, f"the bed is at rest: fastest pellet {vmax:.2e} m/s < 1 cm/s")
D = float(dia.max())
r = 0.5 * dia
# Bed surface: the top of the highest 2 % of the pellets (a few loose ones on top of the bed
# do not count).
surface = float(np.sort(pos[:, 2] + r)[-int(0.02 * cnt)])
half = 0.016
lo = np.array([-half + 3 * D, -half + 3 * D, 3 * D])
hi = np.array([half - 3 * D, half - 3 * D, surface - 3 * D])
h.check(hi[2] - lo[2] > 3 * D, f"the bed ({surface * 1e3:.1f} mm) leaves an interior of "
        f"{(hi[2] - lo[2]) / D:.1f} diameters")
step = D / 20
n = np.ceil((hi - lo) / step).astype(int)
occ = np.zeros(n, dtype=bool)
axes = [lo[k] + (np.arange(n[k]) + 0.5) * step for k in range(3)]
for c, ri in zip(pos, r):
    a = np.maximum(((c - ri - lo) / step).astype(int), 0)
    b = np.minimum(((c + ri - lo) / step).astype(int) + 1, n)
    if np.any(b <= a):
        continue
    X, Y, Z = np.meshgrid(axes[0][a[0]:b[0]] - c[0], axes[1][a[1]:b[1]] - c[1],
                          axes[2][a[2]:b[2]] - c[2], indexing="ij")
    occ[a[0]:b[0], a[1]:b[1], a[2]:b[2]] |= X * X + Y * Y + Z * Z < ri * ri
phi = float(occ.mean())
# Point sampling error: the lattice resolves a sphere to about 0.3 % in volume (D/20), far
# inside the 0.58-0.64 window of the issue.
h.check(0.58 <= phi <= 0.64, f"interior solids fraction {phi:.4f} within 0.58-0.64")
