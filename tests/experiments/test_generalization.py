"""Cross-building protocols, their scores and the furnished-map loader."""

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import Pipeline, make_pipeline
from sklearn.preprocessing import StandardScaler

from sklearn_gvgplace import ConfidenceTreeFuser, MultiLayerGVGTransformer
from sklearn_gvgplace.baselines import LabeledOnlyClassifier
from sklearn_gvgplace.datasets import (
    load_labeled_grid,
    make_office_building,
    paper_train_maps,
)
from sklearn_gvgplace.experiments import (
    PROTOCOL_NAMES,
    format_protocol_tables,
    load_real_maps,
    make_protocols,
    protocol_estimators,
    run_protocols,
    score_map,
    summarize_protocols,
    to_label_space,
)

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
needs_data = pytest.mark.skipif(not DATA.is_dir(), reason="no ../shared/data")


# ------------------------------------------------------------------ score_map
def test_score_map_hand_computed():
    y = np.array([1, 1, 1, 1, 3, 3, 2, -1, -1])
    p = np.array([1, 1, 3, 1, 3, 1, 2, 2, 2])
    s = score_map(y, p, train_labels=[1, 1, 3, 3, -1], classes=[1, 2, 3])
    assert s["n"] == 7
    assert s["accuracy"] == pytest.approx(5 / 7)
    assert s["recall"] == {1: 0.75, 2: 1.0, 3: 0.5}
    assert s["balanced_accuracy"] == pytest.approx((0.75 + 1 + 0.5) / 3)
    assert s["majority"] == pytest.approx(4 / 7)
    # Training draws 1 and 3 at 1/2 each; class 2 is never drawn.
    assert s["stratified"] == pytest.approx(0.5 * 4 / 7 + 0.5 * 2 / 7)
    assert s["ceiling"] == pytest.approx(6 / 7)
    assert s["confusion"] == [[3, 0, 1], [0, 1, 0], [1, 0, 1]]


def test_score_map_errors():
    with pytest.raises(ValueError, match="shape"):
        score_map([1, 2], [1])
    with pytest.raises(ValueError, match="no labelled row"):
        score_map([-1, -1], [1, 2])


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.integers(1, 3), min_size=1, max_size=60),
    st.randoms(use_true_random=False),
)
def test_score_map_invariants(labels, rnd):
    y = np.array(labels)
    p = np.array([rnd.choice([1, 2, 3]) for _ in labels])
    s = score_map(y, p)
    assert 0 <= s["accuracy"] <= 1 and 0 <= s["balanced_accuracy"] <= 1
    # The majority rate is the best constant answer; stratified never beats it.
    for c in (1, 2, 3):
        assert np.mean(y == c) <= s["majority"] + 1e-12
    assert s["stratified"] <= s["majority"] + 1e-12
    assert sum(map(sum, s["confusion"])) == len(y)
    assert score_map(y, y)["accuracy"] == 1.0


# --------------------------------------------------------------- protocols
def test_make_protocols_folds_never_test_on_training_maps():
    names = [f"Freiburg/seq{i}" for i in (1, 2)] + [
        f"Saarbrucken/seq{i}" for i in (1, 2, 3)
    ]
    names += ["intel", "Fr52", "Fr52-furnished", "Fr101"]
    protocols = make_protocols(names)
    assert [p.name for p in protocols] == list(PROTOCOL_NAMES)
    for p in protocols:
        for fold in p.folds:
            assert not set(fold.train) & set(fold.test)
            # The furnished version of a test building is not in training either.
            bases = {t.split("-")[0] for t in fold.test}
            assert not bases & set(fold.train)
    loso = protocols[2]
    assert len(loso.folds) == 5 and all(len(f.test) == 1 for f in loso.folds)
    lobo = protocols[3]
    assert [f.test for f in lobo.folds] == [
        ["intel"],
        ["Fr52", "Fr52-furnished"],
        ["Fr101"],
    ]
    assert {f.label_space for f in protocols[4].folds} == {"paper", "mozos"}


