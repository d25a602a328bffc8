#!/usr/bin/env bash
# Runs two builds' fieldline_dump_segments (tests/arch/dump_segments.cpp) on the same inputs and
# compares their output line by line: the image lines (size, pixel hash) and paper mode's segments
# (integers) must be identical; robust mode's segments must have the same count, order and support,
# with every coordinate, width and confidence within TOLERANCE, and localization's poses, qualities and
# variances too (floating point may round
# differently on another architecture, e.g. where the compiler fuses a multiply and an add).
#
# Usage: compare_arch.sh BASELINE_COMMAND CANDIDATE_COMMAND [IMAGE...]
#   e.g. compare_arch.sh build/tests/fieldline_dump_segments \
#          "qemu-aarch64 -L /usr/aarch64-linux-gnu build-arm64/tests/fieldline_dump_segments" data/samples/torso21_1.png
# FIELDLINE_ARCH_TOLERANCE (default 1e-6) is the tolerance, in pixels (and for the confidence);
# FIELDLINE_ARCH_LOCALIZATION_TOLERANCE (default 1e-3: metres, radians, variances) localization's.
set -euo pipefail
baseline_command=$1 candidate_command=$2
shift 2
tolerance=${FIELDLINE_ARCH_TOLERANCE:-1e-6}
# Localization stops iterating when a step is below 1e-4 (m, rad): two builds whose last digits
# differ may stop one step apart, so its results agree to that order, not to round-off.
localization_tolerance=${FIELDLINE_ARCH_LOCALIZATION_TOLERANCE:-1e-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
$baseline_command "$@" >"$out/baseline.txt"
$candidate_command "$@" >"$out/candidate.txt"
awk -v tolerance="$tolerance" -v localization_tolerance="$localization_tolerance" '
  function abs(v) { return v < 0 ? -v : v }
  NR == FNR { baseline[FNR] = $0; lines = FNR; next }
  {
    candidate_lines = FNR
    if (!(FNR in baseline)) { print "extra line in the candidate: " $0; failed = 1; next }
    split(baseline[FNR], b, " ")
    if ($1 == "localization") {
      if (b[1] != "localization" || b[2] != $2 || NF != length(b)) {
        print "localization differs:\n  baseline:  " baseline[FNR] "\n  candidate: " $0; failed = 1; next
      }
      localization++
      for (i = 3; i <= NF; ++i) {
        d = abs($i - b[i])
        if (d > largest_localization) largest_localization = d
        if (d > localization_tolerance) { print "localization value " i - 2 " beyond the tolerance:\n  baseline:  " baseline[FNR] "\n  candidate: " $0; failed = 1; break }
      }
      next
    }
    if ($1 != "robust") {
      if ($0 != baseline[FNR]) { print "differs:\n  baseline:  " baseline[FNR] "\n  candidate: " $0; failed = 1 }
      else if ($1 == "image") images++; else paper++
      next
    }
    if (b[1] != "robust" || b[2] != $2 || b[3] != $3 || b[4] != $4) {
      print "robust segment differs:\n  baseline:  " baseline[FNR] "\n  candidate: " $0; failed = 1; next
    }
    robust++
    for (i = 5; i <= NF; ++i) {
      d = abs($i - b[i])
      if (d > largest) largest = d
      if (d > tolerance) { print "robust value " i - 4 " beyond the tolerance:\n  baseline:  " baseline[FNR] "\n  candidate: " $0; failed = 1; break }
    }
  }
  END {
    if (candidate_lines < lines) { print "the candidate has " lines - candidate_lines " lines fewer"; failed = 1 }
    printf "compare_arch: %d images, %d paper segments identical, %d robust segments within %s (largest difference %.3g), %d localization results within %s (largest difference %.3g)\n",
           images, paper, robust, tolerance, largest, localization, localization_tolerance, largest_localization
    if (failed) { print "compare_arch: FAILED"; exit 1 }
  }' "$out/baseline.txt" "$out/candidate.txt"
