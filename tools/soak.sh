#!/usr/bin/env bash
# The soak (issue 10, item 4; BENCHMARKS.md "Soak"): dualposed with DDS and LCM both on, N bodies at
# R Hz each for S seconds, half of them sent over DDS and half over LCM (`dualpose send --motion
# screw`), and a meter (bench/soak.cpp) subscribed to every DDS pose topic and every LCM pose
# channel. Fails (exit 1) on any lost or out-of-order pose, any rejected twist, or dualposed's RSS
# growing by more than --max-rss-growth-mib between the end of the warm-up and the end.
# Runs itself inside tools/netns.sh (private loopback only).
# Usage: bash tools/soak.sh [--seconds S] [--bodies N] [--rate HZ] [--interval S] [--warmup S]
#                           [--max-rss-growth-mib M] [--build-dir DIR]
#   defaults: 600 s, 100 bodies, 500 Hz, 60 s rows (the long form); CI: --seconds 60 (ctest soak.short)
# Prints a Markdown table of the rows and the totals on stdout; the meter's JSON lines on stderr.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${DUALPOSE_IN_NETNS:-}" != 1 ]; then exec bash tools/netns.sh bash "$0" "$@"; fi
seconds=600 bodies=100 rate=500 interval=60 warmup=10 growth=16 build=build
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --bodies) bodies=$2; shift 2 ;;
    --rate) rate=$2; shift 2 ;;
    --interval) interval=$2; shift 2 ;;
    --warmup) warmup=$2; shift 2 ;;
    --max-rss-growth-mib) growth=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
bin=$build/bin
for b in dualposed dualpose dualpose_soak; do
  [ -x "$bin/$b" ] || { echo "soak.sh: $bin/$b is missing (cmake --build $build --target dualposed dualpose dualpose_soak)" >&2; exit 2; }
done
if [ -f deploy/cyclonedds-loopback.xml ] && [ -z "${CYCLONEDDS_URI:-}" ]; then
  export CYCLONEDDS_URI="file://$PWD/deploy/cyclonedds-loopback.xml"
fi
# Its own domain and LCM port (other tests use 17..231 and 7301..73xx), so that it may share the
# namespace with them; an 8 MiB receive buffer (capped at net.core.rmem_max) for LCM's bursts.
domain=9
url='udpm://239.255.76.67:7399?ttl=0&recv_buf_size=8388608'
count=$(awk -v s="$seconds" -v r="$rate" 'BEGIN { printf "%d", s * r }')
dds_bodies=$((bodies / 2))
lcm_bodies=$((bodies - dds_bodies))

out=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done; rm -rf "$out"; }
trap cleanup EXIT

"$bin/dualposed" --domain "$domain" --lcm "$url" --instance soak --log-level warn >"$out/dualposed.log" 2>&1 &
svc=$!; pids+=("$svc")
"$bin/dualpose_soak" --domain "$domain" --lcm-url "$url" --group "soak-dds:$dds_bodies" --group "soak-lcm:$lcm_bodies" \
  --count "$count" --service-pid "$svc" --duration "$seconds" --interval "$interval" --warmup "$warmup" \
  --max-rss-growth-mib "$growth" >"$out/soak.jsonl" 2>"$out/meter.err" &
meter=$!; pids+=("$meter")
for _ in $(seq 600); do grep -q '^ready' "$out/meter.err" && break; kill -0 "$meter" 2>/dev/null || break; sleep 0.1; done
grep -q '^ready' "$out/meter.err" || { cat "$out/meter.err" "$out/dualposed.log" >&2; echo "soak.sh: the meter never matched dualposed" >&2; exit 1; }

echo "soak: $bodies bodies ($dds_bodies over DDS, $lcm_bodies over LCM) at $rate Hz for $seconds s, $count samples each" >&2
send() {  # send TRANSPORT NAME BODIES
  "$bin/dualpose" send --transport "$1" --domain "$domain" --lcm-url "$url" --motion screw --name "$2" --bodies "$3" \
    --rate "$rate" --count "$count" --wait-readers 1 --quiet >"$out/send-$1.log" 2>&1
}
send dds soak-dds "$dds_bodies" & sender_dds=$!; pids+=("$sender_dds")
send lcm soak-lcm "$lcm_bodies" & sender_lcm=$!; pids+=("$sender_lcm")
status=0
wait "$sender_dds" || { echo "soak.sh: dualpose send (dds) failed: $(cat "$out/send-dds.log")" >&2; status=1; }
wait "$sender_lcm" || { echo "soak.sh: dualpose send (lcm) failed: $(cat "$out/send-lcm.log")" >&2; status=1; }
wait "$meter" || status=1
kill -INT "$svc" 2>/dev/null || true
wait "$svc" 2>/dev/null || true
cat "$out/soak.jsonl" >&2
if [ "$status" != 0 ]; then
  echo "soak.sh: FAILED; the meter and dualposed said:" >&2
  cat "$out/meter.err" >&2
  tail -20 "$out/dualposed.log" >&2
fi

python3 - "$out/soak.jsonl" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
summary = next((r for r in rows if r["mode"] == "soak"), None)
print("| interval | DDS poses | DDS p50 us | DDS p99 us | DDS p99.9 us | LCM poses | LCM p50 us | LCM p99 us | LCM p99.9 us | dualposed RSS MiB |")
print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
us = lambda x: "-" if x is None else f"{x:.0f}"
for r in rows:
    if r["mode"] != "soak_interval": continue
    d, l = r["dds"], r["lcm"]
    print(f"| {r['from_s']:.0f}-{r['to_s']:.0f} s | {d['poses']:.0f} | {us(d['p50_us'])} | {us(d['p99_us'])} | {us(d['p999_us'])} | "
          f"{l['poses']:.0f} | {us(l['p50_us'])} | {us(l['p99_us'])} | {us(l['p999_us'])} | {r['rss_kb'] / 1024:.1f} |")
if summary:
    s = summary
    print(f"\n{s['bodies']} bodies x {s['per_body']} samples, {s['streams']} streams ({s['expected_per_stream']} poses each): "
          f"lost {s['lost']}, out of order {s['out_of_order']}, twists rejected {s['service_twists_rejected']} "
          f"(of {s['service_twists_received']} received); dualposed RSS {s['rss_warm_kb'] / 1024:.1f} MiB after the warm-up, "
          f"{s['rss_end_kb'] / 1024:.1f} MiB at the end ({s['rss_growth_mib']:+.2f} MiB, bound {s['max_rss_growth_mib']:.0f}): "
          f"{'PASS' if s['pass'] else 'FAIL'}")
    for p in s["per_stream"]:
        if p["lost"] or p["out_of_order"]:
            print(f"- {p['stream']}: received {p['received']}, lost {p['lost']}, out of order {p['out_of_order']}")
PY
exit "$status"
