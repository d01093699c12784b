#!/usr/bin/env bash
# The soak (docs/building-and-testing.md §Soak; BENCHMARKS.md "Soak"): dualposed with DDS and LCM both on, N bodies at
# R Hz each for S seconds, half of them sent over DDS and half over LCM (`dualpose send --motion
# screw`), and a meter (bench/soak.cpp) subscribed to every DDS pose topic and every LCM pose
# channel. Fails (exit 1) on any loss (twists sent but not integrated; a DDS body's last pose
# missing; any LCM pose missing; a stale pose; updates the LCM bridge dropped), any rejected twist,
# dualposed's RSS growing by more than --max-rss-growth-mib between the end of the warm-up and the
# end, or a sender that could not keep its rate (took over 2% + 1 s longer than S: the load was not
# offered). Runs itself inside tools/netns.sh (private loopback only).
# Usage: bash tools/soak.sh [--seconds S] [--bodies N] [--rate HZ] [--interval S] [--warmup S]
#                           [--max-rss-growth-mib M] [--build-dir DIR]
#   defaults: 600 s, 100 bodies, 500 Hz, 60 s rows (the issue's long form); CI: ctest soak.short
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
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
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
# A sender that has not sent its $count samples a body by then stops: it could not offer the load.
send_limit=$(awk -v s="$seconds" 'BEGIN { printf "%.1f", s * 1.02 + 1 }')
dds_bodies=$((bodies / 2))
lcm_bodies=$((bodies - dds_bodies))

out=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done; rm -rf "$out"; }
trap cleanup EXIT

"$bin/dualposed" --domain "$domain" --lcm "$url" --instance soak --log-level info >"$out/dualposed.log" 2>&1 &
svc=$!; pids+=("$svc")
"$bin/dualpose_soak" --domain "$domain" --lcm-url "$url" --group "soak-dds:$dds_bodies" --group "soak-lcm:$lcm_bodies" \
  --count "$count" --service-pid "$svc" --duration "$seconds" --interval "$interval" --warmup "$warmup" \
  --max-rss-growth-mib "$growth" >"$out/soak.jsonl" 2>"$out/meter.err" &
meter=$!; pids+=("$meter")
for _ in $(seq 600); do grep -q '^ready' "$out/meter.err" && break; kill -0 "$meter" 2>/dev/null || break; sleep 0.1; done
grep -q '^ready' "$out/meter.err" || { cat "$out/meter.err" "$out/dualposed.log" >&2; echo "soak.sh: the meter never matched dualposed" >&2; exit 1; }

echo "soak: $bodies bodies ($dds_bodies over DDS, $lcm_bodies over LCM) at $rate Hz for $seconds s, $count samples each" >&2
send() {  # send TRANSPORT NAME BODIES: the sender, then its wall time in $out/send-TRANSPORT.s
  local t0 t1
  t0=$(date +%s.%N)
  "$bin/dualpose" send --transport "$1" --domain "$domain" --lcm-url "$url" --motion screw --name "$2" --bodies "$3" \
    --rate "$rate" --count "$count" --duration "$send_limit" --wait-readers 1 >"$out/send-$1.log" 2>&1 || return 1
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f\n", b - a }' >"$out/send-$1.s"
}
send dds soak-dds "$dds_bodies" & sender_dds=$!; pids+=("$sender_dds")
send lcm soak-lcm "$lcm_bodies" & sender_lcm=$!; pids+=("$sender_lcm")
status=0
wait "$sender_dds" || { echo "soak.sh: dualpose send (dds) failed: $(cat "$out/send-dds.log")" >&2; status=1; }
wait "$sender_lcm" || { echo "soak.sh: dualpose send (lcm) failed: $(cat "$out/send-lcm.log")" >&2; status=1; }
kill -USR1 "$meter" 2>/dev/null || true  # the senders are done: the meter waits for the last poses
wait "$meter" || status=1
kill -INT "$svc" 2>/dev/null || true
wait "$svc" 2>/dev/null || true
cat "$out/soak.jsonl" >&2
# The senders must have offered the load: $count samples a body within $send_limit s (their last
# progress line says how many they sent).
sent_total=0
for t in dds lcm; do
  sent=$(sed -n 's/^dualpose send: \([0-9]*\) samples.*/\1/p' "$out/send-$t.log" | tail -1)
  sent_total=$((sent_total + ${sent:-0}))
  if [ "$t" = dds ]; then planned=$((dds_bodies * count)); else planned=$((lcm_bodies * count)); fi
  if [ "${sent:-0}" != "$planned" ]; then
    echo "soak.sh: the $t sender sent ${sent:-0} of $planned samples in $send_limit s: the load was not offered" >&2
    status=1
  fi
