#!/usr/bin/env bash
# docs/protocol.md shows the wire types as the contract; idl/ holds what the build generates code
# from. The two must say the same: each code block between the BEGIN/END markers of
# docs/protocol.md equals its file, comments, blank lines and indentation aside. (That the .lcm
# types also have the contract's fingerprints is tests/lcm/fingerprint_test.cpp's job.)
# Usage: bash tests/repo/check_protocol_types.sh [SOURCE_DIR]   (ctest: repo.protocol_types)
set -euo pipefail
src=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
doc="$src/docs/protocol.md"

normalize() { sed -E 's://.*$::; s/^[[:space:]]+//; s/[[:space:]]+$//; s/[[:space:]]+/ /g' | grep -v '^$' || true; }
# The lines of the fenced block that follows "<!-- BEGIN <tag>" in the doc.
block() {
  awk -v tag="<!-- BEGIN $1" 'index($0, tag) == 1 { on = 1; next }
    on && /^```/ { if (fenced) exit; fenced = 1; next }
    on && fenced { print }' "$doc"
}

status=0
for pair in "idl:idl/dualpose.idl" "lcm:idl/dualpose.lcm"; do
  tag=${pair%%:*} file=${pair#*:}
  doc_text=$(block "$tag" | normalize)
  file_text=$(normalize < "$src/$file")
  if [[ -z $doc_text ]]; then
    echo "docs/protocol.md has no block after '<!-- BEGIN $tag'"; status=1
  elif [[ $doc_text != "$file_text" ]]; then
    echo "docs/protocol.md ($tag block) and $file differ (< doc, > file):"
    diff <(echo "$doc_text") <(echo "$file_text") || true
    status=1
  else
    echo "$file: $(echo "$file_text" | wc -l) lines, as docs/protocol.md shows them"
  fi
done
exit $status
