#!/usr/bin/env bash
# Issue 9's figures on a held-out set, as a user gets them: the project's empty room frames
# (tests/data/reference/frames) furnished by bench/furnish_frames.py with catalog models that have
# priors in the reference format, the priors imported (`priors import --denoise`), the rooms laid
# out (`layout`) and scored (`eval --json`). Asserts placed >= 0.99, no object out of the room,
# col_scene <= 0.01, no blocked door, win_block 0 and walkable >= 0.99; prints the figures.
#   tests/quality/furnished_frames_test.sh HYPERLAYOUT
set -euo pipefail
hl="$(realpath "$1")"
root="$(cd "$(dirname "$0")/../.." && pwd)"
ref="$root/tests/data/reference"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
/usr/bin/python3 "$root/bench/furnish_frames.py" --frames "$ref/frames" --models "$ref/models.json" \
  --priors "$ref/priors/pos-orient-3" --out frames
"$hl" priors import --from "$ref/priors/pos-orient-3" --models "$ref/models.json" --store store \
  --denoise >/dev/null
"$hl" layout --store store --in frames --out out --seed 1 --no-previews | head -1
"$hl" eval --in frames --out out --models "$ref/models.json" --json >eval.json
/usr/bin/python3 - eval.json <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))['total']
print('rooms %d, furniture %d: placed %.4f, oob %.4f, col_scene %.4f, door_block %.4f, '
      'win_block %.4f, walkable %.4f' % (t['rooms'], t['furniture'], t['placed'], t['oob'],
                                         t['col_scene'], t['door_block'], t['win_block'],
                                         t['walkable']))
checks = [('rooms', t['rooms'] == 200), ('placed >= 0.99', t['placed'] >= 0.99),
          ('oob == 0', t['oob'] == 0), ('col_scene <= 0.01', t['col_scene'] <= 0.01),
          ('door_block == 0', t['door_block'] == 0), ('win_block == 0', t['win_block'] == 0),
          ('walkable >= 0.99', t['walkable'] >= 0.99)]
failed = [name for name, ok in checks if not ok]
if failed:
    sys.exit('FAILED: ' + ', '.join(failed))
print('PASSED')
PY
