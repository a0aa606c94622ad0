#!/usr/bin/env bash
# The computed distributor split (docs/models/distributor.md, issue 15) on STREA-1: the
# empty vessel and run 2 with its bed, computed vs imposed over the same window.
#
#   bench/run-distributor-split.sh [OUT_DIR]           (default runs/distributor-split)
#
# 1. Empty vessel: cfd-node --standalone configs/strea1/air-only-plenum.yaml to AIR_END
#    (default 0.05 s); the split at each output time is in OUT/air.log.
# 2. The bed: BED (env) if given (a particles.h5 or dem_state.h5), else a quick one: the
#    settle preset (configs/strea1/settle-200g.yaml) with the 200 g filled at z = 0-70 mm
#    and settled for SETTLE_END (default 0.12 s; a short pour, not the preset's full bed).
# 3. Run 2 from that bed to BED_END (default 0.1 s), split computed
#    (configs/strea1/computed-split-run-02.yaml) and imposed (configs/strea1/run-02.yaml);
#    the computed split at each output time is in OUT/computed/logs/cfd-node.log.
# 4. bench/distributor-split-metrics.py on both: pellets in the tube, the tube's solids
#    flux, the gas on the axis at mid-tube height and the gas up the tube.
# Measured 2026-12-24 (2-core shared machine, 4 + 3 min for the two 0.1 s runs): see
# cfd-node/README.md, "The computed split".
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-runs/distributor-split}"
BIN="${BIN:-build/bin}"
AIR_END="${AIR_END:-0.05}"
SETTLE_END="${SETTLE_END:-0.12}"
BED_END="${BED_END:-0.1}"
for exe in wurster cfd-node dem-node; do
  [[ -x "$BIN/$exe" ]] || { echo "run-distributor-split: $BIN/$exe missing: build first" >&2; exit 2; }
done
mkdir -p "$OUT"
OUT="$(realpath "$OUT")"
ROOT="$(pwd)"

cat > "$OUT/air.yaml" <<YAML
extends: $ROOT/configs/strea1/air-only-plenum.yaml
run: {end_time: $AIR_END, output_interval: 0.01}
YAML
echo "== empty vessel -> $OUT/air"
"$BIN/cfd-node" --standalone "$OUT/air.yaml" --output "$OUT/air" 2> "$OUT/air.log" | { grep -E "split|fv:   " || true; }

BED="${BED:-}"
if [[ -z "$BED" ]]; then
  cat > "$OUT/settle.yaml" <<YAML
extends: $ROOT/configs/strea1/settle-200g.yaml
run: {name: settle-quick, end_time: $SETTLE_END, output_interval: 0.02}
dem: {insertion: {fill: {vessel: {z_min: 0.0, z_max: 0.07}}}}
YAML
  echo "== quick bed -> $OUT/settle"
  "$BIN/dem-node" --standalone "$OUT/settle.yaml" --output "$OUT/settle" > "$OUT/settle.log" 2>&1
  BED="$OUT/settle/particles.h5"
fi
BED="$(realpath "$BED")"

for mode in computed imposed; do
  preset=computed-split-run-02.yaml
  [[ $mode == imposed ]] && preset=run-02.yaml
  cat > "$OUT/$mode.yaml" <<YAML
extends: $ROOT/configs/strea1/$preset
run: {end_time: $BED_END, output_interval: 0.01, checkpoint_interval: 10.0}
dem: {insertion: {model: bed_file, bed_file: {path: $BED}}}
YAML
  echo "== run 2, split $mode -> $OUT/$mode"
  "$BIN/wurster" run "$OUT/$mode.yaml" --output "$OUT/$mode" --overwrite --no-progress
done
grep -E "split computed|fv:   " "$OUT/computed/logs/cfd-node.log" || true
for mode in imposed computed; do
  echo "== $mode"
  /usr/bin/python3 bench/distributor-split-metrics.py "$OUT/$mode"
done
