"""`wurster sweep` of runs too short for the analysis to find the bed surface (issue 18): the
quickstart preset cut to 0.02 s at two pellet densities. The runs succeed, so the sweep exits
0; the comparison cannot be made (no level of the annulus reaches the bed's solids fraction
yet), and the sweep says so per run, on stderr and in sweep.csv's `compared` column, with the
way out. Given the bed height (--analyze-arg), the same family is compared."""
import csv
import os
import subprocess

import harness as h


def sweep(out, *extra):
    args = [h.exe("wurster"), "sweep", h.config("default.yaml"), "--output", out,
            "--parallel", "2", "--set", "run.end_time=0.02",
            "--vary", "dem.particle.density=1400,1600", *extra]
    p = subprocess.run(args, capture_output=True, text=True, timeout=300)
    print(p.stderr[-2500:])
    with open(os.path.join(out, "sweep.csv")) as f:
        return p, {r["label"]: r for r in csv.DictReader(f)}


members = ["quickstart-density-1400", "quickstart-density-1600"]
out = h.tmpdir("sweep-short")
p, rows = sweep(out)
h.check(p.returncode == 0, f"the sweep of short runs exits 0 (rc {p.returncode})")
h.check(sorted(rows) == members and all(rows[m]["outcome"] == "finished" for m in members),
        "sweep.csv lists both runs as finished")
for m in members:
    h.check(rows[m]["compared"].startswith("no: geometry.bed_surface_mm = auto"),
            f"sweep.csv says why {m} was not compared: {rows[m]['compared']!r}")
    h.check(f"not compared: {m}: geometry.bed_surface_mm = auto" in p.stderr,
            f"the sweep names {m} and the reason on stderr")
h.check("--analyze-arg=geometry.bed_surface_mm=H" in p.stderr, "the sweep says how to compare them")
h.check(not os.path.exists(os.path.join(out, "compare", "index.html")),
        "no comparison report pretends to compare them")

out = h.tmpdir("sweep-short-bed")
p, rows = sweep(out, "--analyze-arg=--set", "--analyze-arg=geometry.bed_surface_mm=30")
h.check(p.returncode == 0, f"with the bed height given the sweep exits 0 (rc {p.returncode})")
h.check(all(rows[m]["compared"] == "yes" for m in members), "sweep.csv: both runs compared")
with open(os.path.join(out, "compare", "index.html")) as f:
    html = f.read()
h.check(all(m in html for m in members), "the comparison report names both runs")
