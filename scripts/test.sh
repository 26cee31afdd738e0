#!/usr/bin/env bash
# The project's test command (CI runs exactly this: .ci/run). Installs what is missing, then two
# passes, each a build with warnings as errors and the whole suite under ctest:
#   1. build/      GCC, RelWithDebInfo (-O2 -g1): what the programs are run from.
#   2. build-asan/ clang, AddressSanitizer + UndefinedBehaviorSanitizer, assertions on, -O1 (the
#                  code inside each physics step -O2 with a high inlining threshold, the console
#                  and the unit-test programs -O0),
#                  with the libFuzzer targets: the same suite again plus a smoke run of each
#                  fuzz target (ctest fuzz_smoke_*, 20 s each; -DTELEMANIP_FUZZ_SECONDS=N).
# The suite is of three kinds, run so that both cores stay busy and no timing bound is disturbed:
#   - real time (no label): 1 kHz stations, emulated devices, 60 s scenarios at 1x; with them the
#     unit tests and the fuzz smoke runs (their budget is wall time). The real-time ones wait far
#     more than they compute (0.1-0.8 of a core each). At normal priority, one tree after the
#     other: the main tree's one at a time (beside the sanitizer build), the sanitizer tree's two
#     at a time. (Both trees' at once was tried: the sanitized ones then missed their
#     timing bounds, a re-key 0.27 s against 0.1 s and a stuck motor never noticed.)
#   - virtual time (label `virtual_time`: the runner's scenarios): bound by the CPU alone, run at
#     nice 19 beside the real-time tests, so they take only the cycles the real-time tests leave;
#     the sanitizer tree builds beside them at nice 10 (before them: its real-time tests wait on
#     it).
#   - `quiet` (the floods, the relay's delay bounds): after every other real-time test, one at a
#     time, with only the nice-19 virtual-time tests beside them (measured: the floods' rates and
#     lateness and the relay's largest delay as with the machine idle).
# Usage: scripts/test.sh                          (both passes)
#        TELEMANIP_SANITIZERS=0 scripts/test.sh   (the first pass only: no sanitizers, no fuzzing)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install_deps.sh
jobs=$(nproc)
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT

cmake --preset default >/dev/null
cmake --build build -j "$jobs"

if [ "${TELEMANIP_SANITIZERS:-1}" = 0 ]; then
  ctest --test-dir build --output-on-failure -j "$jobs" --timeout 600
  exit 0
fi

# One ctest run in the background (NAME NICENESS SLOTS CTEST_ARGS...), its output kept whole and
# printed when it ends.
start_suite() {
  local name=$1 niceness=$2 slots=$3
  shift 3
  (
    set +e  # the exit code is kept, not acted on, here
    nice -n "$niceness" ctest "$@" --output-on-failure -j "$slots" >"$logs/$name.log" 2>&1
    echo $? >"$logs/$name.rc"
  ) &
}
finish_suite() {  # NAME PID
  wait "$2" || true
  echo "==== $1 ===="
  cat "$logs/$1.log"
  return "$(cat "$logs/$1.rc")"
}

status=0
start_suite main_virtual 19 "$jobs" --test-dir build --timeout 1800 -L virtual_time
main_virtual_pid=$!
# One at a time while the sanitizer tree builds: two of them at once beside that build failed the
# PHANTOM double's servo watch in 2 of 3 CI-like runs (its SCHED_FIFO servo threads silent for
# 15-50 ms); the sanitizer tree's real-time tests wait on that build anyway.
start_suite main_real 0 1 --test-dir build --timeout 600 -LE "virtual_time|quiet"
main_real_pid=$!
cmake --preset asan >/dev/null
if ! nice -n 10 cmake --build build-asan -j "$jobs"; then
  finish_suite main_real "$main_real_pid" || true
  finish_suite main_virtual "$main_virtual_pid" || true
  echo "test.sh: the sanitizer tree did not build (above)"
  exit 1
fi
start_suite asan_virtual 19 "$jobs" --preset asan --timeout 1800 -L virtual_time
asan_virtual_pid=$!
finish_suite main_real "$main_real_pid" || status=1
start_suite asan_real 0 "$jobs" --preset asan --timeout 900 -LE "virtual_time|quiet"
asan_real_pid=$!
finish_suite asan_real "$asan_real_pid" || status=1

echo "==== quiet (no other real-time test beside them) ===="
ctest --test-dir build --output-on-failure -L quiet --timeout 600 || status=1
ctest --preset asan -L quiet --timeout 900 || status=1
finish_suite main_virtual "$main_virtual_pid" || status=1
finish_suite asan_virtual "$asan_virtual_pid" || status=1
exit "$status"
