"""The gas solver with its pressure solved by hypre over MPI ranks agrees with one process
(issue 20, point 2; docs/parallel-cfd.md).

1. fv_ranks_check (cfd-node/tests/fv_ranks_check.cpp) under mpirun -np 1, 2 and 4: a
   lid-driven cavity (12^3, Re 100) and a box with a cylinder of solid cells and a
   thin-walled draft tube (12 x 12 x 18), 10 steps each, pressure tolerance 1e-10. Rank 0
   also runs the kernel's own multigrid CG and reports the largest face-velocity
   difference; the face velocities and pressures of 2 and 4 ranks are compared with 1 rank.
2. cfd-node --standalone on tests/integration/configs/restart-vessel.yaml (the STREA-1 bowl
   and tube blocked on an 8 x 8 x 13 grid, air through the distributor; 10 ms): the default
   one-process run (kernel CG) against cfd.fv.pressure_solver=hypre on one process and
   mpirun -np 2 and 4 (which use hypre), every output frame of gas.h5.
(The coupled cfd-node over ranks, cfd.ranks: test_coupled_cfd_ranks.py.)

Tolerances. hypre against the kernel's CG: each solve stops at a residual of tol times the
face-flux norm (FvSolver::pressure_tolerance), which leaves an error of up to about kappa
tol in the pressure correction and so in the velocities, relative to the velocity scale,
with kappa = (2 n / pi)^2 the condition number of the 7-point Laplacian on n cells along
the longest axis; consecutive errors do not add up in these dissipative flows (each solve
starts from the current velocities). Bound: 10 kappa tol (10 for the difference of two
solvers' errors and the pressure gradient's differencing of the pressure), relative to the
largest value of each field. Measured: 1.8e-11 and 5.4e-11 (bounds 5.8e-8 and 1.3e-7) in
part 1; velocity 1.5e-8 and pressure gradient 5.3e-7 of the largest value (bound 6.9e-6)
in part 2. hypre on 2 and 4 ranks against 1 rank: the same arithmetic but for the order in
which the dot products are summed over the ranks, so when the iteration counts are the
same the difference is round-off: bound 1e-11 of the largest value (measured 4.7e-16 to
6.3e-13; a wrong cut gives order-one differences, and PFMG left to pick its coarsening
direction from sums over the ranks gave 9e-11: hypre_pressure.cpp); if a count moved (the
last residual within round-off of the tolerance), the bound above.
Short on purpose: every hypre iteration is tens of messages between
the ranks, and oversubscribed ranks on a loaded machine wait a time slice for each (here, at load 19, a
run of 1.3 s CPU took 110 s). Exit 77 (skipped) without mpirun."""
import math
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

base = h.tmpdir("cfd-ranks")


def launch(ranks, cmd, name):
    if ranks:
        cmd = h.mpirun_prefix(ranks) + cmd  # harness.py: how the rank tests start ranks
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    print(f"--- {name}:", p.stdout[-1500:], p.stderr[-800:])
    h.check(p.returncode == 0, f"{name}: exited 0 (got {p.returncode})")
    return p


def kappa(cells):
    return (2.0 * max(cells) / math.pi) ** 2


# 1. The kernel: hypre against its own CG, and over 1, 2 and 4 ranks.
line = re.compile(r"case (\w+) ranks (\d+) cells (\d+) (\d+) (\d+) steps \d+ tolerance (\S+) "
                  r"hypre_iterations (\d+) own_iterations \d+ .* relative (\S+)")
kernel = {}
for ranks in (1, 2, 4):
    out = os.path.join(base, f"kernel-{ranks}")
    os.makedirs(out, exist_ok=True)
    p = launch(ranks if ranks > 1 else 0, [h.exe("fv_ranks_check"), out], f"kernel {ranks}")
    found = {m.group(1): m for m in line.finditer(p.stdout)}
    h.check(set(found) == {"cavity", "vessel"}, f"kernel {ranks}: both cases reported")
    for name, m in found.items():
        h.check(int(m.group(2)) == ranks, f"kernel {name}: ran on {ranks} ranks")
        cells = [int(m.group(i)) for i in (3, 4, 5)]
        tol = float(m.group(6))
        bound = 10.0 * kappa(cells) * tol
        rel = float(m.group(8))
        h.check(rel <= bound, f"kernel {name}, {ranks} ranks: hypre against the kernel's CG "
                f"{rel:.2e} of the velocity scale <= {bound:.2e}")
        data = np.fromfile(os.path.join(out, f"{name}.bin"))
        kernel[(name, ranks)] = (data, int(m.group(7)), bound)
for name in ("cavity", "vessel"):
    one, its1, bound = kernel[(name, 1)]
    for ranks in (2, 4):
        got, its, _ = kernel[(name, ranks)]
        h.check(got.shape == one.shape, f"kernel {name}: {ranks} ranks wrote the whole grid")
        scale = float(np.abs(one).max())
        rel = float(np.abs(got - one).max()) / scale
        limit = 1e-11 if its == its1 else bound
        h.check(rel <= limit, f"kernel {name}: {ranks} ranks against 1 rank {rel:.2e} of the "
                f"largest value <= {limit:.1e} (hypre iterations {its} and {its1})")

# 2. cfd-node --standalone with blocked cells and the tube.
cfg = h.test_config("restart-vessel.yaml")
sets = ["run.end_time=0.01", "run.output_interval=0.005"]
tol = 1e-8  # cfd.fv.pressure_tolerance's default, which the config keeps
bound = 10.0 * kappa([8, 8, 13]) * tol


def standalone(name, ranks, *extra):
    out = os.path.join(base, name)
    cmd = [h.exe("cfd-node"), "--standalone", cfg, "--output", out]
    for s in sets + list(extra):
        cmd += ["--set", s]
    p = launch(ranks, cmd, name)
    if ranks > 1:
        h.check(f"{ranks} ranks, pressure by hypre" in p.stderr, f"{name}: says it uses hypre")
    its = re.search(r"([\d.]+) CG iterations/substep \(max (\d+)\)", p.stdout)
    h.check(its is not None, f"{name}: the iteration counts are in the summary")
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        fields = {k: f[f"fields/{k}"][()] for k in ("velocity", "pressure_gradient")}
    return fields, its.groups()


ref, _ = standalone("one-process", 0)
h.check(ref["velocity"].shape[0] == 3, "three frames (0, 5, 10 ms)")
hyp1, its1 = standalone("hypre-1", 0, "cfd.fv.pressure_solver=hypre")
for k in ref:
    scale = float(np.abs(ref[k]).max())
    rel = float(np.abs(hyp1[k] - ref[k]).max()) / scale
    h.check(rel <= bound, f"standalone {k}: hypre on one process against the kernel's CG "
            f"{rel:.2e} of the largest value <= {bound:.2e}")
for ranks in (2, 4):
    got, its = standalone(f"hypre-{ranks}", ranks)
    for k in ref:
        scale = float(np.abs(ref[k]).max())
        rel_ref = float(np.abs(got[k] - ref[k]).max()) / scale
        h.check(rel_ref <= bound, f"standalone {k}: {ranks} ranks against one process (CG) "
                f"{rel_ref:.2e} <= {bound:.2e}")
        rel = float(np.abs(got[k] - hyp1[k]).max()) / scale
        limit = 1e-11 if its == its1 else bound
        h.check(rel <= limit, f"standalone {k}: {ranks} ranks against hypre on one process "
                f"{rel:.2e} <= {limit:.1e} (iterations {its} and {its1})")

print("cfd ranks: OK")
