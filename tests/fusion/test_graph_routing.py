"""The layer graph reaches the estimators that request it, and only those."""

import warnings

import numpy as np
import pytest
import sklearn
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer

from sklearn_gvgplace import (
    ConfidenceTreeFuser,
    GraphCRFClassifier,
    GraphRegularizedSAEClassifier,
    MultiLayerGVGTransformer,
    NodeTable,
    make_gvg_pipeline,
)
from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.utils import GraphNotRequestedWarning

FAST = dict(hidden_layer_sizes=(16, 8), pretrain_epochs=1, finetune_epochs=3)


@pytest.fixture(scope="module")
def layered():
    table = NodeTable.from_graphs(
        [make_office_building(scale=0.4, random_state=s) for s in (0, 1)]
    )
    y = table.labels.copy()
    y[table.map_ids == 1] = -1  # the second map takes part unlabelled
    return MultiLayerGVGTransformer(n_layers=2).fit_transform(table), y


def _sae(**params):
    return GraphRegularizedSAEClassifier(random_state=0, **FAST, **params)


def _graph_losses(fuser):
    """Last graph-loss value of every layer's SAE, wherever it sits."""
    losses = []
    for est in fuser.estimators_:
        # A vote (the default pipeline's) holds one network per member.
        for member in getattr(est, "estimators_", [est]):
            sae = member[-1] if hasattr(member, "steps") else member
            losses.append(sae.history_["finetune_graph_loss"][-1])
    return np.array(losses)


def test_graph_loss_is_nonzero_inside_make_gvg_pipeline():
    table = NodeTable.from_graphs([make_office_building(scale=0.4, random_state=0)])
    pipe = make_gvg_pipeline(n_layers=2, random_state=0, **FAST)
    pipe.fit(table, table.labels)
    assert (_graph_losses(pipe[-1]) > 0).all()


def test_graph_loss_is_nonzero_inside_a_wrapped_pipeline(layered):
    X, y = layered
    wrapped = make_pipeline(FunctionTransformer(), _sae())
    with warnings.catch_warnings():
        warnings.simplefilter("error", GraphNotRequestedWarning)
        fuser = ConfidenceTreeFuser(wrapped).fit(X, y)
    assert (_graph_losses(fuser) > 0).all()
    # routing was enabled for the call only
    assert not sklearn.get_config()["enable_metadata_routing"]


def test_graph_reaches_the_pipeline_under_global_routing(layered):
    X, y = layered
    with sklearn.config_context(enable_metadata_routing=True):
        fuser = ConfidenceTreeFuser(make_pipeline(FunctionTransformer(), _sae()))
        fuser.fit(X, y)
        assert (_graph_losses(fuser) > 0).all()
        proba = fuser.predict_proba(X)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)


def test_graph_false_request_trains_without_the_graph_and_silently(layered):
    X, y = layered
    with sklearn.config_context(enable_metadata_routing=True):
        sae = _sae().set_fit_request(graph=False)
        with warnings.catch_warnings():
            warnings.simplefilter("error", GraphNotRequestedWarning)
            fuser = ConfidenceTreeFuser(sae).fit(X, y)
    assert (_graph_losses(fuser) == 0).all()


class _GraphTaker(ClassifierMixin, BaseEstimator):
    """Takes graph= but, like most third-party estimators, requests nothing."""

    def fit(self, X, y, graph=None):
        self.got_graph_ = graph is not None
        self.classes_ = np.unique(y[y != -1])
        return self

    def predict_proba(self, X):
        return np.full((len(X), self.classes_.size), 1.0 / self.classes_.size)


def test_a_graph_estimator_that_did_not_request_it_warns(layered):
    X, y = layered
    with pytest.warns(GraphNotRequestedWarning, match="takes graph= in fit"):
        fuser = ConfidenceTreeFuser(_GraphTaker()).fit(X, y)
    assert not any(est.got_graph_ for est in fuser.estimators_)
    with pytest.warns(GraphNotRequestedWarning, match="_graphtaker of Pipeline"):
        ConfidenceTreeFuser(make_pipeline(FunctionTransformer(), _GraphTaker())).fit(
            X, y
        )


def test_a_requesting_estimator_gets_the_graph_of_its_layer(layered):
    X, y = layered

    class Requesting(_GraphTaker):
        __metadata_request__fit = {"graph": True}

        def fit(self, X, y, graph=None):
            self.shape_ = None if graph is None else graph.shape
            return super().fit(X, y, graph)

    fuser = ConfidenceTreeFuser(Requesting()).fit(X, y)
    assert [est.shape_ for est in fuser.estimators_] == [
        layer.adjacency.shape for layer in X.layers
    ]


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
def test_crf_gets_the_graph_at_prediction(layered, monkeypatch):
    X, y = layered
    seen = []
    original = GraphCRFClassifier.predict_proba

    def spy(self, X, graph=None):
        seen.append(graph is not None)
        return original(self, X, graph=graph)

    monkeypatch.setattr(GraphCRFClassifier, "predict_proba", spy)
    crf = GraphCRFClassifier(estimator=LogisticRegression(max_iter=300), cv=None)
    ConfidenceTreeFuser(crf).fit(X, y).predict(X)
    assert seen == [True] * X.n_layers
