#!/usr/bin/python3
"""Writes the project's own test fixtures into tests/data/reference/.

The files imitate the formats of the reference system (3DScenePlatform): a model catalog, pairwise
priors in its pos-orient-3 layout with one pattern chain file, an SK-format demo house and empty
room frames. Every number here is made up by this script; none comes from that system or from the
3D-FRONT / SUNCG datasets. Standard library only and deterministic:

    /usr/bin/python3 tests/data/generate_fixtures.py

rewrites the same bytes each time. The tests assert figures of these files (model counts, pair
counts, sample counts, the demo house's rooms); change them together.
"""

import json
import math
import os
import random
import shutil

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "reference")
PI = math.pi


def r3(v):
    """Rounds to millimetres (and milliradians) and prints -0 as 0."""
    v = round(v, 3)
    return 0.0 if v == 0 else v


def wrap(t):
    """Wraps an angle to (-pi, pi]."""
    while t <= -PI:
        t += 2 * PI
    while t > PI:
        t -= 2 * PI
    return t


def dump(path, value, compact=True):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        if compact:
            json.dump(value, f, separators=(",", ":"), sort_keys=False)
        else:
            json.dump(value, f, indent=1, sort_keys=False)
        f.write("\n")


# --------------------------------------------------------------------------------------------------
# Catalog. Models are centred in x and z, stand on y = 0 (wall and ceiling items too: the box is
# the model's own extent), front towards +z. Sizes are typical retail dimensions [m].

# The models the priors and the demo house use, with fixed ids and sizes: (id, category, w, h, d).
NAMED = [
    ("101", "desk", 1.60, 0.75, 0.70),  # a wide desk: priors 101.json (two chairs fit)
    ("102", "desk", 1.20, 0.74, 0.60),  # a compact desk: priors 102.json
    ("103", "tv_stand", 1.60, 0.45, 0.42),  # priors 103.json
    ("111", "office_chair", 0.62, 1.05, 0.60),
    ("112", "office_chair", 0.58, 0.95, 0.56),
    ("113", "computer", 0.55, 0.45, 0.20),  # a monitor-style all-in-one on a foot
    ("114", "monitor", 0.60, 0.42, 0.18),
    ("115", "table_lamp", 0.22, 0.45, 0.22),
    ("116", "laptop", 0.34, 0.22, 0.24),
    ("117", "book", 0.16, 0.04, 0.23),
    ("121", "television", 1.23, 0.76, 0.22),
    ("122", "television", 1.45, 0.88, 0.24),
    ("123", "sofa", 2.10, 0.85, 0.92),
    ("124", "coffee_table", 1.10, 0.42, 0.60),
    # The demo house.
    ("131", "wardrobe", 1.80, 2.20, 0.60),
    ("132", "double_bed", 1.70, 1.05, 2.15),
    ("133", "nightstand", 0.48, 0.55, 0.40),
    ("134", "dining_table", 1.60, 0.75, 0.90),
    ("135", "chair", 0.46, 0.88, 0.52),
    ("136", "sideboard", 1.50, 0.82, 0.45),
    ("137", "pendant_lamp", 0.50, 0.60, 0.50),
    ("138", "rug", 2.00, 0.01, 1.40),
    ("139", "picture_frame", 0.80, 0.60, 0.03),
    ("140", "armchair", 0.82, 0.88, 0.80),
]

