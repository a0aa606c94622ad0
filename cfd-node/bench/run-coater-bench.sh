#!/usr/bin/env bash
# The fv gas solver in the coater against the cavity bench, in one run: fv_coater_bench (the
# STREA-1 base case configs/strea1/run-02.yaml through the fv backend, with a circulating
# bed made in the bench; scalars off as the base case, on as the LAB CC drying presets) and
# fv_cavity_bench (lid-driven cavity 64^3, Courant 0.25: the case of the README's cavity
# table), each on 1 and 2 threads. Prints one table; the raw outputs go to
# bench/results/fv-coater/<UTC time>/ (git-ignored).
# Usage: cfd-node/bench/run-coater-bench.sh [BUILD_DIR] (default build)
#   WARMUP=40 STEPS=20 (coupling steps of the coater before / in the timing)
#   CAVITY_CELLS=64 CAVITY_STEPS=12
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$src/build}"
warmup="${WARMUP:-40}"
steps="${STEPS:-20}"
cav_n="${CAVITY_CELLS:-64}"
cav_steps="${CAVITY_STEPS:-12}"
out="$src/bench/results/fv-coater/$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"
export OMP_WAIT_POLICY=passive
cd "$src"
{
  echo "# $(date -u), $(nproc) cores, $(uname -m)"
  echo "# load before: $(uptime)"
} > "$out/table.txt"
for t in 1 2; do
  "$build/bin/fv_cavity_bench" --cells "$cav_n" --steps "$cav_steps" --courant 0.25 --threads "$t" \
    > "$out/cavity-t$t.txt"
  for sc in 0 1; do
    "$build/bin/fv_coater_bench" --threads "$t" --scalars "$sc" --warmup "$warmup" --steps "$steps" \
      > "$out/coater-s$sc-t$t.txt"
  done
done
echo "# load after:  $(uptime)" >> "$out/table.txt"
python3 - "$out" >> "$out/table.txt" <<'EOF'
import sys, re, os
out = sys.argv[1]
def summary(name):
    for line in open(os.path.join(out, name)):
        if line.startswith("summary:"):
            f = line.split()[1:]
            return {f[i]: f[i + 1] for i in range(0, len(f) - 1, 2)}
    raise SystemExit(f"{name}: no summary line")
cav = {t: summary(f"cavity-t{t}.txt") for t in (1, 2)}
rows = []
print("| case | threads | substeps/step | CG/substep | cell-steps/s | us/cell-step wall (cpu) "
      "| momentum | pressure | scalars | other | / cavity | 2 thr / 1 thr |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for t in (1, 2):
    c = cav[t]
    us = 1e6 / float(c["cell_steps_per_s"])
    cpu = float(c["cpu_per_step_per_Mcell"])
    sp = float(cav[2]["cell_steps_per_s"]) / float(cav[1]["cell_steps_per_s"])
    print(f"| cavity {c['cells']}^3 | {t} | 1 | {c['cg_per_step']} | {float(c['cell_steps_per_s']):.0f} "
          f"| {us:.3f} ({cpu:.3f}) | | | | | 1 | {sp if t == 2 else 1:.2f} |")
for sc in (0, 1):
    s = {t: summary(f"coater-s{sc}-t{t}.txt") for t in (1, 2)}
    for t in (1, 2):
        r = s[t]
        ratio = float(cav[t]["cell_steps_per_s"]) / float(r["cell_steps_per_s"])
        sp = float(s[2]["cell_steps_per_s"]) / float(s[1]["cell_steps_per_s"])
        print(f"| coater scalars {'on' if sc else 'off'} | {t} | {r['substeps_per_step']} "
              f"| {r['cg_per_substep']} | {float(r['cell_steps_per_s']):.0f} "
              f"| {float(r['us_per_cell_step']):.3f} ({float(r['cpu_us_per_cell_step']):.3f}) "
              f"| {r['momentum']} | {r['pressure']} | {r['scalars']} | {r['other']} "
              f"| {ratio:.2f} | {sp if t == 2 else 1:.2f} |")
print()
print("us/cell-step: wall (and process CPU) time per cell per gas substep, all cells of the grid "
      "(solid ones included); phases: wall us/cell-step (FvSolver::phase_seconds; backend work "
      "outside the solver counts as other); / cavity: cavity cell-steps/s over the coater's on "
      "the same thread count (1.5 = the issue's bound).")
EOF
cat "$out/table.txt"
echo "raw outputs: $out"
