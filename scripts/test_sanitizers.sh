#!/usr/bin/env bash
# CI's sanitizer stage (issue 13): the test suite and every fuzz target under AddressSanitizer and
# UndefinedBehaviorSanitizer, including float-cast-overflow (which GCC's -fsanitize=undefined
# leaves out, hence clang), every check fatal (-fno-sanitize-recover=all).
#
# One build tree, build-sanitize/ (clang-14, -O1, line tables for the reports' stacks, benchmarks off, -DFIELDLINE_FUZZ=ON): the
# libraries, the command and the tests carry libFuzzer's coverage instrumentation too, which changes
# no behaviour and saves a second full build of the project for the fuzz targets.
#   1. ctest in build-sanitize (the exclusions are listed below with their reasons);
#   2. each fuzz target for FUZZ_SECONDS (default 20) on its seed corpus (scripts/fuzz.sh:
#      -timeout=10 -rss_limit_mb=8192 -malloc_limit_mb=2048); any crash, sanitizer report, timeout or OOM fails.
# Runs after scripts/setup.sh (which installed the normal build dependencies); installs clang-14
# and its runtimes with apt-get when they are missing (or always under CI=true).
#   usage: scripts/test_sanitizers.sh            (FUZZ_SECONDS=30 scripts/test_sanitizers.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
fuzz_seconds=${FUZZ_SECONDS:-20}
jobs=${JOBS:-$(nproc)}

packages=(clang-14 libclang-rt-14-dev)  # libclang-rt-14-dev holds the ASan/UBSan and libFuzzer runtimes
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ "${CI:-}" = "true" ] || [ "${#missing[@]}" -gt 0 ]; then
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null
fi

sanitize="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer"
# Warnings are the native build's gate (g++ -Werror); clang's extra ones are not an error here.
CC=clang-14 CXX=clang++-14 cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Sanitize \
  -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -gline-tables-only $sanitize" \
  -DCMAKE_EXE_LINKER_FLAGS_SANITIZE="$sanitize" -DCMAKE_SHARED_LINKER_FLAGS_SANITIZE="$sanitize" \
  -DFIELDLINE_FUZZ=ON -DFIELDLINE_BUILD_TESTS=ON -DFIELDLINE_BUILD_BENCH=OFF -DFIELDLINE_WERROR=OFF > /dev/null
cmake --build build-sanitize -j"$jobs"
built=$(date +%s)

# Every report is fatal and names its stack; leaks are checked too (LeakSanitizer, part of ASan).
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Excluded, with the reason:
#  - package.find_package_consumer: installs the tree and builds a consumer project with the
#    default compiler and no -fsanitize, which cannot link the instrumented static libraries; the
#    native ctest run covers it. package.shared_libraries: an uninstrumented build of its own,
#    which the native run covers too.
#  - perf.callgrind_instructions*: not built (they belong to the benchmarks, off here); instruction
#    counts of a sanitized build would not match the baselines anyway.
ctest --test-dir build-sanitize -j"$jobs" --output-on-failure -E '^package\.(find_package_consumer|shared_libraries)$'
tested=$(date +%s)

FIELDLINE_FUZZ_BUILD=build-sanitize bash scripts/fuzz.sh "$fuzz_seconds"
end=$(date +%s)
echo "sanitizers: build $((built - start)) s, ctest $((tested - built)) s, fuzz $((end - tested)) s, total $((end - start)) s"