def test_make_protocols_without_real_labels_moves_training_maps_to_unlabelled():
    names = ["Freiburg/seq1", "Saarbrucken/seq1", "Saarbrucken/seq2"]
    names += ["intel", "Fr52", "Fr101", "Fr101-furnished"]
    labelled = make_protocols(names)
    unlabelled = make_protocols(names, real_labels=False)
    assert [p.name for p in unlabelled] == [p.name for p in labelled]
    for p, q in zip(labelled, unlabelled):
        for before, after in zip(p.folds, q.folds, strict=True):
            assert after.train == []
            assert after.test == before.test
            assert after.label_space == before.label_space
            # No map is lost: the labelled ones now take part unlabelled.
            assert sorted(after.unlabelled) == sorted(before.unlabelled + before.train)


def test_make_protocols_skips_what_the_maps_do_not_allow():
    assert [p.name for p in make_protocols(["Fr52"])] == ["synthetic-real"]
    with pytest.raises(ValueError, match="unknown protocol"):
        make_protocols(["Fr52"], protocols=["everything"])


def test_paper_train_maps():
    cold = ["Freiburg/seq1", "Saarbruecken/seq1", "Freiburg/seq2", "Saarbrucken/seq2"]
    assert paper_train_maps(cold, "cold") == [
        ["Freiburg/seq1", "Freiburg/seq2"],
        ["Saarbruecken/seq1", "Saarbrucken/seq2"],
    ]
    ipa = ["training_Fr52", "training_Intel", "lab_intel_furnished"]
    assert paper_train_maps(ipa, "ipa") == [["training_Intel", "lab_intel_furnished"]]
    with pytest.raises(ValueError, match="'Saar' among"):
        paper_train_maps(["Freiburg/seq1", "Freiburg/seq2"], "cold")
    with pytest.raises(ValueError, match="'Freiburg' or 'Saar'"):
        paper_train_maps(["Fr52"], "cold")
    with pytest.raises(ValueError, match="Intel lab"):
        paper_train_maps(["training_Fr52"], "ipa")
    with pytest.raises(ValueError, match="dataset must be"):
        paper_train_maps(cold, "labelled-grid")


def test_to_label_space_mozos():
    g = make_office_building("corridor", scale=0.35, random_state=1)
    m = to_label_space(g, "mozos")
    cat = g.node_attrs["category"]
    assert set(np.unique(m.labels)) <= {-1, 1, 3, 4}
    assert np.all(m.labels[cat == "doorway"] == 4)
    rooms = (cat != "doorway") & np.isin(g.labels, [1, 2])
    assert np.all(m.labels[rooms] == 1)
    assert m.class_names[4] == "doorway"
    assert to_label_space(g, "paper") is g
    with pytest.raises(ValueError, match="space must be"):
        to_label_space(g, "rooms")


def _cheap_estimator():
    return Pipeline(
        [
            ("gvg", MultiLayerGVGTransformer(n_layers=1)),
            (
                "fuse",
                ConfidenceTreeFuser(
                    LabeledOnlyClassifier(
                        make_pipeline(
                            StandardScaler(), LogisticRegression(max_iter=500)
                        )
                    )
                ),
            ),
        ]
    )


