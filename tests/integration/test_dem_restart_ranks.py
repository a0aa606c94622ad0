"""A standalone DEM run restarted on another number of MPI ranks continues as if it had not
stopped (issue 20, point 4; docs/parallel-dem.md "Restart on another rank count").

tests/integration/configs/dem-ranks.yaml (3,000 spheres of 1.5 and 2 mm thrown into a box,
tangential and rolling springs), 20 ms (2,000 steps). The reference is one uninterrupted
process with dem.neighbor.sort_interval 0 (id order, as every rank keeps its particles).
Each case runs the first 14 ms on N ranks (the pellets land, pile up and slide), writes dem_state.h5 (gathered on rank 0 for N > 1),
and continues from it on M ranks to 20 ms with dem.insertion.bed_file.keep_time: true:
2 -> 1, 1 -> 2, 2 -> 4 and 4 -> 2 (4 oversubscribed on 2 cores). The frames of the second
leg (every 2 ms from 14 to 20 ms) must be bitwise those of the reference: tolerance 0, because the decomposed
run sums the same forces in the same order as one process in id order whatever the rank
count (test integration.dem_ranks), and the state carries everything the next step reads
(positions, velocities, spins, the forces of the last evaluation, the springs of every pair
and wall contact), so a spring left behind or a force evaluated again at the restart
changes last bits that the contacts then grow far past zero over 600 steps. The neighbour
list is rebuilt at the restart (the gathered state has no positions at the last build),
which changes no force: only touching pairs contribute. Also checked: the state at 14 ms
holds pair and wall springs (the restart has springs to carry), the second leg's halo
carried springs across slab boundaries, the time continues (its frames are at 14-20 ms),
and the communicator's traffic counts (ranks.csv) agree with the halo's own.
Exit 77 (skipped) when mpirun is not installed."""
import csv
import os
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np
import yaml

import harness as h

mpirun = shutil.which("mpirun")
if mpirun is None:
    print("SKIP: mpirun not found (Debian package openmpi-bin)")
    sys.exit(77)

cfg = h.test_config("dem-ranks.yaml")
base = h.tmpdir("dem-restart-ranks")
SPLIT, END = 0.014, 0.020
FRAMES = [0.014, 0.016, 0.018, 0.020]


def restart_config(state):
    """dem-ranks.yaml with the bed of `state` in place of its fill, keeping its time."""
    with open(cfg) as f:
        c = yaml.safe_load(f)
    c["dem"]["insertion"] = {"model": "bed_file",
                             "bed_file": {"path": state, "keep_time": True}}
    path = state + ".restart.yaml"
    with open(path, "w") as f:
        yaml.safe_dump(c, f)
    return path


def run(name, ranks, *sets, config=cfg):
    out = os.path.join(base, name)
    cmd = [h.exe("dem-node"), "--standalone", config, "--output", out,
           "--set", "run.output_interval=0.002", "--set", "dem.neighbor.sort_interval=0"]
    for s in sets:
        cmd += ["--set", s]
    if ranks > 1:
        cmd = h.mpirun_prefix(ranks) + cmd  # harness.py: how the rank tests start ranks
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    print(f"--- {name}:", p.stdout[-900:], p.stderr[-600:])
    h.check(p.returncode == 0, f"{name}: dem-node exited 0 (got {p.returncode})")
    return out, p.stdout


def frames(out):
    """{time: (ids, positions, velocities)} by id."""
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        result = {}
        for t, o, c in zip(f["frames/time"][:], f["frames/offset"][:], f["frames/count"][:]):
            ids = f["particles/id"][o:o + c]
            k = np.argsort(ids, kind="stable")
            result[round(float(t), 9)] = (ids[k], f["particles/position"][o:o + c][k],
                                          f["particles/velocity"][o:o + c][k])
        return result


ref_out, _ = run("reference", 1, f"run.end_time={END}")
ref = frames(ref_out)
h.check(sorted(ref)[-4:] == FRAMES and len(ref) == 11,
        f"the reference has frames every 2 ms to 20 ms: {sorted(ref)}")

first = {}
for n in (1, 2, 4):
    out, _ = run(f"first-{n}", n, f"run.end_time={SPLIT}", "dem.write_state=true")
    state = os.path.join(out, "dem_state.h5")
    with h5py.File(state, "r") as f:
        pairs = f["dem_state/pair_contacts/id"].shape[0]
        walls = f["dem_state/wall_contacts/id"].shape[0]
        t = float(f["dem_state"].attrs["time"])
    # About 1,000 pair and 100 wall contacts at 14 ms (measured); the bounds only say that
    # the state has many springs to carry, not how many.
    h.check(pairs > 300 and walls > 30,
            f"{n} ranks: the state at {t * 1e3:.3f} ms holds {pairs} pair and {walls} wall springs "
            f"(> 300, > 30: the restart has springs to carry)")
    first[n] = state

for n, m in ((2, 1), (1, 2), (2, 4), (4, 2)):
    out, log = run(f"restart-{n}-to-{m}", m, f"run.end_time={END}",
                   config=restart_config(first[n]))
    got = frames(out)
    h.check(sorted(got) == FRAMES,
            f"{n} -> {m} ranks: the restart continues the time (frames at {sorted(got)} s)")
    for t in sorted(got):
        a, b = ref[t], got[t]
        same_ids = np.array_equal(a[0], b[0])
        dx = float(np.abs(a[1] - b[1]).max()) if same_ids else float("inf")
        dv = float(np.abs(a[2] - b[2]).max()) if same_ids else float("inf")
        h.check(same_ids and dx == 0.0 and dv == 0.0,
                f"{n} -> {m} ranks, t = {t * 1e3:.0f} ms: the {len(b[0])} pellets bitwise those "
                f"of the uninterrupted run (largest differences {dx:.3e} m, {dv:.3e} m/s)")
    if m > 1:
        c = re.search(r"springs carried (\S+), refresh (\S+) bytes/step", log)
        h.check(c is not None and float(c.group(1)) > 0,
                f"{n} -> {m} ranks: springs carried between ranks "
                f"({c.group(1) if c else 'no halo line'})")
        # The communicator's counts (ranks.csv) against the halo's own: per step every rank
        # sends one message to each other rank, and the refresh bytes the halo counted less
        # the flag byte each rank keeps for itself. Tolerance: the log prints 6 digits.
        with open(os.path.join(out, "ranks.csv")) as f:
            rows = list(csv.DictReader(f))
        steps = float(rows[0]["steps"])
        msgs = sum(float(r["step_messages"]) for r in rows)
        sent = sum(float(r["step_bytes"]) for r in rows) / steps
        h.check(len(rows) == m and steps == round((END - SPLIT) / 1e-5) and
                msgs == steps * m * (m - 1),
                f"{n} -> {m} ranks: ranks.csv has {len(rows)} rows, {steps:.0f} steps, "
                f"{msgs:.0f} refresh messages = steps x {m} x {m - 1}")
        halo_bytes = float(c.group(2)) - m
        h.check(abs(sent - halo_bytes) <= 1e-5 * halo_bytes,
                f"{n} -> {m} ranks: {sent:.1f} refresh bytes a step counted by the "
                f"communicator, {halo_bytes:.1f} by the halo")
print("dem restart on other rank counts: OK")
