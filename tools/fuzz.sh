#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz with clang (ASan + UBSan, in build-fuzz) and runs
# each for a while over a scratch copy of its committed corpus, $(nproc) harnesses at a time.
# Usage: bash tools/fuzz.sh [--seconds N] [--seed S] [--update-corpus] [--build-dir DIR] [HARNESS...]
#   --seconds N      seconds per harness (default 30); the long form is e.g. --seconds 3600
#   --seed S         libFuzzer's random seed (default: a new one each run); tools/test.sh, the CI
#                    form, fixes it so that a CI run explores the same inputs each time
#   --update-corpus  afterwards, minimize the committed corpus together with the run's new inputs
#                    (libFuzzer -merge=1) into tests/fuzz/corpus/<harness>; crash-* inputs stay
#   HARNESS          any of twist_json pose_json lcm_codec config integrator mcap (default: all)
# A crash, leak, timeout (10 s an input) or broken invariant fails the run (exit 1); libFuzzer saves
# the input as DIR/fuzz-artifacts/<harness>-crash-<sha1> and the log says what broke. Copy the input
# to tests/fuzz/corpus/<harness>/crash-<what> (the gcc build replays it: ctest -L fuzz) and add a
# named regression test beside the code's own tests.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=30
seed=0
update=0
build=build-fuzz
harnesses=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --update-corpus) update=1; shift ;;
    --build-dir) build=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) harnesses+=("$1"); shift ;;
  esac
done
[ ${#harnesses[@]} -gt 0 ] || harnesses=(twist_json pose_json lcm_codec config integrator mcap)
jobs=$(nproc)

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O1 -g without NDEBUG: Eigen's and the code's assertions stay on; fast enough for the fuzzer.
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDUALPOSE_BUILD_FUZZ=ON \
      -DDUALPOSE_BUILD_TESTS=OFF -DDUALPOSE_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" "${launcher[@]}" >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("dualpose_${h}_fuzz"); done
cmake --build "$build" -j"$jobs" --target "${targets[@]}"

artifacts=$build/fuzz-artifacts
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$artifacts"

dictionary() {  # the libFuzzer dictionary of a harness (keys and edge values of its text format)
  case "$1" in
    twist_json | pose_json) echo "-dict=tests/fuzz/json.dict" ;;
    config) echo "-dict=tests/fuzz/config.dict" ;;
    mcap) echo "-dict=tests/fuzz/mcap.dict" ;;
  esac
}
run_one() {  # run_one HARNESS: a scratch corpus first (new inputs go there), the committed one read-only
  local h=$1
  mkdir -p "$scratch/$h"
  # shellcheck disable=SC2046
  "$build/bin/dualpose_${h}_fuzz" "$scratch/$h" "tests/fuzz/corpus/$h" $(dictionary "$h") -max_total_time="$seconds" \
    -seed="$seed" -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$artifacts/$h-" -print_final_stats=1 >"$scratch/$h.log" 2>&1
}

failed=()
running=()
for h in "${harnesses[@]}"; do
  run_one "$h" &
  running+=("$!:$h")
  if [ ${#running[@]} -ge "$jobs" ]; then
    entry=${running[0]}; running=("${running[@]:1}")
    wait "${entry%%:*}" || failed+=("${entry#*:}")
  fi
done
for entry in "${running[@]}"; do wait "${entry%%:*}" || failed+=("${entry#*:}"); done

for h in "${harnesses[@]}"; do
  execs=$(awk '/stat::number_of_executed_units/ {print $2}' "$scratch/$h.log")
  rate=$(awk '/stat::average_exec_per_sec/ {print $2}' "$scratch/$h.log")
  added=$(awk '/stat::new_units_added/ {print $2}' "$scratch/$h.log")
  echo "fuzz: $h: ${execs:-?} inputs in ${seconds} s (${rate:-?}/s), ${added:-?} new, corpus $(ls "tests/fuzz/corpus/$h" | wc -l) committed"
done
for h in "${failed[@]}"; do
  echo "fuzz: $h FAILED; the end of its log:" >&2
  grep -v '^#\|^INFO\|^\s*NEW_FUNC' "$scratch/$h.log" | tail -40 >&2
done
[ ${#failed[@]} -eq 0 ] || exit 1

if [ "$update" = 1 ]; then
  for h in "${harnesses[@]}"; do
    corpus=tests/fuzz/corpus/$h
    mkdir -p "$scratch/merged-$h"
    "$build/bin/dualpose_${h}_fuzz" -merge=1 "$scratch/merged-$h" "$corpus" "$scratch/$h" >"$scratch/merge-$h.log" 2>&1
    find "$corpus" -type f ! -name 'crash-*' -delete
    cp "$scratch/merged-$h"/* "$corpus"/
    for crash in "$corpus"/crash-*; do  # the merge named its copy of a crash input by its sha1
      [ -e "$crash" ] && rm -f "$corpus/$(sha1sum "$crash" | cut -d' ' -f1)"
    done
    echo "fuzz: $h: corpus minimized to $(ls "$corpus" | wc -l) inputs"
  done
fi
