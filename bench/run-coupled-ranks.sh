#!/usr/bin/env bash
# The coupled verification tests (their CI lengths and tolerances) with the DEM on RANKS
# MPI ranks (default 2; WURSTER_DEM_RANKS, tests/integration/harness.py), and the coupled
# trajectory test on 2 and 4 ranks (4 oversubscribed on 2 cores). Too long for the suite on
# a 2-core machine: every DEM step is a collective of the ranks, and terminal velocity, the
# fluidized bed and U_mf take 30,000-300,000 DEM steps (docs/parallel-dem.md, coupled).
# Usage: RANKS=2 bench/run-coupled-ranks.sh [BUILD]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$here/../build"}
export WURSTER_BIN="$build/bin" WURSTER_SOURCE="$here/.." WURSTER_DEM_RANKS="${RANKS:-2}"
it="$here/../tests/integration"
uptime
for t in test_terminal_velocity.py test_packed_bed.py test_fluidized_bed.py test_umf_ramp.py; do
  echo "== $t with dem.ranks $WURSTER_DEM_RANKS"
  /usr/bin/time -f "$t: %e s wall" /usr/bin/python3 "$it/$t"
done
echo "== coupled trajectory, 2 and 4 ranks against one process"
WURSTER_DEM_RANKS=1 /usr/bin/python3 "$it/test_coupled_ranks.py" 2 4
uptime
