#!/usr/bin/env bash
# The recorder live (issue 21, BENCHMARKS.md "MCAP recorder"): dualposed, `dualpose record` and
# `dualpose send --motion screw --bodies B` at each total twist rate for D seconds. Per rate: the
# twists sent, received by dualposed and recorded, the poses recorded (one position_quaternion per
# accepted twist), whether nothing was lost, the file's size, and the recorder's CPU (user + system
# of the record process) per recorded message. Runs itself inside tools/netns.sh.
# Usage: bash tools/bench_mcap.sh [BUILD_DIR]
#   RATES="10000 20000 40000 80000"  total twists/s    BODIES=100   DURATION=3 (s)
#   TOPICS=""  (record --topics; "" = every topic)     COMPRESSION=zstd
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${DUALPOSE_IN_NETNS:-}" != 1 ]; then exec bash tools/netns.sh bash "$0" "$@"; fi
build=${1:-build}
bin=$build/bin
rates=${RATES:-10000 20000 40000 80000}
bodies=${BODIES:-100}
duration=${DURATION:-3}
topics=${TOPICS:-}
compression=${COMPRESSION:-zstd}
export CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds-loopback.xml
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
count() {  # count FILE TOPIC: the message count `dualpose mcap info` gives a channel
  "$bin/dualpose" mcap info "$1" | awk -v t="$2" '$2 == t {print $3; exit}'
}
echo "rate_twists_per_s,sent,service_received,recorded_twists,recorded_poses,lost,file_bytes,recorder_cpu_s,cpu_ns_per_msg,messages"
domain=60
for rate in $rates; do
  domain=$((domain + 1))
  file=$scratch/run_$rate.mcap
  "$bin/dualposed" --domain "$domain" --log-level info 2>"$scratch/dualposed.log" &
  service=$!
  sleep 1
  args=(record "$file" --domain "$domain" --compression "$compression" --quiet)
  [ -n "$topics" ] && args+=(--topics "$topics")
  /usr/bin/time -f "%U %S" -o "$scratch/time" "$bin/dualpose" "${args[@]}" &
  recorder=$!
  sleep 1
  "$bin/dualpose" send --domain "$domain" --motion screw --bodies "$bodies" --rate "$((rate / bodies))" \
    --duration "$duration" --wait-readers 2 2>"$scratch/send.log"
  sleep 2
  kill -INT "$(pgrep -P "$recorder")" 2>/dev/null || kill -INT "$recorder"
  wait "$recorder" || true
  kill -INT "$service"
  wait "$service" || true
  sent=$(grep -o 'send: [0-9]* samples' "$scratch/send.log" | tail -1 | grep -o '[0-9]*')
  received=$(grep -o 'stopped: [0-9]* twists received' "$scratch/dualposed.log" | grep -o '[0-9]*' | head -1)
  twists=$(count "$file" dualpose/twist)
  poses=$(count "$file" dualpose/pose/position_quaternion)
  messages=$("$bin/dualpose" mcap info "$file" | awk '/^messages:/ {print $2}')
  read -r user system <"$scratch/time"
  cpu=$(python3 -c "print(f'{$user + $system:.2f}')")
  per=$(python3 -c "print(round(($user + $system) * 1e9 / max($messages, 1)))")
  lost=$((sent - twists))
  [ -n "$poses" ] && [ "$poses" -ne "$received" ] && lost="$lost+$((received - poses))p"
  echo "$rate,$sent,$received,$twists,${poses:-0},$lost,$(stat -c %s "$file"),$cpu,$per,$messages"
done
