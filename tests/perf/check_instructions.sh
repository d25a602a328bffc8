#!/usr/bin/env bash
# Instruction-count regression check: callgrind counts the instructions of ten paper-mode frames
# on a fixed image and the count must not exceed the recorded baseline by more than the tolerance.
# A count far below the baseline passes with a note to record the new figure.
# Usage: check_instructions.sh BINARY IMAGE BASELINE_FILE [FUNCTION [BINARY_FLAG]]
set -euo pipefail
binary=$1 image=$2 baseline_file=$3 function=${4:-fieldline_measured_frames} flag=${5:-}
if ! command -v valgrind >/dev/null; then
  echo "valgrind is not installed: skipped (scripts/setup.sh installs it)"
  exit 77
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
valgrind --tool=callgrind --toggle-collect="$function" --callgrind-out-file="$out/callgrind.out" \
  "$binary" $flag "$image" >"$out/stdout" 2>"$out/stderr"
count=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$out/stderr" | tail -n 1)
baseline=$(grep -v '^#' "$baseline_file" | awk 'NF {print $1; exit}')
tolerance=$(grep -v '^#' "$baseline_file" | awk 'NF {print $2; exit}')
if [ -z "$count" ] || [ -z "$baseline" ]; then
  echo "could not read the instruction count or the baseline"; cat "$out/stderr"; exit 1
fi
echo "instructions: $count (baseline $baseline, tolerance ${tolerance}%)"
awk -v c="$count" -v b="$baseline" -v t="$tolerance" 'BEGIN {
  ratio = c / b
  printf "ratio to baseline: %.4f\n", ratio
  if (ratio > 1 + t / 100) { print "FAIL: more instructions than the baseline allows"; exit 1 }
  if (ratio < 1 - t / 100) { print "note: well below the baseline; record the new figure in the baseline file" }
  exit 0 }'
