#!/usr/bin/env bash
# The fv gas solver in the coater against the cavity bench, in one run: fv_coater_bench (the
# STREA-1 base case configs/strea1/run-02.yaml through the fv backend, with a circulating
# bed made in the bench; scalars off as the base case, on as the LAB CC drying presets) and
# fv_cavity_bench (lid-driven cavity 64^3, Courant 0.25: the case of the README's cavity
# table), each on 1 and 2 threads, REPEATS times interleaved (1, 2, 1, 2, ...) so that a
# change of load hits both thread counts alike. Prints one table from the least disturbed
# run of each (least wall time) and the 2-thread speedup per phase (wall and CPU time; the
# load before each run is in the raw files); the raw outputs go to
# bench/results/fv-coater/<UTC time>/ (git-ignored).
# Usage: cfd-node/bench/run-coater-bench.sh [BUILD_DIR] (default build)
#   WARMUP=40 STEPS=20 (coupling steps of the coater before / in the timing)
#   CAVITY_CELLS=64 CAVITY_STEPS=12 REPEATS=3 SCALARS="0 1"
#   POLL=5e-5 (s: cfd.fv.thread_poll of both benches; the STREA-1 base preset's value, so the
#   coater runs as users run it and the cavity alike; 0 = sleep at once, for a loaded machine)
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$src/build}"
warmup="${WARMUP:-40}"
steps="${STEPS:-20}"
cav_n="${CAVITY_CELLS:-64}"
cav_steps="${CAVITY_STEPS:-12}"
repeats="${REPEATS:-3}"
scalars="${SCALARS:-0 1}"
poll="${POLL:-5e-5}"
out="$src/bench/results/fv-coater/$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"
export OMP_WAIT_POLICY=passive
cd "$src"
{
  echo "# $(date -u), $(nproc) cores, $(uname -m)"
  echo "# load before: $(uptime)"
  echo "# thread poll: $poll s"
} > "$out/table.txt"
for r in $(seq "$repeats"); do
  for t in 1 2; do
    f="$out/cavity-t$t-r$r.txt"
    echo "# load $(cut -d' ' -f1-3 /proc/loadavg)" > "$f"
    "$build/bin/fv_cavity_bench" --cells "$cav_n" --steps "$cav_steps" --courant 0.25 \
      --threads "$t" --poll "$poll" >> "$f"
    for sc in $scalars; do
      f="$out/coater-s$sc-t$t-r$r.txt"
      echo "# load $(cut -d' ' -f1-3 /proc/loadavg)" > "$f"
      "$build/bin/fv_coater_bench" --threads "$t" --scalars "$sc" --warmup "$warmup" \
        --steps "$steps" --set "cfd.fv.thread_poll=$poll" >> "$f"
    done
  done
done
echo "# load after:  $(uptime)" >> "$out/table.txt"
python3 - "$out" "$repeats" "$scalars" >> "$out/table.txt" <<'PY'
import os, sys
out, repeats, scalars = sys.argv[1], int(sys.argv[2]), [int(s) for s in sys.argv[3].split()]

def summary(name):
    load = "?"
    for line in open(os.path.join(out, name)):
        if line.startswith("# load"):
            load = line.split()[2]
        if line.startswith("summary:"):
            f = line.split()[1:]
            d = {f[i]: f[i + 1] for i in range(0, len(f) - 1, 2)}
            d["load"] = load
            return d
    raise SystemExit(f"{name}: no summary line")

def best(prefix, t):
    # The least disturbed of the repeats: least wall time.
    runs = [summary(f"{prefix}-t{t}-r{r}.txt") for r in range(1, repeats + 1)]
    key = "wall_per_step"
    return min(runs, key=lambda d: float(d[key])), [d["load"] for d in runs]

cav = {t: best("cavity", t) for t in (1, 2)}
print("| case | threads | substeps/step | CG/substep | cell-steps/s | us/cell-step wall (cpu) "
      "| momentum | pressure | scalars | other | / cavity | loads |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for t in (1, 2):
    c, loads = cav[t]
    us = 1e6 / float(c["cell_steps_per_s"])
    cpu = float(c["cpu_per_step_per_Mcell"])
    print(f"| cavity {c['cells']}^3 | {t} | 1 | {c['cg_per_step']} | {float(c['cell_steps_per_s']):.0f} "
          f"| {us:.3f} ({cpu:.3f}) | | | | | 1 | {' '.join(loads)} |")
speed = []
c1, c2 = cav[1][0], cav[2][0]
speed.append(("cavity", float(c1["wall_per_step"]) / float(c2["wall_per_step"]),
              float(c2["cpu_per_step"]) / float(c1["cpu_per_step"]), {}))
for sc in scalars:
    s = {t: best(f"coater-s{sc}", t) for t in (1, 2)}
    for t in (1, 2):
        r, loads = s[t]
        ratio = float(cav[t][0]["cell_steps_per_s"]) / float(r["cell_steps_per_s"])
        print(f"| coater scalars {'on' if sc else 'off'} | {t} | {r['substeps_per_step']} "
              f"| {r['cg_per_substep']} | {float(r['cell_steps_per_s']):.0f} "
              f"| {float(r['us_per_cell_step']):.3f} ({float(r['cpu_us_per_cell_step']):.3f}) "
              f"| {r['momentum']} | {r['pressure']} | {r['scalars']} | {r['other']} "
              f"| {ratio:.2f} | {' '.join(loads)} |")
    a, b = s[1][0], s[2][0]
    ph = {p: float(a[p]) / float(b[p]) for p in ("momentum", "pressure", "scalars", "other")
          if float(b[p]) > 0.0}
    speed.append((f"coater scalars {'on' if sc else 'off'}",
                  float(a["us_per_cell_step"]) / float(b["us_per_cell_step"]),
                  float(b["cpu_us_per_cell_step"]) / float(a["cpu_us_per_cell_step"]), ph))
print()
print("| case | 2-thread speedup (wall) | CPU 2 thr / 1 thr | momentum | pressure | scalars | other |")
print("|---|---|---|---|---|---|---|")
for name, sw, cr, ph in speed:
    cells = " | ".join(f"{ph[p]:.2f}" if p in ph else "" for p in
                       ("momentum", "pressure", "scalars", "other"))
    print(f"| {name} | {sw:.2f} | {cr:.2f} | {cells} |")
print()
print("us/cell-step: wall (and process CPU) time per cell per gas substep, all cells of the grid "
      "(solid ones included); phases: wall us/cell-step (FvSolver::phase_seconds; backend work "
      f"outside the solver counts as other); best of {repeats} interleaved runs by wall time; "
      "/ cavity: cavity cell-steps/s over the coater's on the same thread count (1.5 = the "
      "issue's bound); speedup: 1-thread over 2-thread wall time, per phase likewise (issue 14 "
      "asks 1.6); CPU 2 thr / 1 thr: CPU time spent for the same work (1 = no threading "
      "overhead); loads: 1-minute load before each repeat (2 cores: above 2 the runs shared "
      "them).")
PY
cat "$out/table.txt"
echo "raw outputs: $out"
