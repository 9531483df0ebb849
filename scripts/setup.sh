#!/usr/bin/env bash
# Installs what flexlink needs from Debian 12 packages (idempotent: only missing packages are
# installed) and builds it. Sourced by run.sh and test.sh; safe to run on its own.
set -euo pipefail
FLEXLINK_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PACKAGES=(build-essential cmake ninja-build pkg-config ccache python3 libeigen3-dev liblapack-dev libsundials-dev libnlopt-cxx-dev
          coinor-libipopt-dev libyaml-cpp-dev libgtest-dev libbenchmark-dev)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "flexlink: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Build into build/ at -O2 (the optimisation the tests' numbers are asserted at) without debug information,
# which doubled the compile time, and with the library in unity batches; reconfigure only when needed.
# For a debugger: cmake -B build-debug -DCMAKE_BUILD_TYPE=RelWithDebInfo (the same -O2 code, with -g).
# Compiles go through ccache (its cache in ~/.cache/ccache, kept between runs on one machine); paths under the
# clone are hashed relative to it, so another clone of the same sources reuses the objects.
BUILD_DIR="${FLEXLINK_BUILD_DIR:-$FLEXLINK_ROOT/build}"
JOBS="${FLEXLINK_JOBS:-$(nproc)}"
export CCACHE_BASEDIR="$FLEXLINK_ROOT" CCACHE_NOHASHDIR=1
CMAKE_LAUNCHER=()
command -v ccache >/dev/null && CMAKE_LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S "$FLEXLINK_ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" \
        -DFLEXLINK_UNITY_BUILD=ON "${CMAKE_LAUNCHER[@]}" >/dev/null
fi
# FLEXLINK_TARGETS: what the calling script needs (run.sh: flexsim only); default everything.
cmake --build "$BUILD_DIR" -j "$JOBS" ${FLEXLINK_TARGETS:+--target $FLEXLINK_TARGETS}
