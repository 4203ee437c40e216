#!/usr/bin/python3
"""Adds seeds taken from the project's own fixtures (tests/data/reference/, written by
tests/data/generate_fixtures.py) to tests/fuzz/corpus/: the demo house and two room frames
(compact SK-format), a slice of the model catalog and a trimmed prior folder. Small on purpose.
Usage: tests/fuzz/seeds_from_fixtures.py [REPO_ROOT]"""
import json
import os
import sys

root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
ref = os.path.join(root, "tests", "data", "reference")
out = os.path.join(root, "tests", "fuzz", "corpus")


def write(target, name, text):
    os.makedirs(os.path.join(out, target), exist_ok=True)
    with open(os.path.join(out, target, name), "w", encoding="utf-8") as f:
        f.write(text)


def compact(value):
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False, allow_nan=True)


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


demo = load(os.path.join(ref, "scenes", "demo.json"))
write("sk_scene_fuzz", "fixture_demo.json", compact(demo))
for i, room in enumerate(demo.get("rooms", [])[:2]):
    write("sk_room_fuzz", "fixture_demo_room_%d.json" % i, compact(room))
frames = sorted(os.listdir(os.path.join(ref, "frames")))
for name in frames[:2]:
    write("sk_scene_fuzz", "fixture_frame_" + name, compact(load(os.path.join(ref, "frames", name))))

models = load(os.path.join(ref, "models.json"))
write("catalog_fuzz", "fixture_models.json", compact(dict(list(models.items())[:24])))

prior_dir = os.path.join(ref, "priors", "pos-orient-3")
files = []
for name in sorted(os.listdir(prior_dir)):
    data = load(os.path.join(prior_dir, name))
    if isinstance(data, dict):  # pairwise: a few secondaries, a few samples each
        data = {k: v[:6] for k, v in list(data.items())[:4]}
    files.append(name + "\n" + compact(data))
write("reference_priors_fuzz", "fixture_folder.txt", "\n%%%\n".join(files))
