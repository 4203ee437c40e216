#!/usr/bin/env bash
# Layout quality and latency on real room frames and on the default corpus, as a user measures them:
#   bench/real_frames.sh [REFERENCE_DIR] [CHECKER]
# REFERENCE_DIR holds frames/, models.json and priors/pos-orient-3/ in the reference system's
# formats (default: $HL_REFERENCE_DIR, else tests/data/reference, the project's own fixtures).
# The frames are furnished (bench/furnish_frames.py, 2 furnishings each) with models that have
# priors, the priors are imported with `priors import --denoise`, the rooms laid out with `layout`
# and scored by `hyperlayout eval` and, when CHECKER is given, by that independent checker script
# too (run with /usr/bin/python3 as `CHECKER --input IN --output OUT/layouts --models FILE`). The
# default corpus (1,000 rooms, seed 8; priors learnt from a disjoint corpus, seed 7) is scored the
# same way.
# Then hl_layout_bench times both sets per room with priors cached (median, p99, mean).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
ref="${1:-${HL_REFERENCE_DIR:-$root/tests/data/reference}}"
checker="${2:-}"
build="${HL_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh" hyperlayout hl_layout_bench >/dev/null
hl="$build/hyperlayout"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"

score() {  # score NAME INPUT LAYOUTS MODELS
  echo "== $1: hyperlayout eval"
  "$hl" eval --in "$2" --out "$3" --models "$4" | grep "^total" | sed "s/^/  /"
  if [[ -n "$checker" ]]; then
    echo "== $1: $(basename "$checker")"
    /usr/bin/python3 "$checker" --input "$2" --output "$3/layouts" --models "$4" | sed 's/^/  /'
  fi
}

/usr/bin/python3 "$root/bench/furnish_frames.py" --frames "$ref/frames" --models "$ref/models.json" \
  --priors "$ref/priors/pos-orient-3" --out frames
"$hl" priors import --from "$ref/priors/pos-orient-3" --models "$ref/models.json" \
  --store frames-store --denoise >/dev/null
"$hl" layout --store frames-store --in frames --out frames-out --seed 1 --no-previews | head -1
score "furnished frames of $ref" frames frames-out "$ref/models.json"

"$hl" corpus --rooms 1000 --seed 7 --out learn >/dev/null
"$hl" corpus --rooms 1000 --seed 8 --out corpus >/dev/null
"$hl" learn --corpus learn --store corpus-store >/dev/null
"$hl" layout --store corpus-store --in corpus/rooms --out corpus-out --seed 1 --no-previews | head -1
score "default corpus" corpus/rooms corpus-out corpus/models.json

echo "== latency"
HL_BENCH_ROOMS="$work/frames" HL_BENCH_STORE="$work/frames-store" \
  "$build/bench/hl_layout_bench" --benchmark_filter=NONE 2>&1 | grep -v "^Failed to match"
