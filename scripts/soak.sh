#!/usr/bin/env bash
# Soak: both stations for N minutes (default 10) at the default rates through the paper delay,
# then RSS growth, loop lateness, counters and whether the object was held.
# Usage: scripts/soak.sh [MINUTES] [--object NAME]
set -euo pipefail
cd "$(dirname "$0")/.."
minutes=${1:-10}
object=box40
[ "${2:-}" = "--object" ] && object=$3
cmake --build build -j "$(nproc)" --target local_station remote_station >/dev/null
run="runs/soak-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$run"
./build/local_station/local_station --keygen "$run/k.key" >/dev/null
port=47031
duration=$((minutes * 60))
./build/remote_station/remote_station --key-file "$run/k.key" --bind 127.0.0.1:$port --delay paper \
  --object "$object" --duration 0 --log-dir "$run" >"$run/remote.log" 2>&1 &
rpid=$!
until grep -q "listening on" "$run/remote.log"; do sleep 0.1; done
# The operator goes back and forth (sine) with the paper's delays, for the whole soak.
./build/local_station/local_station --key-file "$run/k.key" --remote 127.0.0.1:$port --delay paper \
  --operator sine --duration "$duration" --log-dir "$run" >"$run/local.log" 2>&1 &
lpid=$!
rss() { awk '/VmRSS/ {print $2}' "/proc/$1/status"; }
sleep 30  # past start-up: grasp acquired, buffers warmed
r0=$(rss $rpid) l0=$(rss $lpid)
echo "soak: $minutes min, object $object, RSS after 30 s: remote $r0 kB, local $l0 kB"
while kill -0 $lpid 2>/dev/null; do
  r1=$(rss $rpid 2>/dev/null || echo "$r1") l1=$(rss $lpid 2>/dev/null || echo "$l1")
  sleep 5
done
wait $lpid || true
kill -INT $rpid; wait $rpid || true
echo "soak: RSS growth remote $((r1 - r0)) kB, local $((l1 - l0)) kB (limit 1024 kB)"
/usr/bin/python3 - "$run" <<'PY'
import json, sys
run = sys.argv[1]
l = json.load(open(f"{run}/local_summary.json")); r = json.load(open(f"{run}/remote_summary.json"))
for name, s in (("local", l), ("remote", r)):
    lp = s["loop"]
    print(f"soak: {name} loop p50 {lp['lateness_p50_us']} us, p99 {lp['lateness_p99_us']} us, p99.9 {lp['lateness_p999_us']} us, max {lp['lateness_max_us']:.0f} us, overruns {lp['overruns']}")
p = l["packets"]; q = r["packets"]
print(f"soak: commands sent {p['commands_sent']}, accepted {q['command_accepted']}, rejected {q['command_rejected']}; "
      f"feedback sent {q['feedback_sent']}, accepted {p['feedback_accepted']}, rejected {p['feedback_rejected']}")
g = r["grasp"]
print(f"soak: object held: {not g['object_dropped']} (final grasp state {g['final_state']}), force {g['force_min_n']:.2f}..{g['force_max_n']:.2f} N, "
      f"{100*g['force_within_fd_1p5_fraction']:.1f}% within f_d +- 1.5 N; link lost {l['link_lost_events']} times")
PY
echo "soak: run folder $run"
