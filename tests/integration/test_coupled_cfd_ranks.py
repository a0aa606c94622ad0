"""The coupled gas solver over MPI ranks (docs/parallel-cfd.md, the coupled side; issue 20,
point 2): `wurster run` with cfd.ranks N starts cfd-node under mpirun, the coupler deals
every rank the cells of its z-planes and puts the ranks' gas fields together. The case is
the packed bed of test_packed_bed.py (tests/integration/configs/packed-bed.yaml: 10,240
pellets held in place, a 4 x 4 x 30 gas grid, 50 coupling steps of 2 ms; the gas flow and
the bed's pressure gradient are all that changes), at U = 0.3 m/s.

Runs: one process with the kernel's CG (the default) and with hypre
(cfd.fv.pressure_solver=hypre); cfd.ranks 2 (planes 0-14 and 15-29); cfd.ranks 2 with
dem.ranks 2; restarts of the cfd.ranks 2 run from its checkpoint at step 25 on 2 ranks and
on 1.

Bounds, on gas.h5's velocity and pressure gradient, relative to each field's largest value:
- anything against the one process with CG: two solvers that each stop at |r| <= tol |b|
  leave errors of up to about kappa tol in the pressure correction, kappa = (2 n / pi)^2
  the condition number of the 7-point Laplacian on the n = 30 cells along z; they do not
  add up from substep to substep in this dissipative flow (each solve starts from the
  current velocities). Bound 10 kappa tol (the difference of two solvers' errors, and the
  differencing of the pressure into its gradient), as test_cfd_ranks.py: 3.6e-5 at the
  default tol 1e-8.
- cfd.ranks 2 against hypre on one process: the same arithmetic but for the order in which
  hypre sums the dot products over the ranks, so round-off while the iteration counts stay
  the same: bound 1e-9 (four orders above the round-off of the standalone comparison,
  test_cfd_ranks.py, as 50 steps of ~10 solves each may move an iteration count whose last
  residual was within round-off of the tolerance, which costs one CG iteration's worth,
  far below the tolerance's size; measured below).
- cfd.ranks 2 with dem.ranks 2 against cfd.ranks 2: bitwise, gas and particles (the DEM on
  ranks is bitwise the one process's with dem.neighbor.sort_interval 0, which every run
  here sets: test_coupled_ranks.py).
- the restart on 2 ranks: bitwise the uninterrupted cfd.ranks 2 run (the checkpoint is the
  whole gas gathered on rank 0, each rank reads its window of planes back: the same numbers
  in the same order).
- the restart on 1 rank (CG from step 25): the CG bound.
A second case puts solid cells and wall faces on several ranks: the STREA-1 bowl and tube on
8 x 8 x 13 cells (tests/integration/configs/restart-vessel.yaml, 400 pellets falling into
the bowl, 12 coupling steps), cfd.ranks 3 (planes 5, 4, 4) against hypre on one process: the
gas fraction bitwise (the coupler maps into the open cells the ranks reported, put
together), the gas and the pellets within the round-off bound 1e-9 (measured 8e-16 to
5e-14; the pellets fall freely, no contacts amplify the last bits within 12 ms).
The traffic: the coupler's summary line per rank (each rank's own cells only, no gather
through rank 0): per step 8 bytes x 5 values (gas fraction, implicit drag, 3 explicit drag)
x 240 cells to each rank and 8 x 8 values (velocity, pressure gradient, T, Y) x 240 back.

Short enough for the suite (90-115 s on the shared 2-core machine at load 10, 9 runs).
Exit 77 (skipped) without mpirun."""
import math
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

cfg = h.test_config("packed-bed.yaml")
flow = f"cfd.fv.inlet_1.flow_rate={0.3 * 0.028 ** 2 * 3600}"  # U = 0.3 m/s
# A checkpoint at step 25 (50 ms); writing it changes nothing computed. Particles in id
# order in every run (sort_interval 0, as DEM ranks keep them), so that the coupler sums
# over them in one order whether the DEM runs on ranks or not.
base = [flow, "run.checkpoint_interval=0.05", "run.output_interval=0.01",
        "dem.neighbor.sort_interval=0"]


def run(name, *sets, out=None):
    restart = out is not None  # continue the run in `out` from its last checkpoint
    if out is None:
        out = h.tmpdir(f"cfd-ranks-{name}")
    p = h.start_run(cfg, out, *base, *sets, restart=restart)
    log, _ = p.communicate(timeout=600)
    print(f"--- {name}:", log[-1200:])
    h.check(p.returncode == 0, f"{name}: run exited 0 (got {p.returncode})")
    return out


def gas(out):
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        return {k: f[f"fields/{k}"][()] for k in ("velocity", "pressure_gradient")}


def particles(out):
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        return f["particles/position"][()], f["particles/velocity"][()]


def worst(a, b):
    """The largest difference of each field relative to its largest value, the worst field."""
    return max(float(np.abs(a[k] - b[k]).max()) / float(np.abs(a[k]).max()) for k in a)


