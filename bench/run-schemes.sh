#!/usr/bin/env bash
# Issue 14, point 5: the STREA-1 base case (run 2) in both coupling schemes (run.scheme
# sequential and parallel) and for two settle seeds each (two settled beds, two circulating
# states), a window of WINDOW_S (default 0.5 s) from each circulating state; one table of
# the tube's solids mass flux, the solids in the tube and the pressure drop (means over the
# window less its first 0.05 s), the schemes' difference, the seed-to-seed spread, and the
# wall time per simulated second of each. States cached as bench/coater_bench.py says;
# windows and the table (schemes-table.markdown) under bench/results/ (git-ignored). Rerunnable:
# finished windows are reused (--rerun runs them again).
#
#   bench/run-schemes.sh [WINDOW_S] [--seeds 2015,2016] [--discard S] [...]
set -euo pipefail
cd "$(dirname "$0")/.."
args=()
if [[ $# -gt 0 && "$1" != -* ]]; then
  args+=(--window "$1")
  shift
fi
exec /usr/bin/python3 bench/coater_bench.py schemes "${args[@]}" "$@"
