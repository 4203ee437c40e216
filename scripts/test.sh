#!/usr/bin/env bash
# The README's test command: installs dependencies, builds everything and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
cd "${HL_BUILD_DIR:-build}"
ctest --output-on-failure --timeout 600 -j "${HL_TEST_JOBS:-2}"
