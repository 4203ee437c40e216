#!/usr/bin/env bash
# Configures and builds hyperlayout (Release with debug info, Ninja, ccache when present) into
# ${HL_BUILD_DIR:-build}. Usage: scripts/build.sh [ninja targets...]; HL_CMAKE_ARGS adds options to
# the first configure (e.g. HL_CMAKE_ARGS="-DHL_SANITIZE=address,undefined").
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${HL_BUILD_DIR:-build}
# Let ccache share results between checkouts in different folders.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
if [ ! -f "$build_dir/build.ninja" ]; then
  # shellcheck disable=SC2086
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo ${HL_CMAKE_ARGS:-}
fi
ninja -C "$build_dir" -j "${HL_JOBS:-$(nproc)}" "$@"
