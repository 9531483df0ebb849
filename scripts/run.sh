#!/usr/bin/env bash
# The main job: set up, build, and simulate the default scenario into default.csv (current folder).
set -euo pipefail
FLEXLINK_TARGETS=flexsim  # the library and flexsim only: no tests, no other apps
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
"$BUILD_DIR/apps/flexsim" "$FLEXLINK_ROOT/data/scenarios/default.yaml" -o "${1:-default.csv}"
