#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan incl. float-cast-overflow) into build-fuzz
# and runs each for SECONDS on its seed corpus (fuzz/corpus/<target>, copied so the repo's seeds
# stay small). Findings (crash-*, timeout-*, oom-*) land in build-fuzz/findings/<target>/ and make
# the script fail.
#   usage: scripts/fuzz.sh [SECONDS per target (default 60; 0 = no time limit)] [target ...]
# FUZZ_RUNS=N stops each target after N executions instead (the nightly run:
# FUZZ_RUNS=10000000 bash scripts/fuzz.sh 0). FUZZ_TIMEOUT=S (default 10) is libFuzzer's -timeout,
# which counts wall time: on a machine shared with other work at low priority, raise it (a
# starved process can go 10 s without the CPU; rerun any timeout-* file alone to tell).
# Needs: clang-14 libclang-rt-14-dev (apt-get install -y clang-14 libclang-rt-14-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(fuzz_decode_detect fuzz_image_view fuzz_params_yaml fuzz_camera_field_yaml fuzz_truth_scoring
           fuzz_localization)
fi
# FIELDLINE_FUZZ_BUILD: an existing build tree configured with -DFIELDLINE_FUZZ=ON to use instead
# (scripts/test_sanitizers.sh passes build-sanitize, which also holds the sanitized test suite).
build=${FIELDLINE_FUZZ_BUILD:-build-fuzz}
if [ -z "${FIELDLINE_FUZZ_BUILD:-}" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFIELDLINE_FUZZ=ON \
    -DFIELDLINE_BUILD_TESTS=OFF -DFIELDLINE_BUILD_BENCH=OFF -DFIELDLINE_WERROR=OFF > /dev/null
fi
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for target in "${targets[@]}"; do
  corpus=$build/corpus/$target findings=$build/findings/$target
  mkdir -p "$corpus" "$findings"
  cp -n fuzz/corpus/"$target"/* "$corpus"/ 2>/dev/null || true
  echo "== $target: ${seconds}s${FUZZ_RUNS:+ or $FUZZ_RUNS runs}"
  # -timeout: one input may take at most FUZZ_TIMEOUT (10) s; -malloc_limit_mb: one allocation at most
  # 2 GB; -rss_limit_mb: the process at most 8 GB; -max_len: 64 KiB (8 KiB for YAML, below). The RSS limit is far above the
  # allocation limit because libFuzzer purges ASan's allocator every second once RSS passes half the
  # RSS limit, and a long run's RSS grows past 1 GB (ASan's quarantine and size-class caches, not
  # live data): with the old 2 GB limit the purge and its page faults took most of the time, and
  # the YAML targets fell from about 3,400 to 300 runs/s (docs/RELIABILITY.md, "The allocator purge").
  # The YAML targets' inputs are capped at 8 KiB: longer texts exercise yaml-cpp's scanner, not
  # fieldline's readers (every key and value they read fits in far less; nesting is yaml-cpp's
  # depth limit), and at 64 KiB their rate fell from about 4,000 to 850 runs/s as libFuzzer grew
  # the inputs past 16 KiB, too slow for a 10-million run.
  max_len=65536
  case $target in fuzz_params_yaml | fuzz_camera_field_yaml) max_len=8192 ;; esac
  extra=()
  if [ -n "${FUZZ_RUNS:-}" ]; then extra+=(-runs="$FUZZ_RUNS"); fi
  if ! "$build"/fuzz/"$target" "$corpus" "${extra[@]}" -max_total_time="$seconds" -timeout="${FUZZ_TIMEOUT:-10}" -rss_limit_mb=8192 \
       -malloc_limit_mb=2048 -max_len="$max_len" -artifact_prefix="$findings/" -print_final_stats=1 2> "$build/$target.log"; then
    status=1
    echo "   FINDING: see $build/$target.log and $findings/"
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "$build/$target.log" | sed 's/^/   /'
done
exit $status
