#!/usr/bin/env bash
# The clang-tidy check (CI step "clang-tidy" in .ci/run): runs clang-tidy with the
# repository's .clang-tidy over the project's translation units, as the build compiles them
# (build/compile_commands.json of the "default" preset), and fails on any warning.
#
#   scripts/check-tidy.sh                    every translation unit of the project
#   scripts/check-tidy.sh --files F [F ...]  only these sources (paths from the repository
#                                            root or absolute; each must be in the build)
#   scripts/check-tidy.sh -j N               N clang-tidy processes at once (default 2)
#   scripts/check-tidy.sh -p DIR             the build tree (default: build)
#   scripts/check-tidy.sh --no-cache         run clang-tidy on every unit, cached or not
#
# "The project's" translation units: every entry of compile_commands.json whose source lies
# in this repository outside the build trees (so generated code, build/proto/gen and
# build/libs/cli/version.cpp, is left out). Warnings in the project's own headers are
# reported once, at the header. Output: one line per warning, FILE:LINE:COL: CHECK: MESSAGE,
# then a count per check.
#
# Cache (DIR/tidy-cache): a unit's clang-tidy output is kept under a key that hashes
# everything the output depends on: the clang-tidy version, .clang-tidy, the header filter,
# the unit's compile command and the unit as clang preprocesses it (its source and every
# header it includes, with their line markers). A unit whose key is cached is not run
# again; its stored output, warnings included, is reported as if it had been. Only units
# that clang-tidy processed without a compiler error are stored. A unit that clang cannot
# preprocess (or no clang++ beside clang-tidy) is simply run every time. Exit status: 0 clean, 1 warnings (or clang-tidy failed on a
# file), 2 usage or set-up error.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd -P)

usage() { sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}"; }
die() { echo "check-tidy: $*" >&2; exit 2; }

