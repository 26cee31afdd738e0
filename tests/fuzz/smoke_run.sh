#!/bin/sh
# One libFuzzer smoke run (ctest: fuzz_smoke_NAME): SECONDS of fuzzing from a copy of the kept
# corpus (libFuzzer adds what it finds to the directory it is given; the kept one stays as
# committed). A crash, a sanitizer report or a leak fails the test, with libFuzzer's report and
# the reproducer kept under FINDINGS_DIR.
# Usage: smoke_run.sh FUZZ_BINARY CORPUS_DIR SECONDS FINDINGS_DIR
set -eu
binary=$1 corpus=$2 seconds=$3 findings=$4
work=$(mktemp -d)
log=$(mktemp)
trap 'rm -rf "$work" "$log"' EXIT
cp "$corpus"/* "$work"/
mkdir -p "$findings"
status=0
"$binary" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$findings/" "$work" >"$log" 2>&1 || status=$?
if [ "$status" -ne 0 ] || grep -q "SUMMARY:" "$log"; then
  tail -40 "$log"
  echo "$(basename "$binary"): FINDING (exit $status; reproducer in $findings)"
  exit 1
fi
echo "$(basename "$binary"): $(grep -E 'stat::number_of_executed_units' "$log" | awk '{print $2}') executions in ${seconds} s, no findings"
