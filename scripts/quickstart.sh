#!/usr/bin/env bash
# Installs the build dependencies, builds, and runs the default coupled case
# (configs/default.yaml: a half-scale Wurster coater, coupler + dem-node + cfd-node +
# drying-node, 3 s simulated, a few minutes on 2 cores). Extra arguments go to
# `wurster run`, e.g. `--set run.end_time=10`. Ends with the analysis report (the vessel
# is taken from the run's config.resolved.yaml).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset default
cmake --build --preset default -j"$(nproc)"
./build/bin/wurster run configs/default.yaml --overwrite --output runs/quickstart "$@"
./build/bin/wurster-analyze analyze runs/quickstart --out runs/quickstart/report
echo "ParaView: runs/quickstart/particles.xmf and gas.xmf   report: runs/quickstart/report/index.html"