def test_run_protocols_on_tiny_maps():
    a = make_office_building("corridor", scale=0.3, random_state=0, name="A")
    b = make_office_building("loop", scale=0.3, random_state=1, name="B")
    syn = make_office_building("T", scale=0.3, random_state=2, name="S")
    maps = {"A": a, "B": b, "Am": to_label_space(a, "mozos")}
    from sklearn_gvgplace.experiments import Fold, Protocol

    protocols = [
        Protocol("ab", "A to B", [Fold(["A"], ["B"], "paper")]),
        Protocol("syn", "synthetic only", [Fold([], ["Am", "B"], "mozos")]),
    ]
    results = run_protocols(
        {"logreg": _cheap_estimator()}, protocols, maps, synthetic=[syn]
    )
    rows = results["protocols"][0]["rows"]
    assert [r["map"] for r in rows] == ["B"]
    pred = np.asarray(results["predictions"]["ab|0|logreg|B"])
    assert pred.shape == (b.n_nodes,)
    assert rows[0]["accuracy"] == pytest.approx(
        np.mean(pred[b.labels != -1] == b.labels[b.labels != -1])
    )
    syn_rows = results["protocols"][1]["rows"]
    assert {r["map"] for r in syn_rows} == {"Am", "B"}
    # Test maps are scored in their own labels; the training frequencies of
    # the stratified rate are those of the relabelled synthetic building.
    known = maps["Am"].labels[maps["Am"].labels != -1]
    assert syn_rows[0]["majority"] == pytest.approx(
        np.max(np.bincount(known)) / known.size
    )
    # Inductive runs predict the test map on its own and give the same shapes.
    inductive = run_protocols(
        {"logreg": _cheap_estimator()},
        protocols[:1],
        maps,
        synthetic=[syn],
        transductive=False,
    )
    assert len(inductive["predictions"]["ab|0|logreg|B"]) == b.n_nodes
    summary = summarize_protocols(results)
    assert summary["ab"]["logreg"]["n_maps"] == 1
    text = format_protocol_tables(results)
    assert "majority" in text and "**mean**" in text and "class 3" in text
    # The confusion matrix: one row per true class of each test map, whose
    # counts add up to the map's labelled nodes.
    assert "Confusion matrix of logreg" in text
    ab = format_protocol_tables({"protocols": results["protocols"][:1]})
    confusion = ab.split("Confusion matrix of logreg")[1].splitlines()
    b_rows = [line for line in confusion if line.startswith("| B | ")]
    b_score = results["protocols"][0]["rows"][0]
    assert len(b_rows) == sum(1 for row in b_score["confusion"] if sum(row))
    cells = [int(c) for line in b_rows for c in line.strip("| ").split(" | ")[2:]]
    assert sum(cells) == b_score["n"]
    # The tables read back from results.json (where dict keys are str) agree.
    assert format_protocol_tables(json.loads(json.dumps(results))) == text
    with pytest.raises(ValueError, match="no labelled map"):
        run_protocols({"logreg": _cheap_estimator()}, protocols[1:], maps)
    # The fits in parallel (processes: the tasks pickle) give the same results.
    both = {"logreg": _cheap_estimator(), "again": _cheap_estimator()}
    serial = run_protocols(both, protocols, maps, synthetic=[syn])
    parallel = run_protocols(both, protocols, maps, synthetic=[syn], n_jobs=2)
    assert parallel["predictions"] == serial["predictions"]
    for a, b in zip(parallel["protocols"], serial["protocols"]):
        drop = [{k: v for k, v in r.items() if k != "fit_time"} for r in a["rows"]]
        assert drop == [
            {k: v for k, v in r.items() if k != "fit_time"} for r in b["rows"]
        ]


class _WeightSpy(ClassifierMixin, BaseEstimator):
    """Logistic regression on the labelled rows that records its weights."""

    __metadata_request__fit = {"sample_weight": True}
    seen = []

    def fit(self, X, y, sample_weight=None):
        type(self).seen.append(None if sample_weight is None else sample_weight)
        keep = np.asarray(y) != -1
        self.model_ = make_pipeline(StandardScaler(), LogisticRegression(max_iter=500))
        self.model_.fit(X[keep], y[keep])
        self.classes_ = self.model_.classes_
        return self

    def predict_proba(self, X):
        return self.model_.predict_proba(X)

    def predict(self, X):
        return self.model_.predict(X)


