"""The whole method as one Pipeline: cross-validation, grid search, pickling."""

import pickle

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, GroupKFold, cross_validate

from sklearn_gvgplace import (
    LeaveManyOut,
    NodeTable,
    labeled_accuracy,
    labeled_accuracy_score,
    make_gvg_pipeline,
    transductive_cross_validate,
)
from sklearn_gvgplace.datasets import make_buildings

FAST = dict(hidden_layer_sizes=(24, 8), pretrain_epochs=2, finetune_epochs=5)


@pytest.fixture(scope="module")
def table():
    return NodeTable.from_graphs(
        make_buildings(n_buildings=3, scale=0.3, random_state=0)
    )


def test_cross_validate_by_map(table):
    pipe = make_gvg_pipeline(n_layers=2, random_state=0, **FAST)
    scores = cross_validate(
        pipe,
        table,
        table.labels,
        groups=table.map_ids,
        cv=GroupKFold(n_splits=3),
        scoring=labeled_accuracy,
    )
    assert scores["test_score"].shape == (3,)
    assert np.all((scores["test_score"] >= 0) & (scores["test_score"] <= 1))


@pytest.mark.slow
def test_grid_search_over_lambda_and_layers(table):
    pipe = make_gvg_pipeline(ensemble=False, random_state=0, **FAST)
    search = GridSearchCV(
        pipe,
        {"fuse__estimator__lambda_graph": [0.0, 1.0], "gvg__n_layers": [1, 2]},
        scoring=labeled_accuracy,
        cv=GroupKFold(n_splits=3),
    )
    search.fit(table, table.labels, groups=table.map_ids)
    assert set(search.best_params_) == {
        "fuse__estimator__lambda_graph",
        "gvg__n_layers",
    }
    assert np.isfinite(search.cv_results_["mean_test_score"]).all()
    # Pipeline.score (the default scorer) works too and ignores y == -1.
    y = table.labels.copy()
    y[table.map_ids == 2] = -1
    score = search.best_estimator_.score(table, y)
    expected = labeled_accuracy_score(y, search.best_estimator_.predict(table))
    assert score == pytest.approx(expected)


def test_transductive_cross_validate_paper_protocol(table):
    pipe = make_gvg_pipeline(n_layers=2, random_state=0, **FAST)
    res = transductive_cross_validate(
        pipe,
        table,
        table.labels,
        groups=table.map_ids,
        cv=LeaveManyOut(train_groups=[0]),
        scoring=labeled_accuracy,
        return_estimator=True,
        return_indices=True,
    )
    assert res["test_score"].shape == (1,)
    assert 0 <= res["test_score"][0] <= 1
    # The estimator saw every row, the test rows unlabelled.
    fitted = res["estimator"][0]
    sae = fitted.named_steps["fuse"].estimators_[0].named_estimators_.ranges
    assert sae.transduction_.shape == (len(table),)
    assert set(res["indices"]["test"][0]) == set(np.flatnonzero(table.map_ids != 0))


def test_clone_and_pickle_round_trip(table):
    pipe = make_gvg_pipeline(n_layers=2, random_state=0, **FAST)
    assert clone(pipe).get_params()["gvg__n_layers"] == 2
    y = np.where(table.map_ids == 0, table.labels, -1)
    pipe.fit(table, y)
    again = pickle.loads(pickle.dumps(pipe))
    np.testing.assert_array_equal(again.predict(table), pipe.predict(table))
    layer = pipe.named_steps["fuse"].predict_layer(
        pipe.named_steps["gvg"].transform(table), 1
    )
    assert layer.shape == (len(table),)


def test_leave_many_out():
    groups = np.array([0, 0, 1, 1, 2])
    splits = list(LeaveManyOut().split(groups=groups))
    assert len(splits) == LeaveManyOut().get_n_splits(groups=groups) == 3
    for g, (train, test) in zip([0, 1, 2], splits):
        assert np.all(groups[train] == g) and np.all(groups[test] != g)
    with pytest.raises(ValueError, match="do not occur"):
        list(LeaveManyOut(train_groups=[7]).split(groups=groups))
    with pytest.raises(ValueError, match="groups"):
        list(LeaveManyOut().split(np.zeros(5)))


def test_labelled_accuracy_ignores_unlabelled_rows():
    y_true = np.array([1, 2, -1, -1, 3])
    y_pred = np.array([1, 2, 3, 3, 1])
    assert labeled_accuracy_score(y_true, y_pred) == pytest.approx(2 / 3)
    assert np.isnan(labeled_accuracy_score([-1, -1], [1, 2]))


