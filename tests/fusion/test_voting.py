"""SemiSupervisedVotingClassifier: members keep y = -1 and get their graph."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.base import clone
from sklearn.linear_model import LogisticRegression
from sklearn.naive_bayes import GaussianNB
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer

from sklearn_gvgplace import (
    ConfidenceTreeFuser,
    GraphRegularizedSAEClassifier,
    MultiLayerGVGTransformer,
    NodeTable,
)
from sklearn_gvgplace.baselines import LabeledOnlyClassifier
from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.fusion import SemiSupervisedVotingClassifier
from sklearn_gvgplace.persistence import load_model, save_model

FAST = dict(hidden_layer_sizes=(16, 8), pretrain_epochs=1, finetune_epochs=3)


def _members():
    return [
        ("lr", LabeledOnlyClassifier(LogisticRegression())),
        ("nb", LabeledOnlyClassifier(GaussianNB())),
    ]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**16), w=st.floats(0.1, 10.0))
def test_the_vote_is_the_weighted_mean_of_the_members(seed, w):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(30, 3))
    y = np.where(X[:, 0] > 0, 1, 0)
    y[rng.random(30) < 0.3] = -1
    y[:4] = [0, 1, 0, 1]  # both classes labelled
    vote = SemiSupervisedVotingClassifier(_members(), weights=[1.0, w]).fit(X, y)
    lr, nb = vote.named_estimators_.lr, vote.named_estimators_.nb
    expected = (lr.predict_proba(X) + w * nb.predict_proba(X)) / (1.0 + w)
    np.testing.assert_allclose(vote.predict_proba(X), expected)
    np.testing.assert_array_equal(vote.predict(X), vote.classes_[expected.argmax(1)])


def test_unlabelled_rows_reach_the_members_as_minus_one():
    seen = []

    class Spy(LabeledOnlyClassifier):
        def fit(self, X, y, **kw):
            seen.append(np.asarray(y).copy())
            return super().fit(X, y, **kw)

    X = np.arange(8.0)[:, None]
    y = np.array([0, 0, 1, 1, -1, -1, -1, -1])
    vote = SemiSupervisedVotingClassifier([("a", Spy(LogisticRegression()))]).fit(X, y)
    np.testing.assert_array_equal(seen[0], y)
    np.testing.assert_array_equal(vote.classes_, [0, 1])


def test_nested_parameters_clone_and_errors():
    vote = SemiSupervisedVotingClassifier(_members())
    assert vote.get_params()["lr__estimator__C"] == 1.0
    vote.set_params(lr__estimator__C=0.5)
    assert clone(vote).get_params()["lr__estimator__C"] == 0.5
    X, y = np.arange(6.0)[:, None], np.array([0, 0, 1, 1, -1, -1])
    with pytest.raises(ValueError, match="weights has 1 entries for 2"):
        SemiSupervisedVotingClassifier(_members(), weights=[1.0]).fit(X, y)
    with pytest.raises(ValueError, match="no labelled row"):
        SemiSupervisedVotingClassifier(_members()).fit(X, np.full(6, -1))
    with pytest.raises(ValueError, match="non-empty"):
        SemiSupervisedVotingClassifier([]).fit(X, y)
    with pytest.raises(TypeError, match="needs fit and predict_proba"):
        SemiSupervisedVotingClassifier([("f", FunctionTransformer())]).fit(X, y)


@pytest.fixture(scope="module")
def layered():
    table = NodeTable.from_graphs(
        [make_office_building(scale=0.4, random_state=s) for s in (0, 1)]
    )
    y = table.labels.copy()
    y[table.map_ids == 1] = -1
    return MultiLayerGVGTransformer(n_layers=2).fit_transform(table), y


def test_each_network_of_a_vote_inside_the_fuser_trains_with_its_layer_graph(layered):
    X, y = layered
    vote = SemiSupervisedVotingClassifier(
        [
            ("ranges", GraphRegularizedSAEClassifier(random_state=0, **FAST)),
            (
                "hand",
                make_pipeline(
                    FunctionTransformer(),
                    GraphRegularizedSAEClassifier(
                        random_state=1, hand_features=True, **FAST
                    ),
                ),
            ),
        ]
    )
    fuser = ConfidenceTreeFuser(vote).fit(X, y)
    for layer_vote in fuser.estimators_:
        ranges, hand = layer_vote.estimators_
        assert ranges.history_["finetune_graph_loss"][-1] > 0
        assert hand[-1].history_["finetune_graph_loss"][-1] > 0
        assert hand[-1].hand_features_ is not None
    np.testing.assert_allclose(fuser.predict_proba(X).sum(axis=1), 1.0)


def test_a_fused_vote_of_networks_survives_a_model_file(layered, tmp_path):
    X, y = layered
    vote = SemiSupervisedVotingClassifier(
        [
            ("ranges", GraphRegularizedSAEClassifier(random_state=0, **FAST)),
            (
                "hand",
                GraphRegularizedSAEClassifier(
                    random_state=1, hand_features=True, **FAST
                ),
            ),
        ]
    )
    fuser = ConfidenceTreeFuser(vote).fit(X, y)
    proba = fuser.predict_proba(X)
    path = save_model(fuser, tmp_path / "vote.gvgmodel")
    np.testing.assert_array_equal(load_model(path).predict_proba(X), proba)
