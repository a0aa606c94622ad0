"""The computed distributor split (docs/models/distributor.md) through the real processes:
STREA-1 run 2 with its 200 g of pellets and configs/strea1/computed-split-run-02.yaml for 3
coupling steps of 1e-5 s (one DEM substep each, as the preset tests). At the first step the
gas is at rest and hydrostatic, so the pressure referred to z = 0 is the same above both
parts and the plenum's solution is its equal-pressure split, 0.7785 (cfd_tests
DistributorPlenum.ScreenedBranchesAndTheStrea1EmptyVessel); the inlets move from the imposed
0.582 toward it by dt / relaxation_time = 1e-3. The cfd-node log must show both, and the two
parts' flows must add up to the 73.3 m3/h of fluidization air. (The solutions of the next
steps are not checked: after the impulsive start the pressures carry the gas's inertia,
rho L U / dt at dt = 1e-5 s, and the solution swings outside [0, 1] while the relaxation keeps
the inlets near the start; docs/models/distributor.md.)"""
import os
import re
import subprocess

import harness as h

dt = 1e-5
steps = 3
out = h.tmpdir("split")
args = [h.exe("wurster"), "run", h.config("strea1/computed-split-run-02.yaml"), "--output", out,
        "--overwrite", "--no-progress", "--set", f"run.coupling_dt={dt}", "--set", "dem.substeps=1",
        "--set", f"run.end_time={steps * dt}", "--set", "run.output_interval=0",
        "--set", "run.checkpoint_interval=0"]
p = subprocess.run(args, capture_output=True, text=True, timeout=600)
print(p.stdout[-2000:], p.stderr[-2000:])
h.check(p.returncode == 0, f"run 2 with the computed split ran {steps} coupling steps")
with open(os.path.join(out, "logs", "cfd-node.log")) as f:
    log = f.read()
lines = re.findall(r"distributor split computed .* at t = ([0-9.e-]+) s: central fraction ([0-9.e-]+) "
                   r"\(plenum solution ([0-9.e-]+)", log)
print("\n".join(str(l) for l in lines))
h.check(len(lines) == steps, f"the split is logged at each of the {steps} output times ({len(lines)})")
t1, f1, s1 = (float(x) for x in lines[0])
# 1e-4: the log prints 6 digits; the plenum's equal-pressure split is 0.778502 there.
h.check(abs(s1 - 0.7785) < 1e-4, f"first plenum solution {s1} = the equal-pressure split 0.7785")
want = 0.582 + dt / 0.01 * (s1 - 0.582)
h.check(abs(f1 - want) < 2e-6, f"first central fraction {f1} = 0.582 + (dt / 0.01) (solution - 0.582) = {want:.6f}")
flows = [float(q) for q in re.findall(r"fv:   (?:central base|orifice ring): ([0-9.e-]+) m3/h", log)[-2:]]
h.check(abs(sum(flows) - 73.3) < 1e-3, f"base + ring = {sum(flows):.4f} m3/h = 73.3 (6 digits printed)")
