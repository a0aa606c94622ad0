#!/usr/bin/python3
"""The STREA-1 base case (configs/strea1/run-02.yaml) as a benchmark: a circulating state
made once and cached, then windows restarted from it (issue 14, points 1, 5 and 6).

  coater_bench.py window    [--window S] [--scheme sequential|parallel]
  coater_bench.py schemes   [--window S] [--seeds N,N]
  coater_bench.py stiffness [--window S] [--moduli E,E,E]
  coater_bench.py state     [--seed N]            (only make / find the circulating state)

Wrappers: bench/run-base-case.sh --window, bench/run-schemes.sh, bench/run-stiffness.sh.

The circulating state, step by step (each step is skipped when its result is cached):
1. The settled bed: the standalone settle of SETTLE_CONFIG (default
   configs/strea1/settle-200g.yaml; dem.insertion.seed set to the seed), its particles.h5
   last frame. BED (env) gives the bed of the settle config's own seed instead, BED_<seed>
   that of another seed.
2. The warm-up: run 2 from that bed (dem.insertion bed_file), checkpointed every
   --block s (default 0.1), extended block by block until the tube flux is steady: the
   means of the tube's solids mass flux (bench/region_holdup.cpp) over the last
   --steady-blocks blocks (default 3) are all positive and within --steady-tol (default
   0.2) of their mean, and at least --warmup-min s (default 0.5) have passed; at most
   --warmup-max s (default 2.0; then the state is used and the table says that it is not
   steady).
Cache: ${WURSTER_BENCH_CACHE:-$HOME/.cache/wurster-bench}/state-KEY, KEY a hash of the
resolved warm-up config, the bed file's bytes, the steadiness settings and the code
revision of the sources that compute it (git tree ids of coupler, dem-node, cfd-node,
drying-node, launcher, libs, proto and their uncommitted changes). A missing entry is
rebuilt; an interrupted warm-up continues from its last checkpoint.

A window copies the cached run into bench/results/<name>/ (git-ignored), resolves the
window's config (the warm-up's plus its changes: scheme, modulus, substeps) into the
copy's config.resolved.yaml, and restarts it there (`wurster run --restart`) to
t0 + window: the nodes build from the window's config and restore the checkpoint's state.
timings.csv's segment_s column is then the window's own cost (coupler/src/timings.cpp).
Rerunnable: each window starts from the cache again; a finished window whose results exist
is reused unless --rerun.
"""
import argparse
import csv
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.abspath(os.environ.get("BIN", os.path.join(ROOT, "build", "bin")))
CACHE = os.path.abspath(os.path.expanduser(
    os.environ.get("WURSTER_BENCH_CACHE", "~/.cache/wurster-bench")))
RESULTS = os.path.join(ROOT, "bench", "results")
RUN_CONFIG = os.path.join(ROOT, "configs", "strea1", "run-02.yaml")
SETTLE_CONFIG = os.path.abspath(os.environ.get(
    "SETTLE_CONFIG", os.path.join(ROOT, "configs", "strea1", "settle-200g.yaml")))
CODE_DIRS = ["coupler", "dem-node", "cfd-node", "drying-node", "launcher", "libs", "proto"]
REGIONS = ["tube", "fountain", "downbed", "horizontal_transport"]


def say(msg):
    print(f"[coater-bench] {msg}", flush=True)


def run(cmd, log=None, check=True):
    """Runs cmd (a list); its output goes to `log` (appended) or through."""
    say("$ " + " ".join(cmd))
    if log:
        with open(log, "a") as f:
            rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode
    else:
        rc = subprocess.run(cmd).returncode
    if check and rc != 0:
        sys.exit(f"coater-bench: {cmd[0]} failed (exit {rc})" + (f"; see {log}" if log else ""))
    return rc


def sha(*parts):
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else str(p).encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


