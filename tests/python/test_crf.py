"""The CRF side of the module pgm: datasets, training, prediction and
cross-validation, against brute force computed here from the model file's
weights and against the `pgm` program run on the same files."""
import itertools
import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import pgm

SOURCE_DIR = pathlib.Path(os.environ.get("CA_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
PGM_CLI = os.environ.get("PGM_CLI")

CLASSES = {"object": ["mug", "plate", "spoon"], "surface": ["table", "shelf"]}


def make_dataset(seed, two_types=False, groups=("kitchen", "office", "lab"), graphs_per_group=2, unlabelled=()):
    """Dataset text in the pgm-crf-dataset format (docs/pgm/training.md), and
    the labels written, per graph. Labels follow the features loosely so that
    training has something to learn."""
    rng = np.random.default_rng(seed)
    lines = ["# made by test_crf.py", "pgm-crf-dataset 1",
             "node_type object classes mug plate spoon features size flatness",
             "edge_type near object object features distance"]
    if two_types:
        lines.append("node_type surface classes table shelf features height")
        lines.append("edge_type on object surface features gap angle")
    labels = []
    count = 0
    for group in groups:
        for _ in range(graphs_per_group):
            lines.append("graph " + group)
            n = int(rng.integers(2, 5))
            types = ["object"] * n + (["surface"] if two_types else [])
            graph_labels = []
            for i, t in enumerate(types):
                k = len(CLASSES[t])
                c = int(rng.integers(0, k))
                graph_labels.append(c)
                name = "?" if (count, i) in unlabelled else CLASSES[t][c]
                if t == "object":
                    feats = [c - 1 + rng.normal(scale=0.8), (c == 1) + rng.normal(scale=0.8)]
                    conf = rng.dirichlet(np.ones(k) + 2 * (np.arange(k) == c))
                    tail = " confidence " + " ".join("%.4f" % x for x in conf) if rng.random() < 0.8 else ""
                else:
                    feats = [c + rng.normal(scale=0.5)]
                    tail = ""
                lines.append("node %s %s %s%s" % (t, name, " ".join("%.5f" % x for x in feats), tail))
            for i in range(n):
                for j in range(i + 1, n):
                    if rng.random() < 0.7:
                        a, b = (i, j) if rng.random() < 0.5 else (j, i)
                        lines.append("edge %d %d near %.4f" % (a, b, abs(rng.normal())))
            if two_types:
                for i in range(n):
                    if rng.random() < 0.6:
                        lines.append("edge %d %d on %.4f %.4f" % (i, n, rng.normal(), rng.normal()))
            labels.append(graph_labels)
            count += 1
    return "\n".join(lines) + "\n", labels


def parse_graphs(text):
    """The graphs of dataset text: per graph its nodes (type, features,
    confidence or None) and edges (first, second, type, features)."""
    graphs = []
    for raw in text.splitlines():
        tok = raw.split("#")[0].split()
        if not tok:
            continue
        if tok[0] == "graph":
            graphs.append({"nodes": [], "edges": []})
        elif tok[0] == "node":
            rest = tok[3:]
            conf = None
            if "confidence" in rest:
                at = rest.index("confidence")
                conf = [float(x) for x in rest[at + 1:]]
                rest = rest[:at]
            graphs[-1]["nodes"].append((tok[1], [float(x) for x in rest], conf))
        elif tok[0] == "edge":
            graphs[-1]["edges"].append((int(tok[1]), int(tok[2]), tok[3], [float(x) for x in tok[4:]]))
    return graphs


def effective(std, bias, raw):
    x = np.array(raw, dtype=float)
    if std is not None:
        x = (x - np.array(std["mean"])) / np.array(std["scale"])
    return np.append(x, 1.0) if bias else x


def log_scores(model_json, graph):
    """The log-score of every assignment of `graph` under the model file's
    weights (docs/pgm/crf.md, "Model"): a dict assignment -> score."""
    nts = {t["name"]: t for t in model_json["node_types"]}
    ets = {t["name"]: t for t in model_json["edge_types"]}
    unary = []
    for type_name, raw, conf in graph["nodes"]:
        t = nts[type_name]
        w = np.array(t["weights"])
        x = effective(t["standardization"], t["bias"], raw)
        if t["unary_mode"] == "confidence_features":
            # The K log-confidences join the features (0 without confidences).
            k = w.shape[0]
            logc = np.zeros(k) if conf is None else np.log(np.maximum(np.array(conf), t["confidence_floor"]))
            x = np.append(x, logc)
        s = w @ x
        if conf is not None and t["unary_mode"] == "confidence_scaled":
            s = np.array(conf) * s
        elif conf is not None and t["unary_mode"] == "confidence_prior":
            s = s + np.log(np.maximum(np.array(conf), t["confidence_floor"]))
        unary.append(s)
    pair = []
    for a, b, type_name, raw in graph["edges"]:
        if type_name not in ets:
            continue
        t = ets[type_name]
        g = effective(t["standardization"], t["bias"], raw)
        table = sum(np.array(entry["matrix"]) * g[f] for f, entry in enumerate(t["weights"]))
        pair.append((a, b, table))
    cards = [len(u) for u in unary]
    out = {}
    for y in itertools.product(*[range(k) for k in cards]):
        out[y] = sum(unary[i][y[i]] for i in range(len(y))) + sum(t[y[a], y[b]] for a, b, t in pair)
    return out


def brute_force(model_json, graph):
    """MAP labels, marginals per node and the MAP energy by enumeration."""
    scores = log_scores(model_json, graph)
    best = max(scores, key=scores.get)
    top = scores[best]
    z = sum(math.exp(s - top) for s in scores.values())
    n = len(best)
    marginals = [np.zeros(max(y[i] for y in scores) + 1) for i in range(n)]
    for y, s in scores.items():
        p = math.exp(s - top) / z
        for i in range(n):
            marginals[i][y[i]] += p
    return np.array(best), marginals, -top


@pytest.fixture(params=[False, True], ids=["one-type", "two-types"])
def files(request, tmp_path):
    text, labels = make_dataset(7, two_types=request.param)
    path = tmp_path / "data.crfd"
    path.write_text(text)
    return {"text": text, "labels": labels, "data": path, "dir": tmp_path, "two_types": request.param}


def trained(files, **options):
    options.setdefault("threads", 1)
    options.setdefault("l2", 0.01)  # edge weights are not zero: the context matters in the checks
    return pgm.train(pgm.read_dataset(files["data"]), **options)


def run_cli(*args):
    if not PGM_CLI:
        pytest.skip("PGM_CLI (the pgm program) is not set; ctest sets it")
    r = subprocess.run([PGM_CLI, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


def test_dataset_counts_labels_groups_and_types(files):
    ds = pgm.read_dataset(files["data"])
    graphs = parse_graphs(files["text"])
    assert ds.num_graphs == len(ds) == len(graphs) == 6
    np.testing.assert_array_equal(ds.node_counts, [len(g["nodes"]) for g in graphs])
    np.testing.assert_array_equal(ds.edge_counts, [len(g["edges"]) for g in graphs])
    assert ds.node_counts.dtype == np.int64
    for got, want in zip(ds.labels, files["labels"]):
        np.testing.assert_array_equal(got, want)
    assert ds.groups == ["kitchen"] * 2 + ["office"] * 2 + ["lab"] * 2
    assert [t["name"] for t in ds.node_types] == (["object", "surface"] if files["two_types"] else ["object"])
    assert ds.node_types[0]["classes"] == CLASSES["object"]
    assert ds.source == str(files["data"])


def test_unlabelled_nodes_read_as_minus_one(tmp_path):
    text, labels = make_dataset(3, unlabelled={(0, 0), (2, 1)})
    ds = pgm.parse_dataset(text)
    assert ds.labels[0][0] == -1 and ds.labels[2][1] == -1
    assert ds.labels[0][1] == labels[0][1]
    ds.save(tmp_path / "again.crfd")
    np.testing.assert_array_equal(pgm.read_dataset(tmp_path / "again.crfd").labels[2], ds.labels[2])


@pytest.mark.parametrize("method", ["junction-tree", "brute-force"])
def test_exact_predict_equals_enumeration_of_the_model_weights(files, method):
    model = trained(files)
    model.save(files["dir"] / "model.json")
    weights = json.loads((files["dir"] / "model.json").read_text())
    assert any(abs(x) > 1e-6 for t in weights["edge_types"] for e in t["weights"] for row in e["matrix"] for x in row)
    ds = pgm.read_dataset(files["data"])
    p = model.predict(ds, method=method)
    assert p.method == method and p.marginals_method == method
    for g, graph in enumerate(parse_graphs(files["text"])):
        best, marginals, energy = brute_force(weights, graph)
        np.testing.assert_array_equal(p.labels[g], best)
        assert p.labels[g].dtype == np.int64
        assert p.energies[g] == pytest.approx(energy, abs=1e-9)
        m = p.marginals[g]
        assert m.shape == (len(best), 3)
        for i, want in enumerate(marginals):
            np.testing.assert_allclose(m[i, :len(want)], want, atol=1e-9)
            assert np.all(np.isnan(m[i, len(want):]))  # a surface has 2 classes of the 3 columns
            assert np.nansum(m[i]) == pytest.approx(1.0, abs=1e-12)
        names = [CLASSES["object" if i < len(best) - files["two_types"] else "surface"][c] for i, c in enumerate(best)]
        assert p.class_names[g] == names


def test_map_methods_agree_with_enumeration_on_these_small_graphs(files):
    model = trained(files)
    model.save(files["dir"] / "model.json")
    weights = json.loads((files["dir"] / "model.json").read_text())
    ds = pgm.read_dataset(files["data"])
    graphs = parse_graphs(files["text"])
    p = model.predict(ds, method="trw-s", max_iter=200)
    assert p.marginals is None and p.marginals_method is None
    for g, graph in enumerate(graphs):
        best, _, energy = brute_force(weights, graph)
        # TRW-S is exact on trees; on the others its energy is never below the optimum.
        assert p.energies[g] >= energy - 1e-9
    lbp = model.predict(ds, method="icm", marginals="lbp")
    assert lbp.marginals_method == "lbp"
    for m in lbp.marginals:
        assert np.allclose(np.nansum(m, axis=1), 1.0)


def test_factor_graph_of_a_scene_runs_through_infer(files):
    model = trained(files)
    model.save(files["dir"] / "model.json")
    weights = json.loads((files["dir"] / "model.json").read_text())
    ds = pgm.read_dataset(files["data"])
    graph = parse_graphs(files["text"])[3]
    fg = model.factor_graph(ds, 3)
    assert fg.num_variables == len(graph["nodes"])
    best, marginals, energy = brute_force(weights, graph)
    r = pgm.infer(fg, task="MAR", method="junction-tree")
    for got, want in zip(r.marginals, marginals):
        np.testing.assert_allclose(got, want, atol=1e-9)
    m = pgm.infer(fg, task="MAP", method="brute-force")
    np.testing.assert_array_equal(m.assignment, best)
    with pytest.raises(IndexError):
        model.factor_graph(ds, 6)


def test_train_save_load_predict_round_trip_is_identical(files):
    ds = pgm.read_dataset(files["data"])
    model = pgm.train(ds, threads=1)  # strengths chosen by inner cross-validation
    assert model.training["selection"] is not None
    path = files["dir"] / "round.json"
    model.save(path)
    for loaded in (pgm.load_model(path), pgm.CrfModel.load(path)):
        assert loaded == model
        np.testing.assert_array_equal(loaded.parameters, model.parameters)
        assert loaded.training == model.training
        for method in ("icm", "junction-tree"):
            a, b = model.predict(ds, method=method), loaded.predict(ds, method=method)
            for x, y in zip(a.labels, b.labels):
                np.testing.assert_array_equal(x, y)
            np.testing.assert_array_equal(a.energies, b.energies)
            if a.marginals is not None:
                for x, y in zip(a.marginals, b.marginals):
                    np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("flags,options", [
    (["--l2", "0.01"], {"l2": 0.01}),
    ([], {}),
    (["--ties", "full", "--bias-tie", "full", "--no-node-bias", "--unary-mode", "linear"],
     {"ties": "full", "bias_tie": "full", "node_bias": False, "unary_mode": "linear"}),
    (["--l2-edge", "auto", "--select-ties", "full,potts/symmetric", "--l2-grid-node", "0.01,1"],
     {"l2_edge": "auto", "select_ties": ["full", "potts/symmetric"], "l2_grid_node": [0.01, 1]}),
    (["--select-rule", "one-se"], {"select_rule": "one-se"}),
    (["--select-rule", "prefer-default", "--select-default", "0.01,0.1"],
     {"select_rule": "prefer-default", "select_default": [0.01, 0.1]}),
    (["--select-score", "log-loss", "--select-marginals", "junction-tree"],
     {"select_score": "log-loss", "select_marginals": "junction-tree"}),
])
def test_train_gives_the_model_of_the_program(files, flags, options):
    cli_model = files["dir"] / "cli.json"
    run_cli("train", files["data"], "--out", cli_model, "--threads", "1", "--quiet", *flags)
    model = pgm.train(pgm.read_dataset(files["data"]), threads=1, **options)
    cli = pgm.load_model(cli_model)
    assert cli == model
    ours, theirs = model.training, cli.training
    for key in ("seconds",):
        ours.pop(key), theirs.pop(key)
    if ours["selection"]:
        ours["selection"].pop("seconds", None), theirs["selection"].pop("seconds", None)
    assert ours == theirs


@pytest.mark.parametrize("rule,score", [("best", "accuracy"), ("one-se", "accuracy"), ("paired-se", "accuracy"),
                                        ("prefer-default", "accuracy"), ("best", "log-loss"), ("one-se", "log-loss"),
                                        ("prefer-default", "log-loss")])
def test_the_selection_keeps_each_folds_counts_and_picks_by_its_rule(files, rule, score):
    model = pgm.train(pgm.read_dataset(files["data"]), threads=1, select_rule=rule, select_score=score)
    sel = model.training["selection"]
    assert sel["rule"] == rule and sel["score"] == score and sel["default_strengths"] == (0.001, 1.0)
    assert sel["marginal_solver"] == ("lbp" if score == "log-loss" else "")
    cands = sel["candidates"]

    def fold_scores(c):  # higher is better
        if score == "accuracy":
            return np.array(c["fold_correct"]) / np.array(c["fold_total"])
        return -np.array(c["fold_log_loss_sum"]) / np.array(c["fold_total"])

    for c in cands:
        assert len(c["fold_correct"]) == len(c["fold_total"]) == sel["folds"]
        assert sum(c["fold_correct"]) == c["correct"] and sum(c["fold_total"]) == c["total"]
        if score == "log-loss":
            assert c["log_loss"] == pytest.approx(sum(c["fold_log_loss_sum"]) / c["total"], rel=1e-12)
            c["score"] = -c["log_loss"]
        else:
            assert c["fold_log_loss_sum"] == [] and c["log_loss"] == 0
            c["score"] = c["accuracy"]
        f = fold_scores(c)
        assert c["standard_error"] == pytest.approx(np.std(f, ddof=1) / np.sqrt(len(f)), abs=1e-12)

    def strength(c):  # larger regularises more; "no edges" most
        return (np.inf if c["l2_edge"] == "no edges" else c["l2_edge"], c["l2_node"])

    def pick(pool):
        best = max(pool, key=lambda c: (c["score"], strength(c)))
        if rule == "best":
            return best
        if rule == "prefer-default":
            local = all(c["l2_edge"] == "no edges" for c in pool)
            at = [c for c in pool if (c["l2_node"] == 0.001 if local else c["l2_edge"] == 1.0)]
            if not at:
                return best
            default = max(at, key=lambda c: (c["score"], strength(c)))
            return best if best["score"] - default["score"] > best["standard_error"] else default
        if rule == "one-se":
            band = [c for c in pool if c["score"] >= best["score"] - best["standard_error"]]
        else:
            band = []
            for c in pool:
                d = fold_scores(best) - fold_scores(c)
                if d.mean() <= np.std(d, ddof=1) / np.sqrt(len(d)) + 1e-15:
                    band.append(c)
        return max(band, key=lambda c: (strength(c), c["score"]))

    # One unary mode per local step (auto has two), then the step-2 pool.
    local = [c for c in cands if c["l2_edge"] == "no edges"]
    edges = [c for c in cands if c["l2_edge"] != "no edges"]
    picks = []
    for name in dict.fromkeys(c["variant"] for c in local):
        group = [c for c in local if c["variant"] == name]
        picks.append(pick(group))
        mode = name.split(":")[0]
        for c in edges:
            if c["variant"].startswith(mode + ":"):
                assert c["l2_node"] == picks[-1]["l2_node"]
    assert cands[sel["chosen"]] is pick(picks + edges)


@pytest.mark.parametrize("method,marginals", [("icm", None), ("junction-tree", None), ("icm", "lbp"),
                                              ("trw-s", "none")])
def test_predict_gives_the_classes_and_marginals_of_the_program(files, method, marginals):
    model = trained(files)
    path = files["dir"] / "m.json"
    model.save(path)
    args = ["predict", path, files["data"], "--method", method, "--out", files["dir"] / "p.json"]
    if marginals:
        args += ["--marginals", marginals]
    run_cli(*args)
    doc = json.loads((files["dir"] / "p.json").read_text())
    p = model.predict(pgm.read_dataset(files["data"]), method=method, marginals=marginals)
    assert doc["method"] == p.method and doc["marginals_method"] == p.marginals_method
    for g, jg in enumerate(doc["graphs"]):
        assert [n["class"] for n in jg["nodes"]] == p.class_names[g]
        assert jg["energy"] == p.energies[g]
        for i, n in enumerate(jg["nodes"]):
            if p.marginals is None:
                assert n["marginals"] is None
            else:
                assert list(n["marginals"].values()) == list(p.marginals[g][i, :len(n["marginals"])])


@pytest.mark.parametrize("flags,options", [
    (["--methods", "icm,junction-tree"], {"methods": ["icm", "junction-tree"]}),
    (["--method", "trw-s", "--l2", "0.1", "--param", "max_iter=30"],
     {"methods": "trw-s", "l2": 0.1, "param": ["max_iter=30"]}),
    (["--unary-only", "--no-node-bias", "--folds", "2"], {"unary_only": True, "node_bias": False, "folds": 2}),
])
def test_crossval_gives_the_folds_and_totals_of_the_program(files, flags, options):
    out = files["dir"] / "cv.json"
    run_cli("crossval", files["data"], "--threads", "1", "--quiet", "--json", out, *flags)
    doc = json.loads(out.read_text())
    r = pgm.crossval(pgm.read_dataset(files["data"]), threads=1, **options)
    assert [m.method for m in r.methods] == [m["method"] for m in doc["methods"]]
    for ours, theirs in zip(r.methods, doc["methods"]):
        assert (ours.correct, ours.total, ours.accuracy) == (theirs["correct"], theirs["nodes_scored"],
                                                             theirs["accuracy"])
        assert ours.mean_energy == pytest.approx(theirs["mean_energy"], abs=1e-12)
    assert (r.correct, r.total) == (doc["methods"][0]["correct"], doc["methods"][0]["nodes_scored"])
    assert len(r.folds) == len(doc["folds"]) == doc["groups"]
    for f, jf in zip(r.folds, doc["folds"]):
        assert f.test_group == jf["test_group"]
        assert (len(f.train_graphs), len(f.test_graphs)) == (jf["train_graphs"], jf["test_graphs"])
        assert f.l2_node == jf["l2_node"] and f.l2_edge == jf["l2_edge"]
        assert [m.correct for m in f.methods] == [m["correct"] for m in jf["methods"]]
        assert f.accuracy == jf["methods"][0]["accuracy"]
    # The total is the sum of the folds.
    assert r.correct == sum(f.correct for f in r.folds) and r.total == sum(f.total for f in r.folds)


def test_crossval_folds_are_leave_one_group_out_by_default(files):
    r = pgm.crossval(pgm.read_dataset(files["data"]), threads=1, l2=0.1)
    assert r.scheme == "leave-one-group-out"
    assert [f.test_group for f in r.folds] == ["kitchen", "office", "lab"]
    assert [f.test_graphs for f in r.folds] == [[0, 1], [2, 3], [4, 5]]
    assert r.total == sum(len(files["labels"][g]) for g in range(6))


def test_errors_are_exceptions_with_the_message(files, tmp_path):
    ds = pgm.read_dataset(files["data"])
    with pytest.raises(pgm.OptionsError, match="unknown option 'l2_nodes'"):
        pgm.train(ds, l2_nodes=1)
    with pytest.raises(pgm.OptionsError, match="option 'inner_folds': expected an integer"):
        pgm.train(ds, inner_folds="3")
    with pytest.raises(pgm.OptionsError, match="inner_folds"):
        pgm.train(ds, inner_folds=1)
    with pytest.raises(pgm.OptionsError, match="l2_node"):
        pgm.train(ds, l2_node=-1.0)
    with pytest.raises(pgm.OptionsError, match="unknown unary mode 'quadratic' \\(expected auto, linear"):
        pgm.train(ds, unary_mode="quadratic")
    with pytest.raises(ValueError, match="no edge type has that feature"):
        pgm.train(ds, tie=["nosuch=full"])
    model = trained(files)
    with pytest.raises(pgm.OptionsError, match="unknown inference method 'nope'"):
        model.predict(ds, method="nope")
    with pytest.raises(ValueError, match="is not one of the methods run"):
        model.predict(ds, method="icm", param=["trw-s:max_iter=5"])
    bad = tmp_path / "bad.crfd"
    bad.write_text("pgm-crf-dataset 1\nnode_type o classes a b features x\ngraph g\nnode o a 1 2\n")
    with pytest.raises(pgm.FormatError, match=r"bad\.crfd:4: node has 2 features"):
        pgm.read_dataset(bad)
    with pytest.raises(pgm.FormatError, match="missing"):
        pgm.read_dataset(tmp_path / "missing.crfd")
    one_group = pgm.parse_dataset(make_dataset(2, groups=("only",))[0], "one.crfd")
    with pytest.raises(ValueError, match="one.crfd: cross-validation needs at least two groups, found 1"):
        pgm.crossval(one_group, l2=0.1)
    unlabelled = pgm.parse_dataset(make_dataset(2, unlabelled={(1, 0)})[0], "u.crfd")
    with pytest.raises(pgm.ModelError, match=r"has no class \('\?'\)"):
        pgm.train(unlabelled, l2=0.1)
    # Prediction takes unlabelled nodes.
    assert len(model.predict(unlabelled).labels) == 6


def test_the_worked_example_of_the_docs_prints_what_they_show(monkeypatch, capsys, tmp_path):
    text = (SOURCE_DIR / "docs" / "pgm" / "python.md").read_text()
    section = text.split("## CRFs", 1)[1].split("### A worked example", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    shown = section.split("it prints\n\n```\n", 1)[1].split("```", 1)[0]
    code = code.replace("/tmp/tiny-model.json", str(tmp_path / "tiny-model.json"))
    monkeypatch.chdir(SOURCE_DIR)
    exec(compile(code, "python.md", "exec"), {})
    assert capsys.readouterr().out == shown


def share_of_a_counting_thread(run):
    """The counting a Python thread does while `run()` runs in this one,
    against what it does alone: about 1 when `run` releases the GIL, about 0
    when it holds it."""
    import threading
    import time
    stop = threading.Event()
    box = [0]

    def count():
        while not stop.is_set():
            box[0] += 1

    counter = threading.Thread(target=count)
    counter.start()
    try:
        c0, t0 = box[0], time.perf_counter()
        time.sleep(0.1)
        rate = (box[0] - c0) / (time.perf_counter() - t0)
        c0, t0 = box[0], time.perf_counter()
        run()
        done = (box[0] - c0, time.perf_counter() - t0)
    finally:
        stop.set()
        counter.join()
    return done[0] / (rate * done[1]), done[1]


@pytest.mark.parametrize("call", ["train", "crossval"])
def test_training_and_crossval_release_the_gil(call):
    text, _ = make_dataset(5, groups=["g%d" % i for i in range(8)], graphs_per_group=60)
    ds = pgm.parse_dataset(text)

    def repeated():
        # The calls are repeated for a quarter of a second at least, so that
        # the share is measured over many switch intervals on a fast machine
        # as on a slow one.
        import time
        start = time.perf_counter()
        while time.perf_counter() - start < 0.25:
            getattr(pgm, call)(ds, threads=1)

    share, seconds = share_of_a_counting_thread(repeated)
    assert seconds >= 0.25
    # Holding the GIL, the counter could run only at the ends of the call
    # (about one switch interval, 5 ms: a share of a few per cent).
    assert share > 0.15


def dataset_from_arrays(text):
    """The dataset of `text` built through pgm.Dataset and add_graph, from the
    graphs parse_graphs reads (arrays, not the dataset reader)."""
    node_types, edge_types = [], []
    for raw in text.splitlines():
        tok = raw.split()
        if tok and tok[0] == "node_type":
            at = tok.index("features")
            node_types.append({"name": tok[1], "classes": tok[3:at], "features": tok[at + 1:]})
        elif tok and tok[0] == "edge_type":
            edge_types.append({"name": tok[1], "first": tok[2], "second": tok[3], "features": tok[5:]})
    type_index = {t["name"]: i for i, t in enumerate(node_types)}
    edge_index = {t["name"]: i for i, t in enumerate(edge_types)}
    groups = [raw.split()[1] for raw in text.splitlines() if raw.startswith("graph ")]
    labels = pgm.parse_dataset(text).labels
    ds = pgm.Dataset(node_types, edge_types)
    for g, graph in enumerate(parse_graphs(text)):
        nodes, edges = graph["nodes"], graph["edges"]
        index = ds.add_graph(
            node_types=np.array([type_index[t] for t, _, _ in nodes]),
            node_features=[np.array(f) for _, f, _ in nodes],
            edges=np.array([(a, b) for a, b, _, _ in edges], dtype=np.int64).reshape(-1, 2),
            edge_types=[edge_index[t] for _, _, t, _ in edges],
            edge_features=[np.array(f) for _, _, _, f in edges],
            labels=labels[g], group=groups[g],
            confidences=[np.array(c if c is not None else []) for _, _, c in nodes])
        assert index == g
    return ds


def test_a_dataset_built_from_arrays_is_the_dataset_of_the_file(files, tmp_path):
    ds = dataset_from_arrays(files["text"])
    ds.save(tmp_path / "arrays.crfd")
    pgm.read_dataset(files["data"]).save(tmp_path / "file.crfd")
    assert (tmp_path / "arrays.crfd").read_text() == (tmp_path / "file.crfd").read_text()
    assert ds.num_graphs == 6 and ds.source == "<dataset>"
    # Trained on either, the model is the same.
    assert trained(files) == pgm.train(ds, threads=1, l2=0.01)


def test_a_dataset_from_arrays_takes_a_2d_feature_array_and_no_labels():
    ds = pgm.Dataset([{"name": "o", "classes": ["a", "b"], "features": ["x", "y"]}],
                     [{"name": "near", "first": "o", "second": 0, "features": ["d"]}])
    ds.add_graph([0, 0, 0], np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]), edges=np.array([[0, 1], [2, 1]]),
                 edge_features=np.array([[0.5], [0.25]]), group="g1")
    np.testing.assert_array_equal(ds.labels[0], [-1, -1, -1])
    np.testing.assert_array_equal(ds.edge_counts, [2])
    assert ds.edge_types[0]["second"] == "o"


def test_a_dataset_from_arrays_rejects_what_the_reader_rejects():
    ds = pgm.Dataset([{"name": "o", "classes": ["a", "b"], "features": ["x"]},
                      {"name": "s", "classes": ["t"], "features": []}],
                     [{"name": "near", "first": "o", "second": "o", "features": ["d"]},
                      {"name": "on", "first": "o", "second": "s", "features": []}])
    cases = [
        (dict(node_types=[0], node_features=[[1.0, 2.0]]), "node 0 has 2 features, node type 'o' declares 1"),
        (dict(node_types=[2], node_features=[[]]), r"node_types: index 2 out of range \[0, 2\)"),
        (dict(node_types=[0], node_features=[[1.0]], labels=[2]), r"node 0: label 2 out of range \[0, 2\)"),
        (dict(node_types=[0, 0], node_features=[[1.0], [2.0]], labels=[0]), "1 labels for 2 nodes"),
        (dict(node_types=[0, 0], node_features=[[1.0], [2.0]], edges=[[0, 1]], edge_features=[[1.0]]),
         "edge_types is needed"),
        (dict(node_types=[0, 1], node_features=[[1.0], []], edges=[[0, 1]], edge_types=[0], edge_features=[[1.0]]),
         "endpoint node types do not match edge type 'near'"),
        (dict(node_types=[0, 0], node_features=[[1.0], [2.0]], edges=[[0, 0]], edge_types=[0],
              edge_features=[[1.0]]), "from node 0 to itself"),
        (dict(node_types=[0, 0], node_features=[[1.0], [2.0]], edges=[[0, 5]], edge_types=[0],
              edge_features=[[1.0]]), "endpoint out of range"),
        (dict(node_types=[0], node_features=[[float("nan")]]), "not finite"),
        (dict(node_types=[0], node_features=[[1.0]], confidences=[[0.5, -0.5]]), "negative confidence"),
        (dict(node_types=[0], node_features=[[1.0]], confidences=[[1.0]]), "1 confidences, node type 'o' has 2"),
        (dict(node_types=[0.5], node_features=[[1.0]]), "expected integers"),
        (dict(node_types=[0], node_features=[[1.0]], group="two words"), "non-empty word"),
    ]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            ds.add_graph(**kwargs)
    assert ds.num_graphs == 0
    with pytest.raises(ValueError, match="class 'a' listed twice"):
        pgm.Dataset([{"name": "o", "classes": ["a", "a"], "features": []}])
    with pytest.raises(ValueError, match="unknown node type 'x'"):
        pgm.Dataset([{"name": "o", "classes": ["a"]}], [{"name": "e", "first": "o", "second": "x"}])
    with pytest.raises(ValueError, match="at least one node type"):
        pgm.Dataset([])


@pytest.mark.parametrize("methods", ["icm", ["icm", "junction-tree"]])
def test_evaluate_scores_the_labels_predict_gives_as_the_program_does(files, methods):
    model = trained(files)
    ds = pgm.read_dataset(files["data"])
    scores = pgm.evaluate(model, ds, methods=methods)
    names = [methods] if isinstance(methods, str) else methods
    assert [s.method for s in scores] == names
    for s in scores:
        p = model.predict(ds, method=s.method)
        correct = sum(int(np.sum(got == want)) for got, want in zip(p.labels, ds.labels))
        assert (s.correct, s.total, s.graphs) == (correct, sum(ds.node_counts), 6)
        assert s.accuracy == pytest.approx(correct / s.total)
        assert s.mean_energy == pytest.approx(np.mean(p.energies))
    assert [(s.correct, s.total) for s in model.evaluate(ds, methods=methods)] == [(s.correct, s.total)
                                                                                  for s in scores]
    path = files["dir"] / "m.json"
    model.save(path)
    run_cli("evaluate", path, files["data"], "--methods", ",".join(names), "--json", files["dir"] / "e.json")
    doc = json.loads((files["dir"] / "e.json").read_text())
    assert [(m["method"], m["correct"], m["nodes_scored"]) for m in doc["methods"]] == [(s.method, s.correct, s.total)
                                                                                      for s in scores]


def test_the_arrays_example_of_the_docs_builds_its_graph():
    text = (SOURCE_DIR / "docs" / "pgm" / "python.md").read_text()
    section = text.split("**A dataset from arrays.**", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    scope = {}
    exec(compile(code, "python.md", "exec"), scope)
    ds = scope["ds"]
    assert ds.num_graphs == 1 and ds.groups == ["kitchen"]
    np.testing.assert_array_equal(ds.labels[0], [0, 1, 0])
    np.testing.assert_array_equal(ds.edge_counts, [2])