# Bulk models per category: (category, count, w0, w1, h0, h1, d0, d1).
BULK = [
    ("double_bed", 14, 1.50, 1.90, 0.90, 1.15, 2.00, 2.20),
    ("single_bed", 10, 0.90, 1.20, 0.80, 1.00, 1.95, 2.10),
    ("nightstand", 16, 0.40, 0.55, 0.45, 0.60, 0.35, 0.45),
    ("wardrobe", 12, 1.00, 2.00, 2.00, 2.30, 0.55, 0.62),
    ("dresser", 8, 0.90, 1.40, 0.75, 0.95, 0.45, 0.55),
    ("desk", 14, 1.00, 1.60, 0.73, 0.77, 0.55, 0.75),
    ("office_chair", 12, 0.55, 0.66, 0.90, 1.15, 0.55, 0.65),
    ("computer", 8, 0.45, 0.65, 0.35, 0.50, 0.18, 0.25),
    ("monitor", 8, 0.50, 0.72, 0.35, 0.50, 0.16, 0.22),
    ("laptop", 8, 0.31, 0.38, 0.20, 0.24, 0.22, 0.26),
    ("table_lamp", 12, 0.18, 0.32, 0.35, 0.60, 0.18, 0.32),
    ("bookshelf", 10, 0.80, 1.20, 1.80, 2.00, 0.28, 0.38),
    ("tv_stand", 10, 1.40, 2.00, 0.40, 0.55, 0.38, 0.48),
    ("television", 10, 0.95, 1.60, 0.60, 0.95, 0.18, 0.26),
    ("sofa", 14, 1.90, 2.40, 0.78, 0.90, 0.85, 0.98),
    ("armchair", 10, 0.72, 0.90, 0.80, 0.95, 0.75, 0.90),
    ("coffee_table", 10, 0.90, 1.30, 0.38, 0.46, 0.50, 0.70),
    ("dining_table", 10, 1.20, 1.80, 0.73, 0.77, 0.80, 0.95),
    ("chair", 16, 0.42, 0.50, 0.80, 0.95, 0.48, 0.55),
    ("sideboard", 8, 1.20, 1.80, 0.75, 0.90, 0.40, 0.50),
    ("side_table", 8, 0.40, 0.55, 0.50, 0.60, 0.40, 0.55),
    ("floor_lamp", 8, 0.30, 0.45, 1.50, 1.80, 0.30, 0.45),
    ("pendant_lamp", 8, 0.30, 0.80, 0.30, 0.90, 0.30, 0.80),
    ("rug", 10, 1.60, 3.00, 0.01, 0.02, 1.20, 2.20),
    ("picture_frame", 12, 0.40, 1.20, 0.30, 0.90, 0.02, 0.04),
    ("mirror", 6, 0.50, 0.80, 0.60, 0.90, 0.02, 0.03),
    ("plant", 8, 0.35, 0.55, 0.80, 1.50, 0.35, 0.55),
    ("book", 6, 0.13, 0.20, 0.02, 0.06, 0.18, 0.26),
    ("vase", 6, 0.12, 0.25, 0.20, 0.45, 0.12, 0.25),
    ("kitchen_cabinet", 8, 1.80, 2.60, 0.88, 0.92, 0.58, 0.62),
    ("fridge", 6, 0.60, 0.90, 1.70, 1.90, 0.65, 0.75),
    ("toilet", 6, 0.36, 0.42, 0.72, 0.80, 0.62, 0.72),
    ("bathtub", 6, 1.50, 1.80, 0.55, 0.60, 0.70, 0.80),
    ("washing_machine", 4, 0.59, 0.61, 0.84, 0.86, 0.55, 0.62),
]


def box(w, h, d):
    return {"min": [r3(-w / 2), 0.0, r3(-d / 2)], "max": [r3(w / 2), r3(h), r3(d / 2)]}


def make_catalog(rng):
    catalog = {}
    for mid, cat, w, h, d in NAMED:
        catalog[mid] = {"category": cat, "bbox": box(w, h, d)}
    next_id = 1000
    for cat, count, w0, w1, h0, h1, d0, d1 in BULK:
        for _ in range(count):
            w, h, d = rng.uniform(w0, w1), rng.uniform(h0, h1), rng.uniform(d0, d1)
            catalog[str(next_id)] = {"category": cat, "bbox": box(w, h, d)}
            next_id += 1
    return catalog


