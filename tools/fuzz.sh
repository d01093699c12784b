#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz with clang (ASan + UBSan, in build-fuzz) and runs
# each over a scratch copy of its committed corpus, $(nproc) harnesses at a time: for a time, or
# for a fixed number of inputs (the CI form, which explores the same inputs on every machine).
# Usage: bash tools/fuzz.sh [--ci | --runs N | --seconds N] [--seed S] [--update-corpus] [--build-dir DIR] [HARNESS...]
#        bash tools/fuzz.sh --build-only [--build-dir DIR] [HARNESS...]   (tools/test.sh builds ahead)
#   --ci             the CI form (tools/test.sh): seed 1 and a fixed number of inputs a harness,
#                    chosen so that each takes about 20 s of CPU (20-25 s on the idle 2-core
#                    machine, 2 at a time; 30-50 s while it is shared): twist_json 400000,
#                    pose_json 300000, lcm_codec 6000000, config 250000, integrator 65000, mcap 100000 (ci_runs)
#   --runs N         N inputs a harness (libFuzzer -runs=N) instead of a time
#   --seconds N      N seconds a harness (default 30); the long form is e.g. --seconds 3600
#   --seed S         libFuzzer's random seed (default: a new one each run; --ci: 1)
#   --update-corpus  afterwards, minimize the committed corpus together with the run's new inputs
#                    (libFuzzer -merge=1) into tests/fuzz/corpus/<harness>; crash-* inputs stay
#   HARNESS          any of twist_json pose_json lcm_codec config integrator mcap (default: all)
# A run counted in inputs (--ci, --runs) is made repeatable: the same seed and count give the same
# inputs however fast or loaded the machine is (the summary's cov and ft show it). Two runs from one
# seed used to part after a few thousand inputs, because what the harnesses cover depended on
# where ASLR put things (libstdc++'s string code compares addresses, so the edges it takes, the
# comparison values libFuzzer traces and the mallocs it counts for its leak check varied from
# process to process), on libFuzzer re-reading its corpus folder once a second, and on clang's
# stack-depth coverage (left out of the fuzz build, cmake/Fuzz.cmake). So it runs the harness
# without address randomization (setarch -R), in an environment of PATH alone (its size and the
# locale move the heap and the stack too) and with -reload=0. A run for a time keeps all three
# (other processes may add to the folder) and explores as far as the machine gets: a time bound
# once made CI fail on a machine that got further.
# A crash, leak, timeout (10 s an input) or broken invariant fails the run (exit 1); libFuzzer saves
# the input as DIR/fuzz-artifacts/<harness>-crash-<sha1> and the log says what broke. Copy the input
# to tests/fuzz/corpus/<harness>/crash-<what> (the gcc build replays it: ctest -L fuzz) and add a
# named regression test beside the code's own tests.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=30
runs=
seed=
update=0
build_only=0
build=build-fuzz
harnesses=()
while [ $# -gt 0 ]; do
  case "$1" in
    --ci) runs=ci; shift ;;
    --build-only) build_only=1; shift ;;
    --runs) runs=$2; shift 2 ;;
    --seconds) seconds=$2; runs=; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --update-corpus) update=1; shift ;;
    --build-dir) build=$2; shift 2 ;;
    -h|--help) sed -n '2,31p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) harnesses+=("$1"); shift ;;
  esac
done
[ ${#harnesses[@]} -gt 0 ] || harnesses=(twist_json pose_json lcm_codec config integrator mcap)
[ -n "$seed" ] || { [ "$runs" = ci ] && seed=1 || seed=0; }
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
[ "$build_only" -eq 0 ] || exit 0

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
ci_runs() {  # the inputs a harness of the CI form runs: about 20 s of CPU each
  case "$1" in
    twist_json) echo 400000 ;;
    pose_json) echo 300000 ;;
    lcm_codec) echo 6000000 ;;
    config) echo 250000 ;;
    integrator) echo 65000 ;;
    mcap) echo 100000 ;;
  esac
}
bound() {  # the libFuzzer options that end a harness's run: a number of inputs, or a time
  case "$runs" in
    "") echo "-max_total_time=$seconds" ;;
    ci) echo "-runs=$(ci_runs "$1") -reload=0" ;;
    *) echo "-runs=$runs -reload=0" ;;
  esac
}
fixed_addresses=()  # a counted run: every address the same in every run and on every machine
if [ -n "$runs" ]; then
  # No ASLR, and one environment: the variables' size and what the C library allocates for them
  # (a locale) move the heap and the stack, as ASLR does.
  fixed_addresses=(env -i PATH=/usr/bin:/bin)
  if setarch -R true 2>/dev/null; then
    fixed_addresses+=(setarch -R)
  else
    echo "fuzz.sh: setarch -R is not allowed here: this run may explore other inputs than another" >&2
  fi
fi
run_one() {  # run_one HARNESS: a scratch corpus first (new inputs go there), the committed one read-only
  local h=$1 status=0 started
  mkdir -p "$scratch/$h"
  started=$(date +%s%N)
  # shellcheck disable=SC2046
  "${fixed_addresses[@]}" "$build/bin/dualpose_${h}_fuzz" "$scratch/$h" "tests/fuzz/corpus/$h" $(dictionary "$h") $(bound "$h") \
    -seed="$seed" -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$artifacts/$h-" -print_final_stats=1 \
    >"$scratch/$h.log" 2>&1 || status=$?
  echo $(( ($(date +%s%N) - started) / 1000000 )) >"$scratch/$h.ms"
  return $status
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
  # Coverage and features at the end: equal on two machines when they explored the same inputs.
  reached=$(awk '/DONE/ {for (i = 1; i < NF; i++) if ($i == "cov:" || $i == "ft:") printf "%s %s ", $i, $(i + 1)}' "$scratch/$h.log")
  used_seed=$(awk '/INFO: Seed:/ {print $3; exit}' "$scratch/$h.log")  # libFuzzer's own pick for seed 0
  ms=$(cat "$scratch/$h.ms" 2>/dev/null || echo 0)
  echo "fuzz: $h: ${execs:-?} inputs in $((ms / 1000)).$(printf '%03d' $((ms % 1000))) s (${rate:-?}/s, seed ${used_seed:-$seed})," \
       "${reached}${added:-?} new, corpus $(ls "tests/fuzz/corpus/$h" | wc -l) committed"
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
