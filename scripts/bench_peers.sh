#!/usr/bin/env bash
# flexlink side by side with its peers (issue #16 item 5; not part of CI): installs Pinocchio (`pin`) and Exudyn
# from PyPI into a virtual environment (build-peers/venv), builds flexlink's Release benchmarks and flexsim
# (build-release/) and the Pinocchio ABA timing (scripts/peers/pinocchio_aba.cpp, against the wheel's headers and
# library), runs all of them in one invocation and prints the README's benchmark table with the ratios.
# The geometrically exact reference comes from ../shared (FLEXLINK_REFERENCE overrides its path).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PEERS_DIR="${FLEXLINK_PEERS_DIR:-$ROOT/build-peers}"
REFERENCE="${FLEXLINK_REFERENCE:-$ROOT/../shared/data/reference/geometrically-exact/bang_bang_hundredth.csv}"
[ -f "$REFERENCE" ] || { echo "bench_peers: no reference at $REFERENCE (set FLEXLINK_REFERENCE)" >&2; exit 2; }

FLEXLINK_TARGETS=flexsim
source "$ROOT/scripts/setup.sh"  # Debian packages; the library
REL_DIR="$ROOT/build-release"
if [ ! -f "$REL_DIR/build.ninja" ]; then
  cmake -S "$ROOT" -B "$REL_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLEXLINK_BUILD_BENCHMARKS=ON \
        -DFLEXLINK_BUILD_TESTS=OFF -DFLEXLINK_UNITY_BUILD=ON "${CMAKE_LAUNCHER[@]}" >/dev/null
fi
cmake --build "$REL_DIR" -j "$JOBS" --target flexlink_bench flexsim

if [ ! -x "$PEERS_DIR/venv/bin/python" ]; then
  python3 -m venv "$PEERS_DIR/venv"
fi
PY="$PEERS_DIR/venv/bin/python"
"$PY" -m pip install -q pin==4.1.0 exudyn==1.13.6 numpy
PREFIX="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix"
PIN_ABA="$PEERS_DIR/pinocchio_aba"
if [ ! -x "$PIN_ABA" ] || [ "$ROOT/scripts/peers/pinocchio_aba.cpp" -nt "$PIN_ABA" ]; then
  # the definitions Pinocchio's CMake config would add (its config needs packages the wheels do not ship)
  g++ -O3 -DNDEBUG -std=c++17 -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
      -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
      -I"$PREFIX/include" -I/usr/include/eigen3 "$ROOT/scripts/peers/pinocchio_aba.cpp" \
      -L"$PREFIX/lib" -lpinocchio_default -Wl,-rpath,"$PREFIX/lib" -o "$PIN_ABA"
fi
"$PY" "$ROOT/scripts/peers/report.py" "$REL_DIR/tests/bench/flexlink_bench" "$REL_DIR/apps/flexsim" "$PIN_ABA" "$REFERENCE"
