"""A 1.75 mm pellet in still air and in an upward flow, through the three real processes
(coupler, dem-node, cfd-node with the prescribed backend): the settled velocity must match
the terminal velocity of docs/models/gas.md (terminal velocity) within 0.5 %.

The reference is computed here independently of the C++ code: force balance
(rho_p - rho) V g = K_p w with K_p from Schiller-Naumann (C_D = 24/Re (1 + 0.15 Re^0.687)),
solved by bisection.

Optional argument: a dem.backend name (liggghts: the same runs through LIGGGHTS)."""
import math
import sys

import harness as h


def terminal_velocity(d, rho_p, rho, mu, g=9.81):
    def excess(w):
        re = rho * d * w / mu
        cd = 24 / re * (1 + 0.15 * re ** 0.687) if re <= 1000 else 0.44
        return (rho_p - rho) * g * math.pi * d ** 3 / 6 - 0.5 * rho * cd * math.pi * d ** 2 / 4 * w * w
    lo, hi = 1e-6, 100.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


d, rho_p, rho, mu = 1.75e-3, 1500.0, 1.2041, 1.813e-5
vt = terminal_velocity(d, rho_p, rho, mu)
# docs/models/gas.md, terminal velocity table gives 7.95 m/s (3 digits) for these values: cross-check the reference.
h.check(abs(vt - 7.95) < 0.005, f"reference terminal velocity {vt:.4f} m/s matches docs/models/gas.md's 7.95")

backend = h.dem_backend(*sys.argv[1:2])
runs = {}
cases = (("still air", 0.0, []), ("upward flow 5 m/s", 5.0, []),
         ("upward flow 5 m/s, parallel scheme, divided mapping", 5.0,
          ["run.scheme=parallel", "coupling.mapping=divided"]))
for label, gas_w, extra in cases:
    out = h.tmpdir("tv")
    p = h.start_run(h.config("terminal-velocity.yaml"), out, "run.end_time=6.0",
                    f"cfd.prescribed.velocity=[0, 0, {gas_w}]", *extra, *backend)
    log, _ = p.communicate(timeout=300)
    print(log)
    h.check(p.returncode == 0, f"{label}: run exited 0")
    times, counts, offsets, vel, pos = h.read_h5(out)
    vz = vel[:, 2]
    slip = gas_w - vz[-1]
    err = abs(slip - vt) / vt
    print(f"{label}: particle v_z = {vz[-1]:.5f} m/s, slip = {slip:.5f}, v_t = {vt:.5f}, "
          f"error = {100 * err:.4f} %")
    # The drag is explicit over a coupling step, which lags but vanishes at steady state, so
    # the settled slip should be v_t far inside the 0.5 % of the issue.
    h.check(err < 0.005, f"{label}: settled slip within 0.5 % of terminal velocity")
    # Settled, not passing through: over the last 0.5 s the velocity changes by < 0.05 %.
    h.check(abs(vz[-1] - vz[-11]) < 5e-4 * vt, f"{label}: velocity has settled")
    h.check(h.xmf_frames(out) == len(times), f"{label}: XDMF lists every HDF5 frame")

    runs[label] = vel

# With a prescribed (one-way) gas the schemes differ only in which particle data the CFD
# receives, which it ignores; a single particle is alone in its cell with any mapping. So
# the trajectories must agree exactly: a check that the parallel path loses nothing.
a, b = runs["upward flow 5 m/s"], runs["upward flow 5 m/s, parallel scheme, divided mapping"]
h.check(a.shape == b.shape and (a == b).all(), "parallel scheme reproduces the sequential trajectory")
