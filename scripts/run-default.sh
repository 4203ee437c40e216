#!/usr/bin/env bash
# The README's main command: installs dependencies, builds, and runs the embedded cluster on the
# default corpus (`hyperlayout run`): priors go to ./var/hyperlayout/, layouts and the report to ./out/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh hyperlayout
exec "${HL_BUILD_DIR:-build}/hyperlayout" run --overwrite "$@"
