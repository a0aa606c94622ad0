#!/usr/bin/env bash
# Full-length coupled verification (issue 5), too long for CI: the fluidized bed for 1.2 s,
# pressure drop vs bed weight within the issue's 3 %. Usage: bench/run-coupled-verification.sh [BUILD]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$here/../build"}
export WURSTER_BIN="$build/bin" WURSTER_SOURCE="$here/.."
/usr/bin/python3 "$here/../tests/integration/test_fluidized_bed.py" 1.2 0.03
/usr/bin/python3 "$here/../tests/integration/test_packed_bed.py"