tol = 1e-8  # cfd.fv.pressure_tolerance's default
cg_bound = 10.0 * (2.0 * 30 / math.pi) ** 2 * tol
ref = gas(run("one-process"))
hyp1 = gas(run("hypre-one-process", "cfd.fv.pressure_solver=hypre"))
h.check(ref["velocity"].shape[0] == 11, "11 gas frames (every 10 ms)")
d = worst(ref, hyp1)
h.check(0.0 < d <= cg_bound, f"hypre on one process against CG: {d:.2e} <= {cg_bound:.2e}")

two_out = run("cfd-ranks-2", "cfd.ranks=2")
two = gas(two_out)
d = worst(ref, two)
h.check(d <= cg_bound, f"cfd.ranks 2 against one process (CG): {d:.2e} <= {cg_bound:.2e}")
d = worst(hyp1, two)
h.check(d <= 1e-9, f"cfd.ranks 2 against hypre on one process: {d:.2e} <= 1e-9 (round-off)")
with open(os.path.join(two_out, "logs", "coupler.log")) as f:
    coupler_log = f.read()
h.check(all(f"rank {r} of 2" in coupler_log for r in range(2)),
        "cfd.ranks 2: the coupler connected each gas rank itself")
traffic = re.findall(r"cfd-node rank (\d): z-planes (\d+) to (\d+) \((\d+) cells\); per coupling "
                     r"step (\S+) KiB of cell arrays sent to it, (\S+) KiB received", coupler_log)
h.check([t[:4] for t in traffic] == [("0", "0", "14", "240"), ("1", "15", "29", "240")],
        f"cfd.ranks 2: each rank owns 15 whole z-planes (240 cells): {traffic}")
for r, _, _, cells, sent, got in traffic:
    h.check(float(sent) * 1024 == 8 * 5 * int(cells) and float(got) * 1024 == 8 * 8 * int(cells),
            f"cfd rank {r}: {sent} KiB to it and {got} KiB from it per step, its own cells only")
with open(os.path.join(two_out, "logs", "cfd-node.log")) as f:
    cfd_log = f.read()
held = re.findall(r"\[cfd-node rank (\d)\] z-planes (\d+) to (\d+), held (\d+) to (\d+), peak "
                  r"resident memory (\S+) MiB; the slab halo and reductions sent the other ranks "
                  r"(\S+) KiB per coupling step", cfd_log)
# On slabs each rank holds its own planes and two ghost planes across the cut (no more).
h.check(sorted(t[:5] for t in held) == [("0", "0", "14", "0", "16"), ("1", "15", "29", "13", "29")],
        f"cfd.ranks 2: each rank holds its slab and two ghost planes ({held})")

both = run("cfd-and-dem-ranks-2", "cfd.ranks=2", "dem.ranks=2")
d = worst(two, gas(both))
h.check(d == 0.0, f"cfd.ranks 2 with dem.ranks 2: gas bitwise cfd.ranks 2's (differs by {d:.1e})")
pa, pb = particles(two_out), particles(both)
h.check(all(np.array_equal(x, y) for x, y in zip(pa, pb)),
        "cfd.ranks 2 with dem.ranks 2: particles bitwise cfd.ranks 2's")

# Restarts from the checkpoint of step 25 (the whole gas, written by rank 0).
h.check(os.path.isdir(os.path.join(two_out, "checkpoints", "step-000000000025")),
        "cfd.ranks 2: the checkpoint of step 25 was written")
again = h.tmpdir("cfd-ranks-restart")
shutil.rmtree(again)
shutil.copytree(two_out, again)
run("restart-on-2", "cfd.ranks=2", out=again)
h.check(worst(two, gas(again)) == 0.0, "restart at step 25 on 2 ranks: gas.h5 bitwise")
run("restart-on-1", "cfd.ranks=1", out=two_out)
d = worst(ref, gas(two_out))
h.check(d <= cg_bound, f"restart at step 25 on 1 rank (CG): {d:.2e} <= {cg_bound:.2e}")
# Solid cells and the tube's wall faces on 3 ranks of uneven size.
vessel = h.test_config("restart-vessel.yaml")
vessel_sets = ["run.end_time=0.012", "run.checkpoint_interval=0", "dem.neighbor.sort_interval=0"]


def vessel_run(name, *sets):
    out = h.tmpdir(f"cfd-ranks-vessel-{name}")
    p = h.start_run(vessel, out, *vessel_sets, *sets)
    log, _ = p.communicate(timeout=600)
    print(f"--- vessel {name}:", log[-800:])
    h.check(p.returncode == 0, f"vessel {name}: run exited 0 (got {p.returncode})")
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        g = {k: f[f"fields/{k}"][()] for k in ("velocity", "pressure_gradient", "gas_fraction")}
    g["position"] = particles(out)[0]
    return g


one = vessel_run("hypre-one-process", "cfd.fv.pressure_solver=hypre")
three = vessel_run("cfd-ranks-3", "cfd.ranks=3")
h.check(np.array_equal(one["gas_fraction"], three["gas_fraction"]),
        "vessel, cfd.ranks 3: the gas fraction bitwise (the same open cells)")
for k in ("velocity", "pressure_gradient", "position"):
    d = float(np.abs(one[k] - three[k]).max()) / float(np.abs(one[k]).max())
    h.check(d <= 1e-9, f"vessel, cfd.ranks 3: {k} against hypre on one process {d:.1e} <= 1e-9")
print("coupled cfd ranks: OK")
