"""`wurster sweep` (issue 8 item 4): a family of runs from presets and a key over a list
of values, two at a time, then one comparison report across them. The family here is the
quickstart (configs/default.yaml) at two pellet densities, cut to 0.05 s; the test checks
that each member ran in its own folder with its own value, that the table lists every
member, and that wurster-analyze compare wrote a report naming them. A bad value in the
family must be refused before anything starts (exit 2, no run folder)."""
import csv
import os
import subprocess

import harness as h

out = h.tmpdir("sweep")
args = [h.exe("wurster"), "sweep", h.config("default.yaml"), "--output", out, "--parallel", "2",
        "--set", "run.end_time=0.05", "--vary", "dem.particle.density=1400,1600"]
p = subprocess.run(args, capture_output=True, text=True, timeout=600)
print(p.stdout[-2000:], p.stderr[-3000:])
h.check(p.returncode == 0, "wurster sweep exited 0")
members = ["quickstart-density-1400", "quickstart-density-1600"]
for m, rho in zip(members, ("1400", "1600")):
    with open(os.path.join(out, m, "config.resolved.yaml")) as f:
        text = f.read()
    h.check(f"density: {rho}" in text, f"{m} ran with dem.particle.density = {rho}")
    h.check(os.path.exists(os.path.join(out, m, "particles.h5")), f"{m} wrote particles.h5")
with open(os.path.join(out, "sweep.csv")) as f:
    rows = list(csv.DictReader(f))
h.check([r["label"] for r in rows] == members and all(r["outcome"] == "finished" for r in rows),
        "sweep.csv lists both members as finished")
with open(os.path.join(out, "compare", "index.html")) as f:
    html = f.read()
h.check(all(m in html for m in members), "the comparison report names both members")

bad = h.tmpdir("sweep-bad")
p = subprocess.run([h.exe("wurster"), "sweep", h.config("default.yaml"), "--output", bad,
                    "--vary", "dem.particle.density=1500,-3"], capture_output=True, text=True)
print(p.stderr[-1000:])
h.check(p.returncode == 2 and "dem.particle.density" in p.stderr and "-3" in p.stderr,
        "a bad value in the family is refused naming the key and the value (exit 2)")
h.check(not any(os.scandir(bad)), "nothing was started for the refused family")
