#!/usr/bin/env bash
# The repository stands alone: no tracked file refers to anything outside it. Fails on
#   - a path that leaves the source tree: the sibling folder the notes once lived in, or the
#     project's source directory (PROJECT_SOURCE_DIR, CMAKE_SOURCE_DIR) followed by `/..`;
#   - the names of notes that were never part of the repository (the specification's math notes,
#     contract and design sketch, and its "seed" papers), which a reader of the repository cannot
#     open: cite docs/math.md, docs/protocol.md or docs/design.md instead, and name a paper by its
#     author (Condurache eq. 10, Angeles eq. 1.37; full references in docs/math.md §References).
# The patterns are assembled from pieces so that this file does not match itself.
# Usage: bash tests/repo/check_no_outside_refs.sh [SOURCE_DIR]   (ctest: repo.standalone)
set -euo pipefail
src=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
cd "$src"

leaves='\.\./shared|(PROJECT|CMAKE)_SOURCE_DIR\}/\.\.'
notes='MATH''_NOTES|CONT''RACT|DES''IGN\.md|shared''/|[Ss]eeds?''/|[Ss]eed ''0[0-9]'
pattern="$leaves|$notes"

if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files() { git ls-files -z --cached --others --exclude-standard; }
else  # an exported tree without git: every file but build trees
  files() { find . -type f ! -path './build*' ! -path './.git/*' -print0; }
fi
# Third-party licence texts are verbatim (and say "in contract" in capitals): not ours to cite from.
hits=$(files | xargs -0 grep -nIE "$pattern" -- 2>/dev/null | grep -vE '^([^:]*/)?LICENSE[^/:]*:' || true)
if [[ -n $hits ]]; then
  echo "references outside the repository (point them at docs/ or at a file in the tree):"
  echo "$hits"
  exit 1
fi
echo "no tracked file refers outside the repository ($(files | tr -cd '\0' | wc -c) files checked)"
