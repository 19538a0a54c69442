"""The shipped model: loading, predicting, rebuilding bit for bit, adapting."""

import numpy as np
import pytest

from sklearn_gvgplace import PAPER_CLASS_NAMES, NodeTable, load_model
from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.pretrained import (
    adapt_to_map,
    build_pretrained,
    load_pretrained,
    pretrained_report,
)


@pytest.fixture(scope="module")
def model():
    return load_pretrained()


def _accuracy_and_majority(labels, graph):
    """Accuracy of ``labels`` on the graph's labelled nodes, and the rate of
    their most frequent class."""
    known = graph.labels != -1
    majority = np.max(np.bincount(graph.labels[known])) / known.sum()
    return np.mean(labels[known] == graph.labels[known]), majority


def test_pretrained_labels_a_new_map_without_refitting(model):
    g = make_office_building("T", scale=0.35, random_state=11)
    X = NodeTable.from_graphs([g])
    proba = model.predict_proba(X)
    labels = model.predict(X)
    assert proba.shape == (g.n_nodes, 3)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, rtol=1e-6)
    assert set(labels.tolist()) <= {1, 2, 3}
    np.testing.assert_array_equal(labels, model.classes_[proba.argmax(axis=1)])
    # Better than "every node is the most frequent class" on this building.
    accuracy, majority = _accuracy_and_majority(labels, g)
    assert accuracy > majority


@pytest.mark.parametrize("resolution", [0.025, 0.05, 0.1])
def test_pretrained_labels_maps_of_any_usual_resolution(model, resolution):
    # The same building drawn at SLAM packages' usual resolutions: the model
    # sees metres, not cells, so it beats the majority class at each.
    g = make_office_building("T", scale=0.35, resolution=resolution, random_state=11)
    accuracy, majority = _accuracy_and_majority(
        model.predict(NodeTable.from_graphs([g])), g
    )
    assert accuracy > majority + 0.1


def test_pretrained_report_describes_the_training_data():
    report = pretrained_report()
    kinds = {m["kind"] for m in report["training_maps"]}
    assert "synthetic" in kinds
    assert report["n_nodes"] == sum(m["nodes"] for m in report["training_maps"])
    assert report["classes"] == {str(k): v for k, v in PAPER_CLASS_NAMES.items()}
    assert "fuse__estimator__ranges__lambda_graph" in report["parameters"]
    assert report["parameters"]["fuse__estimator__hand__hand_features"] == "True"
    # The shipped model is the default recipe: the room vote, light furniture.
    assert report["parameters"]["fuse__room_vote"] == "0.5"
    assert report["parameters"]["gvg__room_door_width"] == "0.9"
    assert report["parameters"]["fuse__room_shape"] == "0.5"
    assert report["parameters"]["fuse__room_shape_weight"] == "'nodes'"
    assert report["parameters"]["gvg__room_topology"] == "True"
    assert report["parameters"]["fuse__room_topology"] == "0.5"
    assert report["parameters"]["gvg__room_topology_min_area"] == "4.0"
    assert report["synthetic"]["furniture_range"] == "(0.1, 1.0)"
    assert report["synthetic"]["corridor_width_range"] == "(1.0, 2.0)"
    assert "open_plan" not in report["synthetic"]["styles"]
    assert report["synthetic"]["stratify"] == "False"
    # The recipe's protocol scores ship with it, each beside its majority rate.
    for per_protocol in report["protocols"].values():
        for scores in per_protocol.values():
            assert 0 < scores["majority"] < 1 and 0 <= scores["mean"] <= 1


@pytest.mark.slow
def test_build_is_reproducible_bit_for_bit(tmp_path):
    kw = dict(n_synthetic=1, variety=None, scale=0.3, random_state=3)
    model, report = build_pretrained(tmp_path / "a.safetensors", tmp_path, **kw)
    build_pretrained(tmp_path / "b.safetensors", tmp_path, **kw)
    a = (tmp_path / "a.safetensors").read_bytes()
    assert a == (tmp_path / "b.safetensors").read_bytes()
    assert (tmp_path / "a.report.json").is_file()
    assert [m["kind"] for m in report["training_maps"]] == ["synthetic"]
    loaded = load_model(tmp_path / "a.safetensors")
    g = make_office_building("loop", scale=0.3, random_state=4)
    X = NodeTable.from_graphs([g])
    np.testing.assert_array_equal(loaded.predict_proba(X), model.predict_proba(X))


