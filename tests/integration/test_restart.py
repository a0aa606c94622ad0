"""Kill and restart (issue 8 item 3): a run killed with SIGKILL at random moments and
continued with `wurster run --restart` each time must give exactly the outputs of a run
that was never interrupted: the same frames (no step missing, none twice) with the same
values bit for bit in particles.h5 and gas.h5, and the same bytes in exchange.csv and
balances.csv. Bitwise, not to a tolerance: every process saves its whole state bit for
bit, and the computation is deterministic (no threads racing, no clock in the physics),
so any difference is a bug in the checkpoint or the output cut-back.

Usage: test_restart.py CASE [SEED] [KILLS]
  CASE bed:        tests/integration/configs/restart-bed.yaml (settling bed with contacts,
                   fv gas with scalars, film drying with spray);
  CASE bed-parallel: the same in the parallel coupling scheme;
  CASE vessel:     tests/integration/configs/restart-vessel.yaml (a mixture poured into the
                   STREA-1 vessel: wall contacts on its surfaces and the tube);
  CASE tube-spray: tests/integration/configs/tube-spray.yaml (the former quickstart) shortened (prescribed gas, drying on).
The kill moments are drawn from random.Random(SEED) as fractions of the uninterrupted
run's wall time, so they fall before, between and during checkpoints; every process of
the run (the launcher and its four children, each in its own process group) gets
SIGKILL at once."""
import csv
import os
import random
import signal
import subprocess
import sys
import time

import harness as h

case = sys.argv[1] if len(sys.argv) > 1 else "bed"
seed = int(sys.argv[2]) if len(sys.argv) > 2 else 1
kills = int(sys.argv[3]) if len(sys.argv) > 3 else 4
here = os.path.dirname(os.path.abspath(__file__))
if case == "bed":
    cfg, sets = os.path.join(here, "configs", "restart-bed.yaml"), []
elif case == "bed-parallel":  # the same with DEM and CFD side by side (run.scheme)
    cfg, sets = os.path.join(here, "configs", "restart-bed.yaml"), ["run.scheme=parallel"]
elif case == "vessel":  # pellets of two sizes dropped into the STREA-1 bowl (mesh walls)
    cfg, sets = os.path.join(here, "configs", "restart-vessel.yaml"), []
elif case == "tube-spray":
    cfg = h.test_config("tube-spray.yaml")
    sets = ["run.end_time=0.25", "run.checkpoint_interval=0.02"]
else:
    sys.exit(f"unknown case {case}; valid: bed, bed-parallel, vessel, tube-spray")


def launch(out, restart):
    args = [h.exe("wurster"), "run", cfg, "--output", out, "--no-progress"]
    args += ["--restart"] if restart else ["--overwrite"]
    for s in sets:
        args += ["--set", s]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


