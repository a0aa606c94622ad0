"""The quickstart (configs/default.yaml, scripts/quickstart.sh; issue 8 item 2), cut short:
all four processes start on the small coater (vessel walls, fv grid with the vessel
blocked, spray and drying on), run END_TIME simulated seconds, and write a ParaView-ready
run directory; wurster-analyze then takes the vessel from the run's resolved config and
writes its report. The full-length run (3 s, a few minutes) is what the README's first
command does; here CI checks that it starts and that its outputs are complete.

Usage: test_quickstart.py [END_TIME] (default 0.05 s = 50 coupling steps). The pellets are
still falling then, so the bed surface is given (--set geometry.bed_surface_mm=30, which also
checks that --set overrides the run's vessel); the automatic one needs a settled bed."""
import os
import subprocess
import sys

import h5py

import harness as h

end_time = float(sys.argv[1]) if len(sys.argv) > 1 else 0.05
out = h.tmpdir("quickstart")
run_dir = os.path.join(out, "run")
p = h.start_run(h.config("default.yaml"), run_dir, f"run.end_time={end_time}")
log, _ = p.communicate(timeout=600)
print(log[-2000:])
h.check(p.returncode == 0, "the quickstart run exited 0")
for name in ("particles.h5", "particles.xmf", "particles.xdmf.h5", "gas.h5", "gas.xmf",
             "gas.xdmf.h5", "coating.csv",
             "balances.csv", "timings.csv", "config.resolved.yaml"):
    h.check(os.path.exists(os.path.join(run_dir, name)), f"run directory has {name}")
with open(os.path.join(run_dir, "config.resolved.yaml")) as f:
    resolved = f.read()
# The parallel scheme gives DEM and fv each half of the cores (runconfig implied values).
cores = os.cpu_count() or 1
h.check(f"threads: {max(1, cores // 2)} " in resolved, "dem.threads is half of the cores")
with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f:
    frames = len(f["frames/time"])
    count = int(f["frames/count"][-1])
    t_last = float(f["frames/time"][-1])
# 60 g of 3 mm pellets of 1500 kg/m3: 60e-3 / (1500 pi 0.003^3 / 6) = 2829.4, and the fill
# stops at the first pellet that reaches the mass.
h.check(count == 2830, f"2830 pellets in the last frame (got {count})")
h.check(abs(t_last - end_time) < 1e-9, f"last frame at the end time ({t_last} s)")
h.check(frames == round(end_time / 0.01) + 1, f"one frame per 0.01 s plus the first ({frames})")

report = os.path.join(out, "report")
a = subprocess.run([h.exe("wurster-analyze"), "analyze", run_dir, "--out", report,
                    "--set", "geometry.bed_surface_mm=30"],
                   capture_output=True, text=True, timeout=300)
print(a.stdout[-1500:], a.stderr[-1500:])
h.check(a.returncode == 0, "wurster-analyze exited 0")
h.check("tube 25 mm x 75 mm at a 15 mm gap" in a.stdout,
        "the analysis took the half-scale vessel from the run's resolved config")
for name in ("index.html", "summary.csv", "ctd.svg", "rtd.svg", "growth.csv"):
    h.check(os.path.exists(os.path.join(report, name)), f"report has {name}")
h.check("bed surface 30.0" in a.stdout, "the --set bed surface overrides the run's automatic one")
