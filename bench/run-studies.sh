#!/usr/bin/env bash
# The long studies of issue 16 on this machine, one after another in the background at the
# lowest priority (nice 19): base-case, then drag-laws, then mixtures (configs/studies/).
# Restartable: run the same command again after a stop (Ctrl-C, kill, a reboot) and every
# study goes on where it was (wurster study skips finished runs and continues a stopped
# one from its latest checkpoint; docs/studies.md, "Resuming"). When a study has finished,
# its comparison table and summary (comparison.csv, README.md and the plots it shows, with
# the revision and wall time of each run in the table) are copied into this checkout's
# docs/studies/<study>/; the raw runs stay in DIR. Each run that finishes leaves its record
# (definition, attempts, analysis summary: about 50 kB) in docs/studies/<study>/runs/<run>/
# (wurster study --records): committed, it lets a fresh clone on another machine go on
# with the runs still to do (docs/studies.md, "Records").
#
#   bench/run-studies.sh [DIR]              start in the background (DIR: $WURSTER_STUDIES or
#                                           ~/wurster-studies; never inside the source tree)
#   bench/run-studies.sh --status [DIR]     the last progress line of each study
#   bench/run-studies.sh --stop [DIR]       stop it (Ctrl-C to the whole group: every run
#                                           keeps its checkpoints; start again to continue)
#   bench/run-studies.sh --report [DIR]     now, beside a running study: analyse what DIR
#                                           holds, record the finished runs and copy each
#                                           study's table (finished, recorded and partial
#                                           runs) into docs/studies/<study>/
#   bench/run-studies.sh --foreground [DIR] the same, in this terminal
#   STUDIES="base-case" bench/run-studies.sh DIR   another list of configs/studies/ names
#   (STUDY_FILES: the folder of the study files, default configs/studies; DOCS: where the
#   tables go, default docs/studies of this checkout)
#
# Needs a build (README, setup: build/bin/wurster, or $WURSTER_BIN). DIR/run-studies.log
# has a line per study started, finished or refused; DIR/<study>.log the study's own
# output with a progress line every $PROGRESS_S s (default 600). Before each study the free
# space of DIR is checked against what its runs still need (docs/studies.md, "Disk"); a
# study that does not fit is not started (the log says how much is missing) and the
# script stops there: free space, then run it again.
set -euo pipefail
# All in one function, read whole before it runs: a `git pull` that changes this file while
# the studies go (days) does not change what the running script does.
main() {
  here=$(cd "$(dirname "$0")" && pwd)
  src=$(cd "$here/.." && pwd)
  mode=background
  case "${1:-}" in
    --status) mode=status; shift ;;
    --stop) mode=stop; shift ;;
    --foreground) mode=foreground; shift ;;
    --report) mode=report; shift ;;
    --child) mode=child; shift ;;
    -h | --help) awk 'NR > 1 && /^#/ { print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    -*) echo "run-studies.sh: unknown option '$1' (allowed: --status, --stop, --foreground, --report)" >&2; exit 2 ;;
  esac
  dir=${1:-${WURSTER_STUDIES:-$HOME/wurster-studies}}
  studies=${STUDIES:-base-case drag-laws mixtures}
  wurster=${WURSTER_BIN:-$src/build/bin/wurster}
  progress=${PROGRESS_S:-600}
  study_files=${STUDY_FILES:-$src/configs/studies}
  docs=${DOCS:-$src/docs/studies}

  # Disk each study needs, GB: its runs' simulated seconds times what a simulated second of
  # its runs writes with the study files' run.output settings (docs/studies.md, "Disk": run
  # 2 with velocities 0.12 GB/s, without 0.067 GB/s, 0.05 GB of checkpoints per run), plus
  # 0.15 GB per bed, rounded up. A study's folder holding part of it needs only the rest.
  need_gb() {
    case $1 in
      base-case) echo 4 ;;   # 2 runs x 12 s with velocities, 2 beds: 3.3 GB
      drag-laws) echo 3 ;;   # 5 runs x 6 s, 1 bed: 2.5 GB
      mixtures) echo 2 ;;    # 3 runs x 6 s of 22-39k pellets (0.64 of run 2's), 3 beds: 1.4 GB
      *) echo 3 ;;
    esac
  }

  if [ "$mode" = status ]; then
    [ -d "$dir" ] || { echo "run-studies.sh: $dir does not exist (not started?)" >&2; exit 1; }
    [ -f "$dir/run-studies.log" ] && tail -n 3 "$dir/run-studies.log"
    if [ -z "${STUDIES:-}" ] && [ -f "$dir/studies" ]; then
      studies=$(cat "$dir/studies")  # the list the last start was given
    fi
    for s in $studies; do
      if [ -f "$dir/$s.log" ]; then
        echo "$s: $(grep -a '\[wurster study\]' "$dir/$s.log" | tail -n 1)"
      else
        echo "$s: not started"
      fi
    done
    exit 0
  fi
  if [ "$mode" = stop ]; then
    pid=$(cat "$dir/run-studies.pid" 2>/dev/null || true)
    if [ -z "$pid" ] || ! kill -0 "$pid" 2>/dev/null; then
      echo "run-studies.sh: nothing runs in $dir" >&2
      exit 1
    fi
    kill -INT -- "-$pid"
    echo "run-studies.sh: stopping the studies of $dir (process group $pid)"
    exit 0
  fi

  [ -x "$wurster" ] || {
    echo "run-studies.sh: no $wurster: build first (README, setup) or set WURSTER_BIN" >&2
    exit 2
  }
  dir=$(realpath -m "$dir")
  case "$dir/" in
    "$src"/*) echo "run-studies.sh: $dir lies inside the source tree $src; give a folder outside it" >&2
      exit 2 ;;
  esac
  mkdir -p "$dir"
  for s in $studies; do
    [ -f "$study_files/$s.yaml" ] || {
      echo "run-studies.sh: no $study_files/$s.yaml" >&2
      exit 2
    }
  done

  # wurster study on study $1 from the source tree, the file named relative to it (the
  # summary it writes, committed to docs/studies/, names the file as given).
  study() {
    local s=$1
    shift
    (cd "$src" && exec "$wurster" study "$(realpath --relative-to="$src" "$study_files/$s.yaml")" "$@")
  }
  # The table of study $1 (folder $2) into docs/studies/<study>/.
  copy_table() {
    local out=$2 dest="$docs/$1"
    mkdir -p "$dest/plots"
    local summary=README.md  # the study's summary page (docs/studies.md)
    cp "$out/comparison.csv" "$out/$summary" "$dest/"
    if [ -d "$out/plots" ]; then
      find "$out/plots" -maxdepth 1 -name '*.png' -exec cp {} "$dest/plots/" \;
    fi
  }
  if [ "$mode" = report ]; then
    rc=0
    for s in $studies; do
      [ -d "$dir/$s" ] || continue
      study "$s" --output "$dir/$s" --report --records "$docs/$s/runs" || rc=$?
      copy_table "$s" "$dir/$s"
      echo "run-studies.sh: $s: table copied to $docs/$s (records in $docs/$s/runs)"
    done
    exit "$rc"
  fi

  if [ "$mode" = background ]; then
    # Detached from this terminal (a logout does not stop it), at the lowest priority.
    setsid nohup nice -n 19 "$0" --child "$dir" >>"$dir/run-studies.log" 2>&1 </dev/null &
    echo "run-studies.sh: started in $dir; follow it with: $0 --status $dir"
    exit 0
  fi
  if [ "$mode" = foreground ]; then
    nice -n 19 "$0" --child "$dir" 2>&1 | tee -a "$dir/run-studies.log"
    exit "${PIPESTATUS[0]}"
  fi

  # --child: the work itself. One at a time per DIR.
  exec 9>"$dir/.run-studies.lock"
  if ! flock -n 9; then
    echo "run-studies.sh: another run-studies.sh holds $dir; --status shows how far it is" >&2
    exit 2
  fi
  echo $$ >"$dir/run-studies.pid"  # the process group --stop signals (setsid made it ours)
  echo "$studies" >"$dir/studies"
  say() { echo "[run-studies $(date -u +%Y-%m-%dT%H:%M:%SZ)] $*"; }
  rev=$(git -C "$src" describe --always --dirty 2>/dev/null || echo unknown)
  say "studies: $studies; in $dir; source $src at $rev"
  # A finished bed of another study in DIR whose recipe this study has too (same name, and
  # wurster study --check accepts it: the same steps) is linked in, not made again (the
  # base case's bed-200g serves drag-laws); a bed --check refuses is taken out again.
  share_beds() {
    local s=$1 done_file bed name recipe
    for done_file in "$dir"/*/beds/*/DONE; do
      [ -e "$done_file" ] || continue
      bed=$(dirname "$done_file")
      name=$(basename "$bed")
      recipe=${name%-seed-*}
      [ "$(dirname "$(dirname "$bed")")" = "$dir/$s" ] && continue
      [ -e "$dir/$s/beds/$name" ] && continue
      grep -q "^  $recipe:" "$study_files/$s.yaml" || continue
      mkdir -p "$dir/$s/beds"
      cp -al "$bed" "$dir/$s/beds/$name"
      if "$wurster" study "$study_files/$s.yaml" --output "$dir/$s" --check >/dev/null 2>&1; then
        say "$s: bed $name linked from $bed (same recipe)"
      else
        rm -rf "${dir:?}/$s/beds/$name"
      fi
    done
  }
  for s in $studies; do
    out="$dir/$s"
    have_gb=0
    [ -d "$out" ] && have_gb=$(du -s --block-size=1G "$out" | cut -f1)
    free_gb=$(df --output=avail --block-size=1G "$dir" | tail -n 1 | tr -d ' ')
    want_gb=$(($(need_gb "$s") - have_gb))
    if [ "$want_gb" -gt 0 ] && [ "$free_gb" -lt "$((want_gb + 1))" ]; then
      say "$s: not started: it still needs about $want_gb GB (and 1 GB to spare), $dir has $free_gb GB free"
      exit 1
    fi
    share_beds "$s"
    say "$s: starting (output $out, log $dir/$s.log; $free_gb GB free)"
    t0=$(date +%s)
    rc=0
    study "$s" --output "$out" --records "$docs/$s/runs" --progress-interval "$progress" \
      >>"$dir/$s.log" 2>&1 || rc=$?
    wall=$(($(date +%s) - t0))
    if [ "$rc" -ne 0 ]; then
      say "$s: wurster study exited $rc after $wall s (log $dir/$s.log); run this script again to continue"
      exit "$rc"
    fi
    copy_table "$s" "$out"
    say "$s: done in $wall s of this invocation; table copied to $docs/$s (comparison.csv has each run's revision and wall time)"
  done
  say "all done: $studies"
}
main "$@"; exit  # one line: bash has read all it runs before main starts
