#!/usr/bin/env bash
# Builds and tests Wurster inside a clean Debian 12 container (rootful podman).
#
#   docker/run-tests.sh [--shell] [--rebuild] [REPO]
#
# Phases (each one is timed):
#   1. host packages   podman runc mmdebstrap uidmap, apt-get installed if missing
#   2. podman config   a private containers.conf (runc, cgroupfs, file events, ulimits);
#                      the global /etc/containers configuration is not touched
#   3. base image      local/debian:bookworm from mmdebstrap --variant=minbase, if absent
#   4. toolchain image wurster-toolchain:<hash of Containerfile + install-deps.sh>, if absent
#   5. test run        podman run --rm --network=none, REPO mounted read-only at /src, copied
#                      to /work/wurster in the container, then
#                      cmake --preset default && cmake --build --preset default -j2 &&
#                      ctest --preset default -j2
# The exit status is the test run's. The host tree is never written to.
#
# Options:
#   --shell     interactive shell in the toolchain image (source copied to /work/wurster)
#   --rebuild   rebuild the toolchain image even if its tag exists
#   --runtime   instead of the test run: build the runtime image wurster:latest
#               (docker/Containerfile.runtime: the installed programs on Debian's run-time
#               libraries) and run a 20 ms quickstart and the Python package in it
#   REPO        tree to test (default: the repository this script lives in)
# Environment:
#   WURSTER_CONTAINER_CMD  run this (bash -c, in /work/wurster) instead of the test command;
#                          for debugging, e.g. WURSTER_CONTAINER_CMD=false
#   WURSTER_JOBS           parallelism for build and ctest (default 2)
#   WURSTER_DEBIAN_MIRROR  mirror for the base image (default: the one this machine's apt
#                          uses, read from /etc/apt by docker/apt-mirror.sh)
# shellcheck disable=SC2317  # functions called via trap and retry
set -euo pipefail

log() { printf '[run-tests] %s\n' "$*" >&2; }
die() { log "error: $*"; exit 2; }

usage() { sed -n '2,/^# shellcheck/{/^# shellcheck/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}"; }

SHELL_MODE=0
REBUILD=0
RUNTIME=0
REPO_ARG=""
while [ $# -gt 0 ]; do
  case "$1" in
    --shell) SHELL_MODE=1 ;;
    --rebuild) REBUILD=1 ;;
    --runtime) RUNTIME=1 ;;
    -h|--help) usage; exit 0 ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) [ -z "$REPO_ARG" ] || die "more than one repo path given"; REPO_ARG=$1 ;;
  esac
  shift
done

if [ "$(id -u)" -ne 0 ]; then
  # Rootful podman (rootless does not work on these hosts); re-run under sudo.
  command -v sudo >/dev/null || die "must run as root"
  exec sudo --preserve-env=WURSTER_CONTAINER_CMD,WURSTER_JOBS,WURSTER_DEBIAN_MIRROR \
    -- bash "${BASH_SOURCE[0]}" "$@"
fi

SCRIPT_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
REPO=$(cd "${REPO_ARG:-$SCRIPT_DIR/..}" && pwd -P) || die "no such directory: $REPO_ARG"
[ -f "$REPO/CMakePresets.json" ] || die "$REPO has no CMakePresets.json; not a Wurster tree?"
DEPS_SCRIPT=$REPO/scripts/install-deps.sh
[ -f "$DEPS_SCRIPT" ] || die "missing $DEPS_SCRIPT"
CONTAINERFILE=$REPO/docker/Containerfile
[ -f "$CONTAINERFILE" ] || CONTAINERFILE=$SCRIPT_DIR/Containerfile

