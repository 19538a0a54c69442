"""Confidence-tree fusion (Algorithm 2) and the ConfidenceTreeFuser meta-estimator."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.linear_model import LogisticRegression

from sklearn_gvgplace.fusion import ConfidenceTreeFuser, fuse_confidence_trees

FIG5_PARENTS = [[0, 1, 1, 1, 0, 2, 2, 2], [0, 0, 0]]
FIG5_LABELS = [[0, 1, 1, 2, 2, 0, 1, 2], [1, 0, 2], [0]]
FIG5_CONF = [[0.6, 0.5, 0.4, 0.4, 0.6, 0.3, 0.3, 0.3], [0.8, 0.3, 0.9], [0.6]]


def test_paper_figure_5_example():
    fused = fuse_confidence_trees(FIG5_PARENTS, FIG5_LABELS, FIG5_CONF)
    assert fused.tolist() == [1, 1, 1, 2, 1, 2, 2, 2]
    confident_top = [*FIG5_CONF[:2], [0.95]]
    fused = fuse_confidence_trees(FIG5_PARENTS, FIG5_LABELS, confident_top)
    assert fused.tolist() == [0] * 8


def reference_fusion(parents, labels, confidences):
    """Algorithm 2 written node by node, as in the paper."""
    L = len(labels)
    children = [
        {
            i: [j for j, p in enumerate(parents[level]) if p == i]
            for i in range(len(labels[level + 1]))
        }
        for level in range(L - 1)
    ]

    def descendants(level, i):
        if level == 0:
            return [i]
        return [d for c in children[level - 1][i] for d in descendants(level - 1, c)]

    fused = list(labels[0])
    optimised = [list(confidences[0])]
    for level in range(1, L):
        opt = []
        for i in range(len(labels[level])):
            kids = children[level - 1][i]
            mean = np.mean([optimised[level - 1][c] for c in kids]) if kids else -np.inf
            if mean > confidences[level][i]:
                opt.append(mean)
            else:
                opt.append(confidences[level][i])
                for d in descendants(level, i):
                    fused[d] = labels[level][i]
        optimised.append(opt)
    return np.array(fused)


@st.composite
def trees(draw, max_layers=4):
    n_layers = draw(st.integers(1, max_layers))
    sizes = [draw(st.integers(1, 12))]
    parents = []
    for _ in range(n_layers - 1):
        n_up = draw(st.integers(1, sizes[-1]))
        # Every upper node has at least one child (as a kept node is its own).
        par = np.concatenate(
            [
                np.arange(n_up),
                draw(
                    st.lists(
                        st.integers(0, n_up - 1),
                        min_size=sizes[-1] - n_up,
                        max_size=sizes[-1] - n_up,
                    )
                ),
            ]
        ).astype(int)
        perm = draw(st.permutations(range(sizes[-1])))
        parents.append(par[list(perm)])
        sizes.append(n_up)
    labels = [
        np.array(draw(st.lists(st.integers(0, 3), min_size=n, max_size=n)))
        for n in sizes
    ]
    conf = [
        np.array(draw(st.lists(st.floats(0, 1), min_size=n, max_size=n))) for n in sizes
    ]
    return parents, labels, conf


@settings(max_examples=200, deadline=None)
@given(trees())
def test_matches_the_node_by_node_algorithm(tree):
    parents, labels, conf = tree
    np.testing.assert_array_equal(
        fuse_confidence_trees(parents, labels, conf),
        reference_fusion(parents, labels, conf),
    )


@settings(max_examples=100, deadline=None)
@given(trees())
def test_output_labels_come_from_an_ancestor_or_self(tree):
    parents, labels, conf = tree
    fused, source = fuse_confidence_trees(parents, labels, conf, return_layer=True)
    ancestor = np.arange(len(labels[0]))
    candidates = [labels[0][ancestor]]
    for level in range(1, len(labels)):
        ancestor = parents[level - 1][ancestor]
        candidates.append(labels[level][ancestor])
    candidates = np.array(candidates)
    np.testing.assert_array_equal(fused, candidates[source, np.arange(fused.size)])


@settings(max_examples=50, deadline=None)
@given(trees(max_layers=1))
def test_one_layer_returns_the_input(tree):
    _, labels, conf = tree
    np.testing.assert_array_equal(fuse_confidence_trees([], labels, conf), labels[0])


@settings(max_examples=100, deadline=None)
@given(trees())
def test_weak_ancestors_change_nothing(tree):
    parents, labels, conf = tree
    # Every ancestor below its children's mean: lower it to 0 minus a margin.
    weak = [conf[0]] + [np.full(len(c), -1.0) for c in conf[1:]]
    np.testing.assert_array_equal(
        fuse_confidence_trees(parents, labels, weak), labels[0]
    )


@settings(max_examples=100, deadline=None)
@given(trees(), st.data())
def test_confident_top_node_labels_its_whole_tree(tree, data):
    parents, labels, conf = tree
    top = len(labels) - 1
    root = data.draw(st.integers(0, len(labels[top]) - 1))
    conf = [c.copy() for c in conf]
    conf[top][root] = 2.0  # above every confidence below
    fused = fuse_confidence_trees(parents, labels, conf)
    ancestor = np.arange(len(labels[0]))
    for level in range(top):
        ancestor = parents[level][ancestor]
    assert np.all(fused[ancestor == root] == labels[top][root])


def test_invalid_trees():
    with pytest.raises(ValueError, match="one array per layer"):
        fuse_confidence_trees([], FIG5_LABELS, FIG5_CONF)
    with pytest.raises(ValueError, match="outside layer 1"):
        fuse_confidence_trees(
            [[0, 5, 1, 1, 0, 2, 2, 2], [0, 0, 0]], FIG5_LABELS, FIG5_CONF
        )
    with pytest.raises(ValueError, match="finite"):
        fuse_confidence_trees([], [[1]], [[np.nan]])


def test_array_input_reduces_to_the_base_estimator():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(60, 4))
    y = (X[:, 0] > 0).astype(int)
    base = LogisticRegression().fit(X, y)
    fuser = ConfidenceTreeFuser(LogisticRegression()).fit(X, y)
    np.testing.assert_array_equal(fuser.predict(X), base.predict(X))
    np.testing.assert_allclose(fuser.predict_proba(X), base.predict_proba(X))


def test_metadata_routing_of_fit_parameters():
    from sklearn import config_context
    from sklearn.model_selection import GridSearchCV
    from sklearn.pipeline import Pipeline

    rng = np.random.default_rng(1)
    X = rng.normal(size=(80, 3))
    y = (X[:, 0] + 0.3 * rng.normal(size=80) > 0).astype(int)
    weights = np.where(y == 1, 5.0, 0.2)
    with config_context(enable_metadata_routing=True):
        base = LogisticRegression().set_fit_request(sample_weight=True)
        fuser = ConfidenceTreeFuser(base).fit(X, y, sample_weight=weights)
        direct = LogisticRegression().fit(X, y, sample_weight=weights)
        np.testing.assert_allclose(fuser.estimators_[0].coef_, direct.coef_, rtol=1e-6)
        # Unrequested metadata is an error, not silently dropped.
        with pytest.raises(Exception, match="sample_weight"):
            ConfidenceTreeFuser(LogisticRegression()).fit(X, y, sample_weight=weights)
        # Pipeline.score under GridSearchCV needs the self request.
        pipe = Pipeline([("fuse", ConfidenceTreeFuser(LogisticRegression()))])
        search = GridSearchCV(pipe, {"fuse__use_completeness": [True, False]}, cv=3)
        search.fit(X, y)
        assert np.isfinite(search.best_score_)
    # Without routing, parameters go to the base estimator as they are.
    fuser = ConfidenceTreeFuser(LogisticRegression()).fit(X, y, sample_weight=weights)
    np.testing.assert_allclose(fuser.estimators_[0].coef_, direct.coef_, rtol=1e-6)


def test_fuser_warns_when_a_layer_learns_the_unlabelled_marker():
    from sklearn.linear_model import LogisticRegression

    from sklearn_gvgplace import (
        ConfidenceTreeFuser,
        MultiLayerGVGTransformer,
        NodeTable,
    )
    from sklearn_gvgplace.datasets import make_office_building

    a = make_office_building("corridor", scale=0.3, random_state=0)
    b = make_office_building("loop", scale=0.3, random_state=1)
    X = NodeTable.from_graphs([a, b.with_labels(np.full(b.n_nodes, -1))])
    layered = MultiLayerGVGTransformer(n_layers=2).fit_transform(X)
    with pytest.warns(UserWarning, match="LabeledOnlyClassifier"):
        ConfidenceTreeFuser(LogisticRegression(max_iter=50)).fit(layered, X.labels)


@pytest.fixture(scope="module")
def two_building_layers():
    from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
    from sklearn_gvgplace.datasets import make_office_building

    a = make_office_building("corridor", scale=0.3, random_state=0)
    b = make_office_building("loop", scale=0.3, random_state=1)
    X = NodeTable.from_graphs([a, b])
    return MultiLayerGVGTransformer(n_layers=3).fit_transform(X), X.labels


def test_layer_probabilities_are_the_layers_own_spread_down(two_building_layers):
    layered, y = two_building_layers
    fuser = ConfidenceTreeFuser(LogisticRegression(max_iter=300)).fit(layered, y)
    for level, layer in enumerate(layered.layers):
        proba = fuser.predict_layer_proba(layered, level)
        own = fuser.estimators_[level].predict_proba(layer.features)
        np.testing.assert_allclose(proba, own[layered.ancestors(level)])
        np.testing.assert_array_equal(
            fuser.predict_layer(layered, level), fuser.classes_[proba.argmax(axis=1)]
        )
    with pytest.raises(ValueError, match="layer must be an integer"):
        fuser.predict_layer_proba(layered, 3)


def test_confidence_tree_probabilities_come_from_one_layer(two_building_layers):
    layered, y = two_building_layers
    fuser = ConfidenceTreeFuser(LogisticRegression(max_iter=300)).fit(layered, y)
    fused = fuser.predict_proba(layered)
    per_layer = [fuser.predict_layer_proba(layered, k) for k in range(3)]
    from_some_layer = np.zeros(len(layered), dtype=bool)
    for proba in per_layer:
        from_some_layer |= np.all(np.isclose(fused, proba), axis=1)
    assert from_some_layer.all()
    np.testing.assert_array_equal(
        fuser.predict(layered), fuser.classes_[fused.argmax(axis=1)]
    )


@pytest.mark.parametrize("use_completeness", [True, False])
def test_mean_fusion_is_the_weighted_mean_of_the_layers(
    two_building_layers, use_completeness
):
    layered, y = two_building_layers
    fuser = ConfidenceTreeFuser(
        LogisticRegression(max_iter=300),
        fusion="mean",
        use_completeness=use_completeness,
    ).fit(layered, y)
    total, weight = 0.0, 0.0
    for level, layer in enumerate(layered.layers):
        q = layer.completeness[layered.ancestors(level)] if use_completeness else 1.0
        q = np.broadcast_to(q, (len(layered),))[:, None]
        total = total + q * fuser.predict_layer_proba(layered, level)
        weight = weight + q
    fused = fuser.predict_proba(layered)
    np.testing.assert_allclose(fused, total / weight)
    np.testing.assert_allclose(fused.sum(axis=1), 1.0)
    np.testing.assert_array_equal(
        fuser.predict(layered), fuser.classes_[fused.argmax(axis=1)]
    )


def test_fusion_changes_at_prediction_without_refit(two_building_layers):
    layered, y = two_building_layers
    fuser = ConfidenceTreeFuser(LogisticRegression(max_iter=300)).fit(layered, y)
    tree = fuser.predict_proba(layered)
    coefs = [est.coef_.copy() for est in fuser.estimators_]
    mean = fuser.set_params(fusion="mean").predict_proba(layered)
    refit = ConfidenceTreeFuser(LogisticRegression(max_iter=300), fusion="mean")
    np.testing.assert_allclose(mean, refit.fit(layered, y).predict_proba(layered))
    for est, coef in zip(fuser.estimators_, coefs):
        np.testing.assert_array_equal(est.coef_, coef)
    # The two rules differ on these maps (else the option would be moot here).
    assert not np.allclose(tree, mean)


def test_mean_fusion_of_one_layer_is_the_base_estimator():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(60, 4))
    y = (X[:, 0] > 0).astype(int)
    base = LogisticRegression().fit(X, y)
    fuser = ConfidenceTreeFuser(LogisticRegression(), fusion="mean").fit(X, y)
    np.testing.assert_allclose(fuser.predict_proba(X), base.predict_proba(X))
