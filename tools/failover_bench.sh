#!/usr/bin/env bash
# The hot standby's failover gap (docs/state-and-recovery.md, BENCHMARKS.md): runs the kill -9 test of
# tests/recovery/standby_test.cpp N times (default 20) inside the loopback namespace and prints the
# gap from the kill to the first standby pose a contract subscriber receives, p50 and max, in ms.
#   bash tools/failover_bench.sh [N] [build dir]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
runs="${1:-20}"
build="${2:-$here/../build}"
binary="$build/bin/dualpose_recovery_tests"
[[ -x "$binary" ]] || { echo "no $binary: cmake --build $build --target dualpose_recovery_tests" >&2; exit 2; }
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
bash "$here/netns.sh" "$binary" --gtest_filter=Standby.TakesOverWithinTheLeaseAfterKillNine \
  --gtest_repeat="$runs" >"$out" 2>&1 || echo "some runs failed (their gaps are still counted):" \
  "$(grep -c '^\[  FAILED  \] Standby' "$out") failed" >&2
grep -o 'failover_gap_ms=[0-9.]*' "$out" | cut -d= -f2 | sort -g | awk -v runs="$runs" '
  { v[NR] = $1 }
  END {
    if (NR != runs) printf "expected %d gaps, got %d\n", runs, NR > "/dev/stderr"
    p50 = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    printf "failover gap over %d kills (lease 200 ms): p50 %.1f ms, max %.1f ms\n", NR, p50, v[NR]
  }'