# --------------------------------------------------------------------------------------------------
# Priors: the secondary's (x, y, z, theta) in the dominant's frame (dominant at the origin, front
# towards +z). Each pair: clusters (weight, centre, spread) plus a few per cent of uniform outliers.

def cluster_samples(rng, n, clusters, outlier_frac, box_lo, box_hi):
    """n samples: round(n * outlier_frac) uniform in [box_lo, box_hi] (theta uniform), the rest
    split over `clusters` = [(weight, (x, y, z, theta), (sx, sy, sz, st)), ...]."""
    n_out = int(round(n * outlier_frac))
    n_in = n - n_out
    total = sum(c[0] for c in clusters)
    counts = [int(n_in * c[0] / total) for c in clusters]
    counts[0] += n_in - sum(counts)
    samples = []
    for (_, mu, sd), k in zip(clusters, counts):
        for _ in range(k):
            samples.append([mu[i] + rng.gauss(0, sd[i]) for i in range(4)])
    for _ in range(n_out):
        samples.append([rng.uniform(box_lo[0], box_hi[0]), rng.uniform(box_lo[1], box_hi[1]),
                        rng.uniform(box_lo[2], box_hi[2]), rng.uniform(-PI, PI)])
    rng.shuffle(samples)
    return [[r3(s[0]), r3(max(0.0, s[1])), r3(s[2]), r3(wrap(s[3]))] for s in samples]