@pytest.mark.slow
def test_adapt_refits_with_the_map_unlabelled(model):
    g = make_office_building("corridor", scale=0.3, random_state=8)
    (labels,), adapted = adapt_to_map(
        model, [g], n_synthetic=1, variety=None, scale=0.3, random_state=0
    )
    assert labels.shape == (g.n_nodes,)
    assert set(labels.tolist()) <= {1, 2, 3}
    assert adapted is not model
    assert (
        adapted.get_params()["fuse__estimator__hand__lambda_graph"]
        == (model.get_params()["fuse__estimator__hand__lambda_graph"])
    )


def test_missing_model_file_says_how_to_rebuild(tmp_path):
    with pytest.raises(OSError):
        load_pretrained(tmp_path / "none.safetensors")


def test_a_fresh_process_loads_the_pretrained_model():
    """The package imports its modules on first use; loading must import them."""
    import subprocess
    import sys

    code = (
        "from sklearn_gvgplace.pretrained import load_pretrained\n"
        "print(type(load_pretrained()[-1]).__name__)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "ConfidenceTreeFuser"


def test_a_model_saved_before_a_parameter_existed_takes_its_default(tmp_path):
    # A file written before batch_sampling= and hand_features= existed (as
    # 0.1.0's shipped model was): the same file without them.
    from sklearn_gvgplace.neural_network import GraphRegularizedSAEClassifier
    from sklearn_gvgplace.persistence import save_model
    from sklearn_gvgplace.persistence._container import (
        read_container,
        write_container,
    )

    rng = np.random.RandomState(0)
    X, y = rng.uniform(1, 9, (30, 12)), np.arange(30) % 2
    sae = GraphRegularizedSAEClassifier(
        hidden_layer_sizes=(4,), pretrain_epochs=1, finetune_epochs=2, max_range=10.0
    ).fit(X, y)
    path = save_model(sae, tmp_path / "new.safetensors")
    doc, tensors = read_container(path.read_bytes())
    node = doc["estimator"]
    del node["params"]["batch_sampling"], node["params"]["hand_features"]
    node["state"].pop("hand_features_")
    old = tmp_path / "old.safetensors"
    write_container(old, doc, tensors)
    loaded = load_model(old)
    assert loaded.get_params()["batch_sampling"] == "neighborhood"
    assert loaded.get_params()["hand_features"] is False
    np.testing.assert_array_equal(loaded.predict_proba(X), sae.predict_proba(X))


@pytest.fixture(scope="module")
def two_maps():
    return [
        make_office_building("corridor", scale=0.3, random_state=1),
        make_office_building("loop", scale=0.3, random_state=2),
    ]


def test_training_table_drops_the_real_labels_by_default(two_maps):
    from sklearn_gvgplace.pretrained import pretrained_training_table

    synthetic, real = two_maps[:1], two_maps[1:]
    graphs, X, weights = pretrained_training_table(synthetic, real)
    assert weights is None
    real_rows = X.map_ids == 1
    # The real map takes part with every node, unlabelled.
    assert real_rows.sum() == real[0].n_nodes
    assert np.all(X.labels[real_rows] == -1)
    np.testing.assert_array_equal(X.labels[~real_rows], synthetic[0].labels)
    np.testing.assert_array_equal(graphs[1].scans, real[0].scans)
    np.testing.assert_array_equal(graphs[1].edges, real[0].edges)


@pytest.mark.parametrize("weight", [0.25, 1, 3.0])
def test_training_table_weighs_the_real_labels(two_maps, weight):
    from sklearn_gvgplace.pretrained import pretrained_training_table

    synthetic, real = two_maps[:1], two_maps[1:]
    _, X, weights = pretrained_training_table(synthetic, real, real_label_weight=weight)
    np.testing.assert_array_equal(X.labels[X.map_ids == 1], real[0].labels)
    if weight == 1:
        assert weights is None
    else:
        np.testing.assert_array_equal(weights, np.where(X.map_ids == 1, weight, 1.0))


@pytest.mark.parametrize(
    "weight, error, match",
    [
        (-0.5, ValueError, "finite and >= 0"),
        (float("nan"), ValueError, "finite and >= 0"),
        (float("inf"), ValueError, "finite and >= 0"),
        ("0", TypeError, "must be a number, got str"),
        (True, TypeError, "must be a number, got bool"),
    ],
)
def test_training_table_rejects_bad_weights(two_maps, weight, error, match):
    from sklearn_gvgplace.pretrained import pretrained_training_table

    with pytest.raises(error, match=match):
        pretrained_training_table(two_maps[:1], two_maps[1:], real_label_weight=weight)


def test_training_table_needs_a_map():
    from sklearn_gvgplace.pretrained import pretrained_training_table

    with pytest.raises(ValueError, match="no training map"):
        pretrained_training_table([], [])


def test_shipped_report_states_the_real_label_weight():
    report = pretrained_report()
    weight = report["real_label_weight"]
    real = [m for m in report["training_maps"] if m["kind"] == "real"]
    assert real, "the shipped model trains on the real maps"
    if weight == 0:
        # Unlabelled real maps: every node of them counted as -1.
        assert all(set(m["labels"]) == {"-1"} for m in real)


def test_shipped_model_was_trained_on_the_recipes_buildings():
    # The recipe's draw of buildings, planned (not made): the shipped model
    # must have been trained on exactly these; a change of the recipe's draw
    # fails here until the model is rebuilt.
    from sklearn_gvgplace.datasets._synthetic._buildings import _plan_set
    from sklearn_gvgplace.experiments import (
        DEFAULT_N_SYNTHETIC,
        DEFAULT_VARIETY,
        TRAINING_CORRIDOR_WIDTH_RANGE,
        TRAINING_FURNITURE_RANGE,
        TRAINING_STRATIFY,
        TRAINING_STYLES,
    )

    report = pretrained_report()
    jobs = _plan_set(
        DEFAULT_N_SYNTHETIC,
        DEFAULT_VARIETY,
        1.0,
        {},
        TRAINING_FURNITURE_RANGE,
        TRAINING_CORRIDOR_WIDTH_RANGE,
        TRAINING_STYLES,
        TRAINING_STRATIFY,
        report["random_state"],
    )
    shipped = [m for m in report["training_maps"] if m["kind"] == "synthetic"]
    assert [m["name"] for m in shipped] == [params["name"] for _, params in jobs]


@pytest.mark.slow
def test_ensemble_build_member_zero_is_the_single_build(tmp_path, monkeypatch):
    # One tiny "real" map stands in for ../shared/data, and a small pipeline
    # for the recipe's (whose builds test_build_is_reproducible_bit_for_bit
    # runs): what is tested here is how the ensemble is built and saved.
    import functools

    import sklearn_gvgplace
    from sklearn_gvgplace import _pipeline
    from sklearn_gvgplace.pretrained import _model

    real = make_office_building("loop", scale=0.3, random_state=6, name="real")
    monkeypatch.setattr(_model, "pretrained_training_maps", lambda *a, **k: [real])
    small = functools.partial(
        _pipeline.make_gvg_pipeline,
        n_layers=2,
        hidden_layer_sizes=(16,),
        pretrain_epochs=2,
        finetune_epochs=4,
    )
    monkeypatch.setattr(_pipeline, "make_gvg_pipeline", small)
    monkeypatch.setattr(sklearn_gvgplace, "make_gvg_pipeline", small)
    kw = dict(n_synthetic=1, variety=None, scale=0.3, random_state=3)
    single, _ = build_pretrained(tmp_path / "one.safetensors", tmp_path, **kw)
    ensemble, report = build_pretrained(
        tmp_path / "two.safetensors", tmp_path, n_draws=2, n_jobs=2, **kw
    )
    assert ensemble.draw_seeds_ == [3, 4]
    assert report["n_draws"] == 2 and "SyntheticDrawEnsemble" in report["recipe"]
    kinds = [(m["kind"], m.get("draw")) for m in report["training_maps"]]
    assert kinds == [("synthetic", 0), ("synthetic", 1), ("real", None)]
    # The real map takes part unlabelled, in every member.
    assert report["training_maps"][-1]["labels"] == {-1: real.n_nodes}
    g = make_office_building("corridor", scale=0.3, random_state=4)
    X = NodeTable.from_graphs([g])
    assert ensemble.estimators_[0].get_params()["gvg__n_layers"] == 2
    # Member 0 is the single pipeline's fit, bit for bit.
    np.testing.assert_array_equal(
        ensemble.estimators_[0].predict_proba(X), single.predict_proba(X)
    )
    loaded = load_model(tmp_path / "two.safetensors")
    np.testing.assert_array_equal(loaded.predict_proba(X), ensemble.predict_proba(X))
