"""`wurster study` (issue 16 item 2) on the tests' tiny study (tests/studies/tiny.yaml: two
short coupled runs of a 500-pellet box on one settled bed):

1. it runs: one bed made once (one dem-node step) and used by both runs, each run in its
   own folder with its own drag law, a done marker per run, comparison.csv with one row
   per run (the right names, seed, status, simulated time, wall time, revision),
   the summary README.md naming both, the plots as PNG files;
2. a second invocation skips both finished runs (it says so, their markers and attempt
   records are untouched, the bed is not made again);
3. a changed run definition is refused naming the run and the key, nothing started;
4. an interrupted study (Ctrl-C once a checkpoint exists) exits 130, and the next
   invocation continues the run from its checkpoint (wurster run --restart) to the end, with
   other neighbour-list settings (they compute the same contacts);
5. --report on a folder whose run was stopped reports it as partial;
6. a longer end time continues the finished run to it;
7. an attempt killed with the study (SIGKILL) is recorded at the next start, its wall
   time counted."""
import csv
import os
import signal
import subprocess
import time

import harness as h

wurster = h.exe("wurster")
tiny = os.path.join(h.SOURCE, "tests", "studies", "tiny.yaml")
box = h.test_config("restart-bed.yaml")


def study(path, out, *extra, timeout=300):
    p = subprocess.run([wurster, "study", path, "--output", out, "--progress-interval", "2"] +
                       list(extra), capture_output=True, text=True, timeout=timeout)
    print(f"rc={p.returncode}\n{p.stdout[-1500:]}{p.stderr[-3000:]}")
    return p


def rows_of(out):
    with open(os.path.join(out, "comparison.csv")) as f:
        return list(csv.DictReader(f))


# 1. The tiny study runs.
out = os.path.join(h.tmpdir("study"), "tiny")
t0 = time.monotonic()
p = study(tiny, out)
first_wall = time.monotonic() - t0
h.check(p.returncode == 0, "wurster study exited 0")
beds = os.listdir(os.path.join(out, "beds"))
h.check(beds == ["box500-seed-7"], f"one bed, for the recipe and seed 7 ({beds})")
h.check(p.stderr.count("started bed box500-seed-7 step-1") == 1 and
        p.stderr.count("started bed box500-seed-7 step-2") == 1, "the bed was made once, in two steps")
with open(os.path.join(out, "beds", "box500-seed-7", "step-2", "config.resolved.yaml")) as f:
    h.check("beds/box500-seed-7/step-1/dem_state.h5" in f.read(), "step 2 started from step 1's state")
bed_state = "beds/box500-seed-7/step-2/dem_state.h5"
h.check(os.path.exists(os.path.join(out, bed_state)), "the bed's dem_state.h5 exists")
for run, law in (("gidaspow", "gidaspow"), ("wen-yu", "wen_yu")):
    with open(os.path.join(out, "runs", run, "config.resolved.yaml")) as f:
        text = f.read()
    h.check(f"model: {law}" in text, f"{run} ran with the {law} drag law")
    h.check(bed_state in text and "model: bed_file" in text, f"{run} started from the bed")
    h.check(os.path.exists(os.path.join(out, "runs", run + ".done")), f"{run} has its done marker")
    h.check(os.path.exists(os.path.join(out, "runs", run, "particles.h5")), f"{run} wrote particles.h5")
rows = rows_of(out)
h.check([r["run"] for r in rows] == ["gidaspow", "wen-yu"], f"one table row per run ({[r['run'] for r in rows]})")
for r in rows:
    h.check(r["class"] == "all" and r["status"] == "done" and r["seed"] == "7",
            f"{r['run']}: class all, done, seed 7")
    h.check(abs(float(r["simulated_s"]) - 0.02) < 1e-9, f"{r['run']} reached its end time 0.02 s")
    h.check(float(r["wall_s"]) > 0 and r["revision"] != "", f"{r['run']} has wall time and revision")
    version = subprocess.run([wurster, "--version"], capture_output=True, text=True).stdout
    if "(git " in version:
        h.check(f"(git {r['revision']})" in version,
                f"{r['run']}: the revision is the build's ({r['revision']!r}; {version.strip()!r})")
    # 20 ms of a settled box: no pellet goes round, so the cycle columns are empty, not 0.
    h.check(r["cycles"] == "0" and r["cycle_time_s"] == "", f"{r['run']}: no cycles, empty cycle time")