def file_hash(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def code_revision():
    """The git tree ids of the sources as they are in the working tree (committed or not:
    the same files give the same ids), through a scratch index; 'no-git' outside git."""
    idx = os.path.join(CACHE, f"index-{os.getpid()}")
    env = dict(os.environ, GIT_INDEX_FILE=idx)
    try:
        os.makedirs(CACHE, exist_ok=True)
        git = ["git", "-C", ROOT]
        subprocess.run(git + ["read-tree", "HEAD"], env=env, capture_output=True, check=True)
        subprocess.run(git + ["add", "-A", "--"] + CODE_DIRS, env=env, capture_output=True,
                       check=True)
        tree = subprocess.run(git + ["write-tree"], env=env, capture_output=True, check=True,
                              text=True).stdout.strip()
        ids = subprocess.run(git + ["rev-parse"] + [f"{tree}:{d}" for d in CODE_DIRS],
                             capture_output=True, check=True).stdout
        return sha(ids)
    except (subprocess.CalledProcessError, FileNotFoundError):
        return "no-git"
    finally:
        if os.path.exists(idx):
            os.remove(idx)


def resolve(config, sets=()):
    """`wurster check CONFIG --set ...`: the resolved config (every key)."""
    cmd = [f"{BIN}/wurster", "check", config]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"coater-bench: {config} does not check:\n{p.stderr}")
    return p.stdout


def settle_seed():
    with open(SETTLE_CONFIG) as f:
        m = re.search(r"^\s*seed:\s*(\d+)", f.read(), re.M)
    return int(m.group(1)) if m else 1


def bed_for(seed):
    """The settled bed of `seed` (a particles.h5), made when missing."""
    given = os.environ.get(f"BED_{seed}") or (
        os.environ.get("BED") if seed == settle_seed() else None)
    if given:
        if not os.path.isfile(given):
            sys.exit(f"coater-bench: bed file {given} (BED / BED_{seed}) not found")
        return os.path.abspath(given)
    text = open(SETTLE_CONFIG).read()
    d = os.path.join(CACHE, f"bed-{sha(text, seed, code_revision())}")
    bed = os.path.join(d, "particles.h5")
    if os.path.isfile(os.path.join(d, "done")):
        return bed
    os.makedirs(d, exist_ok=True)
    cfg = os.path.join(d, "settle.yaml")
    with open(cfg, "w") as f:
        f.write(f"# coater_bench.py: {SETTLE_CONFIG} with seed {seed}\n"
                f"extends: {SETTLE_CONFIG}\ndem: {{insertion: {{seed: {seed}}}}}\n")
    say(f"settling the bed (seed {seed}): {SETTLE_CONFIG} -> {d} (standalone DEM; long)")
    run([f"{BIN}/dem-node", "--standalone", cfg, "--output", os.path.join(d, "run")],
        log=os.path.join(d, "settle.log"))
    shutil.copyfile(os.path.join(d, "run", "particles.h5"), bed)
    open(os.path.join(d, "done"), "w").write("settled\n")
    return bed


def holdup(run_dir, t_from=-1e300):
    """region_holdup's frames of run_dir from t_from: a list of dicts."""
    p = subprocess.run([f"{BIN}/region_holdup", run_dir, "--from", repr(t_from)],
                       capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"coater-bench: region_holdup {run_dir} failed:\n{p.stderr}")
    rows = list(csv.DictReader(p.stdout.splitlines()))
    return [{k: float(v) if v != "" else math.nan for k, v in r.items()} for r in rows]


def block_means(rows, key, t0, t1, block):
    out = []
    t = t0
    while t + block <= t1 + 1e-9:
        v = [r[key] for r in rows if t < r["time_s"] <= t + block + 1e-9]
        out.append(sum(v) / len(v) if v else math.nan)
        t += block
    return out


def last_checkpoint_time(run_dir):
    best = None
    cdir = os.path.join(run_dir, "checkpoints")
    if os.path.isdir(cdir):
        for name in os.listdir(cdir):
            man = os.path.join(cdir, name, "MANIFEST")  # libs/node checkpoint.cpp
            if os.path.isfile(man):
                text = open(man).read()
                m = re.search(r"^time ([0-9.eE+-]+)$", text, re.M)
                if m and text.rstrip().endswith("end"):
                    best = max(best or 0.0, float(m.group(1)))
    return best