BASE_IMAGE=local/debian:bookworm
if [ -n "${WURSTER_DEBIAN_MIRROR:-}" ]; then
  MIRROR=${WURSTER_DEBIAN_MIRROR%/}
  SECURITY_MIRROR=${MIRROR%/*}/debian-security
else
  # No host name of our own: the mirror the host's apt already trusts.
  { read -r MIRROR && read -r SECURITY_MIRROR; } < <("$SCRIPT_DIR/apt-mirror.sh") ||
    die "no Debian mirror in /etc/apt; set WURSTER_DEBIAN_MIRROR"
fi
JOBS=${WURSTER_JOBS:-2}
case "$JOBS" in ''|*[!0-9]*) die "WURSTER_JOBS must be a number" ;; esac

# ---------------------------------------------------------------- timing and cleanup
T_START=$(date +%s.%N)
TIMINGS=()
PHASE=""; PHASE_T0=""
phase_begin() { PHASE=$1; PHASE_T0=$(date +%s.%N); log "== $PHASE"; }
phase_end() {  # phase_end [note]
  local dt; dt=$(awk -v a="$PHASE_T0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}')
  TIMINGS+=("$(printf '%-16s %7s s  %s' "$PHASE" "$dt" "${1:-}")")
  log "-- $PHASE: ${dt} s ${1:-}"
  PHASE=""
}

STATE=""
CONTAINER=""
cleanup() {
  local rc=$?
  trap - EXIT INT TERM HUP
  if [ -n "$CONTAINER" ] && podman container exists "$CONTAINER" 2>/dev/null; then
    log "removing container $CONTAINER"
    podman rm -f -t 0 "$CONTAINER" >/dev/null 2>&1 || true
  fi
  [ -n "$PHASE" ] && phase_end "(aborted)"
  [ -n "$STATE" ] && rm -rf "$STATE"
  if [ ${#TIMINGS[@]} -gt 0 ]; then
    log "timings:"
    printf '[run-tests]   %s\n' "${TIMINGS[@]}" >&2
    log "  total            $(awk -v a="$T_START" -v b="$(date +%s.%N)" 'BEGIN{printf "%7.1f", b-a}') s"
  fi
  log "exit status $rc"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP

retry() {  # retry TRIES CMD...: for network steps (each CMD is wrapped in timeout by the caller)
  local tries=$1 i rc=0; shift
  for ((i = 1; i <= tries; i++)); do
    "$@" && return 0
    rc=$?
    [ "$i" -lt "$tries" ] && { log "attempt $i/$tries failed (status $rc), retrying in 10 s"; sleep 10; }
  done
  log "giving up after $tries attempts"
  return "$rc"
}

# ---------------------------------------------------------------- 1. host packages
phase_begin "host packages"
HOST_PKGS=(podman runc mmdebstrap uidmap)
missing=()
for p in "${HOST_PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  log "installing ${missing[*]}"
  apt_install() {
    DEBIAN_FRONTEND=noninteractive timeout 600 apt-get update -q &&
      DEBIAN_FRONTEND=noninteractive timeout 1200 \
        apt-get install -y -q --no-install-recommends "${missing[@]}"
  }
  retry 3 apt_install || die "could not install ${missing[*]}"
  phase_end "(installed ${missing[*]})"
else
  phase_end "(present)"
fi

# ---------------------------------------------------------------- 2. podman config
phase_begin "podman config"
STATE=$(mktemp -d /tmp/wurster-container.XXXXXX)
NOFILE=$(ulimit -Hn)
[ "$NOFILE" = unlimited ] && NOFILE=1048576
NPROC=$(ulimit -Hu)
if [ "$NPROC" = unlimited ] || [ "$NPROC" -gt 32768 ]; then NPROC=32768; fi
ULIMITS=(--ulimit "nofile=$NOFILE:$NOFILE" --ulimit "nproc=$NPROC:$NPROC")
# crun fails on these hosts' hybrid cgroups; systemd cgroups/journald events are unavailable.
# The ulimits are set here too so that podman build's RUN steps get them as well.
cat >"$STATE/containers.conf" <<EOF
[containers]
default_ulimits = ["nofile=$NOFILE:$NOFILE", "nproc=$NPROC:$NPROC"]

[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"
EOF
export CONTAINERS_CONF=$STATE/containers.conf
read -r OCI_RT STORAGE < <(podman info --format '{{.Host.OCIRuntime.Name}} {{.Store.GraphDriverName}}')
log "$(podman --version): runtime $OCI_RT, storage $STORAGE; ulimits nofile=$NOFILE nproc=$NPROC"
phase_end

# Serialise image builds between concurrent invocations (the test runs themselves don't clash).
LOCKDIR=/run/lock; [ -d "$LOCKDIR" ] && [ -w "$LOCKDIR" ] || LOCKDIR=/tmp
exec 9>"$LOCKDIR/wurster-container.lock"
flock -w 3600 9 || die "could not take the image-build lock"

# ---------------------------------------------------------------- 3. base image
phase_begin "base image"
if podman image exists "$BASE_IMAGE"; then
  phase_end "(present: $BASE_IMAGE)"
else
  log "building $BASE_IMAGE with mmdebstrap from $MIRROR"
  mmdebstrap_base() {
    rm -f "$STATE/base.tar"
    timeout 1200 mmdebstrap --variant=minbase --quiet bookworm "$STATE/base.tar" \
      "deb $MIRROR bookworm main" \
      "deb $MIRROR bookworm-updates main" \
      "deb $SECURITY_MIRROR bookworm-security main"
  }
  retry 3 mmdebstrap_base || die "mmdebstrap failed"
  podman import --quiet --change 'CMD ["/bin/bash"]' "$STATE/base.tar" "$BASE_IMAGE" >/dev/null
  rm -f "$STATE/base.tar"
  phase_end "(built $BASE_IMAGE)"
fi

# ---------------------------------------------------------------- 4. toolchain image
phase_begin "toolchain image"
HASH=$(cat "$CONTAINERFILE" "$DEPS_SCRIPT" | sha256sum | cut -c1-12)
IMAGE=wurster-toolchain:$HASH
if [ "$REBUILD" -eq 0 ] && podman image exists "$IMAGE"; then
  phase_end "(present: $IMAGE)"
else
  # Minimal context: only what the Containerfile COPYs, so host build dirs are never sent.
  mkdir -p "$STATE/context/scripts"
  cp "$DEPS_SCRIPT" "$STATE/context/scripts/install-deps.sh"
  build_toolchain() {
    timeout 1800 podman build --network=host "${ULIMITS[@]}" \
      --build-arg "BASE=$BASE_IMAGE" -f "$CONTAINERFILE" -t "$IMAGE" "$STATE/context"
  }
  retry 3 build_toolchain || die "toolchain image build failed"
  podman tag "$IMAGE" wurster-toolchain:latest
  phase_end "(built $IMAGE, $(podman image inspect --format '{{.Size}}' "$IMAGE" | awk '{printf "%.0f MB", $1/1e6}'))"
fi
flock -u 9; exec 9>&-

# ---------------------------------------------------------------- 5'. runtime image
if [ "$RUNTIME" -eq 1 ]; then
  phase_begin "runtime image"
  # Context: the source tree without host build trees and run output (as the test run copies).
  mkdir -p "$STATE/runtime"
  excl=(--exclude=./runs --exclude=./.git)
  for d in "$REPO"/build*/; do [ -d "$d" ] && excl+=("--exclude=./$(basename "$d")"); done
  tar -C "$REPO" --anchored "${excl[@]}" -cf - . | tar -C "$STATE/runtime" -xf -
  timeout 3600 podman build --network=host "${ULIMITS[@]}" --build-arg "TOOLCHAIN=$IMAGE" \
    --build-arg "BASE=$BASE_IMAGE" -f "$REPO/docker/Containerfile.runtime" -t wurster:latest \
    "$STATE/runtime" || die "runtime image build failed"
  phase_end "(built wurster:latest, $(podman image inspect --format '{{.Size}}' wurster:latest | awk '{printf "%.0f MB", $1/1e6}'))"
  phase_begin "runtime smoke test"
  podman run --rm --network=none "${ULIMITS[@]}" --entrypoint bash wurster:latest -c \
    'wurster run /opt/wurster/share/wurster/configs/default.yaml --output /runs/q --no-progress \
       --set run.end_time=0.02 && python3 -c "import wurster; r = wurster.load_run(\"/runs/q\"); print(r); assert r.n_frames == 3"' \
    || die "the runtime image does not run the quickstart"
  phase_end
  exit 0
fi

# ---------------------------------------------------------------- 5. test run
# Runs as PID 1 in the container. Copies /src (read-only) to /work/wurster, leaving out host
# build trees and run output (.gitignore: /build*/, /runs/), then runs the test command.
read -r -d '' INNER <<'EOF' || true
set -uo pipefail
ts() { date +%s.%N; }
el() { awk -v a="$1" -v b="$(ts)" 'BEGIN{printf "%.1f", b-a}'; }
say() { printf '[container] %s\n' "$*" >&2; }
t=$(ts)
mkdir -p /work/wurster
excl=(--exclude=./runs)
for d in /src/build*/; do [ -d "$d" ] && excl+=("--exclude=./$(basename "$d")"); done
tar -C /src --anchored "${excl[@]}" -cf - . | tar -C /work/wurster -xf - \
  || { say "copying /src failed"; exit 125; }
say "copy /src -> /work/wurster: $(el "$t") s ($(du -sh /work/wurster | cut -f1))"
cd /work/wurster
if [ "${WURSTER_SHELL:-0}" = 1 ]; then
  say "source in /work/wurster (read-only original at /src); no network"
  exec bash -i
fi
if [ -n "${WURSTER_CONTAINER_CMD:-}" ]; then
  say "WURSTER_CONTAINER_CMD: $WURSTER_CONTAINER_CMD"
  t=$(ts); bash -c "$WURSTER_CONTAINER_CMD"; rc=$?
  say "command: $(el "$t") s, status $rc"
  exit "$rc"
fi
step() {
  local name=$1 t rc; shift
  say "$name: $*"
  t=$(ts); "$@"; rc=$?
  say "$name: $(el "$t") s, status $rc"
  return "$rc"
}
step configure cmake --preset default &&
  step build cmake --build --preset default -j"$WURSTER_JOBS" &&
  step test ctest --preset default -j"$WURSTER_JOBS"
EOF

CONTAINER=wurster-test-$$-$RANDOM
RUN_ARGS=(--rm --name "$CONTAINER" --network=none "${ULIMITS[@]}"
  -v "$REPO:/src:ro" -e WURSTER_JOBS="$JOBS" -e LANG=C.UTF-8)

if [ "$SHELL_MODE" -eq 1 ]; then
  phase_begin "shell"
  tty=(); [ -t 0 ] && [ -t 1 ] && tty=(-t)
  set +e
  podman run -i "${tty[@]}" "${RUN_ARGS[@]}" -e WURSTER_SHELL=1 "$IMAGE" bash -c "$INNER"
  rc=$?
  set -e
  phase_end
  exit "$rc"
fi

phase_begin "test run"
log "$IMAGE: $REPO mounted read-only at /src, --network=none"
# In the background so that a signal reaches our trap (which removes the container) at once;
# bash as PID 1 in the container would ignore it.
set +e
podman run "${RUN_ARGS[@]}" -e WURSTER_CONTAINER_CMD="${WURSTER_CONTAINER_CMD:-}" \
  "$IMAGE" bash -c "$INNER" </dev/null &
wait $!
rc=$?
set -e
phase_end "(status $rc)"
exit "$rc"
