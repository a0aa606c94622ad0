#!/usr/bin/env bash
# Neighbour-list builds in the coupled coater (issue 14): the cost of one DemSolver list
# build on the circulating STREA-1 bed (47,515 pellets) of the coater benchmark's cache
# (bench/coater_bench.py state makes it), by neighbour_build_bench.
#
#   dem-node/bench/run-build-bench.sh [STATE_DIR] [BUILD_DIR ...]
#
# STATE_DIR: a state-KEY folder of ${WURSTER_BENCH_CACHE:-$HOME/.cache/wurster-bench}
# (default: the newest one with a checkpoint). BUILD_DIR: one or more build folders
# (default: build) whose bin/neighbour_build_bench runs, interleaved REPEATS times (default
# 3), THREADS threads (default "1 2"), BUILDS timed builds each (default 20). Each run prints
# its build times and checksums of the list and of the carried springs (equal checksums:
# the same pairs in the same order, the same springs). With INSTRUCTIONS=1 each build
# folder is also run once under valgrind --tool=callgrind (1 thread, 1 and 3 builds): the
# difference / 2 is the instructions of one build, independent of the machine's load.
# The config is this tree's configs/strea1/run-02.yaml with the bed file of the state's
# warm-up (make_solver needs it; the checkpoint then replaces the particles).
set -euo pipefail
cd "$(dirname "$0")/../.."
CACHE="${WURSTER_BENCH_CACHE:-$HOME/.cache/wurster-bench}"
STATE_DIR="${1:-}"
if [[ -z "$STATE_DIR" ]]; then
  STATE_DIR="$(ls -dt "$CACHE"/state-*/ 2>/dev/null | while read -r d; do
    ls "$d"run/checkpoints/*/dem.state >/dev/null 2>&1 && { echo "${d%/}"; break; }; done || true)"
fi
[[ -n "$STATE_DIR" && -d "$STATE_DIR/run/checkpoints" ]] ||
  { echo "run-build-bench: no circulating state (run bench/coater_bench.py state first)" >&2; exit 2; }
shift || true
BUILD_DIRS=("$@")
[[ ${#BUILD_DIRS[@]} -gt 0 ]] || BUILD_DIRS=(build)
CHECKPOINT="$(ls -d "$STATE_DIR"/run/checkpoints/*/ | sort | tail -1)dem.state"
BED="$(sed -n 's/^ *bed_file: *{path: *\(.*\)}$/\1/p' "$STATE_DIR/warmup.yaml")"
[[ -f "$BED" ]] || { echo "run-build-bench: the state's bed file '$BED' is missing" >&2; exit 2; }
OUT="bench/results/build-bench"
mkdir -p "$OUT"
CFG="$OUT/config.yaml"
printf 'extends: %s\ndem:\n  insertion:\n    model: bed_file\n    bed_file: {path: %s}\n' \
  "$PWD/configs/strea1/run-02.yaml" "$BED" >"$CFG"
echo "state: $CHECKPOINT; load: $(uptime | sed 's/.*load/load/')"
export OMP_WAIT_POLICY=passive
for rep in $(seq "${REPEATS:-3}"); do
  for t in ${THREADS:-1 2}; do
    for b in "${BUILD_DIRS[@]}"; do
      echo "== $b, $t threads (repeat $rep)"
      "$b/bin/neighbour_build_bench" "$CFG" "$CHECKPOINT" --builds "${BUILDS:-20}" \
        --set dem.threads="$t" 2>/dev/null | tail -2
    done
  done
done
if [[ "${INSTRUCTIONS:-0}" == 1 ]]; then
  for b in "${BUILD_DIRS[@]}"; do
    ir=()
    for n in 1 3; do
      valgrind --tool=callgrind --callgrind-out-file="$OUT/callgrind-$n.out" \
        "$b/bin/neighbour_build_bench" "$CFG" "$CHECKPOINT" --builds "$n" \
        --set dem.threads=1 >/dev/null 2>"$OUT/callgrind-$n.log"
      ir+=("$(sed -n 's/.*Collected : \([0-9]*\)/\1/p' "$OUT/callgrind-$n.log")")
    done
    echo "== $b: $(( (ir[1] - ir[0]) / 2 )) instructions per build (1 thread)"
  done
fi
