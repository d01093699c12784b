#!/usr/bin/env bash
# clang-tidy (14, Debian) with the checks of .clang-tidy over the project's own translation units,
# compiled as the build compiles them (its compile_commands.json; CMake writes it on every configure).
# Usage: bash tools/tidy.sh [-p BUILD_DIR] [-j JOBS] [--idle] [PATH_REGEX]
#   BUILD_DIR   a configured build tree (default build/)
#   --idle      run clang-tidy in the idle scheduling class (SCHED_IDLE, else nice 19): ctest's
#               lint.tidy, so that it takes only the CPU the tests beside it leave
#   PATH_REGEX  which .c/.cpp files, matched against their repository path
#               (default: every one of client/, service/, python/, bench/ and tests/; the core's headers are
#               checked through the files that include them)
# Prints the findings and exits 1 if there is any.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build jobs=$(nproc) regex='^(client|service|python|bench|tests)/' idle=0
while [ $# -gt 0 ]; do
  case "$1" in
    -p) build=$2; shift 2 ;;
    -j) jobs=$2; shift 2 ;;
    -j*) jobs=${1#-j}; shift ;;
    --idle) idle=1; shift ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) regex=$1; shift ;;
  esac
done
command -v clang-tidy >/dev/null || { echo "tidy: clang-tidy not found (bash tools/setup.sh installs it)" >&2; exit 2; }
db="$build/compile_commands.json"
[ -f "$db" ] || { echo "tidy: no $db: configure a build first (cmake -S . -B $build)" >&2; exit 2; }
# A target built in batches (DUALPOSE_UNITY) lists its batch files (build/.../Unity/unity_N_cxx.cxx)
# instead of its sources: a batch is checked when a source it includes matches (the header filter
# reports the findings in that source), so each source is parsed once, as the build compiles it.
mapfile -t units < <(python3 - "$db" "$PWD" "$regex" <<'PY'
import json, os, re, sys
db, root, regex = sys.argv[1], sys.argv[2], re.compile(sys.argv[3])
batched = re.compile(r'^#include "(.+)"$', re.M)
for entry in json.load(open(db)):
    path = os.path.relpath(os.path.join(entry["directory"], entry["file"]), root)
    if not os.path.isfile(path):
        continue
    sources = [path]
    if "/Unity/unity_" in path:
        sources = [os.path.relpath(s, root) for s in batched.findall(open(path).read())]
    if any(regex.search(s) for s in sources):
        print(path)
PY
)
[ ${#units[@]} -gt 0 ] || { echo "tidy: no translation unit matches $regex in $db" >&2; exit 2; }
# One clang-tidy per file, JOBS at a time; a file's output is printed only when it has findings.
status=0
priority=()
if [ "$idle" -eq 1 ]; then
  priority=(nice -n 19)
  if chrt --idle 0 true 2>/dev/null; then priority=(chrt --idle 0 nice -n 19); fi
fi
printf '%s\0' "${units[@]}" | "${priority[@]}" xargs -0 -n1 -P"$jobs" sh -c \
  'out=$(clang-tidy -p "$0" --quiet "$1" 2>&1) || { printf "%s\n" "$out" | grep -v " warnings* generated\.$"; exit 1; }' \
  "$build" || status=$?
if [ "$status" -ne 0 ]; then
  echo "tidy: findings above (${#units[@]} files checked)" >&2
  exit 1
fi
echo "tidy: ${#units[@]} files, no findings"
