#!/usr/bin/env bash
# The project's test command: installs what is missing, builds with warnings as errors,
# runs the whole test suite (ctest) and a short libFuzzer smoke run of verify+decode.
# Usage: scripts/test.sh   (FUZZ_SECONDS=N changes the fuzz smoke run, default 30;
#                           TELEMANIP_ASAN=1 also runs the whole suite under ASan + UBSan)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install_deps.sh
jobs=$(nproc)

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTELEMANIP_WERROR=ON >/dev/null
cmake --build build -j "$jobs"

ctest --test-dir build --output-on-failure -j "$jobs" --timeout 600

# Fuzz smoke run: clang + libFuzzer, in its own build tree (only the fuzz target is built).
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTELEMANIP_FUZZ=ON -DTELEMANIP_BENCH=OFF >/dev/null
cmake --build build-fuzz -j "$jobs" --target fuzz_verify_decode
corpus=$(mktemp -d)
cp tests/fuzz/corpus_verify_decode/* "$corpus"/

log=$(mktemp)
if ! ./build-fuzz/tests/fuzz_verify_decode -max_total_time="${FUZZ_SECONDS:-30}" -print_final_stats=1 \
    "$corpus" >"$log" 2>&1 || grep -q "SUMMARY:" "$log"; then
  tail -40 "$log"
  echo "fuzz smoke: FINDING (see above)"
  exit 1
fi
grep -E "stat::number_of_executed_units" "$log"
rm -rf "$corpus" "$log"
echo "fuzz smoke: no findings"

if [ "${TELEMANIP_ASAN:-0}" = 1 ]; then
  # The whole suite again, built with AddressSanitizer + UndefinedBehaviorSanitizer (Debug).
  cmake --preset asan >/dev/null
  cmake --build build-asan -j "$jobs"
  ctest --preset asan -j "$jobs" --timeout 900
fi