done
# The service's own LCM account (its info line at stop): poses it dropped (the bridge's ring full)
# or failed to send are lost on LCM whatever a subscriber does.
bridge=$(grep -o 'lcm: bridge stopped: .*' "$out/dualposed.log" || true)
ring_dropped=$(sed -n 's/.* \([0-9]*\) pose updates dropped.*/\1/p' <<<"$bridge")
publish_failed=$(sed -n 's/.* \([0-9]*\) publish failures.*/\1/p' <<<"$bridge")
if [ -z "$bridge" ]; then
  echo "soak.sh: dualposed did not log its LCM bridge's final counts" >&2; status=1
elif [ "${ring_dropped:-0}" != 0 ] || [ "${publish_failed:-0}" != 0 ]; then
  status=1
fi
if [ "$status" != 0 ]; then
  echo "soak.sh: FAILED; the meter and dualposed said:" >&2
  cat "$out/meter.err" >&2
  grep -v '\] \[info\]' "$out/dualposed.log" | tail -20 >&2
fi
[ -z "$bridge" ] || echo "dualposed: $bridge" >&2

SEND_DDS_S=$(cat "$out/send-dds.s" 2>/dev/null || echo nan) SEND_LCM_S=$(cat "$out/send-lcm.s" 2>/dev/null || echo nan) \
SENT_TOTAL=$sent_total RING_DROPPED=${ring_dropped:-?} PUBLISH_FAILED=${publish_failed:-?} RATE=$rate SECONDS_=$seconds \
python3 - "$out/soak.jsonl" <<'PY'
import json, os, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
summary = next((r for r in rows if r["mode"] == "soak"), None)
print("| interval | twists integrated | DDS poses | DDS p50 us | DDS p99 us | DDS p99.9 us | LCM poses | LCM p50 us | LCM p99 us | LCM p99.9 us | dualposed RSS MiB |")
print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
us = lambda x: "-" if x is None else f"{x:.0f}"
for r in rows:
    if r["mode"] != "soak_interval": continue
    d, l = r["dds"], r["lcm"]
    print(f"| {r['from_s']:.0f}-{r['to_s']:.0f} s | {r['twists']} | {d['poses']:.0f} | {us(d['p50_us'])} | {us(d['p99_us'])} | {us(d['p999_us'])} | "
          f"{l['poses']:.0f} | {us(l['p50_us'])} | {us(l['p99_us'])} | {us(l['p999_us'])} | {r['rss_kb'] / 1024:.1f} |")
if summary:
    s, e = summary, os.environ
    offered = lambda t: float(e[t]) if e[t] != "nan" else float("nan")
    print(f"\n{s['bodies']} bodies x {s['per_body']} samples at {e['RATE']} Hz, {s['streams']} streams; senders took "
          f"{offered('SEND_DDS_S'):.1f} s (DDS) and {offered('SEND_LCM_S'):.1f} s (LCM) for {e['SECONDS_']} s of samples.")
    sent = int(e["SENT_TOTAL"])
    print(f"Twists: {s['twists_sent']} planned, {sent} sent, {s['twists_integrated']} integrated, lost "
          f"{sent - s['twists_integrated']}, rejected {s['service_twists_rejected']}."
          + ("" if sent == s["twists_sent"] else " The senders stopped early: the pose counts below are against the plan."))
    print(f"Poses: DDS lost {s['dds_poses_lost']} (a body's last pose missing, or a stale one), superseded "
          f"{s['dds_poses_superseded']} (keep-last 1, not loss); LCM lost {s['lcm_poses_lost']}; out of order "
          f"{s['out_of_order']}; the LCM bridge dropped {e['RING_DROPPED']} updates (ring full), "
          f"{e['PUBLISH_FAILED']} publish failures.")
    print(f"Kernel UDP drops (buffer full, or refused by a socket filter: dualposed's LCM inputs refuse every "
          f"datagram of another channel, its own poses included): dualposed {s['service_udp_drops']}, "
          f"meter {s['meter_udp_drops']}. "
          f"CPU over {s['elapsed_s']:.0f} s: dualposed {s['service_cpu_s']:.1f} s, meter {s['meter_cpu_s']:.1f} s.")
    print(f"dualposed RSS {s['rss_warm_kb'] / 1024:.1f} MiB after the warm-up, {s['rss_end_kb'] / 1024:.1f} MiB at the end "
          f"({s['rss_growth_mib']:+.2f} MiB, bound {s['max_rss_growth_mib']:.0f}).")
    for p in s["per_stream"]:
        if p["lost"] or p["out_of_order"]:
            print(f"- {p['stream']}: received {p['received']}, lost {p['lost']}, superseded {p['superseded']}, "
                  f"without the last pose {p['without_last']} bodies, out of order {p['out_of_order']}")
PY
echo "soak: $([ "$status" = 0 ] && echo PASS || echo FAIL)"
exit "$status"
