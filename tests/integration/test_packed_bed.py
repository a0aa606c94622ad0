"""Packed bed through the real processes with the fv backend (issue 5 coupled verification):
the gas pressure drop across a fixed bed must match the Ergun equation (docs/models/gas.md, Ergun pressure drop)
within 2 % at three superficial velocities. With Gidaspow drag below eps = 0.8 the coupler
hands the fv solver beta_Ergun as the implicit drag, and at steady state
-dp/dz = beta U / eps^2 (docs/models/drag.md, conventions), which is Ergun's dp/L; what is tested is the whole
chain: lattice -> PCM gas fraction -> drag law -> implicit coupling -> pressure solve ->
gas.h5. The 2 % allows for the no-slip duct walls (the drag, beta ~ 1e4 kg/m3/s, dwarfs the
wall shear mu/h^2 ~ 0.4, so the profile is flat) and the developing flow at the bed ends,
which the measurement excludes by using the cells fully inside the bed.

Optional argument: a dem.backend name (liggghts: the same runs through LIGGGHTS)."""
import math
import os
import sys

import harness as h

d, rho, mu = 1.75e-3, 1.2041, 1.813e-5
eps = 1 - math.pi / 6
area = 0.028 ** 2
cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "packed-bed.yaml")
for u_sup, interp in ((0.1, "trilinear"), (0.3, "mapping"), (0.6, "trilinear")):
    q = u_sup * area * 3600  # m3/h
    out = h.tmpdir("bed")
    p = h.start_run(cfg, out, f"cfd.fv.inlet_1.flow_rate={q}", f"coupling.interpolation={interp}",
                    *h.dem_backend(*sys.argv[1:2]))
    log, _ = p.communicate(timeout=300)
    if p.returncode != 0:
        print(log)
    h.check(p.returncode == 0, f"U = {u_sup} m/s: run exited 0")
    import h5py
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        gp = f["fields/pressure_gradient"][-1]  # [nz, ny, nx, 3]
        gf = f["fields/gas_fraction"][-1]
    # Cells fully inside the bed: z-cells 10..19 (z 0.07-0.14 m), inner ones 11..18.
    bed = gf[11:19]
    h.check(abs(bed.mean() - eps) < 1e-12 and bed.std() < 1e-12,
            f"gas fraction in the bed is uniform {bed.mean():.6f} (1 - pi/6 = {eps:.6f})")
    dpdz = -gp[11:19, :, :, 2].mean()
    ergun = (150 * mu * u_sup * (1 - eps) ** 2 / (eps ** 3 * d ** 2)
             + 1.75 * rho * u_sup ** 2 * (1 - eps) / (eps ** 3 * d))
    err = abs(dpdz - ergun) / ergun
    print(f"U = {u_sup} m/s: -dp/dz = {dpdz:.2f} Pa/m, Ergun {ergun:.2f} Pa/m, error {100 * err:.3f} %")
    h.check(err < 0.02, f"U = {u_sup} m/s: bed pressure gradient within 2 % of Ergun")
    if interp == "mapping":
        # Newton's third law every output frame: with the particles' own mapping weights as
        # the grid-to-particle interpolation, the drag on the particles equals the momentum
        # the gas gives up through the cell terms, to round-off (sums over 10,240 particles).
        import csv
        with open(os.path.join(out, "exchange.csv")) as f:
            rows = list(csv.DictReader(f))[1:]  # frame 0 precedes the first exchange
        worst = max(abs(float(r["drag_on_particles_z_N"]) - float(r["from_gas_z_N"]))
                    / abs(float(r["from_gas_z_N"])) for r in rows)
        h.check(worst < 1e-12, f"third law: particle drag = gas momentum loss to {worst:.1e} (relative)")
