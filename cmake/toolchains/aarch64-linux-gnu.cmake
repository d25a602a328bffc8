# Cross-compiling fieldline for 64-bit ARM Linux (Raspberry Pi 4/5, Jetson) with Debian's
# g++-aarch64-linux-gnu; the tests run under user-mode QEMU (qemu-user), so ctest works here.
#
#   cmake -S . -B build-arm64 --toolchain cmake/toolchains/aarch64-linux-gnu.cmake
#
# Libraries come from Debian multiarch (`dpkg --add-architecture arm64`, then e.g.
# libpng-dev:arm64): headers in /usr/include, libraries and CMake/pkg-config files in
# /usr/lib/aarch64-linux-gnu. scripts/test_arm64.sh installs them.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# find_library and find_package look in lib/aarch64-linux-gnu (never the host's x86_64 one).
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# pkg-config must see the arm64 .pc files only, or it hands out x86-64 libraries.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# ctest (and gtest_discover_tests) run the arm64 executables through QEMU. -L finds the
# loader and libc of the cross toolchain when libc6:arm64 is not installed; multiarch libraries
# in /usr/lib/aarch64-linux-gnu are found through the host's ld.so.conf either way.
find_program(FIELDLINE_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(FIELDLINE_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${FIELDLINE_QEMU_AARCH64};-L;/usr/aarch64-linux-gnu")
endif()
