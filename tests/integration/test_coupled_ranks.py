"""The coupled DEM over MPI ranks (docs/parallel-dem.md, coupled; issue 20): `wurster run`
with dem.ranks N starts dem-node under mpirun, every rank exchanges its own particles with
the coupler, and the run must give exactly the run of one dem-node process with
dem.neighbor.sort_interval 0 (particles in id order, the order the ranks keep): every frame
of particles.h5 and gas.h5 and every byte of exchange.csv bitwise equal, with particles
crossing between the ranks during the run (dem-node's log counts them). Bitwise, tolerance
0, because nothing is summed in another order: the coupler maps and computes on the ranks'
particles merged in increasing id, which is the one process's order, and the ranks' DEM is
bitwise the one process's (test integration.dem_ranks); the forces of a particle that
migrates within a coupling step travel with it. A restart from the ranked run's checkpoint
(step 20 of 40) must again give those outputs bitwise.

The default one-process run (sort_interval 20, cell order) sums the same forces in another
order; it is compared too, at the first frame only (2 ms, 4 coupling steps): the last-bit
differences pass through the fv pressure solve, which converges to its tolerance (1e-8),
and the contacts amplify them (measured 1.6e-9 m and 4.7e-6 m/s at 2 ms, 4e-5 m and 0.06
m/s at 20 ms); bound 1e-6 m and 1e-3 m/s, three orders above the measured, three below
the pellets' size and speed.

Usage: test_coupled_ranks.py [RANKS...] (default 2). Exit 77 (skipped) without mpirun."""
import os
import re
import shutil
import sys

import numpy as np

import harness as h

if shutil.which("mpirun") is None:
    print("SKIP: mpirun not found (Debian package openmpi-bin)")
    sys.exit(77)
import h5py

counts = [int(a) for a in sys.argv[1:]] or [2]
cfg = h.test_config("coupled-ranks.yaml")


def run(name, *sets, out=None):
    restart = out is not None  # continue the run in `out` from its last checkpoint
    if out is None:
        out = h.tmpdir(f"coupled-ranks-{name}")
    p = h.start_run(cfg, out, *sets, restart=restart)
    log, _ = p.communicate(timeout=900)
    print(f"--- {name}:", log[-1500:])
    h.check(p.returncode == 0, f"{name}: run exited 0 (got {p.returncode})")
    return out


def frames(out):
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        result = []
        for o, c in zip(f["frames/offset"][:], f["frames/count"][:]):
            ids = f["particles/id"][o:o + c]
            k = np.argsort(ids, kind="stable")
            result.append((ids[k], f["particles/position"][o:o + c][k],
                           f["particles/velocity"][o:o + c][k]))
        return result


def datasets(out, stem):
    found = {}
    with h5py.File(os.path.join(out, stem + ".h5"), "r") as f:
        f.visititems(lambda n, o: found.__setitem__(n, o[()])
                     if isinstance(o, h5py.Dataset) else None)
    return found


ref_out = run("one-process", "dem.ranks=1", "dem.neighbor.sort_interval=0")
ref = frames(ref_out)
h.check(len(ref) == 11 and len(ref[0][0]) == 600, f"the reference: 11 frames of 600 pellets")
with open(os.path.join(ref_out, "exchange.csv"), "rb") as f:
    ref_exchange = f.read()
ref_gas = datasets(ref_out, "gas")

cell_order = frames(run("one-process-cell-order", "dem.ranks=1"))
dx = float(np.abs(ref[1][1] - cell_order[1][1]).max())
dv = float(np.abs(ref[1][2] - cell_order[1][2]).max())
h.check(np.array_equal(ref[1][0], cell_order[1][0]) and dx < 1e-6 and dv < 1e-3,
        f"2 ms: the one process in cell order agrees with id order ({dx:.2e} m < 1e-6 m, "
        f"{dv:.2e} m/s < 1e-3 m/s)")

def same_as_reference(out, n, what):
    got = frames(out)
    h.check(len(got) == len(ref), f"{n} ranks: {len(got)} frames, the reference {len(ref)}")
    for k, (a, b) in enumerate(zip(ref, got)):
        dx = float(np.abs(a[1] - b[1]).max()) if len(a[0]) == len(b[0]) else float("inf")
        dv = float(np.abs(a[2] - b[2]).max()) if len(a[0]) == len(b[0]) else float("inf")
        h.check(np.array_equal(a[0], b[0]) and dx == 0.0 and dv == 0.0,
                f"{n} ranks{what}, frame {k}: the same 600 ids, positions and velocities "
                f"bitwise those of one process (largest differences {dx:.3e} m, {dv:.3e} m/s)")
    gas = datasets(out, "gas")
    for name in sorted(ref_gas):
        h.check(name in gas and np.array_equal(ref_gas[name], gas[name]),
                f"{n} ranks{what}: gas.h5 {name} bitwise the one process's")
    with open(os.path.join(out, "exchange.csv"), "rb") as f:
        h.check(f.read() == ref_exchange, f"{n} ranks{what}: exchange.csv byte for byte")


for n in counts:
    # A checkpoint at 10 ms (step 20): writing it changes nothing computed.
    out = run(f"{n}-ranks", f"dem.ranks={n}", "run.checkpoint_interval=0.01")
    same_as_reference(out, n, "")
    with open(os.path.join(out, "logs", "dem-node.log")) as f:
        log = f.read()
    lines = re.findall(r"\[dem-node rank (\d+)\].*this rank sent (\d+) particles to another "
                       r"rank after the first build", log)
    h.check(sorted(int(r) for r, _ in lines) == list(range(n)),
            f"{n} ranks: every rank served the run ({len(lines)} summaries)")
    crossed = sum(int(c) for _, c in lines)
    h.check(crossed > 0, f"{n} ranks: {crossed} particles changed rank during the run")
    with open(os.path.join(out, "logs", "coupler.log")) as f:
        coupler_log = f.read()
    h.check(all(f"rank {r} of {n}" in coupler_log for r in range(n)),
            f"{n} ranks: the coupler connected each rank itself")
    # Restart from that checkpoint (the ranks' state gathered on rank 0 into one dem.state,
    # read by every rank and divided anew): steps 20-40 again, bitwise the same.
    h.check(os.path.isdir(os.path.join(out, "checkpoints", "step-000000000020")),
            f"{n} ranks: the checkpoint of step 20 was written")
    run(f"{n}-ranks-restart", f"dem.ranks={n}", "run.checkpoint_interval=0.01", out=out)
    same_as_reference(out, n, ", restarted at step 20")
print("coupled ranks: OK")