for col in ("cycle_time_km_s", "cycle_time_little_s", "ctd_rsd", "residence_tube_s", "tube_fraction",
            "recirculations_per_cycle", "spray_residence_s", "entrance_distance_mm",
            "residence_downbed_little_s"):
    h.check(col in rows[0], f"the table has the column {col}")
with open(os.path.join(out, "README.md")) as f:
    md = f.read()
h.check("# Study tiny" in md and "gidaspow" in md and "wen-yu" in md, "the summary names both runs")
pngs = sorted(os.listdir(os.path.join(out, "plots")))
h.check(pngs == ["cycle_time.png", "residence.png", "spray.png"], f"the plots ({pngs})")
for png in pngs:
    with open(os.path.join(out, "plots", png), "rb") as f:
        h.check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{png} is a PNG")

# 2. Again: both runs are skipped, nothing is made again.
markers = {r: os.stat(os.path.join(out, "runs", r + ".done")).st_mtime_ns for r in ("gidaspow", "wen-yu")}
attempts = {r: open(os.path.join(out, "runs", r + ".attempts")).read() for r in markers}
t0 = time.monotonic()
p = study(tiny, out)
second_wall = time.monotonic() - t0
h.check(p.returncode == 0, "the second invocation exited 0")
for r in markers:
    h.check(f"{r}: done" in p.stderr and "skipped" in p.stderr, f"{r} was skipped")
    h.check(os.stat(os.path.join(out, "runs", r + ".done")).st_mtime_ns == markers[r],
            f"{r}'s done marker is untouched")
    h.check(open(os.path.join(out, "runs", r + ".attempts")).read() == attempts[r],
            f"{r} was not started again")
h.check("started" not in p.stderr, "nothing was started")
print(f"first invocation {first_wall:.1f} s, second {second_wall:.1f} s")

# 2b. The table takes the estimators' rows of summary.csv when the analysis writes them
# (cycle_time_km, cycle_time_little, residence_<region>_little): here a row added by hand to
# one run's summary.csv, which --report reuses (it is newer than the run's particles.h5).
# The analysis writes these rows itself now; they are replaced by known values (or added
# where the tiny run has none) so the test sees that the table takes exactly them.
summ = os.path.join(out, "analysis", "gidaspow", "summary.csv")
hand = {("all", "cycle_time_km", "all"):
        "all,cycle_time_km,all,s,40,40,1.5,0.5,0.333,1.4,0.5,3,1.25,1.75,0.4,0.6,0.3,0.4\n",
        ("all", "cycle_time_km_open", "all"):
        "all,cycle_time_km_open,all,1,40,40,0.2,nan,nan,nan,nan,nan,0.1,0.3,nan,nan,nan,nan\n",
        ("all", "residence_tube_little", "all"):
        "all,residence_tube_little,all,s,12,12,0.25,nan,nan,nan,nan,nan,0.2,0.3,nan,nan,nan,nan\n"}
with open(summ) as f:
    lines = f.readlines()
kept = [ln for ln in lines if tuple(ln.split(",")[:3]) not in hand]
with open(summ, "w") as f:
    f.writelines(kept + list(hand.values()))
p = study(tiny, out, "--report", "--no-plots")
rows = {r["run"]: r for r in rows_of(out)}
g = rows["gidaspow"]
h.check(p.returncode == 0 and (g["cycle_time_km_s"], g["cycle_time_km_lo_s"], g["cycle_time_km_hi_s"]) ==
        ("1.5", "1.25", "1.75"), "the Kaplan-Meier row of summary.csv is in the table with its interval")
