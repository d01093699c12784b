#!/usr/bin/env bash
# The test command: installs what is missing, builds, and runs every test (ctest) inside a private
# loopback-only network namespace (the 60 s soak included: ctest soak.short); then runs the core's tests
# again under ASan/UBSan, and every fuzz harness for 30 s.
# Usage: bash tools/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

bash tools/setup.sh
bash tools/netns.sh ctest --test-dir build --output-on-failure -j"$jobs" --timeout 600

# The core is header-only: its tests under the sanitizers catch UB and out-of-bounds in the math.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DDUALPOSE_SANITIZE=ON \
      -DDUALPOSE_BUILD_SERVICE=OFF -DDUALPOSE_BUILD_BENCH=OFF
cmake --build build-asan -j"$jobs" --target dualpose_core_tests
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -L core -j"$jobs"

# Fuzzing, the short form: every harness of tests/fuzz for 30 s (clang, ASan + UBSan, build-fuzz).
# The long form: bash tools/fuzz.sh --seconds 3600 (README, "Fuzzing and soak").
bash tools/fuzz.sh --seconds 30