def descendants(pid):
    """Every process below pid (children in their own process groups included)."""
    parent = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    parent[int(entry)] = int(f.read().rsplit(") ", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    found, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        found += kids
        todo += kids
    return found


def kill_run(p):
    """SIGKILL to the launcher's group and to every descendant's group at once."""
    pids = [p.pid] + descendants(p.pid)
    groups = set()
    for pid in pids:
        try:
            groups.add(os.getpgid(pid))
        except ProcessLookupError:
            pass
    for g in groups:
        try:
            os.killpg(g, signal.SIGKILL)
        except ProcessLookupError:
            pass
    p.communicate()
    h.wait_until(lambda: not any(h.alive(x) for x in pids), 10, "the killed processes to go")
    return len(pids)


def outputs(out):
    import h5py  # Debian's python3-h5py
    data = {}
    for stem in ("particles", "gas"):
        with h5py.File(os.path.join(out, stem + ".h5"), "r") as f:
            def visit(name, obj):
                if isinstance(obj, h5py.Dataset):
                    data[f"{stem}.h5:/{name}"] = (obj.dtype.str, obj.shape, obj[()].tobytes())
            f.visititems(visit)
    for name in ("exchange.csv", "balances.csv", "coating.csv"):
        path = os.path.join(out, name)
        if os.path.exists(path):
            with open(path, "rb") as f:
                data[name] = f.read()
    return data


def steps(out, stem):
    import h5py
    with h5py.File(os.path.join(out, stem + ".h5"), "r") as f:
        return list(f["frames/step"][:])


# 1. The uninterrupted run.
ref = h.tmpdir(f"restart-ref-{case}")
t0 = time.monotonic()
p = launch(ref, restart=False)
log, _ = p.communicate(timeout=600)
wall = time.monotonic() - t0
h.check(p.returncode == 0, f"uninterrupted {case} run exited 0 ({wall:.1f} s)\n{log[-1500:]}")
want = outputs(ref)
h.check(len(want) >= 10, f"the reference run wrote {len(want)} datasets and tables")

# 2. The same run killed at random moments, restarted until it finishes. Each kill comes
# at a seeded random output frame later than the previous kill's (read from particles.xmf,
# rewritten after every frame), plus a random fraction of a frame's wall time, so kills
# land anywhere: before the first checkpoint, between, during a checkpoint or a frame,
# during a restart's start-up; and their number does not depend on the machine's speed.
rng = random.Random(seed)
out = h.tmpdir(f"restart-kill-{case}")
total = len(steps(ref, "particles"))
frame_wall = wall / total
restart = False
done, killed, segments, last_kill_frame = False, 0, 0, 0
while not done:
    p = launch(out, restart)
    segments += 1
    # Kills stop 4 frames before the end, so that a segment running faster than the
    # reference still has frames left to be killed in.
    room = total - 4 - last_kill_frame
    if killed < kills and room > 0:
        target = last_kill_frame + 1 + rng.randrange(max(1, room // (kills - killed)))
        jitter = rng.uniform(0.0, 0.5 * frame_wall)
        while p.poll() is None and h.xmf_frames_or_zero(out) < target:
            time.sleep(0.005)
        if p.poll() is None:
            time.sleep(jitter)
        if p.poll() is None:
            last_kill_frame = max(target, h.xmf_frames_or_zero(out))
            n = kill_run(p)
            killed += 1
            print(f"segment {segments}: killed {n} processes at frame {last_kill_frame} of {total} "
                  f"(+{jitter:.3f} s)")
            restart = True
            continue
    log, _ = p.communicate(timeout=600)
    h.check(p.returncode == 0, f"segment {segments} finished the run (exit 0)\n{log[-2000:]}")
    done = True
with open(os.path.join(out, "run.log")) as f:
    runlog = f.read()
resumed = runlog.count("restart from the checkpoint of step")
print(f"{killed} kills, {segments} segments, {resumed} resumed from a checkpoint")
# A segment may still outrun its planned kill on a loaded machine; the bitwise checks
# below are what the test is about, so two kills (one after a restart) are enough.
h.check(killed >= min(kills, 2), f"the run was killed {killed} times (planned {kills})")
h.check(resumed >= 1, "at least one restart continued from a checkpoint (not from the start)")

# 3. Same outputs, bit for bit; every frame once.
got = outputs(out)
h.check(sorted(got) == sorted(want), "the restarted run wrote the same datasets and tables")
bad = [k for k in want if got[k] != want[k]]
h.check(not bad, "every dataset and table is bitwise identical to the uninterrupted run"
        + (f" (differ: {', '.join(bad)})" if bad else ""))
for stem in ("particles", "gas"):
    s = steps(out, stem)
    h.check(s == steps(ref, stem) and all(b > a for a, b in zip(s, s[1:])),
            f"{stem}.h5: {len(s)} frames, steps strictly increasing, none missing or repeated")
    with open(os.path.join(out, stem + ".xmf")) as f:
        h.check(f.read().count("<Time Value=") == len(s), f"{stem}.xmf lists the {len(s)} frames")
with open(os.path.join(out, "timings.csv")) as f:
    parts = [line.split(",")[0] for line in f.read().split()[1:]]
h.check("checkpoint" in parts and "total" in parts, "timings.csv has its rows (checkpoint, total)")
# The step breakdown of the last segment covers the whole run: its parts come back with the
# checkpoint, so the step count is the run's and transport (round trips less the nodes'
# computing) is not negative.
with open(os.path.join(out, "logs", "coupler.log")) as f:
    lines = [l for l in f.read().splitlines() if "] breakdown of " in l]
n_run = steps(ref, "particles")[-1]
h.check(bool(lines) and f"breakdown of {n_run} coupling steps" in lines[-1],
        f"the final breakdown covers all {n_run} steps: {lines[-1][:90] if lines else 'none'}")
h.check(bool(lines) and "transport -" not in lines[-1], "the breakdown's transport is not negative")
# The solver phases come back with the checkpoint too (coupler.state "phases"): over the
# whole run (wall_s) each is at least its last segment's share (segment_s), and the DEM's
# phases sum to at most its busy time (1e-6 s: the CSV's 6 significant digits).
with open(os.path.join(out, "timings.csv")) as f:
    rows = {r["part"]: (float(r["wall_s"]), float(r["segment_s"])) for r in csv.DictReader(f)}
dem_phases = {k: v for k, v in rows.items() if k.startswith("dem.")}
h.check(bool(dem_phases) and all(w >= s >= 0 for w, s in dem_phases.values()),
        f"dem phases over the run >= over the last segment: {dem_phases}")
h.check(sum(w for w, _ in dem_phases.values()) <= rows["dem_busy"][0] + 1e-6,
        "dem phases sum to at most dem_busy over the run")
# Complete checkpoints beyond run.checkpoint_keep are pruned; a folder whose removal a
# kill cut short has lost its MANIFEST first, so it does not count (the next prune removes it).
ck = sorted(c for c in os.listdir(os.path.join(out, "checkpoints"))
            if os.path.exists(os.path.join(out, "checkpoints", c, "MANIFEST")))
h.check(len(ck) <= 2, f"old checkpoints pruned (run.checkpoint_keep = 2): {ck}")