def make_priors(rng):
    """Returns {dominant id: {secondary id: samples}} and the chain files {name: chains}."""
    priors = {}
    lo, hi = (-2.0, 0.0, -1.5), (2.0, 1.0, 2.5)  # the outliers' box around a desk
    desk_top_a = 0.75
    # Desk 101 (1.60 m wide): one chair centred, or two side by side (a pattern chain).
    chair_a = cluster_samples(rng, 1200, [
        (0.55, (0.0, 0.0, 0.62, PI), (0.04, 0.0, 0.04, 0.08)),
        (0.20, (-0.40, 0.0, 0.60, PI), (0.03, 0.0, 0.03, 0.06)),
        (0.20, (0.40, 0.0, 0.60, PI), (0.03, 0.0, 0.03, 0.06)),
        (0.05, (0.05, 0.0, 0.95, 2.6), (0.05, 0.0, 0.05, 0.10)),  # pushed back and turned
    ], 0.03, lo, hi)
    priors["101"] = {
        "111": chair_a,
        "112": cluster_samples(rng, 480, [
            (0.8, (0.0, 0.0, 0.60, PI), (0.05, 0.0, 0.04, 0.10)),
            (0.2, (0.45, 0.0, 0.70, -2.7), (0.05, 0.0, 0.05, 0.10)),
        ], 0.04, lo, hi),
        "113": cluster_samples(rng, 900, [
            (0.6, (0.0, desk_top_a, -0.15, 0.0), (0.04, 0.002, 0.03, 0.04)),
            (0.4, (-0.45, desk_top_a, -0.15, 0.25), (0.04, 0.002, 0.03, 0.05)),
        ], 0.03, lo, hi),
        "114": cluster_samples(rng, 640, [
            (0.7, (0.0, desk_top_a, -0.18, 0.0), (0.04, 0.002, 0.02, 0.04)),
            (0.3, (0.40, desk_top_a, -0.16, -0.2), (0.04, 0.002, 0.02, 0.05)),
        ], 0.03, lo, hi),
        "115": cluster_samples(rng, 760, [
            (0.5, (0.65, desk_top_a, -0.20, -0.3), (0.03, 0.002, 0.03, 0.15)),
            (0.5, (-0.65, desk_top_a, -0.20, 0.3), (0.03, 0.002, 0.03, 0.15)),
        ], 0.04, lo, hi),
        "116": cluster_samples(rng, 520, [
            (1.0, (0.05, desk_top_a, 0.10, 0.0), (0.08, 0.002, 0.04, 0.10)),
        ], 0.03, lo, hi),
        "117": cluster_samples(rng, 400, [
            (0.6, (0.55, desk_top_a, 0.05, 0.2), (0.06, 0.01, 0.06, 0.40)),
            (0.4, (-0.55, desk_top_a, 0.05, -0.2), (0.06, 0.01, 0.06, 0.40)),
        ], 0.05, lo, hi),
    }
    desk_top_b = 0.74
    priors["102"] = {
        "111": cluster_samples(rng, 700, [
            (0.85, (0.0, 0.0, 0.58, PI), (0.04, 0.0, 0.04, 0.08)),
            (0.15, (0.30, 0.0, 0.75, 2.5), (0.05, 0.0, 0.05, 0.10)),
        ], 0.03, lo, hi),
        "112": cluster_samples(rng, 1000, [
            (0.9, (0.0, 0.0, 0.56, PI), (0.04, 0.0, 0.03, 0.07)),
            (0.1, (-0.30, 0.0, 0.72, -2.5), (0.05, 0.0, 0.05, 0.10)),
        ], 0.03, lo, hi),
        "113": cluster_samples(rng, 1100, [
            (0.7, (0.0, desk_top_b, -0.12, 0.0), (0.03, 0.002, 0.03, 0.04)),
            (0.3, (0.30, desk_top_b, -0.12, -0.2), (0.03, 0.002, 0.03, 0.05)),
        ], 0.03, lo, hi),
        "115": cluster_samples(rng, 850, [
            (0.6, (-0.45, desk_top_b, -0.15, 0.3), (0.03, 0.002, 0.03, 0.12)),
            (0.4, (0.45, desk_top_b, -0.15, -0.3), (0.03, 0.002, 0.03, 0.12)),
        ], 0.04, lo, hi),
        "116": cluster_samples(rng, 450, [
            (1.0, (0.0, desk_top_b, 0.08, 0.0), (0.06, 0.002, 0.03, 0.10)),
        ], 0.04, lo, hi),
    }
    # TV stand 103: a TV on top, the sofa 2.5-3.5 m in front facing back (theta ~ pi), a coffee
    # table between them.
    top = 0.45
    lo_tv, hi_tv = (-2.5, 0.0, -1.0), (2.5, 1.0, 4.0)
    priors["103"] = {
        "121": cluster_samples(rng, 800, [
            (1.0, (0.0, top, -0.05, 0.0), (0.03, 0.002, 0.02, 0.03)),
        ], 0.03, lo_tv, hi_tv),
        "122": cluster_samples(rng, 520, [
            (0.85, (0.0, top, -0.04, 0.0), (0.03, 0.002, 0.02, 0.03)),
            (0.15, (0.0, 1.10, -0.12, 0.0), (0.03, 0.02, 0.02, 0.03)),  # hung above the stand
        ], 0.03, lo_tv, hi_tv),
        "123": cluster_samples(rng, 900, [
            (0.5, (0.0, 0.0, 2.70, PI), (0.08, 0.0, 0.08, 0.06)),
            (0.3, (0.0, 0.0, 3.20, PI), (0.08, 0.0, 0.08, 0.06)),
            (0.2, (0.15, 0.0, 2.90, PI - 0.15), (0.08, 0.0, 0.08, 0.06)),
        ], 0.03, lo_tv, hi_tv),
        "124": cluster_samples(rng, 700, [
            (0.6, (0.0, 0.0, 1.55, 0.0), (0.06, 0.0, 0.08, 0.05)),
            (0.4, (0.0, 0.0, 1.80, 0.0), (0.06, 0.0, 0.08, 0.05)),
        ], 0.04, lo_tv, hi_tv),
    }
    # Pattern chains of 101-111: pairs of samples of the left and the right chair cluster (two
    # chairs side by side), then single centred samples.
    samples = priors["101"]["111"]
    left = [i for i, s in enumerate(samples) if abs(s[0] + 0.40) < 0.08 and abs(s[2] - 0.60) < 0.08]
    right = [i for i, s in enumerate(samples) if abs(s[0] - 0.40) < 0.08 and abs(s[2] - 0.60) < 0.08]
    centre = [i for i, s in enumerate(samples) if abs(s[0]) < 0.06 and abs(s[2] - 0.62) < 0.08]
    chains = [[left[k], right[k]] for k in range(min(len(left), len(right), 60))]
    chains += [[c] for c in centre[:40]]
    return priors, {"101-111.json": chains}