def test_run_protocols_weighs_the_labelled_real_maps():
    a = make_office_building("corridor", scale=0.3, random_state=0, name="A")
    b = make_office_building("loop", scale=0.3, random_state=1, name="B")
    syn = make_office_building("T", scale=0.3, random_state=2, name="S")
    from sklearn_gvgplace.experiments import Fold, Protocol

    protocols = [Protocol("ab", "A to B", [Fold(["A"], ["B"], "paper")])]
    estimator = Pipeline(
        [
            ("gvg", MultiLayerGVGTransformer(n_layers=1)),
            ("fuse", ConfidenceTreeFuser(_WeightSpy())),
        ]
    )
    maps = {"A": a, "B": b}
    _WeightSpy.seen.clear()
    run_protocols({"spy": estimator}, protocols, maps, synthetic=[syn])
    assert _WeightSpy.seen == [None]
    _WeightSpy.seen.clear()
    run_protocols(
        {"spy": estimator}, protocols, maps, synthetic=[syn], real_map_weight=0.25
    )
    (weights,) = _WeightSpy.seen
    # The table holds A (labelled), then the synthetic building, then B.
    n_a, n_s = a.n_nodes, syn.n_nodes
    assert weights.shape == (n_a + n_s + b.n_nodes,)
    assert set(weights[:n_a]) == {0.25}
    assert set(weights[n_a:]) == {1.0}
    # A bad weight is refused before any fit, naming the argument.
    _WeightSpy.seen.clear()
    for bad in (-1.0, float("nan")):
        with pytest.raises(ValueError, match="real_map_weight must be finite"):
            run_protocols(
                {"spy": estimator},
                protocols,
                maps,
                synthetic=[syn],
                real_map_weight=bad,
            )
    with pytest.raises(TypeError, match="real_map_weight must be a number"):
        run_protocols(
            {"spy": estimator}, protocols, maps, synthetic=[syn], real_map_weight="1"
        )
    assert _WeightSpy.seen == []


# -------------------------------------------------------- furnished loader
def _write(path, img):
    Image.fromarray(img).save(path)
    return path


def _floor(tmp_path):
    labels = np.zeros((70, 120), dtype=np.uint8)
    labels[5:25, 5:115] = 115  # corridor
    labels[35:65, 30:90] = 77  # room
    labels[25:35, 55:65] = 179  # door
    furnished = np.where(labels > 0, 255, 0).astype(np.uint8)
    furnished[45:55, 40:50] = 0  # a cabinet in the room
    rgb = np.repeat(furnished[:, :, None], 3, axis=2)
    return (
        _write(tmp_path / "floor.png", labels),
        _write(tmp_path / "floor_furnished.png", rgb),
    )


def test_furnished_map_takes_occupancy_from_the_furnished_image(tmp_path):
    labels_png, furnished_png = _floor(tmp_path)
    empty = load_labeled_grid(labels_png, random_state=0)
    furnished = load_labeled_grid(
        labels_png, occupancy_png=furnished_png, random_state=0
    )
    assert furnished.name == "floor_furnished"
    # The cabinet is an obstacle of the grid and carries no label.
    assert furnished.grid.occupied.sum() == empty.grid.occupied.sum() + 100
    assert np.all(furnished.label_raster[45:55, 40:50] == 0)
    assert sorted(furnished.class_counts()) == [1, 3, 4]
    # Node labels are those of the label map where the node stands.
    rows, cols = furnished.grid.world_to_cell(furnished.positions)
    code = {77: 1, 115: 3, 179: 4}
    raw = np.asarray(Image.open(labels_png))[rows, cols]
    on_label = raw > 0
    expected = np.array([code[v] for v in raw[on_label]])
    assert np.mean(furnished.labels[on_label] == expected) > 0.9


def test_furnished_map_errors(tmp_path):
    labels_png, _ = _floor(tmp_path)
    small = _write(tmp_path / "small.png", np.full((10, 10), 255, np.uint8))
    with pytest.raises(ValueError, match="same grid"):
        load_labeled_grid(labels_png, occupancy_png=small)
    dark = _write(tmp_path / "dark.png", np.zeros((70, 120), np.uint8))
    with pytest.raises(ValueError, match="no pixel of the occupancy map is free"):
        load_labeled_grid(labels_png, occupancy_png=dark)
    with pytest.raises(ValueError, match="free_threshold"):
        load_labeled_grid(labels_png, occupancy_png=dark, free_threshold=0)
    with pytest.raises(ValueError, match="does not exist"):
        load_labeled_grid(labels_png, occupancy_png=tmp_path / "missing.png")


