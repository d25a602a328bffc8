#!/usr/bin/env bash
# Cross-builds fieldline for arm64 (aarch64-linux-gnu) into ./build-arm64, runs its test suite
# under user-mode QEMU, and compares its segments with the x86-64 build's (scripts/compare_arch.sh).
# Run as root on a Debian 12 machine (or as a user with sudo), after scripts/setup.sh: the
# comparison uses the native build in ./build (it builds the one tool it needs if that is missing).
#
# Libraries for arm64 come from Debian multiarch (dpkg --add-architecture arm64). Only packages
# that are Multi-Arch: same install beside their amd64 versions: libpng, TurboJPEG and GoogleTest
# do; yaml-cpp does not (its -dev package would replace the amd64 one), so the command and its
# tests are not built for arm64. If the multiarch packages do not install, only the
# standard-library-only libraries (core, geometry, truth) and their tests are built, with
# GoogleTest compiled from Debian's source in /usr/src/googletest.
#
# FIELDLINE_ARM64_CORE_ONLY=1 takes that fallback on purpose.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
apt_install() {
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends --no-remove "$@" >/dev/null
}
installed() {
  dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}

host_packages=(
  g++-aarch64-linux-gnu qemu-user     # cross compiler and the emulator ctest runs the tests with
  cmake pkg-config googletest         # googletest: the source, for the fallback below
  libeigen3-dev                       # header-only (any architecture), for fieldline::localization
)
target_packages=(libgtest-dev:arm64 libpng-dev:arm64 libturbojpeg0-dev:arm64 libjpeg62-turbo-dev:arm64)

missing=()
for package in "${host_packages[@]}"; do installed "$package" || missing+=("$package"); done
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $sudo dpkg --add-architecture arm64
  missing+=(arm64)  # the package lists need the arm64 index
fi
core_only=${FIELDLINE_ARM64_CORE_ONLY:-0}
if [ "$core_only" != 1 ]; then
  for package in "${target_packages[@]}"; do installed "$package" || missing+=("$package"); done
fi
if [ "${CI:-}" = "true" ] || [ "${#missing[@]}" -gt 0 ]; then
  $sudo apt-get update -qq
  apt_install "${host_packages[@]}"
  if [ "$core_only" != 1 ] && ! apt_install "${target_packages[@]}"; then
    echo "test_arm64: the arm64 -dev packages do not install beside the amd64 ones; building the core libraries only"
    core_only=1
  fi
fi
echo "test_arm64: packages ready after $((SECONDS - start)) s"

build=build-arm64
cmake_args=(-DCMAKE_BUILD_TYPE=Release --toolchain cmake/toolchains/aarch64-linux-gnu.cmake
            -DFIELDLINE_BUILD_TOOLS=OFF -DFIELDLINE_BUILD_CLI=OFF -DFIELDLINE_BUILD_BENCH=OFF)
if [ "$core_only" = 1 ]; then
  # GoogleTest for arm64 from Debian's source, installed into the build tree.
  gtest_prefix="$PWD/$build/googletest-prefix"
  if [ ! -f "$gtest_prefix/lib/cmake/GTest/GTestConfig.cmake" ]; then
    cmake -S /usr/src/googletest -B "$build/googletest" -DCMAKE_BUILD_TYPE=Release \
          --toolchain "$PWD/cmake/toolchains/aarch64-linux-gnu.cmake" -DBUILD_GMOCK=OFF \
          -DCMAKE_INSTALL_PREFIX="$gtest_prefix" >/dev/null
    cmake --build "$build/googletest" -j"$(nproc)" >/dev/null
    cmake --install "$build/googletest" >/dev/null
  fi
  cmake_args+=(-DFIELDLINE_BUILD_IO=OFF -DGTest_DIR="$gtest_prefix/lib/cmake/GTest")
else
  cmake_args+=(-DFIELDLINE_BUILD_IO=ON)
fi
cmake -S . -B "$build" "${cmake_args[@]}" ${FIELDLINE_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" -j"$(nproc)"
echo "test_arm64: built after $((SECONDS - start)) s"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
echo "test_arm64: tests passed after $((SECONDS - start)) s"

# The same inputs through the x86-64 and the arm64 build.
host_dump=build/tests/fieldline_dump_segments
if [ ! -x "$host_dump" ]; then
  [ -f build/CMakeCache.txt ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build --target fieldline_dump_segments -j"$(nproc)" >/dev/null
fi
images=()
if [ "$core_only" != 1 ]; then images=(data/samples/torso21_1.png data/samples/torso21_2.png bench/data/*.png); fi
bash scripts/compare_arch.sh "$host_dump" "qemu-aarch64 -L /usr/aarch64-linux-gnu $build/tests/fieldline_dump_segments" \
     "${images[@]}"
echo "test_arm64: done in $((SECONDS - start)) s"
