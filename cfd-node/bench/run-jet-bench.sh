#!/usr/bin/env bash
# Free round air jet of the sub-grid jet model (docs/models/atomization-jet.md) at the
# coater's cell size (7.8 mm) and at twice the resolution (3.9 mm): the STREA-1 nozzle
# (5 mm, 3.5 m3/h) in a 156 x 156 x 250 mm box with open sides and top, 0.12 s from rest,
# mean over the last 0.03 s. Prints per resolution the momentum flux at the exit and, at
# 10/20/30/40 nozzle diameters, the solver's axis velocity against the correlation
# (Hussein, Capp & George 1994). About 40 s and 10 min of one core on this machine.
# Usage: cfd-node/bench/run-jet-bench.sh [BUILD_DIR] (default build).
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$src/build}"
export OMP_WAIT_POLICY=passive
for h in 0.0078 0.0039; do
  echo "== cell size $h m"
  "$build/bin/fv_jet_bench" --h "$h" --t-end 0.12 --average 0.03 | grep -v '^t = '
done