def state_key(args, seed):
    """(cache folder of the circulating state of `seed`, its warm-up YAML, coupling dt)."""
    bed = bed_for(seed)
    yaml = (f"# coater_bench.py warm-up: STREA-1 run 2 from the settled bed (seed {seed})\n"
            f"extends: {RUN_CONFIG}\n"
            f"run: {{checkpoint_interval: {args.block}, checkpoint_keep: 1}}\n"
            f"dem:\n  insertion:\n    model: bed_file\n    bed_file: {{path: {bed}}}\n")
    tmp_yaml = os.path.join(CACHE, f"warmup-{os.getpid()}.yaml")
    os.makedirs(CACHE, exist_ok=True)
    open(tmp_yaml, "w").write(yaml)
    resolved = resolve(tmp_yaml)
    os.remove(tmp_yaml)
    dt = float(re.search(r"^\s*coupling_dt:\s*([0-9.eE+-]+)", resolved, re.M).group(1))
    key = sha(resolved, file_hash(bed), args.block, args.steady_tol, args.steady_blocks,
              args.warmup_min, args.warmup_max, code_revision())
    return os.path.join(CACHE, f"state-{key}"), yaml, dt


def given_state(state_dir):
    """A circulating state made before (--state DIR: a state-KEY folder of the cache, kept
    across code changes so that two builds run the same window): (run dir, warm-up YAML,
    t0, info dict). Its warm-up YAML is written again against this tree's run 2 config."""
    info_path = os.path.join(state_dir, "state.json")
    if not os.path.isfile(info_path):
        sys.exit(f"coater-bench: --state {state_dir} has no state.json (not a finished state)")
    info = json.load(open(info_path))
    old = open(os.path.join(state_dir, "warmup.yaml")).read()
    cfg = os.path.join(RESULTS, f"warmup-{os.path.basename(os.path.normpath(state_dir))}.yaml")
    os.makedirs(RESULTS, exist_ok=True)
    open(cfg, "w").write(re.sub(r"^extends: .*$", f"extends: {RUN_CONFIG}", old, flags=re.M))
    say(f"circulating state given: {state_dir} (t0 = {info['t0']} s)")
    return os.path.join(state_dir, "run"), cfg, info["t0"], info


def state(args, seed):
    """The circulating state of `seed`: (run dir, warm-up YAML, t0, info dict)."""
    given = getattr(args, "state", None)
    if given and "=" not in given:
        return given_state(given)
    for entry in (given.split(",") if given else []):
        s, _, d = entry.partition("=")
        if s.strip() == str(seed):
            return given_state(d)
    key_dir, yaml, dt = state_key(args, seed)
    run_dir = os.path.join(key_dir, "run")
    cfg = os.path.join(key_dir, "warmup.yaml")
    info_path = os.path.join(key_dir, "state.json")
    if os.path.isfile(info_path):
        info = json.load(open(info_path))
        say(f"circulating state (seed {seed}) cached: {key_dir} (t0 = {info['t0']} s)")
        return run_dir, cfg, info["t0"], info
    os.makedirs(key_dir, exist_ok=True)
    open(cfg, "w").write(yaml)
    log = os.path.join(key_dir, "warmup.log")
    t = last_checkpoint_time(run_dir) or 0.0
    while True:
        t_next = round(t + args.block, 9)  # one block per run: each run stays short
        restart = os.path.isdir(os.path.join(run_dir, "checkpoints"))
        say(f"warm-up (seed {seed}) to t = {t_next} s in {run_dir}")
        # One coupling step past t_next: the coupler writes no checkpoint at the end time.
        run([f"{BIN}/wurster", "run", cfg, "--output", run_dir, "--no-progress",
             "--restart" if restart else "--overwrite",
             "--set", f"run.end_time={round(t_next + dt, 9)}"], log=log)
        t = last_checkpoint_time(run_dir)
        if t is None or abs(t - t_next) > 1e-6:
            sys.exit(f"coater-bench: the warm-up has no checkpoint at t = {t_next} s; see {log}")
        if t < args.warmup_min - 1e-9:
            continue
        rows = holdup(run_dir)
        blocks = block_means(rows, "tube_flux_kg_s", 0.0, t, args.block)
        last = blocks[-args.steady_blocks:] if len(blocks) >= args.steady_blocks else []
        m = sum(last) / len(last) if last else math.nan
        steady = bool(last) and all(b > 0 and abs(b - m) <= args.steady_tol * m for b in last)
        say(f"tube flux over the last {args.steady_blocks} blocks of {args.block} s: "
            + ", ".join(f"{b:.4g}" for b in last) + f" kg/s ({'steady' if steady else 'not steady yet'})")
        if steady or t >= args.warmup_max - 1e-9:
            break
    info = {"t0": t, "seed": seed, "bed": bed_for(seed), "steady": steady,
            "block_flux_kg_s": blocks,
            "criterion": f"the last {args.steady_blocks} {args.block} s blocks' mean tube "
                         f"flux > 0 and within {args.steady_tol:g} of their mean, t >= "
                         f"{args.warmup_min} s (at most {args.warmup_max} s)"}
    json.dump(info, open(info_path, "w"), indent=1)
    return run_dir, cfg, t, info


