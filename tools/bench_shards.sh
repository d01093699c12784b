#!/usr/bin/env bash
# Shards (BENCHMARKS.md "Scaling out"): the same twist stream into 1 unsharded
# dualposed (the baseline), then 1, 2 and 3 shards, all on this machine's loopback inside a private
# network namespace. Per run: each instance's CPU seconds (utime + stime at the end) per million
# twists it received and per million it integrated, and whether every twist sent was integrated by
# exactly one instance (the rate held). Run it as
#   bash tools/netns.sh bash tools/bench_shards.sh [BODIES] [RATE_PER_BODY] [SECONDS]
set -euo pipefail
[ "${DUALPOSE_IN_NETNS:-}" = 1 ] || { echo "bench_shards.sh: run inside tools/netns.sh" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/bin
bodies=${1:-300} rate=${2:-100} seconds=${3:-8}
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
printf '[service]\ncheckpoint_period_s = 0.2\n[dds]\ntopics = ["dual_quaternion"]\n' >"$work/s.toml"
hz=$(getconf CLK_TCK)
sent=$((bodies * rate * seconds))
echo "stream: $bodies bodies x $rate Hz x $seconds s = $sent twists; load average $(cut -d' ' -f1 /proc/loadavg)"
printf '%-9s %-9s %12s %12s %10s %18s %20s\n' run instance received integrated cpu_s "cpu_s/1e6 received" "cpu_s/1e6 integrated"
for run in off 1 2 3; do
  pids=() n=${run/off/1}
  for k in $(seq 1 "$n"); do
    extra=()
    [ "$run" = off ] || extra=(--shard --liveliness-lease 0.5)
    "$bin/dualposed" --instance "i$k" --config "$work/s.toml" "${extra[@]}" >"$work/$run-$k.log" 2>&1 &
    pids+=($!)
  done
  # Every instance up (and, sharded, every shard seeing all the others) before a twist is sent:
  # otherwise bodies are integrated twice while the members' views differ.
  want="running:"
  [ "$run" = off ] || want="members [$(seq -s, -f 'i%g' 1 "$n")]"
  for k in $(seq 1 "$n"); do
    for _ in $(seq 1 200); do grep -qF "$want" "$work/$run-$k.log" && break; sleep 0.05; done
  done
  readers=$((n * 2))  # a transient-local and a volatile twist reader each
  "$bin/dualpose" send --motion coning --bodies "$bodies" --rate "$rate" --count $((rate * seconds)) \
    --wait-readers "$readers" --quiet
  sleep 2
  total=0
  for k in $(seq 1 "$n"); do
    pid=${pids[$((k - 1))]}
    read -r ut st < <(awk '{print $14, $15}' "/proc/$pid/stat")
    kill -INT "$pid"
    wait "$pid" || true
    cpu=$(echo "scale=3; ($ut + $st) / $hz" | bc)
    received=$(sed -n 's/.*stopped: \([0-9]*\) twists received.*/\1/p' "$work/$run-$k.log")
    integrated=$(sed -n 's/.*shard: \([0-9]*\) twists integrated here.*/\1/p' "$work/$run-$k.log")
    integrated=${integrated:-$received}
    total=$((total + integrated))
    printf '%-9s %-9s %12s %12s %10s %18s %20s\n' "$run" "i$k" "$received" "$integrated" "$cpu" \
      "$(echo "scale=2; $cpu * 1000000 / $received" | bc)" "$(echo "scale=2; $cpu * 1000000 / $integrated" | bc)"
  done
  echo "$run: integrated $total of $sent twists sent ($([ "$total" -eq "$sent" ] && echo "rate held" || echo "NOT held"))"
done
