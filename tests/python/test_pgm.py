"""The Python module pgm against brute force computed here with numpy."""
import itertools
import math
import os
import pathlib

import numpy as np
import pytest

import pgm

SOURCE_DIR = pathlib.Path(os.environ.get("CA_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


def random_model(seed, n=5, max_card=3, edges=None, triples=0, scale=1.0):
    """A model and its factors as (variables, table of shape (K_v...))."""
    rng = np.random.default_rng(seed)
    cards = [int(rng.integers(2, max_card + 1)) for _ in range(n)]
    if edges is None:
        edges = [(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < 0.6]
    factors = [([v], rng.normal(scale=scale, size=cards[v])) for v in range(n)]
    factors += [([i, j], rng.normal(scale=scale, size=(cards[i], cards[j]))) for i, j in edges]
    for _ in range(triples):
        scope = sorted(rng.choice(n, size=3, replace=False).tolist())
        factors.append((scope, rng.normal(scale=scale, size=[cards[v] for v in scope])))
    g = pgm.FactorGraph()
    for k in cards:
        g.add_variable(k)
    for scope, table in factors:
        g.add_factor(scope, table)
    return g, cards, factors


def joint_log(cards, factors):
    """The log-score of every assignment, an array of shape cards."""
    total = np.zeros(cards)
    for scope, table in factors:
        shape = [1] * len(cards)
        for v in scope:
            shape[v] = cards[v]
        # The table is indexed by its scope in scope order; sort the axes by
        # variable so that it broadcasts.
        order = np.argsort(scope)
        total = total + np.transpose(table, order).reshape(shape)
    return total


def exact(cards, factors, evidence=None):
    log_p = joint_log(cards, factors)
    if evidence:
        index = [slice(None)] * len(cards)
        mask = np.full(cards, -np.inf)
        for v, x in evidence.items():
            index[v] = x
        sel = tuple(slice(x, x + 1) if isinstance(x, int) else x for x in index)
        mask[sel] = 0.0
        log_p = log_p + mask
    top = log_p.max()
    log_z = top + math.log(np.exp(log_p - top).sum())
    p = np.exp(log_p - log_z)
    marginals = [p.sum(axis=tuple(a for a in range(len(cards)) if a != v)) for v in range(len(cards))]
    best = np.unravel_index(np.argmax(log_p), cards)
    return marginals, log_z, np.array(best), -log_p.max()


EXACT = ["brute-force", "junction-tree"]


@pytest.mark.parametrize("method", EXACT)
@pytest.mark.parametrize("seed", range(5))
def test_exact_methods_match_enumeration(method, seed):
    g, cards, factors = random_model(seed, triples=1)
    marginals, log_z, best, energy = exact(cards, factors)
    r = pgm.infer(g, task="MAR", method=method)
    assert r.log_z == pytest.approx(log_z, abs=1e-9)
    for got, want in zip(r.marginals, marginals):
        np.testing.assert_allclose(got, want, atol=1e-9)
    pr = pgm.infer(g, task="PR", method=method)
    assert pr.log_z == pytest.approx(log_z, abs=1e-9)
    m = pgm.infer(g, task="MAP", method=method)
    assert m.energy == pytest.approx(energy, abs=1e-9)
    assert g.energy(m.assignment.tolist()) == pytest.approx(energy, abs=1e-9)
    assert m.marginals is None and m.log_z is None


@pytest.mark.parametrize("method", EXACT + ["lbp"])
def test_evidence_gives_the_conditionals(method):
    g, cards, factors = random_model(7, edges=[(0, 1), (1, 2), (2, 3), (3, 4)])
    evidence = {1: 1, 3: 0}
    marginals, log_z, best, energy = exact(cards, factors, evidence)
    r = pgm.infer(g, method=method, evidence=evidence)
    assert r.log_z == pytest.approx(log_z, abs=1e-8)
    for got, want in zip(r.marginals, marginals):
        np.testing.assert_allclose(got, want, atol=1e-8)
    m = pgm.infer(g, task="MAP", method=method, evidence=evidence)
    assert m.assignment[1] == 1 and m.assignment[3] == 0
    assert m.energy == pytest.approx(energy, abs=1e-8)


@pytest.mark.parametrize("seed", range(3))
def test_lbp_and_trws_are_exact_on_a_tree(seed):
    tree = [(0, 1), (0, 2), (2, 3), (2, 4), (4, 5)]
    g, cards, factors = random_model(seed, n=6, edges=tree)
    marginals, log_z, best, energy = exact(cards, factors)
    r = pgm.infer(g, method="lbp", tol=1e-12)
    assert r.converged
    assert r.log_z == pytest.approx(log_z, abs=1e-8)
    for got, want in zip(r.marginals, marginals):
        np.testing.assert_allclose(got, want, atol=1e-8)
    for method in ("lbp", "trw-s"):
        m = pgm.infer(g, task="MAP", method=method)
        assert m.energy == pytest.approx(energy, abs=1e-8), method
    t = pgm.infer(g, task="MAP", method="trw-s")
    assert t.lower_bound == pytest.approx(energy, abs=1e-6)


def test_graph_cut_is_exact_on_binary_submodular_models():
    rng = np.random.default_rng(3)
    g = pgm.FactorGraph()
    n = 6
    for _ in range(n):
        g.add_variable(2)
    factors = []
    for v in range(n):
        factors.append(([v], rng.normal(size=2)))
    for i, j in [(0, 1), (1, 2), (2, 0), (2, 3), (3, 4), (4, 5), (5, 3)]:
        w = rng.uniform(0.1, 1.0)
        factors.append(([i, j], np.array([[w, 0.0], [0.0, w]])))  # attractive: submodular
    for scope, table in factors:
        g.add_factor(scope, table)
    _, _, _, energy = exact([2] * n, factors)
    m = pgm.infer(g, task="MAP", method="graph-cut")
    assert m.truncated_terms == 0
    assert m.energy == pytest.approx(energy, abs=1e-9)


@pytest.mark.parametrize("max_card", [2, 3])
def test_every_method_gives_sane_results(max_card):
    g, cards, factors = random_model(11, n=6, max_card=max_card)
    marginals, log_z, best, energy = exact(cards, factors)
    for info in pgm.methods():
        name = info["name"]
        if name == "graph-cut" and max_card > 2:
            with pytest.raises(pgm.ModelError, match="binary"):
                pgm.infer(g, task="MAP", method=name, non_submodular="truncate")
            continue
        if info["map"]:
            options = {"non_submodular": "truncate"} if name == "graph-cut" else {}
            m = pgm.infer(g, task="MAP", method=name, **options)
            assert m.assignment.dtype.kind == "i"
            assert len(m.assignment) == g.num_variables
            assert m.energy >= energy - 1e-9, name
            assert g.energy(m.assignment.tolist()) == pytest.approx(m.energy, abs=1e-9), name
            if m.lower_bound is not None:
                assert m.lower_bound <= energy + 1e-9, name
            assert m.iterations >= 0 and m.seconds >= 0
        if info["marginals"]:
            r = pgm.infer(g, task="MAR", method=name)
            assert len(r.marginals) == g.num_variables
            for v, b in enumerate(r.marginals):
                assert b.shape == (cards[v],)
                assert b.sum() == pytest.approx(1.0, abs=1e-9)
                assert (b >= 0).all()
            if name == "mean-field":
                assert r.log_z <= log_z + 1e-9
    gibbs = pgm.infer(g, method="gibbs", samples=20000, seed=5)
    for got, want in zip(gibbs.marginals, marginals):
        np.testing.assert_allclose(got, want, atol=0.05)


def test_methods_lists_the_registry():
    names = [m["name"] for m in pgm.methods()]
    assert {"brute-force", "junction-tree", "icm", "lbp", "trw-s", "gibbs", "mean-field"} <= set(names)
    lbp = next(m for m in pgm.methods() if m["name"] == "lbp")
    assert lbp["map"] and lbp["marginals"] and "damping" in lbp["options"]
    icm = next(m for m in pgm.methods() if m["name"] == "icm")
    assert icm["map"] and not icm["marginals"]


def test_methods_give_typed_options_whose_defaults_the_solver_accepts():
    g, cards, factors = random_model(3)
    kinds = {"integer": int, "real": float, "boolean": bool, "choice": str}
    for info in pgm.methods():
        caps = info["capabilities"]
        assert caps["map"] == info["map"] and caps["marginals"] == info["marginals"]
        assert caps["exact"] in ("no", "trees", "submodular", "always")
        for name, option in info["options"].items():
            assert option["name"] == name and option["help"]
            assert isinstance(option["default"], kinds[option["kind"]]), (info["name"], name)
            if option["kind"] == "choice":
                assert option["default"] in option["choices"]
            else:
                assert option["choices"] == []
        if caps["binary_only"]:
            continue
        # Every option set to its own default gives the result of no options.
        task = "MAR" if info["marginals"] else "MAP"
        defaults = {name: o["default"] for name, o in info["options"].items()}
        a = pgm.infer(g, task=task, method=info["name"])
        b = pgm.infer(g, task=task, method=info["name"], **defaults)
        if task == "MAP":
            assert list(a.assignment) == list(b.assignment)
        else:
            for x, y in zip(a.marginals, b.marginals):
                np.testing.assert_array_equal(x, y)
    lbp = next(m for m in pgm.methods() if m["name"] == "lbp")
    assert lbp["options"]["schedule"]["choices"] == ["parallel", "sequential", "residual"]
    assert lbp["options"]["max_iter"]["kind"] == "integer"
    assert lbp["capabilities"]["exact"] == "trees" and lbp["capabilities"]["log_z"]
    mean_field = next(m for m in pgm.methods() if m["name"] == "mean-field")
    assert mean_field["capabilities"]["log_z_bound"]


def test_options_are_passed_as_on_the_command_line():
    g, cards, factors = random_model(2)
    r = pgm.infer(g, method="lbp", max_iter=1)
    assert r.iterations == 1
    a = pgm.infer(g, method="gibbs", seed=3, samples=500, rao_blackwell=True)
    b = pgm.infer(g, method="gibbs", seed=3, samples=500, rao_blackwell=True)
    for x, y in zip(a.marginals, b.marginals):
        np.testing.assert_array_equal(x, y)


def test_infer_says_how_the_run_stopped():
    g, cards, factors = random_model(2)
    capped = pgm.infer(g, method="lbp", max_iter=1, tol=0)
    assert capped.stop_reason == "iteration-limit" and not capped.converged
    assert capped.iterations == 1
    # With tol=0 no iteration ends the run: the limit does, after the first.
    timed = pgm.infer(g, method="lbp", tol=0, max_seconds=1e-300)
    assert timed.stop_reason == "time-limit" and not timed.converged
    assert timed.iterations == 1
    exact = pgm.infer(g, method="junction-tree")
    assert exact.stop_reason == "exact" and exact.converged
    sampled = pgm.infer(g, method="gibbs", burn_in=2, samples=3)
    assert sampled.stop_reason == "completed" and sampled.iterations == 5 and not sampled.converged
    mf = next(m for m in pgm.methods() if m["name"] == "mean-field")
    assert mf["options"]["max_seconds"]["kind"] == "real"
    assert mf["options"]["max_seconds"]["default"] == 0
    with pytest.raises(Exception, match="max_seconds"):
        pgm.infer(g, method="lbp", max_seconds=-1)


def test_table_order_is_first_variable_fastest():
    g = pgm.FactorGraph()
    g.add_variable(2)
    g.add_variable(3)
    table = np.arange(6, dtype=float).reshape(2, 3)  # table[x0, x1]
    g.add_factor([0, 1], table)
    flat = pgm.FactorGraph()
    flat.add_variable(2)
    flat.add_variable(3)
    flat.add_factor([0, 1], table.flatten(order="F"))
    for x0, x1 in itertools.product(range(2), range(3)):
        assert g.log_score([x0, x1]) == table[x0, x1]
        assert flat.log_score([x0, x1]) == table[x0, x1]
    np.testing.assert_array_equal(g.factor_table(0), table)
    assert g.factor_variables(0) == [0, 1]


def test_read_and_write_round_trip(tmp_path):
    g = pgm.read_model(SOURCE_DIR / "data" / "models" / "potts_4x4.uai")
    assert g.num_variables == 16
    for ext in ("uai", "fg"):
        path = tmp_path / ("copy." + ext)
        pgm.write_model(g, str(path))
        h = pgm.read_model(path)
        assert h.num_variables == g.num_variables and h.cardinalities == g.cardinalities
        a = pgm.infer(g, method="junction-tree")
        b = pgm.infer(h, method="junction-tree")
        assert a.log_z == pytest.approx(b.log_z, abs=1e-9)
    graph, labels = pgm.read_model(tmp_path / "copy.fg", with_labels=True)
    assert list(labels) == list(range(16))


def test_evidence_file_is_read_as_a_dict(tmp_path):
    g = pgm.read_model(SOURCE_DIR / "data" / "models" / "potts_4x4.uai")
    path = tmp_path / "e.evid"
    path.write_text("2 0 1 5 2\n")
    assert pgm.read_evidence(path, g) == {0: 1, 5: 2}


def test_bad_input_raises_with_the_library_message(tmp_path):
    g, cards, factors = random_model(1)
    with pytest.raises(pgm.OptionsError, match="unknown inference method 'nope'"):
        pgm.infer(g, method="nope")
    with pytest.raises(pgm.OptionsError, match="unknown parameter 'bogus'"):
        pgm.infer(g, method="lbp", bogus=1)
    with pytest.raises(pgm.OptionsError, match="does not compute marginals"):
        pgm.infer(g, task="MAR", method="icm")
    with pytest.raises(ValueError, match="task"):
        pgm.infer(g, task="XYZ")
    with pytest.raises(ValueError, match="gibbs gives no estimate of log Z"):
        pgm.infer(g, task="PR", method="gibbs", samples=10)
    with pytest.raises(pgm.ModelError, match="shape"):
        g.add_factor([0, 1], np.zeros(1000))
    with pytest.raises(pgm.ModelError, match="variable 99 does not exist"):
        g.add_factor([0, 99], np.zeros(4))
    with pytest.raises(pgm.ModelError, match="variable -1 does not exist"):
        g.add_factor([-1], np.zeros((2, 2)))
    with pytest.raises(pgm.ModelError):
        pgm.infer(g, evidence={0: 17})
    with pytest.raises(pgm.ModelError):
        g.log_score([0])
    bad = tmp_path / "bad.uai"
    bad.write_text("MARKOV\n2\n2 x\n")
    with pytest.raises(pgm.FormatError, match="bad.uai"):
        pgm.read_model(bad)
    with pytest.raises(pgm.FormatError):
        pgm.read_model(tmp_path / "missing.fg")
    with pytest.raises(IndexError):
        g.cardinality(99)


def test_the_worked_example_of_the_docs_prints_what_they_show(capsys, monkeypatch):
    text = (SOURCE_DIR / "docs" / "pgm" / "python.md").read_text()
    section = text.split("## A worked example", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    shown = section.split("it prints\n\n```\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(SOURCE_DIR)
    exec(compile(code, "python.md", "exec"), {})
    assert capsys.readouterr().out == shown