@needs_data
def test_real_furnished_maps_are_labelled_from_their_label_maps():
    maps = load_real_maps(DATA)
    for name in ("Fr52", "Fr101"):
        empty, furnished = maps[name], maps[f"{name}-furnished"]
        assert furnished.grid.shape == empty.grid.shape
        # Furniture adds obstacles (2.5-4.4 % of the free cells, per the README).
        added = furnished.grid.occupied & ~empty.grid.occupied
        assert 0.02 < added.sum() / empty.grid.free.sum() < 0.1
        assert set(furnished.class_counts()) >= {1, 3, 4}


def test_run_protocols_scores_each_layer_of_a_fuser():
    from sklearn_gvgplace.experiments import Fold, Protocol

    a = make_office_building("corridor", scale=0.3, random_state=0, name="A")
    b = make_office_building("loop", scale=0.3, random_state=1, name="B")
    est = _cheap_estimator().set_params(gvg__n_layers=2)
    results = run_protocols(
        {"lr": est},
        [Protocol("ab", "A to B", [Fold(["A"], ["B"], "paper")])],
        {"A": a, "B": b},
    )
    names = [r["estimator"] for r in results["protocols"][0]["rows"]]
    assert names == ["lr", "lr L1", "lr L2"]
    # Fused and per-layer labels come with their class probabilities (the
    # layers' own, spread down to the layer-1 nodes); labels are the argmax.
    conf = np.asarray(results["confidences"]["ab|0|lr|B"])
    assert conf.shape == (b.n_nodes,) and conf.min() >= 1 / 3 - 1e-9
    for name in names:
        stored = results["probabilities"][f"ab|0|{name}|B"]
        proba = np.asarray(stored["proba"])
        assert proba.shape == (b.n_nodes, len(stored["classes"]))
        np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-5)
        np.testing.assert_array_equal(
            results["predictions"][f"ab|0|{name}|B"],
            np.asarray(stored["classes"])[proba.argmax(axis=1)],
        )
    # The layers differ from the fused output somewhere, or the test is moot.
    assert any(
        results["predictions"][f"ab|0|{name}|B"] != results["predictions"]["ab|0|lr|B"]
        for name in names[1:]
    )


def test_self_training_in_the_protocols_keeps_its_layers():
    from sklearn_gvgplace.experiments import Fold, Protocol
    from sklearn_gvgplace.semi_supervised import ClassBalancedSelfTrainingClassifier

    key = "fuse__estimator__ranges__finetune_epochs"
    named = protocol_estimators(["self-training"], params={f"estimator__{key}": 5})
    named = named["self-training"]
    assert isinstance(named, ClassBalancedSelfTrainingClassifier)
    assert named.estimator.get_params()[key] == 5
    a = make_office_building("corridor", scale=0.3, random_state=0, name="A")
    b = make_office_building("loop", scale=0.3, random_state=1, name="B")
    c = make_office_building("L", scale=0.3, random_state=2, name="C")
    est = ClassBalancedSelfTrainingClassifier(
        _cheap_estimator().set_params(gvg__n_layers=2)
    )
    # Transductive: B and C unlabelled in training, pseudo-labelled, tested.
    results = run_protocols(
        {"st": est},
        [Protocol("ab", "A to B, C", [Fold(["A"], ["B", "C"], "paper")])],
        {"A": a, "B": b, "C": c},
        transductive=True,
    )
    names = [r["estimator"] for r in results["protocols"][0]["rows"]]
    assert sorted(set(names)) == ["st", "st L1", "st L2"]


