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
# A baseline line is "COUNT TOLERANCE [ISA]": code with AVX2 clones (robust mode's row loops)
# runs other instructions on a CPU with AVX2, so such a file has one line per ISA.
isa=sse2
if grep -qw avx2 /proc/cpuinfo 2>/dev/null; then isa=avx2; fi
line=$(grep -v '^#' "$baseline_file" | awk -v isa="$isa" 'NF >= 3 && $3 == isa {print; exit}')
if [ -z "$line" ]; then
  line=$(grep -v '^#' "$baseline_file" | awk 'NF {print; exit}')
  isa="any CPU"
fi
baseline=$(echo "$line" | awk '{print $1}')
tolerance=$(echo "$line" | awk '{print $2}')
if [ -z "$count" ] || [ -z "$baseline" ]; then
  echo "could not read the instruction count or the baseline"; cat "$out/stderr"; exit 1
fi
echo "instructions: $count (baseline $baseline for $isa, tolerance ${tolerance}%)"
awk -v c="$count" -v b="$baseline" -v t="$tolerance" 'BEGIN {
  ratio = c / b
  printf "ratio to baseline: %.4f\n", ratio
  if (ratio > 1 + t / 100) { print "FAIL: more instructions than the baseline allows"; exit 1 }
  if (ratio < 1 - t / 100) { print "note: well below the baseline; record the new figure in the baseline file" }
  exit 0 }'
