"""The standalone DEM over MPI ranks agrees with one process (issue 20, point 1;
docs/parallel-dem.md). tests/integration/configs/dem-ranks.yaml: 3,000 spheres of 1.5 and
2 mm thrown into a box, tangential and rolling springs, 20 ms (2,000 steps). One process
with dem.neighbor.sort_interval 0 (particles in id order, as every rank keeps them) is the
reference; mpirun -np 1, 2 and 4 (4 oversubscribed on 2 cores) must give every output
frame bitwise: tolerance 0, because each rank sums the same forces in the same order as
the reference (the design's claim, which this checks); a last-bit difference anywhere (a
spring left behind at a migration, a missing ghost, another summation order) grows through
the contacts over 2,000 steps far past zero. The default one-process run (cell order)
agrees to round-off. Also: the particle count and ids conserved in every frame, and
particles and springs crossed slab boundaries after the first build (the halo's counts in
the log), and the dem_state.h5 gathered from 2 and 4 ranks is the one process's. Exit 77
(skipped) when mpirun is not installed."""
import os
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np

import harness as h

mpirun = shutil.which("mpirun")
if mpirun is None:
    print("SKIP: mpirun not found (Debian package openmpi-bin)")
    sys.exit(77)

cfg = h.test_config("dem-ranks.yaml")
base = h.tmpdir("dem-ranks")


def run(name, ranks, *sets):
    out = os.path.join(base, name)
    cmd = [h.exe("dem-node"), "--standalone", cfg, "--output", out]
    for s in sets:
        cmd += ["--set", s]
    if ranks:
        # harness.py: how the rank tests start ranks (dem-node: sleeping, not yielding)
        cmd = h.mpirun_prefix(ranks, yield_when_idle=False) + cmd
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    print(f"--- {name}:", p.stdout[-1200:], p.stderr[-1200:])
    h.check(p.returncode == 0, f"{name}: dem-node exited 0 (got {p.returncode})")
    return out, p.stdout


def frames(out):
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        result = []
        for o, c in zip(f["frames/offset"][:], f["frames/count"][:]):
            ids = f["particles/id"][o:o + c]
            k = np.argsort(ids, kind="stable")
            result.append((ids[k], f["particles/position"][o:o + c][k],
                           f["particles/velocity"][o:o + c][k]))
        return result


def state_datasets(out):
    found = {}
    with h5py.File(os.path.join(out, "dem_state.h5"), "r") as f:
        f.visititems(lambda n, o: found.__setitem__(n, o[()])
                     if isinstance(o, h5py.Dataset) else None)
    return found


ref_out, _ = run("one-process", 0, "dem.neighbor.sort_interval=0", "dem.write_state=true")
ref = frames(ref_out)
h.check(len(ref) == 3, f"the reference has 3 frames (0, 10, 20 ms), got {len(ref)}")
n = len(ref[0][0])
h.check(n == 3000 and len(np.unique(ref[0][0])) == n, f"3000 distinct pellets (got {n})")
# The default one-process run reorders its particles by cell every 20 builds
# (dem.neighbor.sort_interval 20): the same forces summed in another order, so it agrees
# with the reference to round-off that the contacts amplify. Measured on this case: 2e-15 m
# and 7e-12 m/s at 10 ms, 1.2e-11 m and 7.6e-8 m/s at 20 ms (about 1e4-fold per 10 ms).
# Bounds 1e-9 m and 1e-5 m/s: a hundred times that growth, still 6 orders below the
# diameters (mm) and 5 below the speeds (1 m/s) of the flow.
sorted_out, _ = run("one-process-sorted", 0)
for k, (a, b) in enumerate(zip(ref, frames(sorted_out))):
    dx = float(np.abs(a[1] - b[1]).max())
    dv = float(np.abs(a[2] - b[2]).max())
    h.check(np.array_equal(a[0], b[0]) and dx < 1e-9 and dv < 1e-5,
            f"frame {k}: one process in cell order agrees to round-off with id order "
            f"({dx:.2e} m < 1e-9 m, {dv:.2e} m/s < 1e-5 m/s)")
for ranks in (1, 2, 4):
    # One rank is the one-process path: with the reference's settings it must be the
    # reference; more ranks keep id order themselves (they say so) with the config as is.
    sets = ("dem.neighbor.sort_interval=0",) if ranks == 1 else ("dem.write_state=true",)
    out, log = run(f"ranks-{ranks}", ranks, *sets)
    got = frames(out)
    h.check(len(got) == len(ref), f"{ranks} ranks: {len(got)} frames, the reference {len(ref)}")
    for k, (a, b) in enumerate(zip(ref, got)):
        h.check(len(b[0]) == n and np.array_equal(a[0], b[0]),
                f"{ranks} ranks, frame {k}: the same {n} ids (got {len(b[0])})")
        dx = float(np.abs(a[1] - b[1]).max())
        dv = float(np.abs(a[2] - b[2]).max())
        h.check(dx == 0.0 and dv == 0.0,
                f"{ranks} ranks, frame {k}: positions and velocities bitwise those of one "
                f"process (largest differences {dx:.3e} m, {dv:.3e} m/s)")
    if ranks > 1:
        # The state file gathered on rank 0 (particles, forces, the springs of every pair and
        # wall contact) is the one process's, but for the positions at the last build,
        # which the ranks do not gather (docs/parallel-dem.md).
        a, b = state_datasets(ref_out), state_datasets(out)
        for name in sorted(a):
            if name.endswith("position_at_build"):
                continue
            h.check(name in b and np.shape(a[name]) == np.shape(b[name]) and
                    np.array_equal(a[name], b[name]),
                    f"{ranks} ranks: dem_state.h5 {name} {np.shape(a[name])} bitwise the one "
                    f"process's")
        m = re.search(r"migrated \S+ particles \((\S+) after the first build, with (\S+) springs\)"
                      r".*springs carried (\S+),", log)
        h.check(m is not None, f"{ranks} ranks: the halo's counts are in the log")
        crossed, springs_crossed, carried = (float(x) for x in m.groups())
        h.check(crossed > 0 and springs_crossed > 0,
                f"{ranks} ranks: {crossed:.0f} particles crossed a slab boundary after the "
                f"first build, with {springs_crossed:.0f} contact springs")
        h.check(carried > 0, f"{ranks} ranks: {carried:.0f} springs carried in all")
print("dem ranks: OK")
