"""Presets of configs/ (issue 8 item 1): a preset validates, names its source row of
docs/cases.md, and runs for a few coupling steps through the real processes with its
own geometry and its own particles (the insertion of the whole batch, the vessel walls, the
fv grid with the vessel blocked), so that a preset that cannot start is caught in CI.

Usage: test_presets.py PRESET [STEPS]
To keep CI short the run is cut to STEPS (default 3) coupling steps of 1e-5 s with one DEM
substep each: the DEM step stays the presets' 1e-5 s (1e-3 s / 100 substeps), only the
coupling is tighter, and the checkpoint interval is set to one step so that every process
writes and the coupler manifests a checkpoint; output every step. The count of pellets in
particles.h5 must equal the batch mass over the mass of one pellet (monodisperse: to the
one pellet the fill rounds; a mixture: the sum over its components' masses)."""
import csv
import math
import os
import re
import subprocess
import sys

import harness as h

preset = sys.argv[1]
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 3
path = preset if os.path.isabs(preset) else os.path.join(h.SOURCE, "configs", preset)
with open(path) as f:
    text = f.read()
h.check(re.search(r"Source: docs/cases\.md, (STREA-1 particle-motion|LAB CC coating|LAB CC drying) runs", text) is not None,
        f"{preset} names its source row of docs/cases.md")

chk = subprocess.run([h.exe("wurster"), "check", path], capture_output=True, text=True)
h.check(chk.returncode == 0, f"wurster check {preset}: valid\n{chk.stderr[-1500:]}")
resolved = chk.stdout
h.check(re.search(r'description: "?STREA-1 run|description: "?LAB CC', resolved) is not None,
        "run.description names the case")
h.check("extends" not in resolved, "the resolved config is self-contained (no extends)")

dt = 1e-5
out = h.tmpdir("preset")
args = [h.exe("wurster"), "run", path, "--output", out, "--overwrite", "--no-progress",
        "--set", f"run.coupling_dt={dt}", "--set", "dem.substeps=1",
        "--set", f"run.end_time={steps * dt}", "--set", "run.output_interval=0",
        "--set", f"run.checkpoint_interval={dt}"]
p = subprocess.run(args, capture_output=True, text=True, timeout=1800)
print(p.stdout[-3000:], p.stderr[-3000:])
h.check(p.returncode == 0, f"{preset} ran {steps} coupling steps (exit 0)")

import h5py  # Debian's python3-h5py
with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
    frames = list(f["frames/step"][:])
    n = int(f["frames/count"][-1])
    o = int(f["frames/offset"][-1])
    d = f["particles/diameter"][o:o + n]
h.check(frames == list(range(steps + 1)), f"particles.h5 has frames of steps 0..{steps}")
rho = float(re.search(r"\n  particle:\n(?:    .*\n)*?    density: ([0-9.eE+-]+)", resolved).group(1))
fill = resolved[resolved.index("\n    fill:"):]
target = re.search(r"\n      target: (\w+)", fill).group(1)
batch = float(re.search(r"\n      mass: ([0-9.eE+-]+)", fill).group(1)) if target == "mass" else None
placed = rho * math.pi / 6 * float((d ** 3).sum())
# The fill draws pellets until the batch mass is reached: the placed mass exceeds it by
# less than the largest pellet.
largest = rho * math.pi / 6 * float(d.max()) ** 3
h.check(batch is None or 0 <= placed - batch < largest,
        f"{n} pellets, {1000 * placed:.2f} g placed for a {1000 * batch:.0f} g batch")
ck = sorted(os.listdir(os.path.join(out, "checkpoints")))
h.check(len(ck) >= 1 and os.path.exists(os.path.join(out, "checkpoints", ck[-1], "MANIFEST")),
        f"a complete checkpoint was written ({ck[-1]})")
# Momentum (Newton's third law): every coater preset takes the gas at a pellet from the
# pellet's mapping weights (coupling.interpolation: mapping; docs/coupler.md, "The gas at a
# pellet"), so the drag the pellets get is what the gas gives up, frame by frame, to the
# round-off of the sums (1e-9 of the largest drag of the run, or 1e-12 N).
h.check("interpolation: mapping" in resolved, "the preset takes the gas at a pellet from its mapping weights")
with open(os.path.join(out, "exchange.csv")) as f:
    ex = list(csv.DictReader(f))
scale = max([abs(float(r[f"from_gas_{a}_N"])) for r in ex for a in "xyz"] + [1e-3])
gap = max(abs(float(r[f"drag_on_particles_{a}_N"]) - float(r[f"from_gas_{a}_N"])) for r in ex for a in "xyz")
h.check(len(ex) == steps + 1 and gap <= 1e-9 * scale,
        f"the pellets' drag is the gas's loss in each of {len(ex)} frames (largest gap {gap:.1e} N, drag up to {scale:.1e} N)")
