#!/usr/bin/env bash
# Installs fieldline's build dependencies (Debian 12 packages) and builds it into ./build.
# Run as root on a fresh machine (or as a user with sudo). Nothing is downloaded at build time.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config     # toolchain
  libpng-dev libturbojpeg0-dev libjpeg62-turbo-dev   # fieldline::io: PNG and JPEG files
  libavformat-dev libavcodec-dev libswscale-dev libavutil-dev   # fieldline::video: video files (FFmpeg; libavcodec brings libx264 for the tests' H.264 clips)
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev   # the fieldline command
  libeigen3-dev                        # fieldline::localization: small matrices
  libgtest-dev libbenchmark-dev        # tests and benchmarks
  valgrind                             # the instruction-count regression test (callgrind)
  clang-format-14                      # the format check (scripts/check_format.sh)
  pybind11-dev python3-dev python3-numpy   # the Python module (python/), for Debian's /usr/bin/python3
  python3-pytest python3-matplotlib        # its tests, and the README's Python example
  libopencv-core-dev                   # the OpenCV adapter's test (include/fieldline/opencv.hpp); core only, small
)
# Peers for bench/compare_peers.cpp (OpenCV's line detectors), only when asked for: they are large.
if [ "${FIELDLINE_WITH_OPENCV:-0}" = "1" ]; then
  packages+=(libopencv-dev libopencv-contrib-dev)
fi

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

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${FIELDLINE_CMAKE_ARGS:-}
cmake --build build -j"$(nproc)"
