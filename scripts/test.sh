#!/usr/bin/env bash
# The project's test command: installs what is missing, builds with warnings as errors,
# runs the whole test suite (ctest) and a short libFuzzer smoke run of each fuzz target.
# Usage: scripts/test.sh   (FUZZ_SECONDS=N changes each fuzz smoke run, default 20;
#                           TELEMANIP_ASAN=1 also runs the whole suite under ASan + UBSan)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install_deps.sh
jobs=$(nproc)

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTELEMANIP_WERROR=ON >/dev/null
cmake --build build -j "$jobs"

ctest --test-dir build --output-on-failure -j "$jobs" --timeout 600

# Fuzz smoke runs: clang + libFuzzer, in their own build tree (only the fuzz targets and the
# libraries they use, all instrumented). Each target starts from its kept corpus.
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTELEMANIP_FUZZ=ON -DTELEMANIP_BENCH=OFF >/dev/null
cmake --build build-fuzz -j "$jobs" --target fuzz_verify_decode fuzz_session_sequence fuzz_handshake fuzz_dsa_frames \
  fuzz_sdh2_replies
for target in verify_decode session_sequence handshake dsa_frames sdh2_replies; do
  corpus=$(mktemp -d)
  cp tests/fuzz/corpus_${target}/* "$corpus"/
  log=$(mktemp)
  if ! ./build-fuzz/tests/fuzz_${target} -max_total_time="${FUZZ_SECONDS:-20}" -print_final_stats=1 \
      "$corpus" >"$log" 2>&1 || grep -q "SUMMARY:" "$log"; then
    tail -40 "$log"
    echo "fuzz smoke fuzz_${target}: FINDING (see above)"
    exit 1
  fi
  echo "fuzz smoke fuzz_${target}: $(grep -E 'stat::number_of_executed_units' "$log" | awk '{print $2}') executions, no findings"
  rm -rf "$corpus" "$log"
done

if [ "${TELEMANIP_ASAN:-0}" = 1 ]; then
  # The whole suite again, built with AddressSanitizer + UndefinedBehaviorSanitizer (Debug).
  cmake --preset asan >/dev/null
  cmake --build build-asan -j "$jobs"
  ctest --preset asan -j "$jobs" --timeout 900
fi
