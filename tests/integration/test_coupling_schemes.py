"""Coupling schemes and the drag time interpolation through the real processes with fv
(issue 5): the sequential and the parallel scheme, each with and without
coupling.drag_time_interpolation, must agree within splitting error.

Case (configs/dilute-cloud.yaml): 512 pellets, no contacts, released into an upflow that
ramps from 0 to 3 m/s superficial over 0.05 s (the cfd.fv.ramp keys), so gas and pellets
both change smoothly and the coupling is strong both ways. Compared: the mean pellet
velocity after 0.05 s (about -0.424 m/s).
- splitting error: the schemes are first-order in the coupling step dt; the sequential run
  without interpolation changes by |Q(dt) - Q(dt/2)| = 1.1e-3 m/s from dt = 1 ms to 0.5 ms,
  so its error at 1 ms is about twice that, 2.2e-3 m/s (Richardson, first order). The four
  combinations at dt = 1 ms must agree within 1 % of the mean velocity (4.2e-3 m/s, about
  twice that error estimate; measured spread 2.7e-3);
- sequential against parallel (without interpolation) must converge with dt: their
  difference at 0.5 ms below half of that at 1 ms (measured 8.0e-4 -> 3.3e-5 m/s).
Measured and left open: in this cloud, with interpolation the result converges at first
order to a limit 0.18 % (7.5e-4 m/s) away from the one without (dt down to 62.5 us); the
cause is not found (a guess: the PCM gas fraction of the lattice cloud jumps when a whole
layer crosses a cell face, and the extrapolated gas overshoots there).
Second case, the interpolation itself: one pellet in a single-cell column whose upflow ramps
from 0 to 11 m/s over 0.2 s (configs/terminal-velocity-fv.yaml; the gas velocity rises
linearly in time, so a force held over the step lags by dt/2). Without interpolation the
pellet velocity at 0.2 s is first-order in dt (changes 4.2e-3 m/s from 1 ms to 0.5 ms);
with it, the force follows the gas through the substeps and the result changes 40 times
less; the two converge to each other (difference halves with dt)."""
import os

import h5py

import harness as h

cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "dilute-cloud.yaml")


def mean_vz(dt, scheme, interp):
    out = h.tmpdir("schemes")
    p = h.start_run(cfg, out, f"run.coupling_dt={dt}", f"dem.substeps={round(dt / 1e-5)}",
                    f"run.scheme={scheme}", f"coupling.drag_time_interpolation={interp}")
    log, _ = p.communicate(timeout=300)
    if p.returncode != 0:
        print(log)
    h.check(p.returncode == 0, f"dt {dt}, {scheme}, interpolation {interp}: run exited 0")
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        o, c = f["frames/offset"][-1], f["frames/count"][-1]
        t = f["frames/time"][-1]
        v = f["particles/velocity"][o:o + c, 2].mean()
    h.check(abs(t - 0.05) < 1e-9, "the run reached 0.05 s")
    # The step breakdown shows each solver's own busy time; in the parallel scheme also the
    # side-by-side time and the overlap (it used to report CFD as 0 s there).
    with open(os.path.join(out, "logs", "coupler.log")) as f:
        line = [x for x in f.read().splitlines() if "] breakdown of " in x][-1]
    cfd_s = float(line.split("CFD ", 1)[1].split(" s", 1)[0])
    h.check(cfd_s > 0, f"{scheme}: the breakdown shows the CFD's own busy time ({cfd_s} s)")
    h.check(("side by side" in line) == (scheme == "parallel") and "transport -" not in line,
            f"{scheme}: side-by-side time and overlap in the parallel scheme only: {line[:200]}")
    return v


q = {(s, i): mean_vz(1e-3, s, i) for s in ("sequential", "parallel") for i in ("false", "true")}
for k, v in q.items():
    print(f"dt = 1 ms, {k[0]}, interpolation {k[1]}: mean v_z {v:.6f} m/s")
ref = q[("sequential", "false")]
spread = max(q.values()) - min(q.values())
h.check(spread < 0.01 * abs(ref),
        f"all four agree within 1 % of the mean velocity (spread {spread:.2e} m/s)")
half = {s: mean_vz(5e-4, s, "false") for s in ("sequential", "parallel")}
d1 = abs(q[("sequential", "false")] - q[("parallel", "false")])
d2 = abs(half["sequential"] - half["parallel"])
print(f"sequential - parallel: {d1:.2e} m/s at 1 ms, {d2:.2e} at 0.5 ms; "
      f"sequential changes by {abs(half['sequential'] - ref):.2e} m/s from 1 to 0.5 ms")
h.check(d2 < 0.5 * d1, "sequential and parallel converge to each other as dt halves")

# The interpolation on one pellet in a ramped upflow (single-cell column: the gas velocity
# is the inflow, known and linear in time).
tv = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "terminal-velocity-fv.yaml")


def pellet_vz(dt, interp):
    out = h.tmpdir("schemes1")
    p = h.start_run(tv, out, "grid.lower=[-0.05, -0.05, 0]", "grid.upper=[0.05, 0.05, 2]",
                    "grid.cells=[1, 1, 40]", "dem.insertion.lattice.origin=[0, 0, 1]",
                    "run.end_time=0.2", "cfd.fv.inlet_1.flow_rate=400", "cfd.fv.ramp.up_time=0.2",
                    f"run.coupling_dt={dt}", f"dem.substeps={round(dt / 2e-5)}",
                    f"coupling.drag_time_interpolation={interp}")
    log, _ = p.communicate(timeout=300)
    if p.returncode != 0:
        print(log)
    h.check(p.returncode == 0, f"one pellet, dt {dt}, interpolation {interp}: run exited 0")
    times, counts, offsets, vel, pos = h.read_h5(out)
    return vel[-1, 2]


r = {(dt, i): pellet_vz(dt, i) for dt in (1e-3, 5e-4) for i in ("false", "true")}
for k, v in r.items():
    print(f"one pellet, dt {k[0]}, interpolation {k[1]}: v_z {v:.6f} m/s")
held = abs(r[(1e-3, "false")] - r[(5e-4, "false")])
interp = abs(r[(1e-3, "true")] - r[(5e-4, "true")])
gap1 = abs(r[(1e-3, "true")] - r[(1e-3, "false")])
gap2 = abs(r[(5e-4, "true")] - r[(5e-4, "false")])
print(f"one pellet: change from 1 to 0.5 ms {held:.2e} (held) vs {interp:.2e} m/s (interpolated); "
      f"interpolated - held {gap1:.2e} -> {gap2:.2e} m/s")
h.check(interp < 0.2 * held, "one pellet: the interpolated force is far less dependent on dt")
h.check(gap2 < 0.6 * gap1, "one pellet: held and interpolated converge to each other (first order)")
