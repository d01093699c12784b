#!/usr/bin/env bash
# The service benchmarks (BENCHMARKS.md, "Service over DDS"), each beside its baseline
# in the same run, inside the private loopback-only network namespace:
#   - latency twist written -> pose received, one body at 1 kHz: dualposed vs the relay (the
#     thinnest Cyclone program with the same QoS), and ddsperf ping/pong on the same loopback;
#   - throughput: the largest twist rate held with zero loss for 1, 100, 10000 bodies, dualposed
#     vs raw DDS one-way (the same twists, the same QoS, to a plain counting reader);
#   - memory: dualposed's VmRSS before and after 10^5 bodies;
#   - foxglove: the same latency with the Foxglove server off, on with no client, on
#     with a connected client subscribed to every channel, and with one that stopped reading
#     (needs node and tests/foxglove/node_modules);
#   - security: the latency above with DDS Security off and on (deploy/security), in
#     alternating rounds;
#   - loss: the latency across two hosts (tools/hosts.sh: dualposed on h1, the load on
#     h2, deploy/cyclonedds-lan.xml), with no loss and with 5% of UDP packets dropped at random on
#     the service's host (nftables), in alternating rounds.
# Usage: bash tools/bench_service.sh [BUILD_DIR]      (default build; needs the targets dualposed,
#        dualpose_relay, dualpose_service_load). Env: SECTIONS (default "latency throughput memory"; also
#        "security", "loss", "foxglove"), LAT_S (latency seconds, 10), TRIAL_S (seconds per throughput rate,
#        2), MEM_BODIES (100000), ROUNDS (latency rounds, 3). Prints Markdown tables on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${DUALPOSE_IN_NETNS:-}" != 1 ]; then exec bash tools/netns.sh bash "$0" "$@"; fi
build=${1:-build}
bin=$build/bin
LAT_S=${LAT_S:-10}
TRIAL_S=${TRIAL_S:-2}
MEM_BODIES=${MEM_BODIES:-100000}
SECTIONS=${SECTIONS:-latency throughput memory}
want() { [[ " $SECTIONS " == *" $1 "* ]]; }
RATES=${RATES:-1000,2000,5000,10000,20000,30000,40000,50000,60000,70000,80000,90000,100000,120000,150000,200000}
SECTIONS=" ${SECTIONS:-latency throughput memory} "
ROUNDS=${ROUNDS:-3}
section() { [[ $SECTIONS == *" $1 "* ]]; }
if [ -f deploy/cyclonedds-loopback.xml ] && [ -z "${CYCLONEDDS_URI:-}" ]; then
  export CYCLONEDDS_URI="file://$PWD/deploy/cyclonedds-loopback.xml"
fi
out=$(mktemp -d)
pids=()
hosts_tag=""
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  [ -z "$hosts_tag" ] || bash tools/hosts.sh down "$hosts_tag"
  rm -rf "$out"
}
trap cleanup EXIT
results=$out/results.jsonl
load() { "$bin/dualpose_service_load" "$@" | tee -a "$results" >&2; }

start() {  # start NAME CMD...: runs CMD in the background, its pid in $started
  local name=$1; shift
  "$@" >"$out/$name.log" 2>&1 &
  started=$!
  pids+=("$started")
  sleep 1
}
stop() { kill -INT "$1" 2>/dev/null || true; wait "$1" 2>/dev/null || true; }
rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status"; }

if section latency; then
echo "== latency (${LAT_S} s at 1 kHz)" >&2
for round in $(seq "$ROUNDS"); do
  start relay "$bin/relay" --prefix relay/; relay=$started
  load --prefix relay/ --label relay latency --rate 1000 --duration "$LAT_S"
  stop "$relay"
  start dualposed "$bin/dualposed" --log-level warn; svc=$started
  load --label dualposed latency --rate 1000 --duration "$LAT_S"
  stop "$svc"
done
start pong ddsperf -D $((LAT_S + 3)) pong; pong=$started
ddsperf -D "$LAT_S" ping 1kHz size 96 >"$out/ddsperf.txt" 2>&1 || true
stop "$pong"
fi

if section security; then
  echo "== DDS Security off / on (${LAT_S} s at 1 kHz)" >&2
  bash deploy/security/make-pki.sh "$out/pki" 2>/dev/null
  secure_uri="$CYCLONEDDS_URI,file://$PWD/deploy/security/cyclonedds-security.xml"
  for round in $(seq "$ROUNDS"); do
    start dualposed "$bin/dualposed" --log-level warn; svc=$started
    load --label "security off" latency --rate 1000 --duration "$LAT_S"
    stop "$svc"
    export DUALPOSE_SECURITY_DIR=$out/pki
    DUALPOSE_IDENTITY=service CYCLONEDDS_URI=$secure_uri start dualposed "$bin/dualposed" --log-level warn; svc=$started
    sleep 1  # the handshakes
    DUALPOSE_IDENTITY=client CYCLONEDDS_URI=$secure_uri load --label "security on" latency --rate 1000 --duration "$LAT_S"
    stop "$svc"
    unset DUALPOSE_SECURITY_DIR
  done
