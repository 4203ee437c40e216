#!/usr/bin/python3
"""Furnishes empty SK-format room frames with catalog models, as a user preparing rooms would.

    bench/furnish_frames.py --frames DIR --models models.json --priors DIR --out DIR
                            [--variants N] [--seed S]

Each frame is written N times (`<frame>_v<k>.json`), each copy with its own furnishing:
  - one group led by a dominant that has priors in the reference format (`<dominant>.json` in
    --priors: a desk or a TV stand), with the secondaries its priors name most often (a chair, a
    computer, a television, a sofa, ...), at most one per category;
  - or a bedroom: a double bed, two nightstands and a wardrobe (models without priors);
  - then pieces without priors: a plant, a floor lamp, a bookshelf, an armchair, a ceiling lamp.
Pieces are added in that order while the floor they cover stays under a third of the room's area;
a kind whose first piece does not fit that budget is not drawn, so a 3 m x 3 m frame gets a desk
and a chair, not a 3 m sofa. Models are picked from --models by category, the same way for every
catalog (the project's own fixtures or the reference data). Python 3 standard library; the same
bytes on every run for the same arguments.
"""
import argparse
import json
import os
import random

# Pieces that take no floor: they stand on another piece or hang from the ceiling.
OFF_FLOOR = {'computer', 'monitor', 'table_lamp', 'laptop', 'television', 'xbox', 'playstation',
             'book', 'picture_frame', 'vase', 'chandelier', 'pendant_lamp'}
BEDROOM = ['double_bed', 'nightstand|stand', 'nightstand|stand', 'wardrobe|wardrobe_cabinet']
EXTRAS = ['plant', 'floor_lamp', 'bookshelf', 'armchair', 'chandelier|pendant_lamp']
MAX_SECONDARIES = 4


def polygon_area(points):
    a = 0.0
    for i, (x0, z0) in enumerate(points):
        x1, z1 = points[(i + 1) % len(points)]
        a += x0 * z1 - x1 * z0
    return abs(a) / 2


def size(models, model_id):
    b = models[model_id]['bbox']
    return [b['max'][i] - b['min'][i] for i in range(3)]


def cover(models, model_id):
    if models[model_id]['category'] in OFF_FLOOR:
        return 0.0
    s = size(models, model_id)
    return s[0] * s[2]


def by_category(models):
    """Category -> model ids in a stable order (numeric ids first, as the reference data's)."""
    out = {}
    for model_id in sorted(models, key=lambda k: (not k.isdigit(), len(k), k)):
        out.setdefault(models[model_id]['category'], []).append(model_id)
    return out


def pick(categories, spec, rng):
    """A model of one of the '|'-separated categories of `spec`, or None."""
    for c in spec.split('|'):
        ids = categories.get(c)
        if ids:
            return ids[rng.randrange(min(len(ids), 3))]
    return None


def prior_groups(models, priors_dir):
    """Per dominant with priors: [dominant, secondaries by sample count, one per category]."""
    groups = []
    for name in sorted(os.listdir(priors_dir)):
        stem = name[:-len('.json')]
        if not name.endswith('.json') or '-' in stem or stem not in models:
            continue
        with open(os.path.join(priors_dir, name)) as f:
            samples = json.load(f)
        ranked = sorted((k for k in samples if k in models), key=lambda k: (-len(samples[k]), k))
        members, seen = [stem], set()
        for k in ranked:
            c = models[k]['category']
            if c in seen or len(members) > MAX_SECONDARIES:
                continue
            seen.add(c)
            members.append(k)
        groups.append(members)
    return groups


def furnish(room, members, models, rng, tag):
    budget = polygon_area(room['roomShape']) / 3
    used = 0.0
    objects = []
    for i, model_id in enumerate(members):
        if model_id is None:
            continue
        c = cover(models, model_id)
        if used + c > budget:
            continue
        # A piece after the first two is left out now and then, as furnishings vary.
        if i > 1 and rng.random() < 0.25:
            continue
        used += c
        b = models[model_id]['bbox']
        objects.append({
            'id': '%s_%s_%d' % (room['id'], tag, i), 'modelId': model_id, 'type': 'Object',
            'coarseSemantic': models[model_id]['category'], 'translate': [0, 0, 0],
            'scale': [1, 1, 1], 'rotate': [0, 0, 0], 'orient': 0,
            'bbox': {'min': b['min'], 'max': b['max']}, 'roomId': room.get('roomId', 0),
            'inDatabase': True,
        })
    return objects


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--frames', required=True)
    ap.add_argument('--models', required=True)
    ap.add_argument('--priors', required=True, help='reference priors folder (pos-orient-3)')
    ap.add_argument('--out', required=True)
    ap.add_argument('--variants', type=int, default=2)
    ap.add_argument('--seed', type=int, default=9)
    args = ap.parse_args()
    with open(args.models) as f:
        models = json.load(f)
    categories = by_category(models)
    groups = prior_groups(models, args.priors)
    if not groups:
        raise SystemExit('%s: no dominant with priors is in %s' % (args.priors, args.models))
    os.makedirs(args.out, exist_ok=True)
    written = 0
    for name in sorted(os.listdir(args.frames)):
        if not name.endswith('.json'):
            continue
        with open(os.path.join(args.frames, name)) as f:
            frame = json.load(f)
        stem = name[:-len('.json')]
        for v in range(args.variants):
            rng = random.Random('%d/%s/%d' % (args.seed, stem, v))
            scene = json.loads(json.dumps(frame))
            scene['id'] = '%s_v%d' % (stem, v)
            for room in scene['rooms']:
                budget = polygon_area(room['roomShape']) / 3
                bedroom = [pick(categories, spec, rng) for spec in BEDROOM]
                kinds = [g for g in groups if cover(models, g[0]) <= budget]
                if bedroom[0] is not None and cover(models, bedroom[0]) <= budget:
                    kinds.append(bedroom)
                members = list(rng.choice(kinds or groups))
                members += [pick(categories, spec, rng) for spec in EXTRAS]
                room['objList'] = [o for o in room.get('objList', [])
                                   if str(o.get('coarseSemantic', '')).lower() in ('door', 'window')]
                room['objList'] += furnish(room, members, models, rng, 'v%d' % v)
            with open(os.path.join(args.out, '%s_v%d.json' % (stem, v)), 'w') as f:
                json.dump(scene, f, sort_keys=True)
            written += 1
    print('furnished %d scenes from %s into %s' % (written, args.frames, args.out))


if __name__ == '__main__':
    main()
