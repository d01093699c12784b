#!/usr/bin/env bash
# Every reference-vector file in tests/data/vectors is read by some test, every file a test reads
# is there, and the folder's README describes each one. A test names the file it reads through
# vectors_path("NAME") (tests/core) or vectors_file("NAME") (tests/cli); this script collects those
# names from the test sources and compares them with the folder.
# Usage: bash tests/repo/check_vectors_used.sh [SOURCE_DIR]   (ctest: repo.vectors_used)
set -euo pipefail
src=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
dir="$src/tests/data/vectors"
[[ -d $dir ]] || { echo "no folder $dir"; exit 1; }

present=$(cd "$dir" && find . -maxdepth 1 -type f -name '*.jsonl' -printf '%f\n' | sort -u)
used=$(grep -rhoE --include='*.cpp' --include='*.hpp' 'vectors_(path|file)\("[^"]+"\)' "$src/tests" |
  sed -E 's/.*\("([^"]+)"\)/\1/' | sort -u)

status=0
unused=$(comm -23 <(echo "$present") <(echo "$used"))
missing=$(comm -13 <(echo "$present") <(echo "$used"))
if [[ -n $unused ]]; then
  echo "in tests/data/vectors but read by no test:"; echo "$unused" | sed 's/^/  /'; status=1
fi
if [[ -n $missing ]]; then
  echo "read by a test but not in tests/data/vectors:"; echo "$missing" | sed 's/^/  /'; status=1
fi
for f in $present; do
  grep -qF "\`$f\`" "$dir/README.md" || { echo "tests/data/vectors/README.md does not describe $f"; status=1; }
done
[[ -n $present ]] || { echo "no .jsonl files in $dir"; status=1; }
((status == 0)) && echo "$(echo "$present" | wc -l) vector files, each read by a test and described: $(echo $present)"
exit $status
