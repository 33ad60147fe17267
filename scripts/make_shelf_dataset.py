#!/usr/bin/env python3
"""Writes a labelled pgm-crf-dataset of shop shelves, the kind of dataset a
user brings: products on shelf rows, where context is informative by
construction (a row holds mostly one class, and neighbours of the same class
stand closer together than neighbours of different classes), and a local
recogniser that is right about 70 % of the time.

    scripts/make_shelf_dataset.py --seed 7 --out shelves.crfd

Groups are stores (a store's rows are never split by cross-validation); a
graph is one shelf row. Node features: width, height, depth (class-dependent
sizes with a wide spread); a confidence vector from the noisy recogniser.
Edges join each product to its next two neighbours along the row, with the
gap between them and their height difference as features.
"""
import argparse
import math
import random

CLASSES = ["cereal", "pasta", "soup", "bottle", "jar", "snack"]
# Mean (width, height, depth) in metres; the spread (sd 25 %) makes them overlap.
SIZES = {
    "cereal": (0.19, 0.28, 0.07),
    "pasta": (0.12, 0.24, 0.06),
    "soup": (0.08, 0.11, 0.08),
    "bottle": (0.08, 0.26, 0.08),
    "jar": (0.09, 0.13, 0.09),
    "snack": (0.16, 0.22, 0.06),
}


def product(rng, cls):
    w, h, d = SIZES[cls]
    return [max(0.02, rng.gauss(w, 0.25 * w)), max(0.02, rng.gauss(h, 0.25 * h)), max(0.02, rng.gauss(d, 0.25 * d))]


def confidence(rng, cls, accuracy):
    k = len(CLASSES)
    truth = CLASSES.index(cls)
    top = truth if rng.random() < accuracy else rng.choice([c for c in range(k) if c != truth])
    raw = [rng.random() * 0.4 for _ in range(k)]
    raw[top] += 0.6 + rng.random() * 0.6
    s = sum(raw)
    return [x / s for x in raw]


def row(rng, args):
    n = rng.randint(args.min_products, args.max_products)
    dominant = rng.choice(CLASSES)
    classes = []
    while len(classes) < n:
        # Runs of one class: mostly the row's dominant class.
        cls = dominant if rng.random() < args.dominance else rng.choice(CLASSES)
        classes.extend([cls] * rng.randint(1, 3))
    classes = classes[:n]
    nodes = []
    x = 0.0
    prev = None
    for cls in classes:
        size = product(rng, cls)
        if prev is not None:
            gap = rng.gauss(0.015, 0.008) if prev[0] == cls else rng.gauss(0.045, 0.015)
            x += prev[1][0] / 2 + max(0.0, gap) + size[0] / 2
        nodes.append((cls, size, x, confidence(rng, cls, args.recogniser_accuracy)))
        prev = (cls, size)
    edges = []
    for i in range(n):
        for j in (i + 1, i + 2):
            if j < n:
                gap = nodes[j][2] - nodes[i][2] - (nodes[i][1][0] + nodes[j][1][0]) / 2
                edges.append((i, j, max(0.0, gap), nodes[j][1][1] - nodes[i][1][1]))
    return nodes, edges


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--stores", type=int, default=8)
    ap.add_argument("--rows", type=int, default=4, help="shelf rows per store")
    ap.add_argument("--min-products", type=int, default=6)
    ap.add_argument("--max-products", type=int, default=12)
    ap.add_argument("--dominance", type=float, default=0.7, help="share of a row's runs of its dominant class")
    ap.add_argument("--recogniser-accuracy", type=float, default=0.7)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    lines = [
        "# shop shelves: scripts/make_shelf_dataset.py --seed %d" % args.seed,
        "pgm-crf-dataset 1",
        "node_type product classes %s features width height depth" % " ".join(CLASSES),
        "edge_type next product product features gap height_diff",
    ]
    for s in range(args.stores):
        for _ in range(args.rows):
            nodes, edges = row(rng, args)
            lines.append("graph store-%02d" % s)
            for cls, size, _, conf in nodes:
                lines.append("node product %s %s confidence %s" % (
                    cls, " ".join("%.5f" % v for v in size), " ".join("%.5f" % c for c in conf)))
            for i, j, gap, dh in edges:
                lines.append("edge %d %d next %.5f %.5f" % (i, j, gap, dh))
    with open(args.out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
