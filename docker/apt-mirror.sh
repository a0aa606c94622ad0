#!/usr/bin/env bash
# Prints the Debian mirror this machine's apt uses, as two lines: the main archive URI and
# the security archive URI, read from the apt sources (one-line sources.list / *.list and
# deb822 *.sources). No host name is built in: a machine without a Debian source is an
# error, and WURSTER_DEBIAN_MIRROR (docker/run-tests.sh) names one instead.
#
#   docker/apt-mirror.sh [APT_ETC]     (default /etc/apt)
#
# The main archive is the first "deb" source whose suite has no "-security"; the security
# archive the first whose suite ends in "-security" (if none: MAIN with its last path
# component replaced by debian-security, the Debian layout).
set -euo pipefail
ETC=${1:-/etc/apt}
main="" security=""

take() {  # URI SUITE
  local uri=${1%/} suite=$2
  case "$suite" in
    *-security) [ -n "$security" ] || security=$uri ;;
    *) [ -n "$main" ] || main=$uri ;;
  esac
}

one_line() {  # FILE: "deb [options] URI SUITE COMPONENT..."
  local line words i
  while IFS= read -r line || [ -n "$line" ]; do
    line=${line%%#*}
    read -r -a words <<<"$line" || true
    [ "${#words[@]}" -ge 3 ] && [ "${words[0]}" = deb ] || continue
    i=1
    if [[ ${words[1]} == \[* ]]; then  # [arch=amd64 signed-by=...]
      while [ "$i" -lt "${#words[@]}" ] && [[ ${words[$i]} != *\] ]]; do i=$((i + 1)); done
      i=$((i + 1))
    fi
    [ $((i + 1)) -lt "${#words[@]}" ] || continue
    take "${words[$i]}" "${words[$((i + 1))]}"
  done <"$1"
}

deb822() {  # FILE: stanzas separated by blank lines; Types, URIs, Suites, Enabled fields
  local line types="" uris="" suites="" enabled=yes key value u s
  flush() {
    if [[ " $types " == *" deb "* ]] && [ "$enabled" != no ]; then
      for u in $uris; do for s in $suites; do take "$u" "$s"; done; done
    fi
    types="" uris="" suites="" enabled=yes
  }
  while IFS= read -r line || [ -n "$line" ]; do
    [[ $line == \#* ]] && continue
    if [ -z "${line//[[:space:]]/}" ]; then flush; continue; fi
    [[ $line == *:* ]] || continue
    key=${line%%:*} value=${line#*:}
    case "${key,,}" in
      types) types=$value ;;
      uris) uris=$value ;;
      suites) suites=$value ;;
      enabled) enabled=$(echo "$value" | tr -d '[:space:]' | tr '[:upper:]' '[:lower:]') ;;
    esac
  done <"$1"
  flush
}

[ -f "$ETC/sources.list" ] && one_line "$ETC/sources.list"
for f in "$ETC"/sources.list.d/*.list; do [ -f "$f" ] && one_line "$f"; done
for f in "$ETC"/sources.list.d/*.sources; do [ -f "$f" ] && deb822 "$f"; done
if [ -z "$main" ]; then
  echo "apt-mirror: no Debian 'deb' source in $ETC/sources.list, sources.list.d/*.list or" \
    "*.sources; set WURSTER_DEBIAN_MIRROR" >&2
  exit 1
fi
[ -n "$security" ] || security=${main%/*}/debian-security
printf '%s\n%s\n' "$main" "$security"
