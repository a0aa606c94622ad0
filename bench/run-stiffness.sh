#!/usr/bin/env bash
# Issue 14, point 6: the DEM time step of the base case. Short windows of run 2 from its
# circulating state at pellet moduli E = 5e6, 1e7 and 2e7 Pa, dem.substeps scaled so the
# DEM step stays at the same fraction of the Rayleigh time (dt ~ E^-1/2); one table of the
# tube's solids mass flux and the solids hold-up per region (tube, fountain, downbed,
# horizontal transport; the analysis library's regions) and the pressure drop, means over
# the window less its first 0.05 s. Windows and the table (stiffness-table.markdown) under
# bench/results/ (git-ignored); rerunnable as bench/run-schemes.sh.
#
#   bench/run-stiffness.sh [WINDOW_S] [--moduli 5e6,1e7,2e7] [--discard S] [...]
set -euo pipefail
cd "$(dirname "$0")/.."
args=()
if [[ $# -gt 0 && "$1" != -* ]]; then
  args+=(--window "$1")
  shift
fi
exec /usr/bin/python3 bench/coater_bench.py stiffness "${args[@]}" "$@"
