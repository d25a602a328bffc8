#!/usr/bin/env bash
# Instructions per frame on arm64, NEON against scalar, without ARM hardware (docs/BENCHMARKS.md,
# "ARM64"). Debian 12's qemu-user ships no TCG plugins (no libinsn.so) and valgrind does not run
# arm64 binaries here, so the count is QEMU's own trace: with -singlestep every translation block
# is one guest instruction, and -d nochain,exec logs each block as it executes, so the trace has
# one line per executed instruction. Lines are attributed to functions by address (nm -S of a
# non-PIE executable).
#
# Two arm64 builds of fieldline_frame_workload (tests/arch/frame_workload.cpp):
#   neon:   the default build (hand-written NEON kernels, the compiler's NEON for the row loops)
#   scalar: -DFIELDLINE_NO_NEON -fno-tree-vectorize (every kernel runs its scalar fallback)
# Per frame = (count for FRAMES frames - count for 0 frames) / FRAMES.
#
# Usage: scripts/count_arm64_instructions.sh [FRAMES]   (after scripts/test_arm64.sh has set up)
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-2}
qemu=(qemu-aarch64 -L /usr/aarch64-linux-gnu)
common=(-DCMAKE_BUILD_TYPE=Release --toolchain cmake/toolchains/aarch64-linux-gnu.cmake -DFIELDLINE_BUILD_TOOLS=OFF
        -DFIELDLINE_BUILD_CLI=OFF -DFIELDLINE_BUILD_BENCH=OFF -DCMAKE_EXE_LINKER_FLAGS=-no-pie)
cmake -S . -B build-arm64-count-neon "${common[@]}" >/dev/null
cmake -S . -B build-arm64-count-scalar "${common[@]}" "-DCMAKE_CXX_FLAGS=-DFIELDLINE_NO_NEON -fno-tree-vectorize" >/dev/null
for variant in neon scalar; do
  cmake --build build-arm64-count-$variant --target fieldline_frame_workload -j"$(nproc)" >/dev/null
done

# The kernels and their callers (which may inline them), by parts of their mangled names.
kernels='next_rising_peak|next_fall_or_stronger_rise|18CollinearitySearch3run|12find_stripes|12rgb_row_luma|15row_min_channel|8box_mean|10smooth_121'

# trace BINARY ARGS...: "PC COUNT" lines of the executed guest instructions.
trace() {
  "${qemu[@]}" -singlestep -d nochain,exec -D /dev/stderr "$@" 2>&1 >/dev/null |
    awk -F'[][/]' '/^Trace/ { count[$3]++ } END { for (pc in count) print pc, count[pc] }'
}
# attribute BINARY < trace: the total, then per kernel.
attribute() {
  nm -S --defined-only "$1" | awk '$3 ~ /^[tTwW]$/ && NF == 4 { print $1, $2, $4 }' >"$scratch/symbols"
  awk -v kernels="$kernels" '
    function hex(s,   i, v, c) { v = 0; s = tolower(s); for (i = 1; i <= length(s); ++i) { c = index("0123456789abcdef", substr(s, i, 1)) - 1; v = v * 16 + c } return v }
    NR == FNR { if ($3 ~ kernels) { n++; lo[n] = hex($1); hi[n] = lo[n] + hex($2); name[n] = $3 } next }
    { total += $2; pc = hex($1); for (k = 1; k <= n; ++k) if (pc >= lo[k] && pc < hi[k]) by[name[k]] += $2 }
    END { print "total", total; for (k in name) print name[k], by[name[k]] + 0 }' "$scratch/symbols" -
}

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
printf "%-8s %-7s %-70s %14s\n" mode build function "per frame"
for mode in paper robust; do
  image=bench/data/noisy_320x200.png flag=""
  if [ "$mode" = robust ]; then image=bench/data/noisy_320x200_rgb.png flag=--robust; fi
  for variant in neon scalar; do
    binary=build-arm64-count-$variant/tests/fieldline_frame_workload
    trace "$binary" $flag "$image" 0 | attribute "$binary" >"$scratch/zero"
    trace "$binary" $flag "$image" "$frames" | attribute "$binary" >"$scratch/many"
    awk -v frames="$frames" -v mode="$mode" -v variant="$variant" '
      NR == FNR { zero[$1] = $2; next }
      { per = ($2 - zero[$1]) / frames; if ($1 == "total" || per > 0) printf "%-8s %-7s %-70s %14.0f\n", mode, variant, $1, per }' \
      "$scratch/zero" "$scratch/many" | sort -k3
  done
done
