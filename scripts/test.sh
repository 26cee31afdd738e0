#!/usr/bin/env bash
# The project's test command (CI runs exactly this: .ci/run). Installs what is missing, then two
# passes, each a build with warnings as errors and the whole suite under ctest:
#   1. build/      GCC, RelWithDebInfo (-O2 -g1): what the programs are run from.
#   2. build-asan/ clang, AddressSanitizer + UndefinedBehaviorSanitizer, assertions on, -O1 (the
#                  code inside each physics step -O2 with a high inlining threshold, the console
#                  and the unit-test programs -O0),
#                  with the libFuzzer targets: the same suite again plus a smoke run of each
#                  fuzz target (ctest fuzz_smoke_*, 20 s each; -DTELEMANIP_FUZZ_SECONDS=N).
# Much of the main suite waits on real time (1 kHz stations, 60 s scenarios at 1x), so it runs
# while the sanitizer tree builds, and the sanitizer suite starts when that build is done. (Both
# suites at once was tried: the sanitized real-time tests then missed their timing bounds, a
# re-key 0.27 s against 0.1 s and a stuck motor never noticed.)
# The main tree's tests that only compute (ctest label `background`: the every-controller test,
# 320 runs on the virtual-time runner, no wall-clock bound) run from the end of the main suite
# to the end, in the idle scheduling class (chrt --idle): they take only the CPU nothing else
# wants (the sanitizer suite alone leaves ~200 core-s of its 450 s idle), and any other test's
# thread that wakes preempts them at once, so no timing bound sees them.
# The tests that need the machine to themselves (label `quiet`: the floods, the relay's delay
# bounds) run last, with nothing beside them but those idle-class runs.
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

# One ctest run in the background, its output kept whole and printed when it ends.
start_suite() {  # NAME COMMAND... (a ctest command line, perhaps behind a launcher)
  local name=$1
  shift
  (
    set +e  # the exit code is kept, not acted on, here
    "$@" --output-on-failure -j "$jobs" >"$logs/$name.log" 2>&1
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
start_suite main ctest --test-dir build --timeout 600 -LE 'quiet|background'
main_pid=$!
cmake --preset asan >/dev/null
if ! cmake --build build-asan -j "$jobs"; then
  finish_suite main "$main_pid" || true
  echo "test.sh: the sanitizer tree did not build (above)"
  exit 1
fi
finish_suite main "$main_pid" || status=1
# From build/tests, where the test is declared: its ctest logs (Testing/) are then its own, not
# those of the main tree's quiet run beside it.
start_suite background chrt --idle 0 ctest --test-dir build/tests --timeout 1800 -L background
background_pid=$!
start_suite asan ctest --preset asan --timeout 900 -LE quiet
asan_pid=$!
finish_suite asan "$asan_pid" || status=1

echo "==== quiet (alone but for the idle-class tests) ===="
ctest --preset asan -L quiet --timeout 900 || status=1
ctest --test-dir build --output-on-failure -L quiet --timeout 600 || status=1
finish_suite background "$background_pid" || status=1
exit "$status"