fi

if section loss; then
  echo "== two hosts, 0% / 5% UDP loss on the service host (${LAT_S} s at 1 kHz)" >&2
  hosts_tag="dphosts-$$-bench"  # tools/hosts.sh's naming: swept if this script is killed
  bash tools/hosts.sh up "$hosts_tag" 2
  # deploy/cyclonedds-lan.xml as shipped, and with Cyclone's default NackDelay (100 ms) instead of its 10 ms.
  nack_default=$out/nack-default.xml
  echo '<CycloneDDS xmlns="https://cdds.io/config"><Domain id="any"><Internal><NackDelay>100ms</NackDelay></Internal></Domain></CycloneDDS>' >"$nack_default"
  lan="file://$PWD/deploy/cyclonedds-lan.xml"
  for round in $(seq "$ROUNDS"); do
    for variant in "lan.xml|$lan" "NackDelay 100 ms|$lan,file://$nack_default"; do
      export DUALPOSE_HOSTS_CYCLONEDDS_URI=${variant#*|}
      for pct in 0 5; do
        label="two hosts, $pct% loss, ${variant%%|*}"
        bash tools/hosts.sh loss "$hosts_tag" h1 "$pct"
        start dualposed bash tools/hosts.sh exec "$hosts_tag" h1 "$bin/dualposed" --log-level warn; svc=$started
        bash tools/hosts.sh exec "$hosts_tag" h2 "$bin/dualpose_service_load" --label "$label" \
          latency --rate 1000 --duration "$LAT_S" | tee -a "$results" >&2
        echo "{\"mode\":\"dropped\",\"label\":\"$label\",\"packets\":$(bash tools/hosts.sh dropped "$hosts_tag" h1)}" |
          tee -a "$results" >&2
        stop "$svc"
      done
    done
  done
  unset DUALPOSE_HOSTS_CYCLONEDDS_URI
  bash tools/hosts.sh down "$hosts_tag"
  hosts_tag=""
fi

if section throughput; then
echo "== throughput (${TRIAL_S} s per rate)" >&2
for n in 1 100 10000; do
  start sink "$bin/dualpose_service_load" --prefix raw/ sink --duration 600; sink=$started
  load --prefix raw/ --label raw throughput --raw --bodies "$n" --rates "$RATES" --trial "$TRIAL_S"
  stop "$sink"
  start relay "$bin/relay" --prefix relay/; relay=$started
  load --prefix relay/ --label relay throughput --bodies "$n" --rates "$RATES" --trial "$TRIAL_S"
  stop "$relay"
  start dualposed "$bin/dualposed" --log-level warn; svc=$started
  load --label dualposed throughput --bodies "$n" --rates "$RATES" --trial "$TRIAL_S"
  stop "$svc"
done
fi

memory() {  # memory LABEL PREFIX FEED_FLAGS CMD...: VmRSS of CMD before, during and after a feed of MEM_BODIES
  local label=$1 prefix=$2 flags=$3; shift 3
  start svc "$@"; local svc=$started
  sleep 1
  local before during after
  before=$(rss_kb "$svc")
  # shellcheck disable=SC2086
  "$bin/dualpose_service_load" --prefix "$prefix" --label "$label" feed --bodies "$MEM_BODIES" --rate 50000 --hold 3 $flags >"$out/feed.out" 2>&1 &
  local feed=$!; pids+=("$feed")
  for _ in $(seq 1200); do grep -q '"mode":"feed"' "$out/feed.out" && break; sleep 0.1; done
  sleep 1
  during=$(rss_kb "$svc")
  wait "$feed" || echo "feed failed: $(cat "$out/feed.out")" >&2
  sleep 3
  after=$(rss_kb "$svc")
  cat "$out/feed.out" >&2
  echo "{\"mode\":\"memory\",\"label\":\"$label\",\"with_reader\":$([ -n "$flags" ] && echo true || echo false),\"bodies\":$MEM_BODIES,\"rss_before_kb\":$before,\"rss_during_kb\":$during,\"rss_after_kb\":$after}" | tee -a "$results" >&2
  stop "$svc"
}
if section memory; then
echo "== memory (${MEM_BODIES} bodies)" >&2
memory "raw sink (DDS reader only)" raw/ "" "$bin/dualpose_service_load" --prefix raw/ sink --duration 600
memory dualposed dualpose/ "" "$bin/dualposed" --log-level warn
memory dualposed dualpose/ --with-reader "$bin/dualposed" --log-level warn
fi

if section foxglove; then
echo "== foxglove: DDS latency (${LAT_S} s at 1 kHz) without and with a Foxglove client" >&2
port=8765
client() {  # client LABEL [--stall]: a subscribe-all Foxglove client in the background, its pid in $started
  local label=$1; shift
  node tests/foxglove/subscribe_all.mjs "ws://127.0.0.1:$port" "$@" >"$out/client-$label.out" 2>&1 &
  started=$!; pids+=("$started"); sleep 1
}
for round in 1 2 3; do
  for variant in "foxglove off" "foxglove on, no client" "foxglove on, client subscribed to all" "foxglove on, stalled client"; do
    args=(--log-level warn); [ "$variant" = "foxglove off" ] || args+=(--foxglove "$port")
    start dualposed "$bin/dualposed" "${args[@]}"; svc=$started
    cl=""
    case "$variant" in
      *"subscribed to all") client all; cl=$started ;;
      *stalled*) client stalled --stall; cl=$started ;;
    esac
    load --label "$variant" latency --rate 1000 --duration "$LAT_S"
    if [ -n "$cl" ]; then
      stop "$cl"
      got=$(tail -n 1 "$out/client-$([[ $variant == *stalled* ]] && echo stalled || echo all).out")
      [[ $got == "{"* ]] || got=null
      dropped=$(grep -o 'foxglove: [0-9]* frames dropped so far' "$out/dualposed.log" | tail -n 1 | grep -o '[0-9]*' || echo 0)
      echo "{\"mode\":\"foxglove_client\",\"label\":\"$variant\",\"round\":$round,\"client\":$got,\"dropped\":${dropped:-0}}" | tee -a "$results" >&2
    fi
    stop "$svc"
  done
