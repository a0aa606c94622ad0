# shellcheck shell=bash disable=SC2034  # it sets variables for the scripts that source it
# Sourced (not run) by the two benchmarks of dem-node against LIGGGHTS 3.8,
# run_liggghts_comparison.sh and run-coater-liggghts.sh: what both need the same way (the
# tools, the output folder, how a run is launched, timed and read from its log), so that each
# script holds only its cases.
#
#   lg_setup BUILD_DIR [PROGRAM ...]  sets build (absolute), dem (BUILD_DIR/bin/dem-node),
#                       liggghts (LIGGGHTS, else the one on PATH) and mpirun_cmd (empty
#                       without mpirun); each PROGRAM must be in BUILD_DIR/bin too. Exits 2
#                       naming what is missing.
#   lg_workdir OUT PREFIX  sets stamp, work (OUT/work-STAMP, created) and csv
#                       (OUT/PREFIX-STAMP.csv).
#   load1               the 1-minute load average now.
#   rss_of TIMEFILE     peak RSS in kB from /usr/bin/time -v (for mpirun: the largest rank).
#   cpu_cols TIMEFILE N STEPS  "CPU_S,RATE": user + system CPU seconds of the whole process
#                       (start-up, untimed and timed steps; all threads or ranks) and N x
#                       STEPS per CPU second over it: far less disturbed by other users of a
#                       loaded machine than the wall time.
#   liggghts_cmd CORES  sets LG_CMD, the command that runs LIGGGHTS on CORES ranks (mpirun
#                       -np CORES, or LIGGGHTS alone without mpirun).
#   dem_window LOG N STEPS  "WALL CONTACTS" of a dem-node --standalone log: the wall time of
#                       the output intervals after the first (each of STEPS steps of N
#                       particles: N x STEPS / its particle-steps/s) and the contacts of the
#                       last interval line.
#   liggghts_loop LOG   "SECONDS STEPS ATOMS CONTACTS" of a LIGGGHTS log: the last "Loop time
#                       of T on P procs for S steps with N atoms" (the timed run) and the
#                       contacts of the last thermo line (step atoms ke contacts).
# Needs LIGGGHTS 3.8 (Debian: liggghts, openmpi-bin; a benchmark-only dependency, not in
# scripts/install-deps.sh) and /usr/bin/time.

lg_setup() {
  build="$(cd "$1" && pwd)"
  shift
  dem="$build/bin/dem-node"
  local p
  for p in dem-node "$@"; do
    [[ -x "$build/bin/$p" ]] ||
      { echo "no $p in $build/bin (build it: cmake --build $build --target $p)" >&2; exit 2; }
  done
  liggghts="${LIGGGHTS:-$(command -v liggghts || true)}"
  [[ -n "$liggghts" ]] || { echo "liggghts not found (Debian: apt-get install -y liggghts openmpi-bin)" >&2; exit 2; }
  [[ -x /usr/bin/time ]] || { echo "/usr/bin/time missing (apt-get install -y time)" >&2; exit 2; }
  mpirun_cmd=()
  if command -v mpirun >/dev/null; then
    mpirun_cmd=(mpirun --oversubscribe --bind-to none --mca mpi_yield_when_idle 1 -x OMP_NUM_THREADS)
    [[ "$(id -u)" == 0 ]] && mpirun_cmd+=(--allow-run-as-root)
  fi
  return 0
}

lg_workdir() {
  stamp="$(date -u +%Y%m%dT%H%M%SZ)"
  work="$1/work-$stamp"
  mkdir -p "$work"
  csv="$1/$2-$stamp.csv"
}

load1() { cut -d' ' -f1 /proc/loadavg; }
rss_of() { awk -F': ' '/Maximum resident set size/{print $2}' "$1"; }
cpu_cols() {
  awk -F': ' -v n="$2" -v steps="$3" '/User time/{u=$2} /System time/{s=$2}
    END{printf "%.2f,%.0f", u+s, n*steps/(u+s)}' "$1"
}

liggghts_cmd() {
  LG_CMD=("$liggghts")
  [[ ${#mpirun_cmd[@]} -gt 0 ]] && LG_CMD=("${mpirun_cmd[@]}" -np "$1" "$liggghts")
  return 0
}

# Interval lines: "[dem-node] t = T s, contacts C, ..., R particle-steps/s, wall W s". The
# wall time is printed with 17 digits, so a rate computed from it again is the same double.
dem_window() {
  awk -v n="$2" -v steps="$3" '
    /particle-steps\/s/ && /t = / { k++; if (k == 1) next;
      for (f = 1; f <= NF; f++) { if ($f == "contacts") c = $(f+1); if ($f ~ /^particle-steps\/s,?$/) r = $(f-1) }
      sub(",", "", c); wall += n*steps / r; last_c = c }
    END { printf "%.17g %s\n", wall, last_c }' "$1"
}

liggghts_loop() {
  awk '/^Loop time of/ { t = $4; steps = $9; atoms = $12 }
    $1 ~ /^[0-9]+$/ && NF == 4 { c = $4 }
    END { print t, steps, atoms, c }' "$1"
}
