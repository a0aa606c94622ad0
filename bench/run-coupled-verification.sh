#!/usr/bin/env bash
# Full-length coupled verification (issue 5), too long for CI: the fluidized bed for 1.2 s
# (pressure drop vs bed weight within the issue's 3 %), the packed bed, the self-induced gas
# velocity of one pellet against the cell size, U_mf from a slower ramp for both pellet
# sizes, and the 48k-pellet bubbling bed's step breakdown.
# Usage: bench/run-coupled-verification.sh [BUILD]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$here/../build"}
export WURSTER_BIN="$build/bin" WURSTER_SOURCE="$here/.."
/usr/bin/python3 "$here/../tests/integration/test_fluidized_bed.py" 1.2 0.03
/usr/bin/python3 "$here/../tests/integration/test_packed_bed.py"
# One pellet with fv: the self-induced gas velocity error against the cell size (table).
/usr/bin/python3 "$here/../tests/integration/test_terminal_velocity_fv.py" sweep
# U_mf from the pressure-drop curve of a ramp up and down, slower ramp than CI's: smooth
# spheres (the test's beds), then for the record the coater's MCC friction (0.38 / 0.6),
# whose looser packing puts Ergun's U_mf, and the measured one, 20-30 % above Wen-Yu.
UMF_ONLY=all /usr/bin/python3 "$here/../tests/integration/test_umf_ramp.py" 1.0 0.5 2.0
UMF_ONLY=all UMF_SET="dem.contact.particle_particle.friction=0.38;dem.contact.particle_wall.friction=0.6" \
  /usr/bin/python3 "$here/../tests/integration/test_umf_ramp.py" 1.0 0.5 2.0 ||
  echo "U_mf with MCC friction: outside 15 % of Wen-Yu, as expected for its packing (see above)"
# 48,000-pellet bubbling bed: breakdown of a coupling step (logs/coupler.log, timings.csv),
# at 10, 15, 20 and 25 DEM steps per exchange (the coupler's cost is fixed per exchange), and
# at 10 without the shared-memory path for the arrays.
out=$(mktemp -d /tmp/wurster-bubbling-48k-XXXXXX)
for n in 10 15 20 25; do
  dt=$(awk -v n="$n" 'BEGIN { printf "%g", n * 1e-5 }')
  end=$(awk -v n="$n" 'BEGIN { printf "%g", n * 3e-3 }')
  echo "== coupling every $dt s ($n DEM steps), 300 coupling steps"
  "$build/bin/wurster" run "$here/bubbling-48k.yaml" --output "$out" --overwrite --no-progress \
    --set run.coupling_dt="$dt" --set dem.substeps="$n" --set run.end_time="$end"
  grep '\[coupler\] \(breakdown\|coupler work\|large arrays\)' "$out/logs/coupler.log"
done
echo "== coupling every 1e-4 s (10 DEM steps), run.shared_memory false"
"$build/bin/wurster" run "$here/bubbling-48k.yaml" --output "$out" --overwrite --no-progress \
  --set run.shared_memory=false
grep '\[coupler\] \(breakdown\|coupler work\|large arrays\)' "$out/logs/coupler.log"
rm -rf "$out"
