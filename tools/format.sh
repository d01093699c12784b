#!/usr/bin/env bash
# Formats every C and C++ file of the repository with .clang-format (clang-format 14, Debian).
# Usage: bash tools/format.sh          # rewrite files in place
#        bash tools/format.sh --check  # list the files it would change; exit 1 if any (ctest lint.format)
set -euo pipefail
cd "$(dirname "$0")/.."
# In a git checkout: tracked files and new ones not ignored, as they are in the working tree (deleted
# ones skipped); elsewhere (an unpacked archive): every C/C++ file outside build trees.
list_sources() {
  if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git ls-files --cached --others --exclude-standard '*.c' '*.h' '*.cpp' '*.hpp'
  else
    find . \( -name 'build*' -o -name '.*' ! -name . \) -prune -o -type f \( -name '*.[ch]' -o -name '*.[ch]pp' \) -print |
      sed 's|^\./||'
  fi
}
mapfile -t files < <(list_sources | while read -r f; do [ -f "$f" ] && printf '%s\n' "$f"; done | sort -u)
command -v clang-format >/dev/null || { echo "format: clang-format not found (bash tools/setup.sh installs it)" >&2; exit 2; }
if [ "${1:-}" = "--check" ]; then
  # One clang-format for every file; each unformatted place is a line "file:line:col: error: ...".
  status=0
  out=$(clang-format --dry-run -Werror "${files[@]}" 2>&1) || status=$?
  [ "$status" -eq 0 ] && exit 0
  bad=$(grep -oE '^[^:]+:[0-9]+:[0-9]+: error' <<<"$out" | cut -d: -f1 | sort -u || true)
  if [ -z "$bad" ]; then
    printf '%s\n' "$out" >&2  # clang-format failed for another reason
  else
    printf 'format: not formatted (run bash tools/format.sh): %s\n' $bad >&2
  fi
  exit 1
fi
clang-format -i "${files[@]}"
