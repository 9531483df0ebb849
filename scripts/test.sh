#!/usr/bin/env bash
# The whole test suite: set up, build, run every ctest; then rebuild with AddressSanitizer and
# UndefinedBehaviorSanitizer and run the unit tests (label `unit`, except the minutes-long `slow` ones) again
# under them (only their executables are built there: no apps, diagnosis proofs or benchmarks).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"

SAN_DIR="${FLEXLINK_SAN_BUILD_DIR:-$FLEXLINK_ROOT/build-sanitize}"
if [ ! -f "$SAN_DIR/build.ninja" ]; then
  # -O1 with line tables (-g1, enough for the sanitizers' stack traces): at -O2 -g the instrumented Eigen code
  # took three times as long to compile as the whole main build
  cmake -S "$FLEXLINK_ROOT" -B "$SAN_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DFLEXLINK_SANITIZE=ON -DFLEXLINK_BUILD_APPS=OFF \
        -DFLEXLINK_UNITY_BUILD=ON "${CMAKE_LAUNCHER[@]}" >/dev/null
fi
cmake --build "$SAN_DIR" -j "$JOBS" --target unit_tests
# Three long multilink closed-loop runs took 159, 141 and 52 s under the sanitizers (12, 6 and 8 s in the main pass,
# which runs them): what they reach in memory, the shorter Regulation, Inversion and Multilink tests reach too.
SAN_SKIP='^(Regulation\.Theorem61ConvergesFromTwentyRandomStates|Regulation\.PdWithGravityCompensationReachesStaticDeflection|Inversion\.TheJointBasedFeedforwardTracksAsTheFullStateLaw)'
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$SAN_DIR" --output-on-failure -j "$JOBS" -L unit -LE slow -E "$SAN_SKIP"
