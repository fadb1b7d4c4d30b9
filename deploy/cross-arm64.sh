#!/bin/sh
# Cross-builds pomnet's pure libraries (core, rle, pomfile, mcap, pom, align)
# and their unit tests for arm64 with Debian's cross compiler, and runs the
# tests under qemu-user: the POM solver's NEON and SVE kernels (whichever the
# emulated CPU has: qemu's default arm64 CPU has both) against the naive
# solver, and the rest as on x86-64.
#
#   deploy/cross-arm64.sh [BUILD_DIR]        (default: build-arm64)
#   deploy/cross-arm64.sh --install-deps     apt-get what it needs (root), then build
#
# Needs (Debian 12): g++-aarch64-linux-gnu, qemu-user-static (or qemu-user),
# and the arm64 development packages of what the pure libraries link:
#   dpkg --add-architecture arm64 && apt-get update
#   apt-get install g++-aarch64-linux-gnu qemu-user-static \
#     libhwy-dev:arm64 libgtest-dev:arm64 libzstd-dev:arm64 liblz4-dev:arm64
# QEMU_CPU picks the emulated CPU (e.g. QEMU_CPU=max,sve256=on for 256-bit
# SVE, QEMU_CPU=cortex-a72 for NEON only); POMNET_CROSS_JOBS the build's and
# ctest's -j; POMNET_CROSS_CTEST_ARGS more ctest arguments (e.g. -E PATTERN
# to leave tests out, -R to pick some). Each test may take 10 minutes under
# emulation. Some sandboxed hosts cannot run a guest's second thread under
# qemu-user at all (a three-line std::thread program hangs); there, leave out
# the tests that start threads (the script's last lines say which).
set -eu

here=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = "--install-deps" ]; then
  shift
  dpkg --add-architecture arm64
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y g++-aarch64-linux-gnu qemu-user-static \
    libhwy-dev:arm64 libgtest-dev:arm64 libzstd-dev:arm64 liblz4-dev:arm64 cmake ninja-build pkgconf
fi
build=${1:-"$here/build-arm64"}

missing=""
command -v aarch64-linux-gnu-g++ >/dev/null || missing="$missing g++-aarch64-linux-gnu"
qemu=$(command -v qemu-aarch64-static || command -v qemu-aarch64 || true)
[ -n "$qemu" ] || missing="$missing qemu-user-static"
for f in /usr/lib/aarch64-linux-gnu/libhwy.so /usr/lib/aarch64-linux-gnu/libgtest.a \
  /usr/lib/aarch64-linux-gnu/pkgconfig/libzstd.pc /usr/lib/aarch64-linux-gnu/pkgconfig/liblz4.pc; do
  [ -e "$f" ] || missing="$missing $f"
done
if [ -n "$missing" ]; then
  echo "cross-arm64: missing:$missing" >&2
  echo "cross-arm64: run $0 --install-deps (as root), or see the packages at the top of $0" >&2
  exit 2
fi

# pkg-config must find the arm64 .pc files, not the host's.
export PKG_CONFIG_LIBDIR=/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig
export PKG_CONFIG_SYSROOT_DIR=/

cmake -S "$here" -B "$build" -G Ninja \
  -DPOMNET_PURE_ONLY=ON -DPOMNET_BUILD_BENCH=OFF -DPOMNET_WERROR=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_SYSTEM_NAME=Linux -DCMAKE_SYSTEM_PROCESSOR=aarch64 \
  -DCMAKE_CXX_COMPILER=aarch64-linux-gnu-g++ \
  -DCMAKE_LIBRARY_ARCHITECTURE=aarch64-linux-gnu \
  -DCMAKE_FIND_ROOT_PATH="/usr/aarch64-linux-gnu;/usr" \
  -DCMAKE_FIND_ROOT_PATH_MODE_PROGRAM=NEVER \
  -DCMAKE_FIND_ROOT_PATH_MODE_LIBRARY=ONLY \
  -DCMAKE_FIND_ROOT_PATH_MODE_INCLUDE=BOTH \
  -DCMAKE_FIND_ROOT_PATH_MODE_PACKAGE=ONLY \
  "-DCMAKE_CROSSCOMPILING_EMULATOR=$qemu;-L;/usr/aarch64-linux-gnu"
ninja -C "$build" -j"${POMNET_CROSS_JOBS:-2}" pomnet_pure_tests
file "$build/tests/pom/test_pom" | grep -q aarch64 || { echo "cross-arm64: test_pom is not an arm64 binary" >&2; exit 1; }
# The emulated CPU and the POM kernel targets it runs.
"$qemu" -L /usr/aarch64-linux-gnu "$build/tests/pom/test_pom" --gtest_filter='KernelTarget.Automatic*' |
  grep 'kernel targets' || true
cd "$build"
# shellcheck disable=SC2086
ctest --output-on-failure --timeout 600 -j"${POMNET_CROSS_JOBS:-2}" ${POMNET_CROSS_CTEST_ARGS:-}