JOBS=2
BUILD=build
FILES=()
USE_CACHE=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    -j) [[ $# -ge 2 ]] || die "-j needs a number"; JOBS=$2; shift ;;
    -j*) JOBS=${1#-j} ;;
    -p) [[ $# -ge 2 ]] || die "-p needs a build directory"; BUILD=$2; shift ;;
    --files)
      shift
      [[ $# -gt 0 ]] || die "--files needs at least one file"
      FILES=("$@")
      break
      ;;
    --no-cache) USE_CACHE=0 ;;
    -h | --help) usage; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
  shift
done
[[ "$JOBS" =~ ^[1-9][0-9]*$ ]] || die "-j must be a positive number, got '$JOBS'"

CT="${CLANG_TIDY:-}"
if [[ -z "$CT" ]]; then
  for c in clang-tidy-14 clang-tidy; do command -v "$c" >/dev/null && { CT="$c"; break; }; done
fi
[[ -n "$CT" ]] && command -v "$CT" >/dev/null ||
  die "clang-tidy${CT:+ ($CT)} not found (scripts/install-deps.sh installs clang-tidy-14)"
DB="$BUILD/compile_commands.json"
[[ -f "$DB" ]] || die "no $DB: configure first (cmake --preset default)"

# The translation units: all of the project's, or the --files subset (checked against the db).
units_file=$(mktemp /tmp/check-tidy-units.XXXXXX)
python3 - "$DB" "$ROOT" "${FILES[@]}" >"$units_file" <<'EOF' || { rm -f "$units_file"; exit 2; }
import json, os, sys
db, root, wanted = sys.argv[1], sys.argv[2], sys.argv[3:]
build_dirs = [os.path.join(root, d) + os.sep for d in os.listdir(root) if d.startswith("build")]
ours = set()
for entry in json.load(open(db)):
    path = os.path.realpath(os.path.join(entry["directory"], entry["file"]))
    if path.startswith(root + os.sep) and not any(path.startswith(b) for b in build_dirs):
        ours.add(path)
if not wanted:
    print("\n".join(sorted(ours)))
    sys.exit(0)
bad = []
for w in wanted:
    path = os.path.realpath(w if os.path.isabs(w) else os.path.join(root, w))
    if path in ours:
        print(path)
    else:
        bad.append(w)
if bad:
    sys.stderr.write("check-tidy: not a translation unit of the build (headers are checked "
                     "through the sources that include them): %s\n" % " ".join(bad))
    sys.exit(2)
EOF
mapfile -t units <"$units_file"
rm -f "$units_file"
[[ ${#units[@]} -gt 0 ]] || die "no translation units found in $DB"

# Only the project's own headers, anchored at this checkout (not its build tree, not
# /usr/include): a warning in a header is then reported by every unit that includes it.
HEADER_FILTER="^$ROOT/(analysis|bench|coupler|cfd-node|dem-node|drying-node|launcher|libs)/"

LOG=$(mktemp -d /tmp/check-tidy.XXXXXX)
trap 'rm -rf "$LOG"' EXIT
mkdir "$LOG/hits"

# The cache key of a unit (see the header): printed on stdout, or nothing when clang cannot
# preprocess the unit.
CACHE=""
CLANGXX=""
if [[ "$USE_CACHE" -eq 1 ]]; then
  CLANGXX=$(dirname "$(command -v "$CT")")/$(basename "$CT" | sed 's/^clang-tidy/clang++/')
  if [[ -x "$CLANGXX" ]]; then
    CACHE="$BUILD/tidy-cache"
    mkdir -p "$CACHE"
  else
    echo "check-tidy: no $CLANGXX beside $CT; running without the cache" >&2
  fi
fi
KEY_SALT=$({
  "$CT" --version
  cat .clang-tidy
  echo "$HEADER_FILTER"
} | sha256sum | cut -c1-64)
read -r -d '' KEY_PY <<'EOF' || true
import hashlib, json, os, re, shlex, subprocess, sys
db, unit, clangxx, salt = sys.argv[1:5]
for entry in json.load(open(db)):
    if os.path.realpath(os.path.join(entry["directory"], entry["file"])) == unit:
        break
else:
    sys.exit(0)
args = entry.get("arguments") or shlex.split(entry["command"])
pre, skip = [clangxx], False
for a in args[1:]:
    if skip:
        skip = False
    elif a in ("-o", "-MF", "-MT", "-MQ"):
        skip = True
    elif a not in ("-c", "-MD", "-MMD"):
        pre.append(a)
pre += ["-E", "-o", "-"]
res = subprocess.run(pre, cwd=entry["directory"], capture_output=True)
if res.returncode != 0:
    sys.exit(0)
h = hashlib.sha256()
for part in (salt, json.dumps(args), entry["directory"]):
    h.update(part.encode() + b"\0")
h.update(res.stdout)
# The preprocessed text has no comments (NOLINT) and not every column as written: the raw
# bytes of every file it came from, named by its line markers, go into the key as well.
marker = re.compile(rb'^# [0-9]+ "(.*)"( [0-9])*$')
files = set()
for line in res.stdout.splitlines():
    m = marker.match(line)
    if m and not m.group(1).startswith(b"<"):
        files.add(os.path.realpath(os.path.join(entry["directory"], m.group(1).decode())))
for name in sorted(files):
    with open(name, "rb") as fh:
        h.update(name.encode() + b"\0" + hashlib.sha256(fh.read()).digest())
print(h.hexdigest())
EOF

t0=$SECONDS
echo "check-tidy: $CT on ${#units[@]} translation units, $JOBS at a time${CACHE:+, cache $CACHE}" >&2
export CT BUILD HEADER_FILTER LOG CACHE CLANGXX KEY_SALT KEY_PY DB
status=0
# -Wno-error: the build's -Werror would turn clang's warnings (clang-diagnostic-*) into
# errors, which NOLINT cannot silence; here they stay warnings, and any warning fails.
printf '%s\0' "${units[@]}" | xargs -0 -n1 -P"$JOBS" bash -c '
  f=$1
  name=$(echo "$f" | tr / _)
  out="$LOG/$name.out"
  key=""
  if [[ -n "$CACHE" ]]; then
    key=$(python3 -c "$KEY_PY" "$DB" "$f" "$CLANGXX" "$KEY_SALT") || key=""
    if [[ -n "$key" && -f "$CACHE/$key" ]]; then
      cp "$CACHE/$key" "$out"
      touch "$LOG/hits/$name"
      exit 0
    fi
  fi
  if ! "$CT" -p "$BUILD" --quiet --header-filter="$HEADER_FILTER" --extra-arg=-Wno-error \
    "$f" >"$out" 2>"$out.err"; then
    # clang-tidy exits nonzero on a compiler error in the unit (not on warnings).
    echo "check-tidy: clang-tidy failed on $f:" >&2
    cat "$out.err" "$out" >&2
    touch "$LOG/failed"
  elif [[ -n "$key" ]]; then
    cp "$out" "$CACHE/$key.$$" && mv "$CACHE/$key.$$" "$CACHE/$key"
  fi
' _ || status=1
[[ -e "$LOG/failed" ]] && status=1

# FILE:LINE:COL: warning: MESSAGE [CHECK] -> FILE:LINE:COL: CHECK: MESSAGE, unique, sorted.
cat "$LOG"/*.out 2>/dev/null |
  sed -nE "s#^$ROOT/([^:]+):([0-9]+):([0-9]+): (warning|error): (.*) \[([^]]+)\]\$#\1:\2:\3: \6: \5#p" |
  sort -u | sort -t: -k1,1 -k2,2n -k3,3n >"$LOG/warnings"
n=$(wc -l <"$LOG/warnings")
cat "$LOG/warnings"
if [[ "$n" -gt 0 ]]; then
  echo "check-tidy: $n warnings, by check:" >&2
  awk -F': ' '{print $2}' "$LOG/warnings" | sort | uniq -c | sort -rn | sed 's/^/  /' >&2
  status=1
fi
hits=$(find "$LOG/hits" -type f | wc -l)
echo "check-tidy: ${#units[@]} units ($hits from the cache) in $((SECONDS - t0)) s, $n warnings" >&2
exit "$status"