done
fi

python3 - "$results" "$out/ddsperf.txt" <<'PY'
import json, os, re, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
def pick(mode, **kw): return [r for r in rows if r["mode"] == mode and all(r.get(k) == v for k, v in kw.items())]
def latency_table(title, labels):
    got = [r for r in pick("latency") if r["label"] in labels]
    if not got: return {}
    print(f"### {title}\n")
    print("| program | samples | lost | p50 us | p90 us | p99 us | p99.9 us | max us |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in got:
        print(f"| {r['label']} | {r['samples']} | {r['lost']} | {r['p50_us']:.1f} | {r['p90_us']:.1f} | {r['p99_us']:.1f} | {r['p999_us']:.1f} | {r['max_us']:.1f} |")
    return {l: [r for r in got if r["label"] == l] for l in labels}
def median_ratio(by, a, b, k): return statistics.median(r[k] for r in by[a]) / statistics.median(r[k] for r in by[b])
latency_table("Latency, twist written -> pose received (one body, 1 kHz, loopback)", ("relay", "dualposed"))
lat = {l: [r for r in pick("latency", label=l)] for l in ("relay", "dualposed")}
sec = latency_table("DDS Security: latency, twist written -> pose received (one body, 1 kHz, loopback)",
                    ("security off", "security on"))
if sec and sec["security off"] and sec["security on"]:
    print(f"\nRatio security on / off (medians of the rounds): p50 {median_ratio(sec, 'security on', 'security off', 'p50_us'):.2f}x, "
          f"p99 {median_ratio(sec, 'security on', 'security off', 'p99_us'):.2f}x.\n")
variants = ("lan.xml", "NackDelay 100 ms")
lossy = latency_table("Two hosts (veth + bridge), packet loss: latency, twist written on h2 -> pose received on h2 via dualposed on h1 (one body, 1 kHz)",
                      [f"two hosts, {p}% loss, {v}" for v in variants for p in (0, 5)])
for v in variants:
    on, off = f"two hosts, 5% loss, {v}", f"two hosts, 0% loss, {v}"
    if lossy and lossy[on] and lossy[off]:
        drops = sum(r["packets"] for r in pick("dropped", label=on))
        print(f"\n{v}: ratio 5% loss / no loss (medians of the rounds): p50 {median_ratio(lossy, on, off, 'p50_us'):.2f}x, "
              f"p99 {median_ratio(lossy, on, off, 'p99_us'):.2f}x; {drops} UDP packets dropped by the rule in all.")
if lossy: print()
if lat["relay"] and lat["dualposed"]:
    med = lambda l, k: statistics.median(r[k] for r in lat[l])
    print(f"\nRatio dualposed / relay (medians of the rounds): p50 {med('dualposed','p50_us')/med('relay','p50_us'):.2f}x "
          f"(target <= 1.2x), p99 {med('dualposed','p99_us')/med('relay','p99_us'):.2f}x (target <= 1.5x).")
pings = []
for line in (open(sys.argv[2]) if os.path.exists(sys.argv[2]) else []):
    m = re.search(r"size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us 99% ([\d.]+)us max ([\d.]+)us cnt (\d+)", line)
    if m: pings.append([float(x) for x in m.groups()])
if pings:
    pings = pings[1:] or pings  # the first second includes discovery
    print(f"\n`ddsperf ping 1kHz size 96` / `ddsperf pong` (round trip, two hops): per-second medians of "
          f"{len(pings)} s: p50 {statistics.median(p[3] for p in pings):.1f} us, p90 {statistics.median(p[4] for p in pings):.1f} us, "
          f"p99 {statistics.median(p[5] for p in pings):.1f} us, {sum(p[7] for p in pings):.0f} round trips.")
if pick("foxglove_client") or any(r["label"].startswith("foxglove") for r in pick("latency")):
    print("### Foxglove: DDS latency twist -> pose without and with a Foxglove client (one body, 1 kHz)\n")
    print("| dualposed | samples | lost | p50 us | p90 us | p99 us | p99.9 us | max us | client frames received | frames dropped |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    clients = [c for c in pick("foxglove_client")]
    per_label = {}
    for r in pick("latency"):
        if not r["label"].startswith("foxglove"): continue
        n = per_label.get(r["label"], 0); per_label[r["label"]] = n + 1
        c = [c for c in clients if c["label"] == r["label"] and c["round"] == n + 1]
        got = (c[0]["client"] or {}).get("messages", "?") if c else "—"
        dropped = c[0]["dropped"] if c else "—"
        print(f"| {r['label']} | {r['samples']} | {r['lost']} | {r['p50_us']:.1f} | {r['p90_us']:.1f} | {r['p99_us']:.1f} | {r['p999_us']:.1f} | {r['max_us']:.1f} | {got} | {dropped} |")
    off = [r for r in pick("latency", label="foxglove off")]
    if off:
        med = lambda l, k: statistics.median(r[k] for r in pick("latency", label=l))
        for l in ("foxglove on, no client", "foxglove on, client subscribed to all", "foxglove on, stalled client"):
            if pick("latency", label=l):
                print(f"\n{l} / foxglove off (medians of the rounds): p50 {med(l,'p50_us')/med('foxglove off','p50_us'):.2f}x, p99 {med(l,'p99_us')/med('foxglove off','p99_us'):.2f}x", end="")
        print()
if pick("throughput_max"):
    print("\n### Throughput: the largest twist rate held with zero loss\n")
    print("| bodies | raw DDS one-way, samples/s | relay twist -> pose, samples/s | dualposed twist -> pose, samples/s | dualposed / raw | first losing trial (dualposed) |")
    print("|---:|---:|---:|---:|---:|---|")
    for n in (1, 100, 10000):
        best = lambda l: (pick("throughput_max", label=l, bodies=n) or [{"max_zero_loss_hz": float("nan")}])[0]["max_zero_loss_hz"]
        a, r, b = best("raw"), best("relay"), best("dualposed")
        fail = [x for x in pick("throughput", label="dualposed", bodies=n) if x["lost"] > 0]
        note = f"asked {fail[0]['rate_hz']:.0f}/s, sent {fail[0]['achieved_hz']:.0f}/s: {fail[0]['lost']} of {fail[0]['sent']} poses lost" if fail else "none (writer-limited)"
        print(f"| {n} | {a:.0f} | {r:.0f} | {b:.0f} | {b / a if a else float('nan'):.2f} | {note} |")
if pick("memory"):
    print("\n### Memory: dualposed VmRSS with 10^5 bodies\n")
    print("| process | pose reader matched | bodies | RSS before | RSS, feeder alive | RSS, feeder gone | bytes per body (feeder alive) |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in pick("memory"):
        per = (r["rss_during_kb"] - r["rss_before_kb"]) * 1024 / r["bodies"]
        print(f"| {r['label']} | {'yes (dual_quaternion)' if r['with_reader'] else 'no'} | {r['bodies']} | {r['rss_before_kb']/1024:.1f} MiB | "
              f"{r['rss_during_kb']/1024:.1f} MiB | {r['rss_after_kb']/1024:.1f} MiB | {per:.0f} |")
PY