def window(args, name, seed, sets, window_s):
    """Runs one window from the circulating state of `seed` with the config changes
    `sets` (KEY=VALUE); returns (result dir, t0, state info)."""
    src, cfg, t0, info = state(args, seed)
    out = os.path.join(RESULTS, name)
    t1 = round(t0 + window_s, 9)
    done = os.path.join(out, "window.json")
    if os.path.isfile(done) and not args.rerun:
        w = json.load(open(done))
        if w.get("source") == src and abs(w.get("t1", -1) - t1) < 1e-9 and w.get("sets") == sets:
            say(f"{name}: reusing {out} (--rerun runs it again)")
            return out, t0, info
    if os.path.exists(out):
        shutil.rmtree(out)
    os.makedirs(RESULTS, exist_ok=True)
    say(f"{name}: copying the state {src} -> {out}")
    shutil.copytree(src, out, symlinks=True)
    # The base case's checkpoints (the warm-up's every block are for the cache), so the
    # window's checkpoint cost is the base case's.
    ck = re.search(r"^\s*checkpoint_interval:\s*([0-9.eE+-]+)", resolve(RUN_CONFIG), re.M).group(1)
    sets_all = [f"run.checkpoint_interval={ck}", "run.checkpoint_keep=2"] + list(sets) + [
        f"run.end_time={t1}"]
    resolved = resolve(cfg, sets_all)
    with open(os.path.join(out, "config.resolved.yaml"), "w") as f:
        f.write(resolved)
    with open(os.path.join(out, "run.log"), "a") as f:
        f.write(f"coater_bench.py: forked from {src} at t = {t0} s with {' '.join(sets) or 'no change'}\n")
    cmd = [f"{BIN}/wurster", "run", cfg, "--output", out, "--restart", "--no-progress"]
    for s in sets_all:
        cmd += ["--set", s]
    run(cmd, log=os.path.join(out, "window.log"))
    json.dump({"source": src, "t0": t0, "t1": t1, "sets": sets}, open(done, "w"))
    return out, t0, info


def timings(run_dir):
    """timings.csv's segment column: {part: seconds}."""
    with open(os.path.join(run_dir, "timings.csv")) as f:
        return {r["part"]: float(r["segment_s"]) for r in csv.DictReader(f)}


def uptime():
    try:
        return open("/proc/loadavg").read().split()[:3]
    except OSError:
        return ["?"] * 3


