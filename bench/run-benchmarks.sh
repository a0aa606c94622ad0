#!/usr/bin/env bash
# Runs the benchmarks and writes their tables under bench/results/ (CSV).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$here/../build"}
mkdir -p "$here/results"
"$build/bin/exchange_bench" --particles 100000 --iterations 30 --csv "$here/results/exchange.csv"
