#!/usr/bin/env bash
# Benchmarks against the physical floor, measured side by side in one run on this machine.
# Prints one table with the ratios. Takes about 8 minutes.
# Usage: bench/run_bench.sh [SECONDS] [--json PATH]
#   --json PATH  also writes the figures (tools/bench_figures.py parses this run's output), from
#                which tools/refresh_docs.py renders the README's benchmark table
set -euo pipefail
cd "$(dirname "$0")/.."
secs=20 json=""
while [ $# -gt 0 ]; do
  case "$1" in
    --json) json=$2; shift 2 ;;
    *) secs=$1; shift ;;
  esac
done
log=$(mktemp)
trap 'rm -f "$log"' EXIT
bench() {
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j "$(nproc)" --target bench_components bench_loop bench_udp_pingpong bench_remote_tick bench_phantom_servo bench_recording local_station remote_station telemanip_sim >/dev/null
out=$(mktemp -d)
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), kernel $(uname -r)"
echo
echo "== per-step cost of the hot components (Google Benchmark; allocs=0 = no allocation in the loop)"
./build/bench/bench_components --benchmark_min_time=0.3 2>/dev/null | grep -E "^BM_"
echo
echo "== 1 kHz loop wake-up lateness, the local station beside a bare clock_nanosleep loop ($secs s each)"
./build/bench/bench_loop --seconds "$secs"
./build/bench/bench_loop --seconds "$secs" --rt
echo
echo "== software latency, shim 'none', vs a bare UDP ping-pong of the same sizes: 3 rounds of (floor, stations), medians"
./build/local_station/local_station --keygen "$out/k.key" >/dev/null
run_pair() {  # rate_hz seconds dir [remote options...]
  mkdir -p "$3"
  /usr/bin/time -f "%U %S %e" -o "$3/remote.time" ./build/remote_station/remote_station --key-file "$out/k.key" \
    --bind 127.0.0.1:47061 --object "${OBJECT:-box40}" --duration 0 --log-dir "$3" "${@:4}" >"$3/remote.log" 2>&1 &
  local rpid=$!
  until grep -q "listening on" "$3/remote.log"; do sleep 0.1; done
  /usr/bin/time -f "%U %S %e" -o "$3/local.time" ./build/local_station/local_station --key-file "$out/k.key" \
    --remote 127.0.0.1:47061 --operator sine --rate-hz "$1" --duration "$2" --log-dir "$3" >"$3/local.log" 2>&1
  pkill -INT -P $rpid; wait $rpid || true  # the station is the child of /usr/bin/time, which ignores SIGINT
}
# One stations run's p50 depends on where the two loops' ticks fall against each other (a
# run-long phase), so the figure is the median of three rounds, each beside its own floor.
for round in 1 2 3; do
  ./build/bench/bench_udp_pingpong --count 20000 >"$out/floor$round.txt"
  run_pair 1000 "$secs" "$out/r1000-$round"
done
/usr/bin/python3 - "$out" <<'PY'
import json, re, statistics, sys
out = sys.argv[1]
rounds = []
for i in (1, 2, 3):
    floor = re.search(r"p50 ([\d.]+) us, p99 ([\d.]+) us", open(f"{out}/floor{i}.txt").read()).groups()
    l = json.load(open(f"{out}/r1000-{i}/local_summary.json")); r = json.load(open(f"{out}/r1000-{i}/remote_summary.json"))
    rounds.append([float(floor[0]), float(floor[1]), r["one_way_command_delay_fine_p50_us"], r["one_way_command_delay_fine_p99_us"],
                   l["one_way_feedback_delay_fine_p50_us"], l["one_way_feedback_delay_fine_p99_us"]])
m = [statistics.median(col) for col in zip(*rounds)]
print(f"bare UDP ping-pong on loopback (69 B / 128 B), one-way = RTT/2, median of 3 rounds: p50 {m[0]:.1f} us, p99 {m[1]:.1f} us")
print(f"stations, one-way software latency p50 / p99, median of 3 rounds: command local -> remote {m[2]:.1f} / {m[3]:.1f} us, "
      f"feedback remote -> local {m[4]:.1f} / {m[5]:.1f} us (both loops wake on their sockets)")
for i, x in enumerate(rounds, 1):
    print(f"  round {i}: floor {x[0]:.1f} / {x[1]:.1f}, command {x[2]:.0f} / {x[3]:.0f} ({x[2] / x[0]:.1f}x), "
          f"feedback {x[4]:.0f} / {x[5]:.0f} ({x[4] / x[0]:.1f}x) us")
PY
echo
echo "== CPU and lateness vs command rate (local station; remote at its defaults), $secs s each"
for rate in 100 1000 5000; do
  run_pair "$rate" "$secs" "$out/rate$rate"
  /usr/bin/python3 - "$out/rate$rate" "$rate" <<'PY'
import json, sys
d, rate = sys.argv[1], sys.argv[2]
def cpu(name):
    u, s, e = map(float, open(f"{d}/{name}.time").read().split()[-3:])
    return 100 * (u + s) / e
l = json.load(open(f"{d}/local_summary.json")); r = json.load(open(f"{d}/remote_summary.json"))
print(f"rate {rate:>5} Hz: local CPU {cpu('local'):5.1f} % of a core, lateness p50 {l['loop']['lateness_p50_us']:.0f} us p99 {l['loop']['lateness_p99_us']:.0f} us; "
      f"remote CPU {cpu('remote'):5.1f} %, lateness p99 {r['loop']['lateness_p99_us']:.0f} us")
