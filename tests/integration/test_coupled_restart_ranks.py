"""A coupled run restarted on another DEM rank count (issue 20; docs/parallel-dem.md,
"Checkpoints"): `wurster run --restart --set dem.ranks=N` continues a run whose checkpoint
was written with another dem.ranks, 1 -> 2 and 2 -> 1, and every output (every dataset of
particles.h5 and gas.h5, exchange.csv byte for byte) is bitwise that of the uninterrupted
one-process run. Tolerance 0: the checkpoint's DEM state does not depend on the rank count
(particles in id order, the springs of every pair once, the forces of the last evaluation),
every rank reads it whole and keeps its share, and with dem.neighbor.sort_interval 0 one
process sums in the id order the ranks keep (integration.coupled_ranks: 2 ranks bitwise one
process; integration.dem_restart_ranks: the standalone DEM restarted on other counts).

The case is integration.coupled_ranks' (600 pellets thrown into upward air, fv gas,
two-way), 40 coupling steps with the checkpoint at step 20. Exit 77 (skipped) without
mpirun."""
import os
import shutil
import sys

import numpy as np

import harness as h

if shutil.which("mpirun") is None:
    print("SKIP: mpirun not found (Debian package openmpi-bin)")
    sys.exit(77)
import h5py

cfg = h.test_config("coupled-ranks.yaml")
SAME = ("dem.neighbor.sort_interval=0", "run.checkpoint_interval=0.01")


def run(name, out, *sets, restart=False):
    p = h.start_run(cfg, out, *SAME, *sets, restart=restart)
    log, _ = p.communicate(timeout=600)
    print(f"--- {name}:", log[-1200:])
    h.check(p.returncode == 0, f"{name}: run exited 0 (got {p.returncode})")
    return log


def datasets(out, stem):
    found = {}
    with h5py.File(os.path.join(out, stem + ".h5"), "r") as f:
        f.visititems(lambda n, o: found.__setitem__(n, o[()])
                     if isinstance(o, h5py.Dataset) else None)
    return found


def outputs(out):
    with open(os.path.join(out, "exchange.csv"), "rb") as f:
        return datasets(out, "particles"), datasets(out, "gas"), f.read()


def ran_on(out, n):
    with open(os.path.join(out, "logs", "coupler.log")) as f:
        log = f.read()
    return all(f"rank {r} of {n}" in log for r in range(n))


ref_out = h.tmpdir("restart-ranks-ref")
run("one process, uninterrupted", ref_out, "dem.ranks=1")
ref = outputs(ref_out)
h.check(len(ref[0]["frames/count"]) == 11 and ref[0]["frames/count"][0] == 600,
        "the reference: 11 frames of 600 pellets")
h.check(os.path.isdir(os.path.join(ref_out, "checkpoints", "step-000000000020")),
        "the reference wrote its checkpoint of step 20")


def same_as_reference(out, what):
    got = outputs(out)
    for k, stem in enumerate(("particles.h5", "gas.h5")):
        differ = sorted(n for n in ref[k] if n not in got[k] or
                        not np.array_equal(ref[k][n], got[k][n]))
        h.check(sorted(got[k]) == sorted(ref[k]) and not differ,
                f"{what}: every dataset of {stem} bitwise the uninterrupted run's "
                f"(differing: {differ or 'none'})")
    h.check(got[2] == ref[2], f"{what}: exchange.csv byte for byte")


# 1 -> 2: the reference's own checkpoint (one process), continued on 2 ranks.
one_two = h.tmpdir("restart-ranks-1-2")
shutil.rmtree(one_two)
shutil.copytree(ref_out, one_two)
log = run("1 -> 2 ranks", one_two, "dem.ranks=2", restart=True)
h.check("restarted from the checkpoint of step 20" in log, "1 -> 2: restarted at step 20")
h.check(ran_on(one_two, 2), "1 -> 2: the coupler connected both DEM ranks")
same_as_reference(one_two, "1 -> 2 ranks")

# 2 -> 1: 2 ranks up to just past the checkpoint (step 21), continued by one process to the
# end (run.end_time may differ on a restart).
two_one = h.tmpdir("restart-ranks-2-1")
run("2 ranks to step 21", two_one, "dem.ranks=2", "run.end_time=0.0105")
h.check(ran_on(two_one, 2), "2 ranks: the coupler connected both DEM ranks")
log = run("2 -> 1 rank", two_one, "dem.ranks=1", restart=True)
h.check("restarted from the checkpoint of step 20" in log, "2 -> 1: restarted at step 20")
same_as_reference(two_one, "2 -> 1 rank")
print("coupled restart on another rank count: OK")
