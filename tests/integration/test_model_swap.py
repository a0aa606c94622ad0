"""Swapping the drag law or the mapping in the config changes nothing else (issue 5).
Base: configs/coarse-coupling.yaml (a fixed bed across a tube wall, coupling grid coarser
than the fluid grid, Gidaspow drag, PCM). Each variant sets only coupling.drag.model or
coupling.mapping on the command line; for each:
- the resolved configuration (config.resolved.yaml, the keys in force) differs from the
  base run's only in coupling.drag.* or coupling.mapping / its own parameter block;
- the initial particles (frame 0 of particles.h5) are bitwise the same;
- the run passes the conservation checks: solid volume on the fluid grid equals the pellets'
  to round-off (1e-12 relative), drag on the pellets equals the gas momentum loss
  (exchange.csv) to round-off (1e-12 relative);
- and the model does act: the bed pressure drop differs from the base run's (a swap that
  silently did nothing would pass the other checks)."""
import csv
import math
import os

import h5py
import numpy as np
import yaml

import harness as h

cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "coarse-coupling.yaml")
d, n = 1.75e-3, 20 * 20 * 12
vp_total = n * math.pi * d ** 3 / 6
vcell = (0.042 / 12) ** 2 * (0.105 / 30)


def flatten(tree, prefix=""):
    out = {}
    for k, v in tree.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def run(label, *sets):
    out = h.tmpdir("swap")
    p = h.start_run(cfg, out, *sets)
    log, _ = p.communicate(timeout=300)
    if p.returncode != 0:
        print(log)
    h.check(p.returncode == 0, f"{label}: run exited 0")
    with open(os.path.join(out, "config.resolved.yaml")) as f:
        conf = flatten(yaml.safe_load(f))
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        c0 = f["frames/count"][0]
        x0 = f["particles/position"][:c0]
    with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
        eps = f["fields/gas_fraction"][-1]
        gp = f["fields/pressure_gradient"][-1, :, :, :, 2]
    solid = ((1 - eps) * vcell).sum()
    h.check(abs(solid - vp_total) < 1e-12 * vp_total, f"{label}: solid volume conserved ({solid:.15e} m3)")
    with open(os.path.join(out, "exchange.csv")) as f:
        rows = list(csv.DictReader(f))[1:]
    worst = max(abs(float(r["drag_on_particles_z_N"]) - float(r["from_gas_z_N"])) / abs(float(r["from_gas_z_N"]))
                for r in rows)
    h.check(worst < 1e-12, f"{label}: third law to {worst:.1e}")
    dp = -(gp.mean(axis=(1, 2)) * 0.0035).sum()
    return conf, x0, dp


base_conf, base_x0, base_dp = run("base (gidaspow, pcm)")
variants = [("drag beetstra", "coupling.drag.model=beetstra", ("coupling.drag.",)),
            ("drag tang", "coupling.drag.model=tang", ("coupling.drag.",)),
            ("drag wen_yu", "coupling.drag.model=wen_yu", ("coupling.drag.",)),
            ("mapping divided", "coupling.mapping=divided", ("coupling.mapping", "coupling.divided.")),
            ("mapping gaussian", "coupling.mapping=gaussian", ("coupling.mapping", "coupling.gaussian."))]
for label, setting, allowed in variants:
    conf, x0, dp = run(label, setting)
    changed = sorted(k for k in set(conf) | set(base_conf) if conf.get(k) != base_conf.get(k))
    stray = [k for k in changed if not k.startswith(allowed)]
    print(f"{label}: resolved keys that differ: {changed}; pressure drop {dp:.6f} Pa (base {base_dp:.6f})")
    h.check(changed and not stray, f"{label}: only {', '.join(allowed)} keys differ (stray: {stray})")
    h.check(np.array_equal(x0, base_x0), f"{label}: same initial particles, bitwise")
    h.check(abs(dp - base_dp) > 1e-6 * abs(base_dp), f"{label}: the swapped model acts (pressure drop changed)")