def test_the_ensemble_pipeline_fits_two_networks_per_layer_with_the_graph(table):
    pipe = make_gvg_pipeline(n_layers=2, random_state=0, **FAST)
    params = pipe.get_params()
    assert params["fuse__estimator__ranges__hand_features"] is False
    assert params["fuse__estimator__hand__hand_features"] is True
    assert params["fuse__estimator__hand__hidden_layer_sizes"] == (24, 8)
    pipe.fit(table, table.labels)
    for vote in pipe[-1].estimators_:
        for sae in vote.estimators_:
            assert sae.history_["finetune_graph_loss"][-1] > 0
    proba = pipe.predict_proba(table)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    with pytest.raises(ValueError, match="do not pass it"):
        make_gvg_pipeline(ensemble=True, hand_features=True)


def test_sample_weight_reaches_every_network_of_every_layer(table, monkeypatch):
    # Per-node weights given to the pipeline's fuser reach each layer's two
    # networks, at the layer's own nodes; equal weights change nothing.
    from sklearn_gvgplace import GraphRegularizedSAEClassifier

    seen = []
    fit = GraphRegularizedSAEClassifier.fit

    def spy(self, X, y, graph=None, sample_weight=None):
        seen.append(None if sample_weight is None else np.asarray(sample_weight))
        return fit(self, X, y, graph=graph, sample_weight=sample_weight)

    monkeypatch.setattr(GraphRegularizedSAEClassifier, "fit", spy)
    pipe = make_gvg_pipeline(n_layers=2, random_state=0, **FAST)
    plain = pipe.fit(table, table.labels).predict_proba(table)
    assert seen == [None] * 4
    seen.clear()
    weights = np.where(table.map_ids == 0, 0.25, 1.0)
    weighted = pipe.fit(table, table.labels, fuse__sample_weight=weights)
    layered = weighted[:-1].transform(table)
    expected = [weights[layer.node_index] for layer in layered.layers]
    assert len(seen) == 4
    for got, want in zip(seen, [expected[0], expected[0], expected[1], expected[1]]):
        np.testing.assert_array_equal(got, want)
    assert not np.allclose(weighted.predict_proba(table), plain)
    same = pipe.fit(table, table.labels, fuse__sample_weight=np.full(len(table), 2.0))
    np.testing.assert_array_equal(same.predict_proba(table), plain)


def test_fusion_of_the_default_and_of_the_paper_pipeline():
    from sklearn_gvgplace import make_paper_pipeline

    fuse = make_gvg_pipeline()[-1]
    assert (fuse.fusion, fuse.use_completeness) == ("mean", False)
    # Algorithm 2 comes with the paper's confidence c = p * q unless told.
    fuse = make_gvg_pipeline(fusion="confidence_tree")[-1]
    assert (fuse.fusion, fuse.use_completeness) == ("confidence_tree", True)
    fuse = make_gvg_pipeline(fusion="mean", use_completeness=True)[-1]
    assert (fuse.fusion, fuse.use_completeness) == ("mean", True)
    fuse = make_paper_pipeline()[-1]
    assert (fuse.fusion, fuse.use_completeness) == ("confidence_tree", True)


def test_n_seeds_averages_the_networks_of_consecutive_seeds(table):
    # n_seeds=2 from seed 0 is the mean of the networks of seeds 0 and 1: with
    # one layer and no room vote the pipeline's output is that mean itself.
    kw = dict(n_layers=1, room_vote=0.0, doorway_class=None, **FAST)
    both = make_gvg_pipeline(n_seeds=2, random_state=0, **kw)
    members = both[-1].estimator.estimators
    assert [n for n, _ in members] == ["ranges", "hand", "ranges_1", "hand_1"]
    assert [e.random_state for _, e in members] == [0, 0, 1, 1]
    assert [e.hand_features for _, e in members] == [False, True, False, True]
    proba = both.fit(table, table.labels).predict_proba(table)
    single = [
        make_gvg_pipeline(random_state=seed, **kw)
        .fit(table, table.labels)
        .predict_proba(table)
        for seed in (0, 1)
    ]
    assert not np.allclose(single[0], single[1])
    np.testing.assert_allclose(proba, (single[0] + single[1]) / 2, atol=1e-6)


def test_n_seeds_with_one_network_per_kind_and_bad_values():
    pipe = make_gvg_pipeline(ensemble=False, n_seeds=3, random_state=5)
    members = pipe[-1].estimator.estimators
    assert [(n, e.random_state) for n, e in members] == [
        ("ranges", 5),
        ("ranges_1", 6),
        ("ranges_2", 7),
    ]
    # A RandomState instance or None is handed on as it is.
    rng = np.random.RandomState(0)
    pipe = make_gvg_pipeline(n_seeds=2, random_state=rng)
    assert all(e.random_state is rng for _, e in pipe[-1].estimator.estimators)
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="n_seeds must be an int >= 1"):
            make_gvg_pipeline(n_seeds=bad)
