#!/usr/bin/env bash
# The style check (test style.clang_format): every C++ source and header of the project is
# formatted as .clang-format says. Fix with: scripts/check-format.sh --fix
set -euo pipefail
cd "$(dirname "$0")/.."
CF="${CLANG_FORMAT:-}"
if [[ -z "$CF" ]]; then
  for c in clang-format-14 clang-format; do command -v "$c" >/dev/null && { CF="$c"; break; }; done
fi
[[ -n "$CF" ]] || { echo "check-format: clang-format not found (scripts/install-deps.sh installs clang-format-14)" >&2; exit 2; }
mapfile -d '' files < <(find . \( -path ./build -o -path './build-*' -o -path ./.git -o -path ./runs \) -prune -o \
  -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) -print0 | sort -z)
if [[ "${1:-}" == "--fix" ]]; then
  "$CF" -i "${files[@]}"
  echo "check-format: formatted ${#files[@]} files"
  exit 0
fi
if ! "$CF" --dry-run -Werror "${files[@]}" 2> /tmp/check-format.$$; then
  grep -E '^[^ ].*: (error|warning):' /tmp/check-format.$$ | cut -d: -f1 | sort | uniq -c | sed 's/^/  /' >&2
  rm -f /tmp/check-format.$$
  echo "check-format: the files above differ from .clang-format; run scripts/check-format.sh --fix" >&2
  exit 1
fi
rm -f /tmp/check-format.$$
echo "check-format: ${#files[@]} files formatted as .clang-format says"