h.check((g["residence_tube_little_s"], g["residence_tube_little_lo_s"]) == ("0.25", "0.2"),
        "the Little's-law residence row is in the table")
h.check(rows["wen-yu"]["cycle_time_km_s"] == "", "a run without the row has an empty cell")
h.check((g["cycle_time_km_open"], g["cycle_time_km_open_lo"], g["cycle_time_km_open_hi"]) == ("0.2", "0.1", "0.3"),
        "the share of cycles open past the longest one is in the table with its interval")
with open(os.path.join(out, "README.md")) as f:
    summary_md = f.read()
h.check("1.5 [1.25, 1.75] *" in summary_md and "Restricted mean" in summary_md,
        "the summary shows the estimate with its interval, marked as a restricted mean")

# An analysis by another build is not reused: the report analyses the run again (the hand
# rows go).
with open(os.path.join(out, "analysis", "gidaspow", "analyzer-version"), "w") as f:
    f.write("0.0.1 (git older)\n")
p = study(tiny, out, "--report", "--no-plots")
g = {r["run"]: r for r in rows_of(out)}["gidaspow"]
h.check(p.returncode == 0 and "analysing gidaspow" in p.stderr and "analysing wen-yu" not in p.stderr,
        "a run analysed by another build is analysed again, the other reused")
h.check(g["cycle_time_km_s"] != "1.5", "the new analysis replaced the old table row")

# 3. A changed definition is refused.
changed = os.path.join(h.tmpdir("study-changed"), "tiny.yaml")
with open(tiny) as f:
    text = f.read().replace("../integration/configs/restart-bed.yaml", box)
with open(changed, "w") as f:
    f.write(text.replace("coupling.drag.model: wen_yu", "coupling.drag.model: schiller_naumann"))
p = study(changed, out)
h.check(p.returncode == 2, "a changed run definition exits 2")
h.check("run 'wen-yu'" in p.stderr and "coupling.drag.model" in p.stderr and "nothing was started" in p.stderr,
        "the refusal names the run and the key that changed")
h.check(open(os.path.join(out, "runs", "wen-yu.attempts")).read() == attempts["wen-yu"],
        "the changed run was not started")

# 4. Interrupted, then resumed from the checkpoint.
long_study = os.path.join(h.tmpdir("study-long"), "long.yaml")
with open(long_study, "w") as f:
    f.write(f"""name: long
beds:
  box:
    steps:
      - preset: {box}
        set: {{run.end_time: 0.01}}
runs:
  - name: one
    preset: {box}
    bed: box
    end_time: 0.08
    set: {{drying.enabled: false, run.checkpoint_interval: 0.004}}
""")
out2 = os.path.join(h.tmpdir("study-int"), "long")
proc = subprocess.Popen([wurster, "study", long_study, "--output", out2, "--progress-interval", "2"],
                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                        start_new_session=True)
ck = os.path.join(out2, "runs", "one", "checkpoints")
h.wait_until(lambda: os.path.isdir(ck) and any(os.path.exists(os.path.join(ck, c, "MANIFEST"))
                                               for c in os.listdir(ck)), 180, "a checkpoint of the run")
os.killpg(proc.pid, signal.SIGINT)
log, _ = proc.communicate(timeout=60)
print(log[-1500:])
h.check(proc.returncode == 130, "the interrupted study exited 130")
h.check("one stopped (interrupted, exit 130)" in log and "one failed" not in log,
        "the interrupted run is said to be stopped, not failed")
h.check(not os.path.exists(os.path.join(out2, "runs", "one.done")), "the stopped run has no done marker")
# 5. --report on what exists: the stopped run is partial.
p = study(long_study, out2, "--report", "--no-plots")
h.check(p.returncode == 0 and rows_of(out2)[0]["status"] == "partial", "--report shows the stopped run as partial")
# The resume may change how the DEM keeps its contact list (the same contacts: run_setup.cpp,
# may_differ_on_restart), in the run and in its finished bed: a faster setting for the rest.
with open(long_study) as f:
    text = f.read()
