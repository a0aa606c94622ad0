"""The gas solver over MPI ranks agrees with one process (issue 20, point 2;
docs/parallel-cfd.md).

1. fv_ranks_check (cfd-node/tests/fv_ranks_check.cpp) under mpirun -np 1, 2 and 4: a
   lid-driven cavity (12^3, Re 100) and a box with a cylinder of solid cells and a
   thin-walled draft tube (12 x 12 x 18), 10 steps each, pressure tolerance 1e-10. Rank 0
   also runs the kernel's own multigrid CG and reports the largest face-velocity
   difference; the face velocities and pressures of 2 and 4 ranks are compared with 1 rank.
2. cfd-node --standalone on tests/integration/configs/restart-vessel.yaml (the STREA-1 bowl
   and tube blocked on an 8 x 8 x 13 grid, air through the distributor; 10 ms): the default
   one-process run (kernel CG) against cfd.fv.pressure_solver=hypre on one process and
   mpirun -np 2 and 4, where each rank holds only its z-slab and two ghost planes (stage 2:
   planes 7+6 and 4+3+3+3, so cuts cross the bowl's blocked cells and the tube's thin
   walls), every output frame of gas.h5 and its blocked mask; each rank reports the planes
   it owns (slab_planes' rule). Then the same with the scalars on (hot, humid inlet air:
   temperature and vapour fraction transported, their ghost planes exchanged every stage)
   on 6 planes at 10 times the flow (2+2+1+1 on 4 ranks: every z-face of the grid a cut,
   the ghost planes of the last rank from two other ranks, the warmed air crossing them:
   without the scalars' ghost exchange the temperature differs by 8e-6, so the check
   below sees a missing one), and the heat and vapour contents of the summary (sums over
   the ranks).
   Then the quickstart's coater (configs/default.yaml, 6 ms) with hypre on one process and
   on 2 ranks against the kernel's CG, within the solver bound below (measured 6.0e-9
   velocity and 2.4e-8 pressure gradient of the largest value, bound 2.0e-5, on 1 and 2
   ranks alike):
   hypre's PCG broke down there while PFMG smoothed with red-black Gauss-Seidel.
3. A part not divided into slabs yet (the computed distributor split) is refused by name.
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
which sums are taken over the ranks (hypre's dot products; on slabs also the norms of the
pressure tolerance and the scalar balances), so when the iteration counts are the same the
difference is round-off: bound 1e-11 of the largest value (measured 4.7e-16 to 6.3e-13 in
part 1; on slabs in part 2 4.7e-16 velocity, 3.6e-14 to 4.1e-14 pressure gradient; in the
scalar case 3.4e-14 temperature, 5.2e-13 to 5.4e-13 vapour, 3.5e-13 velocity and 4.4e-11
to 4.5e-11 pressure gradient, which is why the flow there is held to the solver bound
(kappa of its 8 x 8 x 6 grid) and the scalars to the round-off bound; a wrong cut or a stale ghost plane gives order-one differences,
and PFMG left to pick its coarsening direction from sums over the ranks gave 9e-11:
hypre_pressure.cpp); if a count moved (the last residual within round-off of the
tolerance), the bound above. Contents: sums over the slabs in another order, 1e-12
relative (printed to 6 digits, so compared only to what is printed: 1e-5).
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


def slab(n, ranks, r):
    """slab_planes (cfd-node/include/wurster/cfd/slab_decomposition.hpp)."""
    q, extra = divmod(n, ranks)
    z0 = r * q + min(r, extra)
    return z0, z0 + q + (1 if r < extra else 0)


def standalone(name, ranks, *extra, keys=("velocity", "pressure_gradient"), n_z=13):
    out = os.path.join(base, name)
    cmd = [h.exe("cfd-node"), "--standalone", cfg, "--output", out]
    for s in sets + list(extra):
        cmd += ["--set", s]
    p = launch(ranks, cmd, name)
    if ranks > 1:
        h.check(f"{ranks} ranks, pressure by hypre, z-slabs" in p.stderr,
                f"{name}: says it runs on slabs with hypre")
        for r in range(ranks):
            z0, z1 = slab(n_z, ranks, r)
            h.check(f"rank {r} of {ranks}: planes [{z0}, {z1}) of {n_z}" in p.stderr,
                    f"{name}: rank {r} owns planes [{z0}, {z1})")
    its = re.search(r"([\d.]+) CG iterations/substep \(max (\d+)\)", p.stdout)
    h.check(its is not None, f"{name}: the iteration counts are in the summary")
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        fields = {k: f[f"fields/{k}"][()] for k in keys}
        fields["blocked"] = f["blocked"][()]
    contents = re.search(r"heat content (\S+) J.*vapour content (\S+) kg", p.stdout)
    return fields, its.groups(), contents.groups() if contents else None


ref, _, _ = standalone("one-process", 0)
h.check(ref["velocity"].shape[0] == 3, "three frames (0, 5, 10 ms)")
h.check(int(ref.pop("blocked").sum()) > 0, "the vessel blocks cells")
hyp1, its1, _ = standalone("hypre-1", 0, "cfd.fv.pressure_solver=hypre")
blocked1 = hyp1.pop("blocked")
for k in ref:
    scale = float(np.abs(ref[k]).max())
    rel = float(np.abs(hyp1[k] - ref[k]).max()) / scale
    h.check(rel <= bound, f"standalone {k}: hypre on one process against the kernel's CG "
            f"{rel:.2e} of the largest value <= {bound:.2e}")
for ranks in (2, 4):
    got, its, _ = standalone(f"hypre-{ranks}", ranks)
    h.check(np.array_equal(got.pop("blocked"), blocked1),
            f"standalone: {ranks} ranks block the same cells")
    for k in ref:
        scale = float(np.abs(ref[k]).max())
        rel_ref = float(np.abs(got[k] - ref[k]).max()) / scale
        h.check(rel_ref <= bound, f"standalone {k}: {ranks} ranks against one process (CG) "
                f"{rel_ref:.2e} <= {bound:.2e}")
        rel = float(np.abs(got[k] - hyp1[k]).max()) / scale
        limit = 1e-11 if its == its1 else bound
        h.check(rel <= limit, f"standalone {k}: {ranks} ranks against hypre on one process "
                f"{rel:.2e} <= {limit:.1e} (iterations {its} and {its1})")

# 2b. The scalars on: hot, humid air in (T and Y fronts cross the cuts).
hot = ["cfd.fv.transport_scalars=true", "cfd.fv.inlet_temperature=333.15",
       "cfd.fv.inlet_vapour_fraction=0.01", "grid.cells=[8, 8, 6]", "cfd.fv.inlet_1.flow_rate=200"]
scalar_keys = ("velocity", "pressure_gradient", "temperature", "vapour_fraction")
sbound = 10.0 * kappa([8, 8, 6]) * tol  # the solver bound of part 2 on this grid
sc1, sits1, cont1 = standalone("scalars-1", 0, "cfd.fv.pressure_solver=hypre", *hot,
                               keys=scalar_keys, n_z=6)
sc1.pop("blocked")
h.check(cont1 is not None, "scalars: the contents are in the summary")
h.check(float(np.abs(sc1["temperature"][-1] - 293.15).max()) > 1.0,
        "scalars: the hot inlet air warms the gas (the case tests the transport)")
h.check(float(np.abs(sc1["temperature"][-1][1:3] - 293.15).max()) > 1.0,
        "scalars: the warmed air reaches planes 1 and 2 (across the cuts)")
for ranks in (2, 4):
    got, its, cont = standalone(f"scalars-{ranks}", ranks, *hot, keys=scalar_keys, n_z=6)
    got.pop("blocked")
    # The scalars first (what this case tests; round-off bound as above), then the flow,
    # which carries them, within the solver bound: at 10 times the flow of the case above
    # hypre's round-off over the ranks reached 4.5e-11 in the pressure gradient.
    for k in ("temperature", "vapour_fraction", "velocity", "pressure_gradient"):
        scale = float(np.abs(sc1[k]).max())
        rel = float(np.abs(got[k] - sc1[k]).max()) / scale
        limit = 1e-11 if its == sits1 and k in ("temperature", "vapour_fraction") else sbound
        h.check(rel <= limit, f"scalars {k}: {ranks} ranks against hypre on one process "
                f"{rel:.2e} <= {limit:.1e} (iterations {its} and {sits1})")
    for a, b, what in zip(cont, cont1, ("heat", "vapour")):
        h.check(abs(float(a) - float(b)) <= 1e-5 * abs(float(b)),
                f"scalars: {ranks} ranks' {what} content {a} as one process's {b}")

# 2c. The quickstart's coater (configs/default.yaml: 15 x 15 x 22 cells, the atomization
# inlet, the distributor and the tube's thin walls): hypre's PCG broke down in the first
# iteration of every solve there while PFMG smoothed with red-black Gauss-Seidel
# (hypre_pressure.cpp), and the gas stopped after 3 ms; a breakdown is now an error, so a
# run that goes on to the end has converged solves. 6 ms: past the 3 ms, seconds of CPU.
qcfg = h.config("default.yaml")
qsets = ["run.end_time=0.006", "run.output_interval=0.003"]
qbound = 10.0 * kappa([15, 15, 22]) * tol  # the solver bound of part 2 on this grid


def quickstart(name, ranks, *extra):
    out = os.path.join(base, name)
    cmd = [h.exe("cfd-node"), "--standalone", qcfg, "--output", out]
    for s in qsets + list(extra):
        cmd += ["--set", s]
    launch(ranks, cmd, name)
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        return {k: f[f"fields/{k}"][()] for k in ("velocity", "pressure_gradient")}


qref = quickstart("quickstart-cg", 0)
h.check(qref["velocity"].shape[0] == 3, "quickstart: three frames (0, 3, 6 ms)")
for ranks in (0, 2):
    got = quickstart(f"quickstart-hypre-{ranks}", ranks, "cfd.fv.pressure_solver=hypre")
    for k in qref:
        scale = float(np.abs(qref[k]).max())
        rel = float(np.abs(got[k] - qref[k]).max()) / scale
        h.check(rel <= qbound, f"quickstart {k}: hypre on {max(ranks, 1)} rank(s) against the "
                f"kernel's CG {rel:.2e} of the largest value <= {qbound:.2e}")

# 3. A part that is not divided into slabs yet is refused by name (exit 2), not run wrong.
p = subprocess.run(h.mpirun_prefix(2) + [
    h.exe("cfd-node"), "--standalone", cfg, "--output", os.path.join(base, "refused"),
    "--set", "run.end_time=0.002", "--set", "cfd.fv.inlet_1.flow_rate=0",
    "--set", "cfd.fv.distributor.enabled=true", "--set", "cfd.fv.distributor.split=computed",
    "--set", "cfd.fv.distributor.central_loss_coefficient=1"],
    capture_output=True, text=True, timeout=300)
h.check(p.returncode == 2 and "cfd.fv.distributor.split: computed is not divided into slabs"
        in p.stderr, f"the computed distributor split on slabs is refused with exit 2 (got "
        f"{p.returncode}: {p.stderr[:200]!r})")
print("cfd ranks: OK")
