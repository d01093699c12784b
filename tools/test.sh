#!/usr/bin/env bash
# The test command: installs what is missing, builds, and runs every test (ctest) inside a private
# loopback-only network namespace (the 60 s soak included: ctest soak.short); then runs the core's tests
# again under ASan/UBSan, and every fuzz harness for 30 s.
# No root needed: tools/netns.sh makes the namespace inside a user namespace for a normal user, and
# tools/hosts.sh its hosts. Where this kernel refuses that, ctest runs outside a namespace and the
# networked tests skip (ctest shows them as skipped); either way the run ends with a table of
# passed, skipped and failed tests per label and every skip's reason (tools/test_summary.py).
# Usage: bash tools/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
started=$SECONDS
phase() { echo "test.sh: $1 done at $((SECONDS - started)) s" >&2; }

bash tools/setup.sh
phase "setup and build"
in_netns=(bash tools/netns.sh)
if ! why=$(bash tools/netns.sh true 2>&1); then
  echo "$why" >&2
  echo "test.sh: ctest runs outside a private network namespace: every networked test skips" >&2
  in_netns=()
fi
junit=$PWD/build/Testing/junit.xml
status=0
"${in_netns[@]}" ctest --test-dir build --output-on-failure -j"$jobs" --timeout 600 --output-junit "$junit" || status=$?
python3 tools/test_summary.py --test-dir build "$junit"
[ "$status" -eq 0 ] || exit "$status"
phase "tests"

# The core is header-only: its tests under the sanitizers catch UB and out-of-bounds in the math.
# Debug keeps the preconditions (assert) on; -O1 because Eigen at -O0 under ASan is ~10x slower;
# -g1: line tables (reports still name file and line), as full debug info of Eigen builds slowly.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DDUALPOSE_SANITIZE=ON \
      -DDUALPOSE_BUILD_SERVICE=OFF -DDUALPOSE_BUILD_BENCH=OFF
cmake --build build-asan -j"$jobs" --target dualpose_core_tests
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -L core -j"$jobs"
phase "sanitizer tests"

# Fuzzing, the short form: every harness of tests/fuzz for 30 s from a fixed seed (clang, ASan +
# UBSan, build-fuzz), so a CI run is repeatable. The long form, with fresh seeds:
# bash tools/fuzz.sh --seconds 3600 (README, "Fuzzing and soak").
bash tools/fuzz.sh --seconds 30 --seed 1
phase "fuzzing"