def test_run_protocols_keeps_probabilities_and_the_temperature_of_calibration():
    from sklearn_gvgplace.calibration import MapCalibratedClassifierCV
    from sklearn_gvgplace.experiments import Fold, Protocol

    a = make_office_building("corridor", scale=0.3, random_state=0, name="A")
    b = make_office_building("loop", scale=0.3, random_state=1, name="B")
    syn = make_office_building("T", scale=0.3, random_state=2, name="S")
    # Labelled training maps A and S: two folds of held-out maps.
    est = MapCalibratedClassifierCV(_cheap_estimator(), cv=2)
    results = run_protocols(
        {"cal": est},
        [Protocol("ab", "A to B", [Fold(["A"], ["B"], "paper")])],
        {"A": a, "B": b},
        synthetic=[syn],
    )
    (row,) = results["protocols"][0]["rows"]
    assert row["temperature"] > 0
    stored = results["probabilities"]["ab|0|cal|B"]
    proba = np.asarray(stored["proba"])
    assert proba.shape == (b.n_nodes, len(stored["classes"]))
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(
        results["confidences"]["ab|0|cal|B"], proba.max(axis=1), atol=1e-6
    )
    pred = np.asarray(results["predictions"]["ab|0|cal|B"])
    np.testing.assert_array_equal(
        pred, np.asarray(stored["classes"])[proba.argmax(axis=1)]
    )


def test_training_set_uses_the_recipes_furniture_and_corridors():
    from sklearn_gvgplace.datasets import make_buildings
    from sklearn_gvgplace.experiments import (
        TRAINING_CORRIDOR_WIDTH_RANGE,
        TRAINING_FURNITURE_RANGE,
        TRAINING_STYLES,
        make_synthetic_training_set,
    )

    kw = dict(scale=0.3, random_state=2)
    recipe = make_synthetic_training_set(3, **kw)
    light = make_buildings(
        3,
        variety="realistic",
        furniture_range=TRAINING_FURNITURE_RANGE,
        corridor_width_range=TRAINING_CORRIDOR_WIDTH_RANGE,
        styles=TRAINING_STYLES,
        **kw,
    )
    generator = make_buildings(3, variety="realistic", **kw)
    own = make_synthetic_training_set(
        3,
        furniture_range=(0.25, 3.0),
        corridor_width_range=(1, 1),
        styles=None,
        **kw,
    )
    for a, b, c, d in zip(recipe, light, generator, own):
        np.testing.assert_array_equal(a.positions, b.positions)
        np.testing.assert_array_equal(c.positions, d.positions)
    # The recipe's furniture is not the generator's: some building differs.
    assert any(
        a.positions.shape != c.positions.shape or np.any(a.positions != c.positions)
        for a, c in zip(recipe, generator)
    )
    # Nor are its corridors: some building of the recipe is widened.
    narrow = make_synthetic_training_set(3, corridor_width_range=(1, 1), **kw)
    assert any(
        a.positions.shape != n.positions.shape or np.any(a.positions != n.positions)
        for a, n in zip(recipe, narrow)
    )


def test_training_set_passes_the_recipes_stratification():
    from sklearn_gvgplace.datasets import make_buildings
    from sklearn_gvgplace.experiments import (
        TRAINING_CORRIDOR_WIDTH_RANGE,
        TRAINING_FURNITURE_RANGE,
        TRAINING_STRATIFY,
        TRAINING_STYLES,
        make_synthetic_training_set,
    )

    kw = dict(scale=0.3, random_state=6)
    ranges = dict(
        furniture_range=TRAINING_FURNITURE_RANGE,
        corridor_width_range=TRAINING_CORRIDOR_WIDTH_RANGE,
        styles=TRAINING_STYLES,
    )
    for stratify in (True, False):
        recipe = make_synthetic_training_set(3, stratify=stratify, **kw)
        direct = make_buildings(
            3, variety="realistic", stratify=stratify, **ranges, **kw
        )
        assert [g.name for g in recipe] == [g.name for g in direct]
        for a, b in zip(recipe, direct):
            np.testing.assert_array_equal(a.positions, b.positions)
    default = make_synthetic_training_set(3, **kw)
    chosen = make_synthetic_training_set(
        3, stratify=TRAINING_STRATIFY, styles=TRAINING_STYLES, **kw
    )
    assert [g.name for g in default] == [g.name for g in chosen]
    # The styles reach make_buildings: a set of one style is that style.
    rings = make_synthetic_training_set(2, styles=["ring"], **kw)
    assert [g.name for g in rings] == ["office-0-ring", "office-1-ring"]
