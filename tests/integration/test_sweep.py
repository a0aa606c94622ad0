"""`wurster sweep` (issue 8 item 4): a family of runs from presets and a key over a list
of values, two at a time, then one comparison report across them. The family here is the
tube-spray case (tests/integration/configs/tube-spray.yaml, the former quickstart) at two pellet densities, cut to 0.05 s; the test checks
that each member ran in its own folder with its own value, that the table lists every
member, and that wurster-analyze compare wrote a report naming them. A bad value in the
family must be refused before anything starts (exit 2, no run folder). Ctrl-C stops the
family cleanly and --restart continues it from the members' checkpoints."""
import csv
import os
import subprocess

import harness as h

out = h.tmpdir("sweep")
args = [h.exe("wurster"), "sweep", h.test_config("tube-spray.yaml"), "--output", out, "--parallel", "2",
        "--set", "run.end_time=0.05", "--vary", "dem.particle.density=1400,1600"]
p = subprocess.run(args, capture_output=True, text=True, timeout=600)
print(p.stdout[-2000:], p.stderr[-3000:])
h.check(p.returncode == 0, "wurster sweep exited 0")
members = ["tube-spray-density-1400", "tube-spray-density-1600"]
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
p = subprocess.run([h.exe("wurster"), "sweep", h.test_config("tube-spray.yaml"), "--output", bad,
                    "--vary", "dem.particle.density=1500,-3"], capture_output=True, text=True)
print(p.stderr[-1000:])
h.check(p.returncode == 2 and "dem.particle.density" in p.stderr and "-3" in p.stderr,
        "a bad value in the family is refused naming the key and the value (exit 2)")
h.check(not any(os.scandir(bad)), "nothing was started for the refused family")

# Ctrl-C (SIGINT to the sweep's process group) stops every running member cleanly, starts
# no more, exits 130; `--restart` then continues the stopped members from their
# checkpoints and runs the one never started.
import signal
import time
intr = h.tmpdir("sweep-int")
args = [h.exe("wurster"), "sweep", h.test_config("tube-spray.yaml"), "--output", intr, "--parallel", "2",
        "--set", "run.end_time=0.4", "--set", "run.checkpoint_interval=0.02",
        "--vary", "dem.particle.density=1400,1600,1800"]
p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                     start_new_session=True)
first = os.path.join(intr, "tube-spray-density-1400")
h.wait_until(lambda: os.path.isdir(os.path.join(first, "checkpoints")) and
             any(os.path.exists(os.path.join(first, "checkpoints", c, "MANIFEST"))
                 for c in os.listdir(os.path.join(first, "checkpoints"))),
             120, "a checkpoint of the first member")
os.killpg(p.pid, signal.SIGINT)
log, _ = p.communicate(timeout=60)
print(log[-1500:])
h.check(p.returncode == 130, "the interrupted sweep exited 130")
with open(os.path.join(intr, "sweep.csv")) as f:
    rows = {r["label"]: r["outcome"] for r in csv.DictReader(f)}
h.check(rows["tube-spray-density-1800"] == "not started", "no member was started after Ctrl-C")
p = subprocess.run(args + ["--restart"], capture_output=True, text=True, timeout=600)
print(p.stderr[-1500:])
h.check(p.returncode == 0, "sweep --restart finished the family")
with open(os.path.join(first, "run.log")) as f:
    h.check("restart from the checkpoint of step" in f.read(),
            "the stopped member continued from its checkpoint")
