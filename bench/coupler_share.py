#!/usr/bin/python3
"""The coupler's share of a coupling step (issue 14: coupler plus exchanges below 5 % on
bench/bubbling-48k.yaml at 10 DEM steps per exchange), from timings.csv.

Runs the bubbling bed with each BUILD in turn, REPEATS rounds interleaved (A B A B ...: the
vCPUs' speed drifts over minutes, so builds are compared within a round), and prints per
run and as medians per build: the coupling step's wall time and the shares of the coupler's
own work (mapping, drag, message packing: timings.csv's exchange, mapping, drag rows), of
the transport (each round trip less its node's busy time), and of the nodes' gathering and
copies of the exchanged arrays (a node's busy time outside its solver's ROLE.PHASE rows:
applying the forces, filling the particle state or the gas fields). "coupler + exchanges"
is the coupler's work plus the transport, the figure of the coupler's breakdown line
(logs/coupler.log) and of docs/performance.md; "+ node copies" adds the nodes' part.
Each run also prints the DEM's and the gas solver's busy ms per step (a share can also fall
because the nodes got slower). The load average is printed with every run: measured while
other work runs, the shares are noisy; compare builds within one invocation.

Usage: bench/coupler_share.py [--steps N] [--repeats R] [--dem-steps K]
                              [--set KEY=VALUE ...] BUILD [BUILD ...]
  BUILD: a build folder (its bin/wurster runs); default the repository's build/.
  --steps: coupling steps per run (default 300); --dem-steps: DEM steps per exchange
  (default 10, dt_dem 1e-5 s); --set: more config overrides for every run."""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))


def load():
    try:
        return " ".join(open("/proc/loadavg").read().split()[:3])
    except OSError:
        return "?"


def read_timings(run_dir):
    with open(os.path.join(run_dir, "timings.csv")) as f:
        return {r["part"]: float(r["wall_s"]) for r in csv.DictReader(f)}


def shares(t):
    """The parts of the coupling steps' wall time, s, and the step total."""
    step = t["dem"] + t["cfd"] + t["drying"] + t["exchange"]
    parallel = t.get("dem_cfd_side_by_side", 0.0) > 0.0
    if parallel:
        transport = max(0.0, t["dem"] - t["dem_cfd_side_by_side"])
    else:
        transport = max(0.0, t["dem"] - t["dem_busy"]) + max(0.0, t["cfd"] - t["cfd_busy"])
    transport += max(0.0, t["drying"] - t["drying_busy"])
    copies = 0.0
    for role in ("dem", "cfd"):
        phases = sum(v for k, v in t.items() if k.startswith(role + "."))
        if phases > 0.0:
            copies += max(0.0, t[role + "_busy"] - phases)
    parts = {
        "mapping": t["mapping"],
        "drag": t["drag"],
        "packing": max(0.0, t["exchange"] - t["mapping"] - t["drag"]),
        "transport": transport,
        "node copies": copies,
    }
    parts["coupler + exchanges"] = t["exchange"] + transport
    parts["+ node copies"] = parts["coupler + exchanges"] + copies
    return step, parts


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("builds", nargs="*")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--dem-steps", type=int, default=10)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    a = ap.parse_args()
    builds = [os.path.abspath(b) for b in (a.builds or [os.path.join(here, "..", "build")])]
    for b in builds:
        if not os.access(os.path.join(b, "bin", "wurster"), os.X_OK):
            sys.exit(f"{b}/bin/wurster: not found or not executable (build it first)")
    dt = a.dem_steps * 1e-5
    sets = [f"run.coupling_dt={dt:g}", f"dem.substeps={a.dem_steps}",
            f"run.end_time={a.steps * dt:g}", "run.output_interval=1.0"] + a.sets
    print(f"bench/bubbling-48k.yaml, {a.steps} coupling steps of {a.dem_steps} DEM steps; "
          f"--set {' '.join(sets)}")
    cols = ["mapping", "drag", "packing", "transport", "coupler + exchanges", "node copies",
            "+ node copies"]
    print(f"{'build':<10} {'round':>5} {'ms/step':>8} {'DEM ms':>7} {'CFD ms':>7} " +
          " ".join(f"{c:>20}" for c in cols) + "  load")
    results = {b: [] for b in builds}
    env = dict(os.environ, WURSTER_SOURCE=os.path.join(here, ".."))
    with tempfile.TemporaryDirectory(prefix="wurster-coupler-share-") as tmp:
        for r in range(a.repeats):
            for k, b in enumerate(builds):
                out = os.path.join(tmp, f"b{k}")
                cmd = [os.path.join(b, "bin", "wurster"), "run",
                       os.path.join(here, "bubbling-48k.yaml"), "--output", out, "--overwrite",
                       "--no-progress"]
                for s in sets:
                    cmd += ["--set", s]
                before = load()
                p = subprocess.run(cmd, env=env, capture_output=True, text=True)
                if p.returncode != 0:
                    sys.exit(f"{' '.join(cmd)} failed:\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
                t = read_timings(out)
                step, parts = shares(t)
                results[b].append((step, parts))
                # The nodes' busy time per step beside the shares: a share can also fall
                # because the nodes got slower.
                busy = [1e3 * t[role + "_busy"] / a.steps for role in ("dem", "cfd")]
                print(f"{chr(65 + k):<10} {r + 1:>5} {1e3 * step / a.steps:>8.2f} " +
                      f"{busy[0]:>7.1f} {busy[1]:>7.1f} " +
                      " ".join(f"{100 * parts[c] / step:>19.2f}%" for c in cols) +
                      f"  {before} -> {load()}", flush=True)
    print("medians over the rounds (shares of the coupling steps' wall time):")
    for k, b in enumerate(builds):
        rows = results[b]
        med = {c: statistics.median(100 * p[c] / s for s, p in rows) for c in cols}
        ms = statistics.median(1e3 * s / a.steps for s, _ in rows)
        print(f"{chr(65 + k)} = {b}\n  {ms:.2f} ms/step; " +
              ", ".join(f"{c} {med[c]:.2f} %" for c in cols))


if __name__ == "__main__":
    main()