# --------------------------------------------------------------------------------------------------
# SK-format helpers.

def edge_normals(shape):
    """Inward normal and its angle (atan2(nx, nz)) per edge of a counter-clockwise polygon."""
    norms, orients = [], []
    n = len(shape)
    for i in range(n):
        (x0, z0), (x1, z1) = shape[i], shape[(i + 1) % n]
        length = math.hypot(x1 - x0, z1 - z0)
        nx, nz = -(z1 - z0) / length, (x1 - x0) / length
        norms.append([r3(nx), r3(nz)])
        orients.append(round(math.atan2(nx, nz), 6) + 0.0)  # no -0.0
    return norms, orients


def opening(kind, x0, y0, z0, x1, y1, z1, room_index, oid=None):
    o = {}
    if oid is not None:
        o["id"] = oid
    o.update({"modelId": "noUse", "roomId": room_index, "scale": [1, 1, 1], "orient": 0,
              "rotate": [0, 0, 0], "key": kind, "translate": [0, 0, 0],
              "bbox": {"min": [r3(x0), r3(y0), r3(z0)], "max": [r3(x1), r3(y1), r3(z1)]},
              "inDatabase": False, "format": kind, "coarseSemantic": kind})
    return o


def wall_opening(kind, shape, edge, offset, width, y0, y1, room_index, oid=None, thick=0.12):
    """An opening `width` wide on edge `edge`, starting `offset` along it, in the wall's
    thickness just outside the room (as the reference frames have them)."""
    (x0, z0), (x1, z1) = shape[edge], shape[(edge + 1) % len(shape)]
    length = math.hypot(x1 - x0, z1 - z0)
    ux, uz = (x1 - x0) / length, (z1 - z0) / length
    nx, nz = -uz, ux  # inward
    ax, az = x0 + ux * offset, z0 + uz * offset
    bx, bz = ax + ux * width, az + uz * width
    ox, oz = -nx * thick, -nz * thick  # outward by the wall's thickness
    xs = [ax, bx, ax + ox, bx + ox]
    zs = [az, bz, az + oz, bz + oz]
    return opening(kind, min(xs), y0, min(zs), max(xs), y1, max(zs), room_index, oid)


def yaw_extents(hx, hz, t):
    c, s = abs(math.cos(t)), abs(math.sin(t))
    return c * hx + s * hz, s * hx + c * hz


def furniture(catalog, oid, model, room_index, x, z, yaw, rotate=None, scale=(1, 1, 1), y=0.0):
    """An objList entry; `rotate` defaults to [0, yaw, 0]; bbox is the world AABB."""
    b = catalog[model]["bbox"]
    hx = (b["max"][0] - b["min"][0]) / 2 * scale[0]
    hz = (b["max"][2] - b["min"][2]) / 2 * scale[2]
    ex, ez = yaw_extents(hx, hz, yaw)
    y0 = y + b["min"][1] * scale[1]
    y1 = y + b["max"][1] * scale[1]
    return {
        "id": oid, "type": "Object", "modelId": model,
        "bbox": {"min": [round(x - ex, 6), round(y0, 6), round(z - ez, 6)],
                 "max": [round(x + ex, 6), round(y1, 6), round(z + ez, 6)]},
        "translate": [x, y, z], "scale": list(scale),
        "rotate": rotate if rotate is not None else [0, yaw, 0], "rotateOrder": "XYZ",
        "orient": yaw, "coarseSemantic": catalog[model]["category"], "roomId": room_index,
        "inDatabase": True,
    }


