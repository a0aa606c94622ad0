#!/usr/bin/env bash
# Cost of the fv backend per cell-step on the standalone STREA-1 air-only case
# (cfd-node/examples/strea1-air.yaml) at its own and at half its cell size, the three pressure
# preconditioners. Usage: cfd-node/bench/run-fv-bench.sh [BUILD_DIR] (default build).
# Prints the backend summary lines (cell-steps/s, CG iterations per substep).
# The comparison with OpenFOAM on a lid-driven cavity: run-openfoam-comparison.sh.
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$src/build}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
base="$src/cfd-node/examples/strea1-air.yaml"
for cells in "24, 24, 60" "48, 48, 120"; do
  for pc in multigrid jacobi incomplete_cholesky; do
    cfg="$work/case.yaml"
    sed -e "s/cells: \[24, 24, 60\]/cells: [$cells]/" -e "s/end_time: 0.1/end_time: 0.005/" \
        -e "s/output_interval: 0.01/output_interval: 0.005/" \
        -e "s/convection: limited/convection: limited\n    pressure_preconditioner: $pc/" "$base" > "$cfg"
    echo "== cells [$cells], $pc"
    "$build/bin/cfd-node" --standalone "$cfg" --output "$work/out" 2>/dev/null | grep "^fv: t ="
  done
done
