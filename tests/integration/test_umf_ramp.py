"""Minimum fluidization velocity from a velocity ramp up and down (issue 5): the pressure
drop across the bed against the superficial velocity, through the real processes with fv
(configs/umf-ramp.yaml), must give U_mf within 15 % of Wen-Yu (docs/models/gas.md, Wen-Yu U_mf, computed
here) for 1.75 mm and 2.65 mm pellets.

The pellets start as a random fill and settle at the low flow of the ramp's start; the bed
must then really fluidize in the hold (checked: the bed expanded by more than two
diameters, and the mean pressure drop of the hold is within 35 % of the buoyant weight
over the area, W), so that the falling
branch measures the random packing the bed settles into. (A cubic lattice exactly as wide
as the duct, the earlier start, rose as one crystal piston until its layers crossed a
7 mm cell face, hovered there through the hold without fluidizing, and its falling branch
measured the lattice again; a single slug spike in the fit once gave -5.1 % for it.)

Reading U_mf (the usual way, Kunii & Levenspiel ch. 3): the packed part of the falling
branch - the frames after the last one in which the bed still moved (99th-percentile pellet
speed >= 1 cm/s; a pressure criterion alone let single slug dips of a fluidized frame far
below W into the fit) - is fitted with the Ergun form a U + b U^2, and U_mf is where the
fit reaches W. Printed beside it: the rising branch (from the fill's settled packing) and
Ergun's U_mf for the bed's own mean gas fraction (from the settled bed's height), which
separates the coupling's error from the packing's.
Why 15 %: the issue's limit. Why 35 % for the hold: the hold is 0.14 s of a slugging bed
whose pressure drop has a standard deviation of ~26 % of W and a period of ~0.05 s
(measured; test_fluidized_bed.py saw 20 %), so ~3 periods give a standard error of ~15 %
and single holds measured 98-140 Pa for W = 134.7 Pa: 35 % is ~2.3 standard errors. It is a
sanity check only (the lattice piston gave +33 %; the expansion check is what caught it).
The pellets are smooth spheres (friction 0.1 pellet-pellet and pellet-wall, set in
configs/umf-ramp.yaml), as in the U_mf data behind Wen-Yu, whose constants imply a gas
fraction at minimum fluidization of about 0.38-0.42 for spheres (1/eps^3 = 14 and
(1 - eps)/eps^3 = 11). Measured 2026-12-12 (CI ramp, loaded 2-core machine): 1.75 mm, 28 mm
duct, 7 mm cells: U_mf 0.774 m/s, +12.5 % of Wen-Yu (0.688), -0.5 % of Ergun for the settled
bed (mean gas fraction 0.425); hold 108 Pa for W 134.7 Pa. 2.65 mm, 42 mm duct
(UMF_ONLY=2.65): 1.054 m/s, +8.2 % of Wen-Yu (0.973); the settled bed is only 6 diameters
deep, so its mean gas fraction from the height (0.452) is uncertain by a few hundredths and
Ergun for it (1.180 m/s, -10.7 %) is only indicative; hold 88 Pa for W 127.9 Pa.
With the coater's MCC friction (0.38 pellet-pellet, 0.6 pellet-wall: the defaults,
UMF_SET="dem.contact.particle_particle.friction=0.38;dem.contact.particle_wall.friction=0.6")
the same 1.75 mm bed settles looser, mean gas fraction 0.446, and gives 0.877 m/s: +27.5 %
of Wen-Yu but +2.5 % of Ergun for that packing (2.65 mm: +19.2 %); the bench ramp
(1.0/0.5/2.0 s) gave +23.7 % and -0.3 %. So the coupling follows Ergun for the packing the
bed has, and the 15 % of the issue holds for the beds Wen-Yu describes. (Earlier builds:
the arithmetic drag weighting on the faces, cfd.fv.drag_face_weighting = arithmetic, gave
+39 % for the MCC bed; 3.5 mm cells in z +22 %, a 42 mm duct +21 %, a 32 mm deep bed +20 %.)
Usage: test_umf_ramp.py [UP HOLD DOWN [DEM_BACKEND]] (s; default the short CI ramp 0.3 0.2 0.5;
bench/run-coupled-verification.sh runs 1.0 0.5 2.0; DEM_BACKEND a dem.backend name,
liggghts: through LIGGGHTS). UMF_ONLY=1.75 (default), 2.65 or all;
UMF_SET="key=value;..." adds --set options."""
import math
import os
import sys

