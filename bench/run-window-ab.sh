#!/usr/bin/env bash
# Two builds on the same coater window, interleaved (A, B, A, B, ...: same state, same load):
#
#   bench/run-window-ab.sh STATE_DIR BIN_A BIN_B [WINDOW_S [REPEATS]]   (0.05 s, 2 repeats)
#
# STATE_DIR: a circulating state folder of the cache (state-KEY under
# ${WURSTER_BENCH_CACHE:-$HOME/.cache/wurster-bench}, made by bench/run-base-case.sh
# --window), used whatever the code revision, so both builds start from the same state.
# BIN_A, BIN_B: build/bin folders (wurster, dem-node, cfd-node, region_holdup). Each window
# is bench/coater_bench.py window --state STATE_DIR --name ab-SIDE-REPEAT (results and
# tables under bench/results/, git-ignored); at the end one line per window: wall time per
# simulated second, DEM and CFD busy time and the DEM phases per simulated second, the load.
# SETS_A, SETS_B (env, space-separated KEY=VALUE): config changes of each side's windows, so
# one build can be compared with itself under two settings (BIN_A = BIN_B), e.g.
#   SETS_B=dem.neighbor.skin_model=per_particle bench/run-window-ab.sh STATE build/bin build/bin
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 3 ]] || { sed -n 2,16p "$0" >&2; exit 2; }
state=$1 bin_a=$2 bin_b=$3 win=${4:-0.05} repeats=${5:-2}
for r in $(seq 1 "$repeats"); do
  for side in a b; do
    bin=$bin_a sets=${SETS_A:-}
    [[ $side == b ]] && bin=$bin_b sets=${SETS_B:-}
    set_args=()
    for kv in $sets; do set_args+=(--set "$kv"); done
    BIN=$bin /usr/bin/python3 bench/coater_bench.py window --window "$win" --state "$state" \
      --name "ab-$side-$r" --rerun "${set_args[@]}" > "bench/results/ab-$side-$r.out" 2>&1 ||
      { echo "window $side $r failed: bench/results/ab-$side-$r.out" >&2; exit 1; }
    echo "$side $r $(cut -d' ' -f1-3 /proc/loadavg)" >> bench/results/ab-load.txt
  done
done
/usr/bin/python3 - "$win" "$repeats" "$bin_a" "$bin_b" <<'PY'
import csv, sys
win, reps = float(sys.argv[1]), int(sys.argv[2])
print(f"A = {sys.argv[3]}\nB = {sys.argv[4]}\nwindow {win:g} s; per simulated second:")
print("| run | total | DEM | neighbor | pairs | walls | integrate | CFD |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for r in range(1, reps + 1):
    for side in "ab":
        with open(f"bench/results/ab-{side}-{r}/timings.csv") as f:
            t = {row["part"]: float(row["segment_s"]) for row in csv.DictReader(f)}
        cols = [t["total"], t["dem_busy"], t.get("dem.neighbor", 0), t.get("dem.pairs", 0),
                t.get("dem.walls", 0), t.get("dem.integrate", 0), t["cfd_busy"]]
        print(f"| {side.upper()} {r} | " + " | ".join(f"{c / win:.0f}" for c in cols) + " |")
PY
