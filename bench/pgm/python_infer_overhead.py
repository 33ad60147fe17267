"""Call overhead of pgm.infer against the same C++ solve.

On a scene-graph-sized model (20 variables, K = 10, 80 random edges, N(0, 1)
log-potentials: the model of bench_models.hpp's random_graph, drawn here with
numpy), times `pgm.infer(graph, task, method)` from Python and the C++ call it
makes (pgm::solve_task on the same graph, timed in C++ by
pgm._time_solve_task), and prints the difference per call.

    PYTHONPATH=build/python python3 bench/pgm/python_infer_overhead.py

Each figure is the best of --rounds rounds of --calls calls (the least
disturbed round), in microseconds per call.
"""
import argparse
import time

import numpy as np

import pgm


def scene_graph(n=20, k=10, edges=80, seed=2027):
    rng = np.random.default_rng(seed)
    g = pgm.FactorGraph()
    for _ in range(n):
        g.add_variable(k)
    for v in range(n):
        g.add_factor([v], rng.normal(size=k))
    perm = rng.permutation(n)
    used = set()
    for a, b in zip(perm[:-1], perm[1:]):  # a spanning chain first: connected
        used.add((min(a, b), max(a, b)))
    while len(used) < edges:
        a, b = rng.integers(0, n, size=2)
        if a != b:
            used.add((min(a, b), max(a, b)))
    for a, b in sorted(used):
        g.add_factor([int(a), int(b)], rng.normal(size=(k, k)))
    return g


def best_per_call(fn, calls, rounds):
    best = float("inf")
    for _ in range(rounds):
        t0 = time.perf_counter()
        fn(calls)
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=20)
    args = ap.parse_args()
    g = scene_graph()
    # Fast solves, so that the overhead is not lost in the solve's own
    # variation: ICM (MAP: one numpy assignment back), one sweep of loopy BP
    # (MAR: a list of 20 numpy marginals back), and one TRW-S iteration (MAP
    # with a lower bound), the last two through keyword options.
    cases = [("MAP", "icm", {}), ("MAR", "lbp", {"max_iter": 1}), ("MAP", "trw-s", {"max_iter": 1})]
    print("model: %d variables, K = 10, %d factors (%d edges)" % (g.num_variables, g.num_factors,
                                                                   g.num_factors - g.num_variables))
    print("%-5s %-11s %12s %12s %12s" % ("task", "method", "python [us]", "c++ [us]", "overhead [us]"))
    for task, method, options in cases:
        def py_loop(calls):
            for _ in range(calls):
                pgm.infer(g, task, method, **options)

        def cpp_loop(calls):
            pgm._time_solve_task(g, task, method, calls, **options)

        # Warm both up once.
        py_loop(10)
        cpp_loop(10)
        # Interleave so that both see the same machine state.
        py = cpp = float("inf")
        for _ in range(args.rounds):
            py = min(py, best_per_call(py_loop, args.calls, 1))
            cpp = min(cpp, best_per_call(cpp_loop, args.calls, 1))
        print("%-5s %-11s %12.2f %12.2f %12.2f" % (task, method, py * 1e6, cpp * 1e6, (py - cpp) * 1e6))


if __name__ == "__main__":
    main()