def room_entry(rid, model_id, types, index, shape, height, objs, blocks, origin, bbox=None):
    norms, orients = edge_normals(shape)
    xs, zs = [p[0] for p in shape], [p[1] for p in shape]
    if bbox is None:
        bbox = {"min": [min(xs), 0, min(zs)], "max": [max(xs), height, max(zs)]}
    return {"id": rid, "modelId": model_id, "roomTypes": types, "bbox": bbox, "origin": origin,
            "roomId": index, "roomShape": shape, "roomNorm": norms, "roomOrient": orients,
            "objList": objs, "blockList": blocks}


# --------------------------------------------------------------------------------------------------
# The demo house: four rooms side by side along x, walls 0.12 m thick between them.
#   bedroom   [0.00, 4.20] x [0.00, 3.60]   window (objList), two doors (blockList only)
#   kitchen   [4.32, 7.12] x [0.00, 2.40]   five-vertex polygon (a collinear vertex), empty
#   living    L-shape over [-6.12, -0.12] x [0.00, 4.80], 9 pieces, window + doors in objList
#   bathroom  [4.32, 6.32] x [2.52, 4.80]   empty, its bbox the inverted "empty" sentinel

def make_demo(catalog):
    origin = "hyperlayout-demo"
    rooms = []
    # Bedroom. Edges: 0 east, 1 north, 2 west, 3 south.
    shape = [[4.2, 0.0], [4.2, 3.6], [0.0, 3.6], [0.0, 0.0]]
    objs = [
        wall_opening("Window", shape, 0, 1.0, 1.6, 0.9, 2.2, 0, "701_1"),
        # The wardrobe against the west wall, turned to face +x, squeezed to 1.62 m x 0.54 m.
        furniture(catalog, "701_2", "131", 0, 0.33, 2.4, PI / 2, rotate=[PI, PI / 2, PI],
                  scale=(0.9, 1, 0.9)),
        furniture(catalog, "701_3", "132", 0, 2.4, 1.1, 0.0),
        furniture(catalog, "701_4", "133", 0, 1.3, 0.22, 0.0),
        furniture(catalog, "701_5", "133", 0, 3.5, 0.22, 0.0, scale=(1.05, 1.0, 1.05)),
        # A TV stand on the north wall facing south: [pi, 0, pi] is a yaw of pi.
        furniture(catalog, "701_6", "103", 0, 2.4, 3.35, PI, rotate=[PI, 0, PI]),
        furniture(catalog, "701_7", "139", 0, 2.4, 0.03, 0.0, y=1.3),
    ]
    # The doors are only in blockList.
    doors = [
        wall_opening("Door", shape, 2, 2.4, 0.9, 0.0, 2.1, 0, "701_8"),
        wall_opening("Door", shape, 1, 0.2, 0.8, 0.0, 2.1, 0, "701_9"),
    ]
    rooms.append(room_entry("701_0", "Bedroom-1", ["Bedroom"], 0, shape, 2.65, objs, doors,
                            origin))
    # Kitchen: a collinear vertex on the north wall.
    shape = [[4.32, 0.0], [7.12, 0.0], [7.12, 2.4], [5.6, 2.4], [4.32, 2.4]]
    doors = [wall_opening("Door", shape, 4, 0.7, 0.9, 0.0, 2.1, 1, "701_11")]
    objs = [wall_opening("Window", shape, 1, 0.6, 1.2, 1.0, 2.1, 1, "701_12")]
    rooms.append(room_entry("701_10", "Kitchen-2", ["Kitchen"], 1, shape, 2.65, objs, doors,
                            origin))
    # Living and dining room, L-shaped: the dining part at the west end is deeper.
    shape = [[-0.12, 0.0], [-0.12, 3.6], [-3.0, 3.6], [-3.0, 4.8], [-6.12, 4.8], [-6.12, 0.0]]
    openings = [
        wall_opening("Window", shape, 5, 1.0, 2.0, 0.5, 2.3, 2, "701_14"),
        wall_opening("Door", shape, 0, 0.6, 0.9, 0.0, 2.1, 2, "701_15"),
        wall_opening("Door", shape, 0, 2.2, 0.9, 0.0, 2.1, 2, "701_16"),
        wall_opening("Door", shape, 2, 0.15, 0.9, 0.0, 2.1, 2, "701_17"),
    ]
    objs = openings + [
        # The sofa against the north wall faces south across the coffee table.
        furniture(catalog, "701_18", "123", 2, -1.6, 3.1, PI, rotate=[PI, 0, PI]),
        furniture(catalog, "701_19", "124", 2, -1.6, 1.9, 0.0),
        # The dining table runs north-south with a chair at each side.
        furniture(catalog, "701_20", "134", 2, -4.6, 2.6, PI / 2, rotate=[PI, PI / 2, PI]),
        furniture(catalog, "701_21", "135", 2, -4.6, 1.45, 0.0),
        furniture(catalog, "701_22", "135", 2, -4.6, 3.75, PI, rotate=[PI, 0, PI]),
        furniture(catalog, "701_23", "135", 2, -5.35, 2.6, PI / 2, rotate=[PI, PI / 2, PI]),
        furniture(catalog, "701_24", "135", 2, -3.85, 2.6, -PI / 2),
        furniture(catalog, "701_25", "136", 2, -4.6, 4.55, PI, rotate=[PI, 0, PI]),
        furniture(catalog, "701_26", "137", 2, -4.6, 2.6, 0.0, y=1.95),
    ]
    rooms.append(room_entry("701_13", "LivingDiningRoom-3", ["LivingDiningRoom"], 2, shape, 2.6,
                            objs, [], origin))
    # Bathroom: no furniture; the inverted bbox is the reference system's "empty" sentinel.
    shape = [[4.32, 2.52], [6.32, 2.52], [6.32, 4.8], [4.32, 4.8]]
    doors = [wall_opening("Door", shape, 0, 0.5, 0.8, 0.0, 2.1, 3, "701_28")]
    sentinel = {"min": [1e9, 1e9, 1e9], "max": [-1e9, -1e9, -1e9]}
    rooms.append(room_entry("701_27", "Bathroom-4", ["Bathroom"], 3, shape, 2.6, [], doors,
                            origin, bbox=sentinel))
    return {
        "origin": origin, "id": "701",
        "bbox": {"min": [-6.24, 0, -0.12], "max": [7.24, 2.65, 4.92]},
        "up": [0, 1, 0], "front": [0, 0, 1], "rooms": rooms, "coarseWallHeight": 2.6,
        "PerspectiveCamera": {"fov": 75, "focalLength": 35, "origin": [0.5, 8.0, 2.4],
                              "rotate": [-PI / 2, 0, 0], "target": [0.5, 0, 2.4], "roomId": 2,
                              "up": [0, 0, -1]},
        "canvas": {"width": 1200, "height": 900},
    }


