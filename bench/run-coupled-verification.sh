#!/usr/bin/env bash
# Full-length coupled verification (issue 5), too long for CI: the fluidized bed for 1.2 s,
# the packed bed, the self-induced gas velocity of one pellet against the cell size,
# (fluidized bed: pressure drop vs bed weight within the issue's 3 %). Usage: bench/run-coupled-verification.sh [BUILD]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$here/../build"}
export WURSTER_BIN="$build/bin" WURSTER_SOURCE="$here/.."
/usr/bin/python3 "$here/../tests/integration/test_fluidized_bed.py" 1.2 0.03
/usr/bin/python3 "$here/../tests/integration/test_packed_bed.py"
# One pellet with fv: the self-induced gas velocity error against the cell size (table).
/usr/bin/python3 "$here/../tests/integration/test_terminal_velocity_fv.py" sweep