import h5py
import numpy as np

import harness as h

up, hold, down = (float(a) for a in sys.argv[1:4]) if len(sys.argv) >= 4 else (0.3, 0.2, 0.5)
backend = h.dem_backend(*sys.argv[4:5])
cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "umf-ramp.yaml")
mu, rho, rho_p, g = 1.813e-5, 1.2041, 1500.0, 9.81
height, hz = 0.14, 0.007


def wen_yu(d):
    ar = d ** 3 * rho * (rho_p - rho) * g / mu ** 2
    return (math.sqrt(33.7 ** 2 + 0.0408 * ar) - 33.7) * mu / (rho * d)


def ergun_umf(d, eps, weight, bed_height):
    """U where Ergun's pressure drop over the bed (docs/models/gas.md, Ergun pressure drop) reaches the weight."""
    lo, hi = 0.0, 20.0
    for _ in range(100):
        u = 0.5 * (lo + hi)
        dp = (150 * mu * (1 - eps) ** 2 / (eps ** 3 * d * d) * u
              + 1.75 * rho * (1 - eps) / (eps ** 3 * d) * u * u) * bed_height
        lo, hi = (lo, u) if dp > weight else (u, hi)
    return 0.5 * (lo + hi)


cases = {
    # d: (pellets, top superficial velocity m/s, duct side m); beds of about 16 mm settled
    # in ducts of 16 diameters (28 mm; 42 mm for 2.65 mm)
    1.75e-3: (2560, 1.2, 0.028),
    2.65e-3: (1575, 1.7, 0.042),
}
# CI runs the 1.75 mm bed; the 2.65 mm one runs in the benchmark script (UMF_ONLY=all).
only = os.environ.get("UMF_ONLY", "1.75")
for d, (n, u_top, side) in cases.items():
    if only != "all" and abs(float(only) - 1000 * d) > 1e-9:
        continue
    area = side * side
    ncell = round(side / hz)
    label = f"d = {1000 * d:.2f} mm"
    vp = math.pi * d ** 3 / 6
    weight = n * rho_p * vp * g * (1 - rho / rho_p) / area
    out = h.tmpdir("umf")
    p = h.start_run(cfg, out, f"grid.lower=[{-side / 2}, {-side / 2}, 0]", f"grid.upper=[{side / 2}, {side / 2}, {height}]",
                    f"grid.cells=[{ncell}, {ncell}, 20]", f"dem.box.lower=[{-side / 2}, {-side / 2}, 0]",
                    f"dem.box.upper=[{side / 2}, {side / 2}, {height}]", f"dem.particle.diameter={d}",
                    f"dem.insertion.fill.box.lower=[{-side / 2}, {-side / 2}, 0]",
                    f"dem.insertion.fill.box.upper=[{side / 2}, {side / 2}, 0.045]",
                    f"dem.insertion.fill.count={n}",
                    f"cfd.fv.inlet_1.flow_rate={u_top * area * 3600}",
                    f"cfd.fv.ramp.up_time={up}", f"cfd.fv.ramp.hold_time={hold}",
                    f"cfd.fv.ramp.down_time={down}", f"run.end_time={up + hold + down}",
                    *[x for x in os.environ.get("UMF_SET", "").split(";") if x], *backend)
    log, _ = p.communicate(timeout=3600)
    print(log[-1500:])
    h.check(p.returncode == 0, f"{label}: run exited 0")
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        t = f["frames/time"][:]
        gp = f["fields/pressure_gradient"][:, :, :, :, 2]
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        off, cnt, pos = f["frames/offset"][:], f["frames/count"][:], f["particles/position"]
        top = np.array([np.percentile(pos[o:o + c, 2], 99) for o, c in zip(off, cnt)])
        vel = f["particles/velocity"]
        speed = np.array([np.percentile(np.linalg.norm(vel[o:o + c], axis=1), 99) for o, c in zip(off, cnt)])
        z_end = pos[off[-1]:off[-1] + cnt[-1], 2]
    dp = -(gp.mean(axis=(2, 3)) * hz).sum(axis=1) - rho * g * height
    # Superficial velocity of each frame from the ramp (cfd.fv.ramp, start fraction 0; the
    # solver applies the scale at the end of each substep, within 1e-4 s of the frame time).
    u = np.where(t < up, u_top * t / up,
                 np.where(t < up + hold, u_top, u_top * np.clip(1 - (t - up - hold) / down, 0, 1)))
    rising, falling = t <= up, t >= up + hold
    in_hold = (t > up + 0.3 * hold) & (t < up + hold)
    plateau = dp[in_hold].mean()
    settled_top = top[-1]
    h.check(abs(plateau - weight) < 0.35 * weight,
            f"{label}: fluidized in the hold: mean pressure drop {plateau:.1f} Pa, W {weight:.1f} Pa (within 35 %)")
    h.check(top[in_hold].max() > settled_top + 2 * d,
            f"{label}: the bed expanded in the hold (99th-percentile pellet height up to "
            f"{1000 * top[in_hold].max():.1f} mm, settled {1000 * settled_top:.1f} mm)")
    moving = np.flatnonzero(falling & (speed >= 0.01))
    t_def = t[moving[-1]] if len(moving) else up + hold
    packed = falling & (t > t_def) & (u > 0.02)
    h.check(packed.sum() >= 10, f"{label}: {packed.sum()} packed points on the falling branch "
            f"(the bed came to rest below U = {u[t == t_def][0]:.3f} m/s)")
    a, b = np.linalg.lstsq(np.stack([u[packed], u[packed] ** 2], axis=1), dp[packed], rcond=None)[0]
    umf = (-a + math.sqrt(a * a + 4 * b * weight)) / (2 * b) if b > 0 else weight / a
    pr = rising & (dp < 0.7 * weight) & (u > 0.02)
    ar_, br_ = np.linalg.lstsq(np.stack([u[pr], u[pr] ** 2], axis=1), dp[pr], rcond=None)[0]
    umf_up = (-ar_ + math.sqrt(ar_ * ar_ + 4 * br_ * weight)) / (2 * br_) if br_ > 0 else weight / ar_
    # The settled bed's own mean gas fraction: pellets' volume over the area times the
    # height of the 99th-percentile pellet centre plus a radius.
    bed_h = np.percentile(z_end, 99) + d / 2
    eps_bed = 1 - n * vp / (area * bed_h)
    ergun_bed = ergun_umf(d, eps_bed, weight, bed_h)
    ref = wen_yu(d)
    err = (umf - ref) / ref
    print(f"{label}: {n} pellets, W = {weight:.1f} Pa, fluidized plateau {plateau:.1f} Pa; "
          f"U_mf falling branch {umf:.3f} m/s, rising branch {umf_up:.3f} m/s, Wen-Yu {ref:.3f} m/s, "
          f"error {100 * err:+.1f} %; settled bed {1000 * bed_h:.1f} mm, mean gas fraction "
          f"{eps_bed:.3f}, Ergun U_mf for it {ergun_bed:.3f} m/s (falling branch {100 * (umf / ergun_bed - 1):+.1f} % of it)")
    for tt, uu, pp in zip(t[::10], u[::10], dp[::10]):
        print(f"  t {tt:.3f} s  U {uu:.3f} m/s  dp {pp:.1f} Pa")
    h.check(abs(err) < 0.15, f"{label}: U_mf within 15 % of Wen-Yu")