# --------------------------------------------------------------------------------------------------
# Empty room frames: 100 rooms, 3 x 3 m to 8 x 4.5 m, mostly rectangles, some L-shapes.

ROOM_TYPES = ["Bedroom", "LivingRoom", "Study", "DiningRoom", "Bathroom", "Kitchen", "Library"]


def make_frame(rng, index):
    w = rng.choice([3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0])
    d = rng.choice([3.0, 3.5, 4.0, 4.5])
    if d > w:
        w, d = d, w
    if index == 0:
        w, d = 3.0, 3.0  # the smallest and the largest frame are always there
    elif index == 99:
        w, d = 8.0, 4.5
    l_shape = index % 5 == 4 and w >= 4.5
    if l_shape:
        # Cut a notch out of the north-east corner.
        cw = rng.choice([1.0, 1.5, 2.0])
        cd = rng.choice([1.0, 1.5]) if d >= 3.5 else 1.0
        shape = [[0.0, 0.0], [w, 0.0], [w, d - cd], [w - cw, d - cd], [w - cw, d], [0.0, d]]
    else:
        shape = [[0.0, 0.0], [w, 0.0], [w, d], [0.0, d]]
    fid = "%.1f_%.1f_%d" % (w, d, index)
    room_type = ROOM_TYPES[index % len(ROOM_TYPES)]
    n = len(shape)
    lengths = [math.hypot(shape[(i + 1) % n][0] - shape[i][0], shape[(i + 1) % n][1] - shape[i][1])
               for i in range(n)]
    used = {}  # edge -> list of (start, end) taken

    def place(width, margin=0.2):
        for _ in range(50):
            e = rng.randrange(n)
            if lengths[e] < width + 2 * margin:
                continue
            off = round(rng.uniform(margin, lengths[e] - width - margin), 2)
            if all(off + width + 0.1 < a or off > b + 0.1 for a, b in used.get(e, [])):
                used.setdefault(e, []).append((off, off + width))
                return e, off
        return None

    objs = []
    for _ in range(1 if rng.random() < 0.7 else 2):
        width = round(rng.uniform(0.8, 1.0), 2)
        spot = place(width)
        if spot:
            objs.append(wall_opening("Door", shape, spot[0], spot[1], width, 0.0, 2.2, 0))
    for _ in range(rng.choice([1, 1, 2])):
        width = round(rng.uniform(0.8, 2.0), 1)
        spot = place(width)
        if spot:
            objs.append(wall_opening("Window", shape, spot[0], spot[1], width, 0.8, 2.2, 0))
    norms, orients = edge_normals(shape)
    room = {"id": fid + "_0", "modelId": "%s-%d" % (room_type, 100 + index),
            "roomTypes": [room_type], "bbox": {"min": [0, 0, 0], "max": [w, 3, d]},
            "origin": "roomframe", "roomId": 0, "roomShape": shape, "roomNorm": norms,
            "roomOrient": orients, "roomShapeBBox": {"min": [0, 0], "max": [w, d]},
            "objList": objs, "blockList": [dict(o) for o in objs]}
    doc = {"origin": "roomframe", "id": fid, "bbox": {"min": [0, 0, 0], "max": [w, 3, d]},
           "up": [0, 1, 0], "front": [0, 0, 1], "rooms": [room],
           "PerspectiveCamera": {"fov": 75, "focalLength": 35, "rotate": [-PI / 2, 0, 0],
                                 "up": [0, 0, -1], "roomId": 0, "target": [w / 2, 0, d / 2],
                                 "origin": [w / 2, 1.3 * max(w, d), d / 2]},
           "canvas": {"width": 1000, "height": 1000}}
    return fid, doc


def main():
    if os.path.isdir(OUT):
        shutil.rmtree(OUT)
    catalog = make_catalog(random.Random(20260101))
    dump(os.path.join(OUT, "models.json"), catalog)
    priors, chains = make_priors(random.Random(20260102))
    for dom, secs in priors.items():
        dump(os.path.join(OUT, "priors", "pos-orient-3", dom + ".json"), secs)
    for name, value in chains.items():
        dump(os.path.join(OUT, "priors", "pos-orient-3", name), value)
    dump(os.path.join(OUT, "scenes", "demo.json"), make_demo(catalog), compact=False)
    rng = random.Random(20260103)
    for i in range(100):
        fid, doc = make_frame(rng, i)
        dump(os.path.join(OUT, "frames", fid + ".json"), doc)
    # A summary for the tests' expectations.
    print("models: %d in %d categories" % (len(catalog),
                                           len({m["category"] for m in catalog.values()})))
    for dom, secs in priors.items():
        print("priors %s: %d pairs, %s" % (dom, len(secs),
                                            {s: len(v) for s, v in secs.items()}))
    for name, value in chains.items():
        print("chains %s: %d" % (name, len(value)))


if __name__ == "__main__":
    main()
