#!/usr/bin/env bash
# The installed package, as a downstream project sees it.
#
#   check_install.sh BUILD_DIR SOURCE_DIR   installs BUILD_DIR (static libraries by default)
#   check_install.sh --shared SOURCE_DIR    first builds the libraries alone with BUILD_SHARED_LIBS=ON
#                                           into a scratch directory (FIELDLINE_PACKAGE_JOBS, 2 jobs)
#
# into a scratch prefix, then checks, with nothing but that prefix:
#   1. find_package(fieldline CONFIG) without COMPONENTS: tests/package/consumer builds and runs
#      robust and paper mode on a synthetic field, a PNG round trip and the distance map; Eigen is
#      disabled (localization keeps it private).
#   2. COMPONENTS core alone, with PNG, pkg-config and Eigen disabled: core needs none of them, and
#      its exported targets do not name them.
#   3. io with PNG disabled: refused for static archives (they need libpng to link), accepted for
#      shared libraries (which link it themselves); as an OPTIONAL_COMPONENTS, left out (static).
#   4. pkg-config: the same program compiled and linked by hand with `pkg-config --cflags --libs
#      fieldline` (--static for archives) and run.
#   5. the libraries are what the variant says: shared objects with SONAME lib*.so.MAJOR.MINOR that
#      the consumer loads (and no archives), or archives only; the installed fieldline command,
#      when there is one, runs without LD_LIBRARY_PATH (its RUNPATH).
set -euo pipefail
if [ "$1" = "--shared" ]; then
  variant=shared
  source_dir=$2
else
  build_dir=$1
  source_dir=$2
  variant=static
  if grep -qiE '^BUILD_SHARED_LIBS:[A-Z]*=(ON|1|TRUE|YES|Y)$' "$build_dir/CMakeCache.txt"; then variant=shared; fi
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
unset LD_LIBRARY_PATH PKG_CONFIG_PATH
start=$SECONDS
consumer_src="$source_dir/tests/package/consumer"

# Runs a command quietly; shows its output when it fails.
quiet() {
  local log="$scratch/log"
  if ! "$@" >"$log" 2>&1; then
    cat "$log"
    echo "check_install: FAILED: $*"
    exit 1
  fi
}
fail() {
  echo "check_install: FAILED: $*"
  exit 1
}

if [ "$variant" = shared ] && [ -z "${build_dir:-}" ]; then
  build_dir="$scratch/build"
  quiet cmake -S "$source_dir" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON \
        -DFIELDLINE_BUILD_TESTS=OFF -DFIELDLINE_BUILD_TOOLS=OFF -DFIELDLINE_BUILD_BENCH=OFF -DFIELDLINE_BUILD_PYTHON=OFF
  quiet cmake --build "$build_dir" -j"${FIELDLINE_PACKAGE_JOBS:-2}"
  echo "check_install: shared libraries built in $((SECONDS - start)) s"
fi
prefix="$scratch/prefix"
quiet cmake --install "$build_dir" --prefix "$prefix"
cmake_dir=$(dirname "$(find "$prefix" -name fieldlineConfig.cmake)")
libdir=$(cd "$cmake_dir/../.." && pwd)

# 1. Every component, no COMPONENTS.
quiet cmake -S "$consumer_src" -B "$scratch/all" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
      -DFIELDLINE_CONSUMER_DATA_DIR="$source_dir/data" -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON
quiet cmake --build "$scratch/all"
"$scratch/all/consumer" || fail "the consumer of every component"

# 2. COMPONENTS core: no PNG, no pkg-config, no Eigen.
quiet cmake -S "$consumer_src" -B "$scratch/core" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
      -DFIELDLINE_CONSUMER_COMPONENTS=core -DCMAKE_DISABLE_FIND_PACKAGE_PNG=ON \
      -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON
if grep -qiE 'png|turbojpeg|eigen' "$cmake_dir"/fieldline-core-targets*.cmake; then
  fail "fieldline-core-targets names PNG, TurboJPEG or Eigen"
fi
if [ -f "$cmake_dir/fieldline-core-dependencies.cmake" ]; then fail "core has dependencies"; fi
quiet cmake --build "$scratch/core"
"$scratch/core/consumer" | grep -q 'ok: core: robust' || fail "the core-only consumer"
echo "check_install: COMPONENTS core configured and ran with PNG, PkgConfig and Eigen disabled"