def breakdown_rows(t, sim):
    """The table's rows: (label, seconds, indent)."""
    total = t["total"]
    parallel = t.get("dem_cfd_side_by_side", 0.0) > 0.0
    rows = []
    for role, busy in (("DEM", "dem_busy"), ("CFD", "cfd_busy"), ("drying", "drying_busy")):
        if t.get(busy, 0.0) <= 0.0:
            continue
        prefix = {"DEM": "dem.", "CFD": "cfd.", "drying": "drying."}[role]
        rows.append((f"{role} (its node's computing)", t[busy], 0))
        phases = {k[len(prefix):]: v for k, v in t.items() if k.startswith(prefix)}
        for k, v in phases.items():
            rows.append((k, v, 1))
        rows.append(("outside the solver's phases", t[busy] - sum(phases.values()), 1))
    if parallel:
        transport = max(0.0, t["dem"] - t["dem_cfd_side_by_side"])
    else:
        transport = max(0.0, t["dem"] - t["dem_busy"]) + max(0.0, t["cfd"] - t["cfd_busy"])
    transport += max(0.0, t["drying"] - t["drying_busy"])
    packing = max(0.0, t["exchange"] - t["mapping"] - t["drag"])
    rows.append(("coupler (exchange)", t["exchange"], 0))
    rows += [("mapping", t["mapping"], 1), ("drag", t["drag"], 1), ("message packing", packing, 1)]
    rows.append(("transport (round trips less computing)", transport, 0))
    rows.append(("output", t["output"], 0))
    rows.append(("checkpoint", t["checkpoint"], 0))
    steps = t["dem"] + t["cfd"] + t["drying"] + t["exchange"]
    rows.append(("start-up, restore and the rest", total - steps - t["output"] - t["checkpoint"], 0))
    if parallel:
        rows.append(("parallel scheme: DEM and CFD side by side", t["dem_cfd_side_by_side"], 0))
        rows.append(("overlap (DEM busy + CFD busy - side by side)",
                     t["dem_busy"] + t["cfd_busy"] - t["dem_cfd_side_by_side"], 1))
    return rows


def cmd_window(args):
    name = args.name or f"window-{args.scheme}"
    out, t0, info = window(args, name, settle_seed(), [f"run.scheme={args.scheme}"] + args.set,
                           args.window)
    t = timings(out)
    sim = args.window
    load = uptime()
    steps = t["dem"] + t["cfd"] + t["drying"] + t["exchange"]
    lines = [f"STREA-1 run 2, {args.scheme} scheme: window of {sim:g} s simulated from the "
             f"circulating state at t0 = {t0:g} s ({'steady' if info['steady'] else 'NOT steady'}"
             f" by: {info['criterion']})",
             f"load average before/after (1, 5, 15 min): {' '.join(args.load0)} / {' '.join(load)}"
             f"; {os.cpu_count()} cores",
             f"wall time per simulated second: {t['total'] / sim:.0f} s "
             f"(steps, output and checkpoints only, without the restart's start-up: "
             f"{(steps + t['output'] + t['checkpoint']) / sim:.0f} s)",
             "",
             f"| part | wall s | s per simulated s | % of total |",
             f"|---|---:|---:|---:|"]
    for label, v, indent in breakdown_rows(t, sim):
        lab = ("&nbsp;&nbsp;" * indent) + label
        lines.append(f"| {lab} | {v:.1f} | {v / sim:.0f} | {100 * v / t['total']:.1f} |")
    lines.append(f"| **total** | {t['total']:.1f} | {t['total'] / sim:.0f} | 100.0 |")
    if t.get("dem_cfd_side_by_side", 0.0) > 0.0:
        lines.append("\n(parallel scheme: DEM and CFD compute at the same time; the steps wait "
                     "for 'side by side', so the rows above DEM, CFD and side by side overlap)")
    text = "\n".join(lines)
    print(text)
    open(os.path.join(out, "table.markdown"), "w").write(text + "\n")
    say(f"run directory and table: {out}")


def mean(v):
    v = [x for x in v if not math.isnan(x)]
    return sum(v) / len(v) if v else math.nan


def pressure_drop(run_dir, t_from, t_to):
    """Mean of the cfd-node's 'fv: pressure drop' lines with t_from < t <= t_to, Pa."""
    vals = []
    pat = re.compile(r"cfd-node: t = ([0-9.eE+-]+) s: fv: pressure drop .* ([0-9.eE+-]+) Pa")
    with open(os.path.join(run_dir, "logs", "cfd-node.log"), errors="replace") as f:
        for line in f:
            m = pat.search(line)
            if m and t_from < float(m.group(1)) <= t_to + 1e-9:
                vals.append(float(m.group(2)))
    return mean(vals)


def window_physics(out, t0, t1, discard):
    rows = holdup(out, t0 + discard + 1e-9)
    rows = [r for r in rows if r["time_s"] <= t1 + 1e-9]
    p = {"flux": mean([r["tube_flux_kg_s"] for r in rows]),
         "dp": pressure_drop(out, t0 + discard, t1), "frames": len(rows),
         "bed_mm": 1e3 * rows[0]["bed_surface_m"] if rows else math.nan}
    for reg in REGIONS:
        p[reg] = mean([r[f"mass_{reg}_kg"] for r in rows])
    return p


