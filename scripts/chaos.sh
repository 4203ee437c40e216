#!/usr/bin/env bash
# The chaos suite's long form: MINUTES (default 30) of random faults - SIGKILL and SIGSTOP of the
# store, the coordinator and each worker - while job after job of default-corpus rooms runs
# through them (tests/chaos/random_faults_test.cc). Prints the faults injected, the room layouts
# submitted, lost and duplicated; exits non-zero when a room was lost or duplicated, a layout
# differs from `hyperlayout layout`'s, or a process died of anything but the injected faults.
# Usage: scripts/chaos.sh [MINUTES]   (builds first, like scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
minutes=${1:-30}
if ! [[ $minutes =~ ^[0-9]+$ ]] || [ "$minutes" -eq 0 ]; then
  echo "usage: $0 [MINUTES]  (a whole number of minutes, at least 1)" >&2
  exit 2
fi
scripts/build.sh >/dev/null
test_binary=$PWD/${HL_BUILD_DIR:-build}/tests/hl_chaos_test
# A process that dies of a signal leaves its core in a scratch folder, named at the end.
scratch=$(mktemp -d)
cd "$scratch"
ulimit -c unlimited 2>/dev/null || true
set +e
HL_CHAOS_SECONDS=$((minutes * 60)) "$test_binary" --gtest_filter='RandomFaultsTest.*' 2>&1 |
  grep -E '^chaos:|^\[  (PASSED|FAILED) |Failure|Expected|Which is|exit'
status=${PIPESTATUS[0]}
if ls "$scratch"/core* >/dev/null 2>&1; then echo "cores: $(ls "$scratch"/core*)"; fi
exit "$status"