neighbor = "dem.neighbor.skin_model: per_particle, dem.neighbor.sort_interval: 3"
with open(long_study, "w") as f:
    f.write(text.replace("run.end_time: 0.01}", "run.end_time: 0.01, " + neighbor + "}")
            .replace("run.checkpoint_interval: 0.004}", "run.checkpoint_interval: 0.004, " + neighbor + "}"))
bed_log = os.path.join(out2, "beds", "box", "step-1.log")
bed_mtime = os.path.getmtime(bed_log)
p = study(long_study, out2)
h.check(p.returncode == 0, "the study continued to the end (with other neighbour-list settings)")
h.check(os.path.getmtime(bed_log) == bed_mtime, "the finished bed was not made again")
with open(os.path.join(out2, "runs", "one", "config.resolved.yaml")) as f:
    h.check("sort_interval: 3" in f.read(), "the resumed run took the new settings")
h.check("continues from its latest checkpoint" in p.stderr, "the study said the run continues")
with open(os.path.join(out2, "runs", "one", "run.log")) as f:
    h.check("restart from the checkpoint of step" in f.read(), "the run continued from its checkpoint")
r = rows_of(out2)[0]
h.check(r["status"] == "done" and abs(float(r["simulated_s"]) - 0.08) < 1e-9, "the resumed run is done at 0.08 s")
h.check(len(open(os.path.join(out2, "runs", "one.attempts")).read().splitlines()) == 2,
        "two attempts recorded (stopped, finished); the wall time is their sum")

# 6. A longer end time extends the finished run from its checkpoint (not a new definition).
with open(long_study) as f:
    text = f.read()
with open(long_study, "w") as f:
    f.write(text.replace("end_time: 0.08", "end_time: 0.1"))
p = study(long_study, out2, "--no-plots")
h.check(p.returncode == 0 and "run.end_time changed" in p.stderr, "the finished run continued to the new end time")
r = rows_of(out2)[0]
h.check(r["status"] == "done" and abs(float(r["simulated_s"]) - 0.1) < 1e-9, "the extended run is done at 0.1 s")

# 7. A study killed with its run (SIGKILL: a reboot, the end of a session) records nothing
# then; the next start records that attempt as killed, with its wall time up to the last
# line of the run's logs, and the table's wall time counts it.
with open(long_study) as f:
    text = f.read()
with open(long_study, "w") as f:
    f.write(text.replace("end_time: 0.1", "end_time: 0.3"))
wall_before = float(rows_of(out2)[0]["wall_s"])
proc = subprocess.Popen([wurster, "study", long_study, "--output", out2, "--progress-interval", "2"],
                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
open_record = os.path.join(out2, "runs", "one.attempt-open")
h.wait_until(lambda: os.path.exists(open_record), 60, "the open record of the attempt")
time.sleep(3)
os.killpg(proc.pid, signal.SIGKILL)
proc.wait(timeout=30)
attempts_file = os.path.join(out2, "runs", "one.attempts")
h.check("killed" not in open(attempts_file).read(), "nothing recorded while the study was killed")
p = study(long_study, out2, "--no-plots")
lines = open(attempts_file).read().splitlines()
killed = [ln for ln in lines if ln.endswith(" killed")]
h.check(p.returncode == 0 and len(killed) == 1, "the next start recorded the killed attempt")
h.check(1.0 <= float(killed[0].split()[2]) <= 60.0,
        f"its wall time is the time it ran before the kill ({killed[0]})")
h.check(not os.path.exists(open_record), "the open record is gone")
r = rows_of(out2)[0]
h.check(r["status"] == "done" and float(r["wall_s"]) >= wall_before + float(killed[0].split()[2]),
        "the table's wall time counts the killed attempt")
