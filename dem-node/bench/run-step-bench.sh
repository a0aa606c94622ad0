#!/usr/bin/env bash
# DEM steps in the coupled coater (issue 14): the cost of DemSolver steps on the
# circulating STREA-1 bed (47,515 pellets) of the coater benchmark's cache (bench/
# coater_bench.py state makes it), by step_bench: phases, per-thread busy time of the pair
# pass, listed and touching pairs, and a checksum of the final state.
#
#   dem-node/bench/run-step-bench.sh [STATE_DIR] [BUILD_DIR ...]
#
# STATE_DIR: a state-KEY folder of ${WURSTER_BENCH_CACHE:-$HOME/.cache/wurster-bench}
# (default: the newest one with a checkpoint). BUILD_DIR: one or more build folders
# (default: build) whose bin/step_bench runs, interleaved REPEATS times (default 3), THREADS
# threads (default "1 2"), STEPS coupling steps of dem.substeps each (default 5). Equal
# checksums: bitwise the same positions, velocities, spins and contact forces. With
# INSTRUCTIONS=1 each build folder also runs once under perf stat (instructions, cycles,
# cache misses; counted for all threads; a VM without hardware counters has none). With
# CALLGRIND=1 each runs once on 1 thread under valgrind's callgrind, counting advance()
# only: instructions per particle-step of the DEM and of its parts (pair pass, particle
# pass, of which the walls, list builds), load-independent (about 40x slower: STEPS=4 takes
# ~3 min a build). SETS (env, space-separated KEY=VALUE): config
# changes. The config is this tree's configs/strea1/run-02.yaml with the bed file of the
# state's warm-up (make_solver needs it; the checkpoint then replaces the particles).
set -euo pipefail
cd "$(dirname "$0")/../.."
CACHE="${WURSTER_BENCH_CACHE:-$HOME/.cache/wurster-bench}"
STATE_DIR="${1:-}"
if [[ -z "$STATE_DIR" ]]; then
  STATE_DIR="$(ls -dt "$CACHE"/state-*/ 2>/dev/null | while read -r d; do
    ls "$d"run/checkpoints/*/dem.state >/dev/null 2>&1 && { echo "${d%/}"; break; }; done || true)"
fi
[[ -n "$STATE_DIR" && -d "$STATE_DIR/run/checkpoints" ]] ||
  { echo "run-step-bench: no circulating state (run bench/coater_bench.py state first)" >&2; exit 2; }
shift || true
BUILD_DIRS=("$@")
[[ ${#BUILD_DIRS[@]} -gt 0 ]] || BUILD_DIRS=(build)
CHECKPOINT="$(ls -d "$STATE_DIR"/run/checkpoints/*/ | sort | tail -1)dem.state"
# BED (env): any bed file of the same vessel and pellets, when the state's own is gone (it
# only lets make_solver build the solver; the checkpoint then replaces every particle).
BED="${BED:-$(sed -n 's/^ *bed_file: *{path: *\(.*\)}$/\1/p' "$STATE_DIR/warmup.yaml")}"
[[ -f "$BED" ]] || { echo "run-step-bench: the state's bed file '$BED' is missing (set BED)" >&2; exit 2; }
OUT="bench/results/step-bench"
mkdir -p "$OUT"
CFG="$OUT/config.yaml"
printf 'extends: %s\ndem:\n  insertion:\n    model: bed_file\n    bed_file: {path: %s}\n' \
  "$PWD/configs/strea1/run-02.yaml" "$BED" >"$CFG"
set_args=()
for kv in ${SETS:-}; do set_args+=(--set "$kv"); done
echo "state: $CHECKPOINT; load: $(uptime | sed 's/.*load/load/')"
export OMP_WAIT_POLICY=passive
for rep in $(seq "${REPEATS:-3}"); do
  for t in ${THREADS:-1 2}; do
    for b in "${BUILD_DIRS[@]}"; do
      echo "== $b, $t threads (repeat $rep; load $(cut -d' ' -f1 /proc/loadavg))"
      "$b/bin/step_bench" "$CFG" "$CHECKPOINT" --steps "${STEPS:-5}" \
        --set dem.threads="$t" "${set_args[@]}" 2>/dev/null
    done
  done
done
if [[ "${INSTRUCTIONS:-0}" == 1 ]]; then
  for t in ${THREADS:-1 2}; do
    for b in "${BUILD_DIRS[@]}"; do
      echo "== $b, $t threads: perf stat"
      perf stat -e instructions,cycles,cache-misses -x, -o "$OUT/perf.txt" \
        "$b/bin/step_bench" "$CFG" "$CHECKPOINT" --steps "${STEPS:-5}" \
        --set dem.threads="$t" "${set_args[@]}" 2>/dev/null | tail -1
      cut -d, -f1,3 "$OUT/perf.txt" | grep -v '^#' | grep .
    done
  done
fi
if [[ "${CALLGRIND:-0}" == 1 ]]; then
  k=0
  for b in "${BUILD_DIRS[@]}"; do
    k=$((k + 1))
    cg="$OUT/callgrind.$k"
    echo "== $b, 1 thread: callgrind (advance() only)"
    log=$(OMP_WAIT_POLICY=passive valgrind --tool=callgrind --callgrind-out-file="$cg" \
      --toggle-collect='wurster::dem::DemSolver::advance*' "$b/bin/step_bench" "$CFG" \
      "$CHECKPOINT" --steps "${STEPS:-5}" --set dem.threads=1 "${set_args[@]}" 2>/dev/null)
    echo "$log" | grep -E '^pairs|^checksum'
    # particle-steps: "particles N, threads 1, dt ..., S x K steps"
    ps=$(echo "$log" | sed -n 's/^particles \([0-9]*\),.* \([0-9]*\) x \([0-9]*\) steps.*/\1 \2 \3/p' |
      awk '{print $1 * $2 * $3}')
    callgrind_annotate --inclusive=yes "$cg" 2>/dev/null | grep -v '=>' | awk -v ps="$ps" '
      function show(name, v) { printf "  %-36s %8.1f instructions per particle-step\n", name, v / ps }
      { x = $1; gsub(",", "", x) }
      /PROGRAM TOTALS/ { show("DEM (advance)", x) }
      /DemSolver::pair_pass</ && /pair_contacts.cpp/ { show("pair pass", x) }
      /DemSolver::particle_pass</ && /integrator.cpp/ { show("particle pass (walls, integration)", x) }
      /DemSolver::wall_pass</ && /walls.cpp/ { show("  of which the walls", x) }
      /DemSolver::build_neighbours\(\) \[/ { show("list builds", x) }'
    rm -f "$cg"
  done
fi