# 3. io without PNG: only shared libraries can do without it. As an optional component, io is then
#    left out of a static install's consumer, which still builds with core.
if cmake -S "$consumer_src" -B "$scratch/io-no-png" -DCMAKE_PREFIX_PATH="$prefix" \
         -DFIELDLINE_CONSUMER_COMPONENTS=io -DCMAKE_DISABLE_FIND_PACKAGE_PNG=ON >"$scratch/log" 2>&1; then
  [ "$variant" = shared ] || fail "COMPONENTS io was accepted without PNG, but static archives need it"
  echo "check_install: COMPONENTS io configured with PNG disabled (shared)"
else
  [ "$variant" = static ] || { cat "$scratch/log"; fail "COMPONENTS io needs PNG with shared libraries"; }
  grep -q 'PNG' "$scratch/log" || { cat "$scratch/log"; fail "COMPONENTS io refused, but not for PNG"; }
  echo "check_install: COMPONENTS io refused with PNG disabled (static archives need libpng)"
fi
quiet cmake -S "$consumer_src" -B "$scratch/optional-io" -DCMAKE_PREFIX_PATH="$prefix" \
      -DFIELDLINE_CONSUMER_COMPONENTS=core -DFIELDLINE_CONSUMER_OPTIONAL_COMPONENTS=io -DCMAKE_DISABLE_FIND_PACKAGE_PNG=ON
expected="core io"
if [ "$variant" = static ]; then expected="core"; fi
grep -q "fieldline components used: ${expected// /;}\$" "$scratch/log" || { cat "$scratch/log"; fail "OPTIONAL_COMPONENTS io"; }
quiet cmake --build "$scratch/optional-io"
"$scratch/optional-io/consumer" >/dev/null || fail "the consumer with optional io"
echo "check_install: OPTIONAL_COMPONENTS io without PNG: used components $expected"

# 4. pkg-config.
export PKG_CONFIG_PATH="$libdir/pkgconfig"
version=$(pkg-config --modversion fieldline)
static_flag=""
rpath=""
if [ "$variant" = static ]; then static_flag="--static"; else rpath="-Wl,-rpath,$(pkg-config --variable=libdir fieldline)"; fi
# shellcheck disable=SC2046  # the flags are words
quiet c++ -std=c++17 -O1 -o "$scratch/pc_consumer" "$consumer_src/main.cpp" \
      -DFIELDLINE_CONSUMER_IO -DFIELDLINE_CONSUMER_LOCALIZATION -DFIELDLINE_CONSUMER_CONFIG -DFIELDLINE_CONSUMER_DATA_DIR="\"$source_dir/data\"" \
      $(pkg-config --cflags fieldline) $(pkg-config --libs $static_flag fieldline) $rpath
"$scratch/pc_consumer" >/dev/null || fail "the pkg-config consumer"
echo "check_install: pkg-config fieldline $version: compiled, linked ($variant) and ran"

# 5. What was installed and linked.
shopt -s nullglob
shared_objects=("$libdir"/libfieldline_*.so*)
archives=("$libdir"/libfieldline_*.a)
if [ "$variant" = shared ]; then
  [ ${#archives[@]} -eq 0 ] || fail "archives installed by a shared build: ${archives[*]}"
  soname=$(readelf -d "$libdir/libfieldline_core.so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
  [ "$soname" = "libfieldline_core.so.${version%.*}" ] || fail "SONAME $soname"
  for binary in "$scratch/all/consumer" "$scratch/pc_consumer"; do
    readelf -d "$binary" | grep -q "NEEDED.*\[$soname\]" || fail "$binary does not load $soname"
  done
  readelf -d "$libdir/libfieldline_io.so" | grep -q 'R.*PATH.*\$ORIGIN' || fail "libfieldline_io has no \$ORIGIN RUNPATH"
  echo "check_install: shared: SONAME $soname, loaded by both consumers"
else
  [ ${#shared_objects[@]} -eq 0 ] || fail "shared objects installed by a static build: ${shared_objects[*]}"
  if readelf -d "$scratch/all/consumer" | grep -q 'NEEDED.*libfieldline'; then fail "the consumer loads a libfieldline"; fi
  echo "check_install: static: archives only"
fi
if [ -x "$prefix/bin/fieldline" ]; then
  "$prefix/bin/fieldline" --version >/dev/null || fail "the installed fieldline command does not run"
  echo "check_install: the installed fieldline command runs ($("$prefix/bin/fieldline" --version))"
fi
echo "check_install: $variant package checked in $((SECONDS - start)) s"
