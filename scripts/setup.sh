#!/usr/bin/env bash
# Installs what flexlink needs from Debian 12 packages (idempotent: only missing packages are
# installed) and builds it. Sourced by run.sh and test.sh; safe to run on its own.
set -euo pipefail
FLEXLINK_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PACKAGES=(build-essential cmake ninja-build pkg-config ccache python3 python3-dev python3-venv libeigen3-dev liblapack-dev libsundials-dev libnlopt-cxx-dev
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
# The Python module (python/) and its tests, for a whole build (not run.sh's flexsim only; FLEXLINK_PYTHON=OFF skips
# it): a Python with nanobind, numpy, pytest, dask, … (python/requirements-test.txt) in a virtual environment kept
# between runs like the compiler cache (~/.cache/flexlink/venv), made again when the requirements change.
PY_CMAKE=()
if [ -z "${FLEXLINK_TARGETS:-}" ] && [ "${FLEXLINK_PYTHON:-ON}" != OFF ]; then
  PY_VENV="${FLEXLINK_PYTHON_VENV:-$HOME/.cache/flexlink/venv}"
  PY_REQ="$FLEXLINK_ROOT/python/requirements-test.txt"
  if [ ! -x "$PY_VENV/bin/python" ] || ! cmp -s "$PY_REQ" "$PY_VENV/requirements-test.txt"; then
    echo "flexlink: installing the Python test requirements into $PY_VENV" >&2
    rm -rf "$PY_VENV"
    python3 -m venv "$PY_VENV"
    "$PY_VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$PY_REQ"
    cp "$PY_REQ" "$PY_VENV/requirements-test.txt"
  fi
  PY_CMAKE=(-DFLEXLINK_BUILD_PYTHON=ON "-DPython_EXECUTABLE=$PY_VENV/bin/python")
fi
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S "$FLEXLINK_ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" \
        -DFLEXLINK_UNITY_BUILD=ON "${CMAKE_LAUNCHER[@]}" "${PY_CMAKE[@]}" >/dev/null
elif [ ${#PY_CMAKE[@]} -gt 0 ] && ! grep -q '^FLEXLINK_BUILD_PYTHON:BOOL=ON' "$BUILD_DIR/CMakeCache.txt"; then
  cmake -B "$BUILD_DIR" "${PY_CMAKE[@]}" >/dev/null  # a tree run.sh configured: add the module
fi
# FLEXLINK_TARGETS: what the calling script needs (run.sh: flexsim only); default everything.
cmake --build "$BUILD_DIR" -j "$JOBS" ${FLEXLINK_TARGETS:+--target $FLEXLINK_TARGETS}
