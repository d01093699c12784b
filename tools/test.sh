#!/usr/bin/env bash
# The test command: installs what is missing, builds, and runs every test (ctest) inside a private
# loopback-only network namespace (the 60 s soak included: ctest soak.short); beside it, in the idle
# scheduling class, the core's tests again under ASan/UBSan, every fuzz harness for a fixed number
# of inputs (about 20 s each) and clang-tidy; then, alone on the machine, the tests labelled `alone`
# (the expiry churn, which measures RSS). Each phase's end is printed ("test.sh: ... done at N s").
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
# Beside the tests, in the idle scheduling class (SCHED_IDLE, or nice 19 where chrt cannot set it):
# the core's tests under ASan and UBSan, the fuzzers' CI form and clang-tidy (lint.tidy, taken out
# of the ctest run for this). Most tests wait on processes, timers and the network and leave CPU
# idle, which this work takes, while a test gets the CPU whenever it wants it; none of it depends
# on time (the fuzzers run a fixed number of inputs), so it checks the same at any priority.
# The core is header-only: its tests under the sanitizers catch UB and out-of-bounds in the math.
# Debug keeps the preconditions (assert) on; -O1 because Eigen at -O0 under ASan is ~10x slower;
# -g1: line tables (reports still name file and line), as full debug info of Eigen builds slowly.
# Fuzzing, the short form: every harness of tests/fuzz for a fixed number of inputs from seed 1
# (clang, ASan + UBSan, build-fuzz; the numbers are in tools/fuzz.sh), so that every CI run, on any
# machine, explores the same inputs. The long form, for a time with fresh seeds:
# bash tools/fuzz.sh --seconds 3600 (docs/building-and-testing.md §Fuzzing).
beside_tests() {
  { cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DDUALPOSE_SANITIZE=ON \
          -DDUALPOSE_BUILD_SERVICE=OFF -DDUALPOSE_BUILD_BENCH=OFF &&
      cmake --build build-asan -j"$jobs" --target dualpose_core_tests &&
      ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
        ctest --test-dir build-asan --output-on-failure -L core -j"$jobs"; } >build/beside-asan.log 2>&1 || return 1
  echo "test.sh: sanitizer tests done at $((SECONDS - started)) s" >build/beside-phases.log
  bash tools/fuzz.sh --ci >build/beside-fuzz.log 2>&1 || return 2
  echo "test.sh: fuzzing done at $((SECONDS - started)) s" >>build/beside-phases.log
  bash tools/tidy.sh -p build -j "$jobs" "^(client|service)/" >build/beside-tidy.log 2>&1 || return 3
  echo "test.sh: clang-tidy done at $((SECONDS - started)) s" >>build/beside-phases.log
}
idle=(nice -n 19)
if chrt --idle 0 true 2>/dev/null; then idle=(chrt --idle 0 nice -n 19); fi
setsid "${idle[@]}" bash -c "$(declare -f beside_tests); jobs=$jobs started=$started SECONDS=$SECONDS; beside_tests" &
beside=$!  # a process group of its own (setsid): a failed run stops all of it

# Every test but lint.tidy (beside) and those labelled `alone` (after the work beside has ended).
junit=$PWD/build/Testing/junit.xml
junit_alone=$PWD/build/Testing/junit-alone.xml
rm -f "$junit_alone"
status=0
"${in_netns[@]}" ctest --test-dir build --output-on-failure -j"$jobs" --timeout 600 --output-junit "$junit" \
  -E '^lint\.tidy$' -LE '^alone$' || status=$?
if [ "$status" -ne 0 ]; then
  kill -- "-$beside" 2>/dev/null || true
  python3 tools/test_summary.py --test-dir build "$junit"
  exit "$status"
fi
phase "tests"

beside_status=0
wait "$beside" || beside_status=$?
cat build/beside-phases.log >&2 2>/dev/null || true
case "$beside_status" in
  0) tail -n 8 build/beside-fuzz.log; tail -n 1 build/beside-tidy.log ;;
  1) cat build/beside-asan.log >&2; echo "test.sh: the sanitizer tests failed (log above)" >&2; exit 1 ;;
  2) cat build/beside-fuzz.log >&2; echo "test.sh: fuzzing failed (log above)" >&2; exit 1 ;;
  *) cat build/beside-tidy.log >&2; echo "test.sh: lint.tidy: clang-tidy findings (above)" >&2; exit 1 ;;
esac
phase "sanitizer tests, fuzzing, clang-tidy (beside the tests)"

"${in_netns[@]}" ctest --test-dir build --output-on-failure --timeout 600 --output-junit "$junit_alone" \
  -L '^alone$' || status=$?
python3 tools/test_summary.py --test-dir build "$junit" "$junit_alone"
[ "$status" -eq 0 ] || exit "$status"
phase "tests that run alone"
