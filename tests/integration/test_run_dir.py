"""Nothing lost to a wrong argument (issue 17): --overwrite replaces only a folder that
wurster run made (it holds .wurster-run) and refuses anything else, naming it: a plain
file, a folder of other data, runs/ itself (what run.name "" named). After the launcher
itself is SIGKILLed, both .h5 carry HDF5's "open for write" marks and plain readers refuse
them; `wurster repair RUN_DIR` (and `wurster run --restart`) clear them, and every frame
written before the kill reads back."""
import os
import re
import shutil
import signal
import subprocess

import h5py  # Debian's python3-h5py

import harness as h

W = h.exe("wurster")
CFG = h.config("terminal-velocity.yaml")
SHORT = ["--set", "run.end_time=0.004", "--no-progress"]


def wurster(*args, cwd=None):
    p = subprocess.run([W, *args], capture_output=True, text=True, timeout=120, cwd=cwd)
    print(f"wurster {' '.join(args)}: rc={p.returncode}\n{p.stderr.strip()}")
    return p


base = h.tmpdir("rundir")
# runs/ with another run's results in it; run.name "" would have made runs/ the target.
other = os.path.join(base, "runs", "other")
os.makedirs(other)
with open(os.path.join(other, "results.csv"), "w") as f:
    f.write("precious\n")
p = wurster("run", CFG, "--output", os.path.join(base, "runs"), "--overwrite", *SHORT)
h.check(p.returncode == 2 and "is not a Wurster run directory" in p.stderr and
        os.path.join(base, "runs") in p.stderr, "--overwrite of runs/ is refused, naming it")
h.check(os.path.exists(os.path.join(other, "results.csv")), "the other run's results are kept")
p = wurster("run", CFG, "--set", 'run.name=""', "--overwrite", *SHORT, cwd=base)
h.check(p.returncode == 2 and "run.name: value '' is empty" in p.stderr, "run.name '' is refused")
h.check(os.path.exists(os.path.join(other, "results.csv")), "runs/ is still there")

plain = os.path.join(base, "notes.txt")
with open(plain, "w") as f:
    f.write("keep\n")
p = wurster("run", CFG, "--output", plain, "--overwrite", *SHORT)
h.check(p.returncode == 2 and "is a file, not a run directory" in p.stderr and plain in p.stderr,
        "--overwrite of a plain file is refused, naming it")
with open(plain) as f:
    h.check(f.read() == "keep\n", "the file is unchanged")

# A run directory wurster made is replaced.
run = os.path.join(base, "run")
p = wurster("run", CFG, "--output", run, *SHORT)
h.check(p.returncode == 0 and os.path.isfile(os.path.join(run, ".wurster-run")),
        "a run writes the .wurster-run marker")
p = wurster("run", CFG, "--output", run, "--overwrite", *SHORT)
h.check(p.returncode == 0, "--overwrite replaces a run directory")

# The launcher SIGKILLed mid-run: its children die with it (PDEATHSIG), nobody closes the
# HDF5 files.
killed = os.path.join(base, "killed")
lp = h.start_run(CFG, killed, "run.end_time=1000", "run.output_interval=0.002")
h.wait_until(lambda: h.progress_step(killed) >= 20 or lp.poll() is not None, 60,
             "the run to make progress")
p = wurster("repair", killed)
h.check(p.returncode != 0 and "is still going" in p.stderr, "repair refuses a live run")
p = wurster("run", CFG, "--output", killed, "--overwrite", *SHORT)
h.check(p.returncode == 2 and "is still going" in p.stderr, "--overwrite refuses a live run")
pids = h.started_pids(killed)
os.kill(lp.pid, signal.SIGKILL)
lp.wait(timeout=10)
h.wait_until(lambda: not any(h.alive(pid) for pid in pids.values()), 10,
             "the launcher's processes to die with it")
files = [os.path.join(killed, n) for n in ("particles.h5", "gas.h5")
         if os.path.exists(os.path.join(killed, n))]
h.check(len(files) == 2, "the killed run left particles.h5 and gas.h5")


def plain_open(path):
    try:
        with h5py.File(path, "r") as f:
            return len(f["frames/time"])
    except OSError as e:
        return str(e)


for f in files:
    r = plain_open(f)
    h.check(isinstance(r, str), f"before: a plain reader refuses {os.path.basename(f)} ({r})")
with h5py.File(files[0], "r", swmr=True) as f:
    frames = len(f["frames/time"])
# wurster-analyze, the other command that touches a run, clears them too (on a copy).
copy = os.path.join(base, "killed-copy")
shutil.copytree(killed, copy)
a = subprocess.run([h.exe("wurster-analyze"), "analyze", copy, "--out", os.path.join(base, "rep")],
                   capture_output=True, text=True, timeout=120)
print(a.stdout[-500:], a.stderr[-500:])
with open(os.path.join(base, "rep", "summary.json")) as f:
    summary = f.read()
h.check(a.returncode == 0 and "cleared the write mark a killed run left on" in summary,
        "wurster-analyze clears the marks and says so in its report")
h.check(plain_open(os.path.join(copy, "particles.h5")) == frames,
        "after analyze the copy's particles.h5 opens plainly")
p = wurster("repair", killed)
h.check(p.returncode == 0 and all(f in p.stderr for f in files), "wurster repair names both files")
for f in files:
    r = plain_open(f)
    h.check(isinstance(r, int) and r > 0, f"after: {os.path.basename(f)} opens plainly, {r} frames")
h.check(plain_open(files[0]) == frames, f"particles.h5 keeps its {frames} frames")
p = wurster("repair", killed)
h.check(p.returncode == 0 and "cleared" not in p.stderr, "a second repair has nothing to do")
p = wurster("repair", base)
h.check(p.returncode == 2 and "is not a Wurster run directory" in p.stderr,
        "repair refuses a folder that is no run directory")

# --restart clears the marks by itself (then continues the run a little further).
killed2 = os.path.join(base, "killed2")
RESTART = ["run.output_interval=0.002", "run.checkpoint_interval=0.01"]
lp = h.start_run(CFG, killed2, "run.end_time=1000", *RESTART)
h.wait_until(lambda: h.progress_step(killed2) >= 20 or lp.poll() is not None, 60,
             "the second run to make progress")
os.kill(lp.pid, signal.SIGKILL)
lp.wait(timeout=10)
pids = h.started_pids(killed2)
h.wait_until(lambda: not any(h.alive(pid) for pid in pids.values()), 10,
             "the second run's processes to die")
with open(os.path.join(killed2, "run.log")) as f:
    t_last = float(re.findall(r"t = ([0-9.]+) /", f.read())[-1])
h.check(isinstance(plain_open(os.path.join(killed2, "particles.h5")), str),
        "the second killed run's particles.h5 is marked")
p = wurster("run", CFG, "--output", killed2, "--restart", "--set", f"run.end_time={t_last + 0.01}",
            *sum((["--set", s] for s in RESTART), []), "--no-progress")
h.check("cleared the write mark a killed run left on" in p.stderr, "--restart clears the marks\n" + p.stderr[-1500:])
h.check(p.returncode == 0, "the restarted run finishes")
h.check(isinstance(plain_open(os.path.join(killed2, "particles.h5")), int),
        "its particles.h5 opens plainly")