PY
done
echo
echo "== remote_station CPU at the default rates on every shipped object (held, 15 s each)"
for o in $(ls remote_station/objects | sed 's/\.toml$//'); do
  OBJECT=$o run_pair 1000 15 "$out/object-$o"
  /usr/bin/python3 - "$out/object-$o" "$o" <<'PY'
import sys
d, o = sys.argv[1], sys.argv[2]
u, s, e = map(float, open(f"{d}/remote.time").read().split()[-3:])
print(f"remote CPU on {o}: {100 * (u + s) / e:.1f} % of a core")
PY
done
echo
echo "== loop lateness of the real programs (sockets, CSV on disk, MuJoCo), beside a bare loop process, $secs s"
./build/bench/bench_loop --bare-only --seconds "$secs" > "$out/bare.txt" &
bare_pid=$!
run_pair 1000 "$secs" "$out/real"
wait $bare_pid
/usr/bin/python3 - "$out/real" "$out/bare.txt" <<'PY'
import json, re, sys
d, bare = sys.argv[1], open(sys.argv[2]).read()
p50, p99 = map(float, re.search(r"p50 ([\d.]+) us p99 ([\d.]+) us", bare).groups())
l = json.load(open(f"{d}/local_summary.json")); r = json.load(open(f"{d}/remote_summary.json"))
for name, s in (("local_station", l), ("remote_station", r)):
    lp50, lp99 = s["loop"]["lateness_p50_us"], s["loop"]["lateness_p99_us"]
    print(f"{name:>14}: lateness p50 {lp50:.0f} / p99 {lp99:.0f} us against the bare loop's {p50:.0f} / {p99:.0f} us "
          f"(p99 ratio {lp99 / p99:.2f})")
PY
echo
echo "== feedback periodic (every Delta_r3 = 10 ms, the paper) vs on-command, 1 kHz commands, $secs s each"
for mode in periodic on-command; do
  run_pair 1000 "$secs" "$out/fb-$mode" --feedback "$mode"
  /usr/bin/python3 - "$out/fb-$mode" "$mode" <<'PY'
import json, sys
d, mode = sys.argv[1], sys.argv[2]
def cpu(name):
    u, s, e = map(float, open(f"{d}/{name}.time").read().split()[-3:])
    return 100 * (u + s) / e
l = json.load(open(f"{d}/local_summary.json")); r = json.load(open(f"{d}/remote_summary.json"))
rate = r["packets"]["feedback_sent"] / r["duration_s"]
rt = l["round_trip_T_l_plus_T_r"]
# 120-byte datagram + 8 UDP + 20 IPv4 header bytes on the wire
print(f"{mode:>10}: {rate:6.0f} feedback/s = {rate * 148 * 8 / 1e6:.2f} Mbit/s, so the newest feedback at the local "
      f"station is up to {1e3 / rate:.1f} ms old; the remote holds the newest command p50 {rt['remote_hold_p50_us']:.0f} / "
      f"p99 {rt['remote_hold_p99_us']:.0f} us before its answer leaves; round trip through both stations (software, "
      f"loopback) p50 {rt['fine_p50_us']:.0f} / p99 {rt['fine_p99_us']:.0f} us; local loop lateness with this incoming "
      f"stream p50 {l['loop']['lateness_p50_us']:.0f} / p99 {l['loop']['lateness_p99_us']:.0f} us; "
      f"CPU local {cpu('local'):.1f} %, remote {cpu('remote'):.1f} %")
PY
done
echo
echo "== the console's cost: both stations without it, then with --console and 20 clients on each, 10 s each, alternating 3 times"
/usr/bin/python3 bench/console_bench.py build 10 20 3
echo
echo "== the recording's cost: both stations without --record, then with it, 10 s each, alternating 3 times"
/usr/bin/python3 bench/recording_bench.py build 10 3
./build/bench/bench_recording box40 20 "$out/bench_recording.mcap"
./build/bench/bench_phantom_servo --seconds "$secs" --record "$out/phantom.mcap" 2>/dev/null | grep -E "^(station step|allocations|recorded)" | sed 's/^/with --record: /'
echo
echo "== one remote servo tick with the object held (6 pad pieces per finger), 20 s of sweeps each"
for o in box40 cylinder_r20 sphere_r15; do ./build/bench/bench_remote_tick "$o" 20; done
echo
echo "== virtual-time runner, 60 s 'paper' scenario, N runs in parallel"
for n in 1 2 4; do
  start=$(date +%s.%N)
  for i in $(seq "$n"); do ./build/sim/telemanip_sim --quiet --seed "$i" --out "$out/sim$n-$i" >/dev/null 2>&1 & done
  wait
  end=$(date +%s.%N)
  /usr/bin/python3 -c "n=$n; w=$end-$start; print(f'{n} parallel: {w:.2f} s wall, {60/w:.0f}x real time each, {n*60/w:.0f}x aggregate')"
done
echo
echo "== the PHANTOM's servo callback clocking the local station, on the HD API double ($secs s)"
./build/bench/bench_phantom_servo --seconds "$secs" 2>/dev/null | grep -v "^\["
rm -rf "$out"
}
bench 2>&1 | tee "$log"
if [ -n "$json" ]; then
  echo
  /usr/bin/python3 tools/bench_figures.py "$log" "$json"
fi
