#!/usr/bin/env bash
# No stall behind a dead reader (BENCHMARKS.md "Scaling out", issue 22): how long the writes of a
# KEEP_ALL twist writer (`dualpose send --history keep-all`) wait for room in its history in all
# (the stall), how far it falls behind its schedule and its longest write, when one of three shards
# (lease 0.5 s) is killed with -9, with the shards' participant lease following the liveliness lease (what
# dualposed does) and with Cyclone's default participant lease (DUALPOSE_PARTICIPANT_LEASE=cyclone,
# the baseline), in alternating rounds of the same run, on this machine's loopback. Run it as
#   bash tools/netns.sh bash tools/bench_lease_stall.sh [BODIES] [RATE_PER_BODY] [SECONDS] [ROUNDS]
# (default 300 bodies x 100 Hz = 30 000 twists/s for 8 s, the kill 3 s in, 2 rounds: about 90 s).
set -euo pipefail
[ "${DUALPOSE_IN_NETNS:-}" = 1 ] || { echo "bench_lease_stall.sh: run inside tools/netns.sh" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/bin
bodies=${1:-300} rate=${2:-100} seconds=${3:-8} rounds=${4:-2}
lease=0.5
if [ -f "$root/deploy/cyclonedds-loopback.xml" ] && [ -z "${CYCLONEDDS_URI:-}" ]; then
  export CYCLONEDDS_URI="file://$root/deploy/cyclonedds-loopback.xml"
fi
work=$(mktemp -d)
trap 'kill -KILL $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
printf '[service]\ncheckpoint_period_s = 0.2\n[dds]\ntopics = ["dual_quaternion"]\n' >"$work/s.toml"
echo "stream: $bodies bodies x $rate Hz x $seconds s (keep-all), kill -9 of one of 3 shards 3 s in, lease $lease s;" \
  "load average $(cut -d' ' -f1 /proc/loadavg)"
printf '%-6s %-22s %16s %14s %18s %16s %8s\n' round "participant lease" "writes waited s" "waited writes" \
  "behind schedule s" "longest write s" "send s"
for round in $(seq 1 "$rounds"); do
  for mode in cyclone follows; do
    pids=()
    for k in 1 2 3; do
      DUALPOSE_PARTICIPANT_LEASE=$mode "$bin/dualposed" --shard --liveliness-lease "$lease" --instance "i$k" \
        --config "$work/s.toml" >"$work/$mode-$k.log" 2>&1 &
      pids+=($!)
    done
    for k in 1 2 3; do
      for _ in $(seq 1 400); do grep -qF "members [i1,i2,i3]" "$work/$mode-$k.log" && break; sleep 0.05; done
    done
    start=$SECONDS
    "$bin/dualpose" send --history keep-all --motion coning --bodies "$bodies" --rate "$rate" \
      --count $((rate * seconds)) --wait-readers 6 2>"$work/send.err" &
    send=$!
    sleep 3
    kill -KILL "${pids[1]}"
    wait "$send"
    took=$((SECONDS - start))
    for k in 0 2; do kill -INT "${pids[$k]}"; wait "${pids[$k]}" || true; done
    wait "${pids[1]}" 2>/dev/null || true
    report=$(grep -F 'dualpose send: longest write' "$work/send.err" || echo "no report")
    longest=$(sed -n 's/.*longest write \([0-9.]*\) s.*/\1/p' <<<"$report")
    behind=$(sed -n 's/.*behind schedule \([0-9.]*\) s.*/\1/p' <<<"$report")
    waited=$(sed -n 's/.*, \([0-9]*\) writes waited.*/\1/p' <<<"$report")
    stall=$(sed -n 's/.*history, \([0-9.]*\) s in all.*/\1/p' <<<"$report")
    label=$([ "$mode" = cyclone ] && echo "Cyclone's (baseline)" || echo "= lease ($lease s)")
    printf '%-6s %-22s %16s %14s %18s %16s %8s\n' "$round" "$label" "${stall:-?}" "${waited:-?}" "${behind:-?}" \
      "${longest:-?}" "$took"
  done
done
