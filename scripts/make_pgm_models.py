#!/usr/bin/env python3
"""Writes the small demo models of data/models/ (deterministic; stdlib only).

  potts_4x4.uai  4x4 grid, 3 labels, random unaries, Potts couplings.
  scene_crf.uai  a scene-graph-like CRF: 20 objects on a table, 9 classes,
                 unaries from noisy detector confidences, pairwise class
                 co-occurrence potentials on the 60 closest object pairs.

Run from the repository root: python3 scripts/make_pgm_models.py
"""
import math
import os
import random

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "models")


def fmt(x):
    return "%.6g" % x


def write_uai(path, cards, factors):
    """factors: list of (scope, table) with the table in UAI order (last
    scope variable changes fastest)."""
    with open(path, "w") as f:
        f.write("MARKOV\n%d\n%s\n%d\n" % (len(cards), " ".join(map(str, cards)), len(factors)))
        for scope, _ in factors:
            f.write("%d %s\n" % (len(scope), " ".join(map(str, scope))))
        for scope, table in factors:
            row = cards[scope[-1]]
            f.write("\n%d\n" % len(table))
            for k in range(0, len(table), row):
                f.write(" ".join(fmt(x) for x in table[k:k + row]) + "\n")


def potts(rng):
    n, k, beta = 4, 3, 0.8
    cards = [k] * (n * n)
    factors = []
    for v in range(n * n):
        factors.append(([v], [math.exp(rng.gauss(0.0, 0.7)) for _ in range(k)]))
    for r in range(n):
        for c in range(n):
            v = r * n + c
            for u in ([v + 1] if c + 1 < n else []) + ([v + n] if r + 1 < n else []):
                factors.append(([v, u], [math.exp(beta) if a == b else 1.0
                                         for a in range(k) for b in range(k)]))
    write_uai(os.path.join(OUT, "potts_4x4.uai"), cards, factors)


def scene(rng):
    classes = 9  # e.g. cup, mug, bowl, plate, spoon, fork, knife, bottle, book
    n = 20
    truth = [rng.randrange(classes) for _ in range(n)]
    pos = [(rng.uniform(0.0, 1.6), rng.uniform(0.0, 0.8)) for _ in range(n)]
    # Co-occurrence compatibility: a random symmetric matrix with a few strong
    # affinities, which the true labels of neighbouring objects tend to follow.
    compat = [[0.0] * classes for _ in range(classes)]
    for a in range(classes):
        for b in range(a, classes):
            compat[a][b] = compat[b][a] = rng.gauss(0.0, 0.4)
    for a in range(classes):
        compat[a][(a + 1) % classes] = compat[(a + 1) % classes][a] = 0.9
    factors = []
    for v in range(n):
        conf = [0.05 + rng.random() * 0.3 for _ in range(classes)]
        if rng.random() < 0.75:  # the detector usually favours the true class
            conf[truth[v]] += 1.0 + rng.random()
        s = sum(conf)
        factors.append(([v], [c / s for c in conf]))
    pairs = sorted((math.dist(pos[i], pos[j]), i, j) for i in range(n) for j in range(i + 1, n))
    for _, i, j in pairs[:60]:
        factors.append(([i, j], [math.exp(compat[a][b]) for a in range(classes) for b in range(classes)]))
    write_uai(os.path.join(OUT, "scene_crf.uai"), [classes] * n, factors)


def main():
    os.makedirs(OUT, exist_ok=True)
    potts(random.Random(4))
    scene(random.Random(7))


if __name__ == "__main__":
    main()
