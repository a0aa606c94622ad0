#!/usr/bin/env bash
# Builds the libFuzzer targets (CMake preset "fuzz", clang, build-fuzz/) and runs each for a
# bounded time from its seed corpus (fuzz/corpus/<name>/). Fails on any crash, hang (one
# input over --timeout s), leak, out-of-memory or sanitizer report; the input that caused it
# is kept in build-fuzz/fuzz-artifacts/ and the report is printed. See fuzz/README.md.
#
#   scripts/fuzz.sh [--time S] [--timeout S] [--no-build] [TARGET...]
#
#   --time S      seconds of fuzzing per target (default 30, env WURSTER_FUZZ_TIME)
#   --timeout S   an input taking longer is a hang (default 10)
#   --no-build    use the targets already in build-fuzz/bin
#   TARGET        config frames pept stl bed (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."

TIME=${WURSTER_FUZZ_TIME:-30}
TIMEOUT=10
RSS_MB=2048  # well above what a target needs on the seeds (~100-300 MB with ASan)
BUILD=1
TARGETS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --time) TIME=$2; shift ;;
    --timeout) TIMEOUT=$2; shift ;;
    --no-build) BUILD=0 ;;
    -h|--help) sed -n '2,/^set -e/{/^set -e/d;s/^# \{0,1\}//;p}' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) TARGETS+=("$1") ;;
  esac
  shift
done
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(config frames pept stl bed)

if [ "$BUILD" = 1 ]; then
  bash scripts/install-deps.sh --fuzz
  cmake --preset fuzz
  cmake --build --preset fuzz -j"$(nproc)"
fi

BIN=$PWD/build-fuzz/bin
ART=$PWD/build-fuzz/fuzz-artifacts
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1}
# HDF5's own leak on damaged files is suppressed (the file says why); nothing else is.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
command -v llvm-symbolizer-14 >/dev/null && export ASAN_SYMBOLIZER_PATH=${ASAN_SYMBOLIZER_PATH:-$(command -v llvm-symbolizer-14)}

failed=()
summary=()
for t in "${TARGETS[@]}"; do
  exe=$BIN/fuzz_$t
  seeds=$PWD/fuzz/corpus/$t
  [ -x "$exe" ] || { echo "fuzz.sh: no $exe (build with: cmake --build --preset fuzz)" >&2; exit 2; }
  [ -d "$seeds" ] || { echo "fuzz.sh: no seed corpus $seeds" >&2; exit 2; }
  # New inputs go to a scratch corpus (first folder); the committed seeds are only read.
  work=$PWD/build-fuzz/fuzz-corpus/$t
  mkdir -p "$work" "$ART/$t"
  # An empty working folder: the config target's `extends:` paths are relative to it.
  cwd=$(mktemp -d "${TMPDIR:-/tmp}/wurster-fuzz-$t.XXXXXX")
  log=$PWD/build-fuzz/fuzz-$t.log
  dict=()
  [ -f "$PWD/fuzz/$t.dict" ] && dict=(-dict="$PWD/fuzz/$t.dict")
  echo "== fuzz_$t: ${TIME} s from $(find "$seeds" -type f | wc -l) seeds"
  set +e
  (cd "$cwd" && "$exe" -max_total_time="$TIME" -timeout="$TIMEOUT" -rss_limit_mb="$RSS_MB" \
      -max_len=65536 "${dict[@]}" -print_final_stats=1 -artifact_prefix="$ART/$t/" "$work" "$seeds") >"$log" 2>&1
  rc=$?
  set -e
  rm -rf "$cwd"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  if [ "$rc" -ne 0 ] || grep -qE '^(==[0-9]+==ERROR|SUMMARY: )' "$log"; then
    failed+=("$t")
    summary+=("$(printf '%-7s FAILED (status %s): see %s' "$t" "$rc" "$log")")
    echo "-- fuzz_$t failed (status $rc); its report:"
    grep -vE '^#[0-9]+' "$log" | tail -60
    ls -l "$ART/$t/" || true
  else
    summary+=("$(printf '%-7s ok: %s runs, %s exec/s, %s' "$t" "${execs:-?}" "${speed:-?}" "${cov:-cov: ?}")")
  fi
done
echo "== fuzz summary (${TIME} s per target)"
printf '  %s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: ${#failed[@]} target(s) failed: ${failed[*]}"
  exit 1
fi
echo "fuzz: all ${#TARGETS[@]} targets ran without a finding"