def spread(v):
    """Sample standard deviation (nan for fewer than 2)."""
    v = [x for x in v if not math.isnan(x)]
    if len(v) < 2:
        return math.nan
    m = sum(v) / len(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))


def cmd_schemes(args):
    seeds = [int(s) for s in args.seeds.split(",")]
    res = {}
    for seed in seeds:
        for scheme in ("sequential", "parallel"):
            out, t0, info = window(args, f"schemes-{scheme}-seed{seed}", seed,
                                   [f"run.scheme={scheme}"], args.window)
            ph = window_physics(out, t0, t0 + args.window, args.discard)
            ph["wall_per_sim"] = timings(out)["total"] / args.window
            ph["steady"] = info["steady"]
            res[(scheme, seed)] = ph
    load = uptime()
    qty = [("tube mass flux, kg/s", "flux"), ("solids in the tube, g", "tube"),
           ("pressure drop bottom-to-outlet, Pa", "dp"), ("wall s per simulated s", "wall_per_sim")]
    scale = {"tube": 1e3}
    lines = [f"STREA-1 run 2, both coupling schemes: windows of {args.window:g} s from the "
             f"circulating state of each seed (settle seeds {args.seeds}), means over "
             f"(t0 + {args.discard:g} s, t0 + {args.window:g} s]; load {' '.join(args.load0)} / "
             f"{' '.join(load)}", "",
             "| quantity | " + " | ".join(f"{s[:3]} seed {d}" for s in ("sequential", "parallel")
                                          for d in seeds)
             + " | parallel - sequential (mean over seeds) | seed spread (std over seeds, "
             "both schemes pooled) | differs less than the spread |",
             "|---|" + "---:|" * (2 * len(seeds) + 3)]
    for label, k in qty:
        f = scale.get(k, 1.0)
        vals = {key: f * v[k] for key, v in res.items()}
        diff = mean([vals[("parallel", d)] - vals[("sequential", d)] for d in seeds])
        sp = math.sqrt(0.5 * (spread([vals[("sequential", d)] for d in seeds]) ** 2
                              + spread([vals[("parallel", d)] for d in seeds]) ** 2))
        verdict = "n/a" if k == "wall_per_sim" or math.isnan(sp) else (
            "yes" if abs(diff) < sp else "no")
        lines.append(f"| {label} | " + " | ".join(f"{vals[(s, d)]:.4g}" for s in
                                                   ("sequential", "parallel") for d in seeds)
                     + f" | {diff:+.3g} | {sp:.3g} | {verdict} |")
    if any(not v["steady"] for v in res.values()):
        lines.append("\n(at least one state is NOT steady by the criterion: see the state.json "
                     "in the cache)")
    text = "\n".join(lines)
    print(text)
    os.makedirs(RESULTS, exist_ok=True)
    open(os.path.join(RESULTS, "schemes-table.markdown"), "w").write(text + "\n")


