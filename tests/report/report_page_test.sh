#!/usr/bin/env bash
# The report page of real runs in a real browser: `hyperlayout layout` of a small default corpus
# (re-laid-out furnished rooms: the 3D view has a before and an after), then check_report.py opens
# its index.html in headless Chromium and fails on any console error or warning, any request
# outside the report's folder, or a 3D view that does not draw. The page written by `submit` is the
# same code (report::WriteReport); the cluster tests check it has its files.
# Usage: report_page_test.sh HYPERLAYOUT_BINARY
set -euo pipefail
binary=${1:?usage: $0 HYPERLAYOUT_BINARY}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$binary" corpus --rooms 40 --seed 3 --out "$work/learn" >/dev/null
"$binary" corpus --rooms 12 --seed 4 --out "$work/rooms" >/dev/null
"$binary" learn --corpus "$work/learn" --store "$work/store" >/dev/null
"$binary" layout --store "$work/store" --in "$work/rooms/rooms" --out "$work/out" --seed 7 \
  >/dev/null
# The first room, and the largest (most objects: labels must stay readable).
largest=$(grep -c '"id"' "$work"/out/scenes/*.js | sort -t: -k2 -n | tail -1 | cut -d: -f1)
/usr/bin/python3 "$here/check_report.py" "$work/out"
/usr/bin/python3 "$here/check_report.py" "$work/out" --scene "$(basename "$largest" .js)"
