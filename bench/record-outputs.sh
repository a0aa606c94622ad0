#!/usr/bin/env bash
# Records the outputs of short coupled runs (the quickstart and the coupled verification
# configs, both schemes), to compare two builds bitwise with bench/compare-outputs.py:
#   bench/record-outputs.sh BUILD_A OUT_A && bench/record-outputs.sh BUILD_B OUT_B
#   bench/compare-outputs.py OUT_A OUT_B
# Usage: bench/record-outputs.sh BUILD OUT [CASE...]   (default: every case below)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "$1" && pwd)
out=$2
shift 2
export WURSTER_SOURCE="$here/.."
ti="$here/../tests/integration/configs"
# name | config | --set overrides (short end times: seconds of wall time each)
cases=(
  "quickstart|$here/../configs/default.yaml|run.end_time=0.03"
  "quickstart_seq|$here/../configs/default.yaml|run.end_time=0.02 run.scheme=sequential"
  "coarse|$ti/coarse-coupling.yaml|run.end_time=0.01"
  "dilute_seq|$ti/dilute-cloud.yaml|run.end_time=0.01 run.scheme=sequential"
  "dilute_par|$ti/dilute-cloud.yaml|run.end_time=0.01 run.scheme=parallel"
  "packed|$ti/packed-bed.yaml|run.end_time=0.01"
  "fluidized|$ti/fluidized-bed.yaml|run.end_time=0.01"
  "restart_bed|$ti/restart-bed.yaml|run.end_time=0.02"
  "tube_spray|$ti/tube-spray.yaml|run.end_time=0.05"
  "packed_divided|$ti/packed-bed.yaml|run.end_time=0.01 coupling.mapping=divided"
  "fluidized_gaussian|$ti/fluidized-bed.yaml|run.end_time=0.01 coupling.mapping=gaussian run.scheme=parallel"
  "coarse_divided|$ti/coarse-coupling.yaml|run.end_time=0.01 coupling.mapping=divided"
  # What drying-node tells the coupler in its Ready (initial liquid, coating density, size
  # classes; a model without film, with and without the gas's scalars).
  "tube_spray_wet|$ti/tube-spray.yaml|run.end_time=0.03 drying.film.initial_liquid=0.02 drying.film.polymer_density=1100 drying.coating.size_threshold=1.7e-3"
  "tube_lumped|$out/configs/lumped-tube-spray.yaml|run.end_time=0.03"
  "quickstart_lumped|$out/configs/lumped-default.yaml|run.end_time=0.01"
  # The DEM on 2 MPI ranks (mpirun; docs/parallel-dem.md): a bubbling bed with migration
  # and ghosts, and one pellet (a neighbour build every few steps).
  "fluidized_ranks2|$ti/fluidized-bed.yaml|run.end_time=0.02 dem.ranks=2"
  "terminal_ranks2|$here/../configs/terminal-velocity.yaml|run.end_time=0.1 dem.ranks=2"
)
want=("$@")
mkdir -p "$out/configs"
# The lumped_heat cases: the film cases with the film model's keys taken out.
for f in "$ti/tube-spray.yaml" "$here/../configs/default.yaml"; do
  sed -e 's/^  model: film$/  model: lumped_heat/' -e '/^  film: /d' -e '/^  spray: /d' "$f" \
    >"$out/configs/lumped-$(basename "$f")"
done
for c in "${cases[@]}"; do
  IFS='|' read -r name cfg sets <<<"$c"
  if [ ${#want[@]} -gt 0 ] && [[ ! " ${want[*]} " =~ " $name " ]]; then continue; fi
  args=()
  for s in $sets; do args+=(--set "$s"); done
  echo "== $name"
  "$build/bin/wurster" run "$cfg" --output "$out/$name" --overwrite --no-progress \
    --set run.strict_balances=true "${args[@]}" >"$out/$name.log" 2>&1 ||
    { echo "$name failed:"; tail -5 "$out/$name.log"; }
done