def cmd_stiffness(args):
    moduli = [float(e) for e in args.moduli.split(",")]
    base = resolve(RUN_CONFIG)
    e0 = float(re.search(r"youngs_modulus:\s*([0-9.eE+-]+)", base).group(1))
    sub0 = int(re.search(r"^\s*substeps:\s*(\d+)", base, re.M).group(1))
    res = {}
    for e in moduli:
        # Rayleigh time ~ R sqrt(rho / G), G = E / (2 (1 + nu)): dt ~ E^-1/2 at the same
        # fraction of it; substeps = coupling_dt / dt rounded.
        sub = max(1, round(sub0 * math.sqrt(e / e0)))
        out, t0, info = window(args, f"stiffness-E{e:g}", settle_seed(),
                               [f"dem.particle.youngs_modulus={e:g}", f"dem.substeps={sub}"],
                               args.window)
        ph = window_physics(out, t0, t0 + args.window, args.discard)
        ph["substeps"] = sub
        ph["fraction"] = (sub0 / sub) * math.sqrt(e / e0)  # of the base case's Rayleigh fraction
        ph["wall_per_sim"] = timings(out)["total"] / args.window
        res[e] = ph
    load = uptime()
    lines = [f"STREA-1 run 2 at three pellet moduli: windows of {args.window:g} s from the "
             f"circulating state (made at E = {e0:g} Pa), means over (t0 + {args.discard:g} s, "
             f"t0 + {args.window:g} s]; load {' '.join(args.load0)} / {' '.join(load)}", "",
             "| E, Pa | substeps | dt / base Rayleigh fraction | tube flux, kg/s | "
             + " | ".join(f"{r}, g" for r in REGIONS) + " | bed surface, mm | dp, Pa | "
             "wall s per sim s |",
             "|---:|---:|---:|---:|" + "---:|" * len(REGIONS) + "---:|---:|---:|"]
    for e, ph in res.items():
        lines.append(f"| {e:g} | {ph['substeps']} | {ph['fraction']:.3f} | {ph['flux']:.4g} | "
                     + " | ".join(f"{1e3 * ph[r]:.1f}" for r in REGIONS)
                     + f" | {ph['bed_mm']:.1f} | {ph['dp']:.4g} | {ph['wall_per_sim']:.0f} |")
    text = "\n".join(lines)
    print(text)
    os.makedirs(RESULTS, exist_ok=True)
    open(os.path.join(RESULTS, "stiffness-table.markdown"), "w").write(text + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("command", choices=["window", "schemes", "stiffness", "state"])
    ap.add_argument("--window", type=float, default=None,
                    help="simulated seconds per window (window 0.2, schemes 0.5, stiffness 0.3)")
    ap.add_argument("--scheme", default="sequential", choices=["sequential", "parallel"])
    ap.add_argument("--seeds", default=None, help="settle seeds (schemes; default: the settle "
                    "config's seed and the next)")
    ap.add_argument("--seed", type=int, default=None, help="state: the settle seed")
    ap.add_argument("--moduli", default="5e6,1e7,2e7", help="stiffness: pellet moduli, Pa")
    ap.add_argument("--discard", type=float, default=0.05,
                    help="schemes, stiffness: s at the window's start left out of the means")
    ap.add_argument("--block", type=float, default=0.1, help="warm-up block and checkpoint, s")
    ap.add_argument("--steady-tol", type=float, default=0.2)
    ap.add_argument("--steady-blocks", type=int, default=3)
    ap.add_argument("--warmup-min", type=float, default=0.5)
    ap.add_argument("--warmup-max", type=float, default=2.0)
    ap.add_argument("--rerun", action="store_true", help="run windows again even if done")
    ap.add_argument("--state", default=None, help="window, stiffness: a cached state-KEY folder "
                    "to start from, whatever the code revision (A/B runs of two builds: BIN=...); "
                    "schemes: SEED=DIR[,SEED=DIR] for the seeds given, the others cached by key")
    ap.add_argument("--name", default=None, help="window: result folder under bench/results "
                    "(default window-SCHEME)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="window: a config change of the window (repeatable), e.g. "
                    "dem.neighbor.skin_model=per_particle")
    args = ap.parse_args()
    args.load0 = uptime()
    if not (0 < args.block and 0 < args.warmup_min <= args.warmup_max and args.steady_tol > 0
            and args.steady_blocks >= 2):
        sys.exit("coater-bench: need --block > 0, 0 < --warmup-min <= --warmup-max, "
                 "--steady-tol > 0 and --steady-blocks >= 2")
    for exe in ("wurster", "dem-node", "region_holdup"):
        if not os.access(os.path.join(BIN, exe), os.X_OK):
            sys.exit(f"coater-bench: {BIN}/{exe} missing: build first "
                     "(cmake --preset default && cmake --build --preset default)")
    if args.seeds is None:
        args.seeds = f"{settle_seed()},{settle_seed() + 1}"
    if args.window is None:
        args.window = {"window": 0.2, "schemes": 0.5, "stiffness": 0.3, "state": 0.0}[args.command]
    if args.command == "state":
        _, _, t0, info = state(args, args.seed if args.seed is not None else settle_seed())
        print(json.dumps(info, indent=1))
    else:
        {"window": cmd_window, "schemes": cmd_schemes, "stiffness": cmd_stiffness}[args.command](args)


if __name__ == "__main__":
    main()
