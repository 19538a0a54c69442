"""ClassBalancedSelfTrainingClassifier and its class-balanced choice of rows."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.linear_model import LogisticRegression
from sklearn.model_selection import GridSearchCV
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils._param_validation import InvalidParameterError

from sklearn_gvgplace.baselines import LabeledOnlyClassifier
from sklearn_gvgplace.semi_supervised import (
    ClassBalancedSelfTrainingClassifier,
    select_pseudo_labels,
)


def _blobs(n=240, n_labeled=30, seed=0):
    rng = np.random.RandomState(seed)
    centers = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 3.0]])
    y = rng.randint(3, size=n)
    X = centers[y] + rng.normal(scale=0.8, size=(n, 2))
    y_semi = y.copy()
    y_semi[n_labeled:] = -1
    return X, y, y_semi


def _base():
    return LabeledOnlyClassifier(LogisticRegression())


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 40).flatmap(
        lambda n: st.tuples(
            arrays(np.float64, (n, 3), elements=st.floats(0.01, 1.0)),
            arrays(np.bool_, n),
        )
    ),
    st.floats(0.01, 1.0),
)
def test_selection_is_the_top_share_of_each_predicted_class(data, fraction):
    raw, candidates = data
    proba = raw / raw.sum(axis=1, keepdims=True)
    classes = np.array([10, 20, 30])
    rows, labels = select_pseudo_labels(proba, classes, candidates, fraction)
    assert np.all(np.diff(rows) > 0) and np.all(candidates[rows])
    pred = proba.argmax(axis=1)
    np.testing.assert_array_equal(labels, classes[pred[rows]])
    chosen = np.zeros(len(proba), dtype=bool)
    chosen[rows] = True
    confidence = proba.max(axis=1)
    for k in range(3):
        pool = candidates & (pred == k)
        n_pool = int(pool.sum())
        assert (chosen & pool).sum() == (
            max(1, int(fraction * n_pool)) if n_pool else 0
        )
        # No unchosen candidate of the class is more confident than a chosen one.
        if (pool & ~chosen).any():
            assert confidence[pool & chosen].min() >= confidence[pool & ~chosen].max()


def test_one_round_pseudo_labels_unlabelled_rows_only():
    X, y, y_semi = _blobs()
    clf = ClassBalancedSelfTrainingClassifier(_base(), fraction=0.5).fit(X, y_semi)
    labeled = y_semi != -1
    # Labelled rows keep their labels; the pseudo-labels are half of each
    # class the first model predicts among the 210 unlabelled rows.
    np.testing.assert_array_equal(clf.pseudo_labels_[labeled], y_semi[labeled])
    got = clf.pseudo_labels_[~labeled] != -1
    assert clf.n_pseudo_labeled_.tolist() == [got.sum()]
    first = clone(_base()).fit(X, y_semi).predict(X[~labeled])
    for c in range(3):
        assert got[first == c].sum() == max(1, int(0.5 * (first == c).sum()))
    # On these blobs the confident half is nearly all right.
    assert np.mean(clf.pseudo_labels_[~labeled][got] == y[~labeled][got]) > 0.9
    assert clf.n_iter_ == 1 and set(clf.classes_) == {0, 1, 2}


def test_rounds_and_no_round():
    X, _, y_semi = _blobs()
    plain = clone(_base()).fit(X, y_semi)
    none = ClassBalancedSelfTrainingClassifier(_base(), max_iter=0).fit(X, y_semi)
    np.testing.assert_array_equal(none.predict(X), plain.predict(X))
    np.testing.assert_allclose(none.predict_proba(X), plain.predict_proba(X))
    assert none.n_iter_ == 0 and none.n_pseudo_labeled_.size == 0
    three = ClassBalancedSelfTrainingClassifier(_base(), max_iter=3).fit(X, y_semi)
    assert three.n_iter_ == 3 and three.n_pseudo_labeled_.size == 3
    # Every round chooses anew among all unlabelled rows, with the same share.
    assert np.all(np.abs(three.n_pseudo_labeled_ - 105) <= 3)
    # Fully labelled data: nothing to pseudo-label, one fit.
    _, y, _ = _blobs()
    full = ClassBalancedSelfTrainingClassifier(_base(), max_iter=2).fit(X, y)
    assert full.n_iter_ == 0
    np.testing.assert_array_equal(full.pseudo_labels_, y)


class _RecordsFitParams(ClassifierMixin, BaseEstimator):
    """Remembers what each fit received (labels, extra arguments)."""

    def fit(self, X, y, graph=None):
        self.seen_ = (np.asarray(y).copy(), graph)
        self.classes_ = np.unique(y[y != -1])
        return self

    def predict_proba(self, X):
        # Class of the first feature's sign, sure in proportion to |x0|.
        p = 1 / (1 + np.exp(-4 * np.asarray(X)[:, 0]))
        return np.column_stack([1 - p, p])


def test_every_fit_gets_every_row_and_the_fit_params():
    X, _, y_semi = _blobs(n=50, n_labeled=10)
    y_semi = np.where(X[:, 0] > 0, 1, 0)
    y_semi[10:] = -1
    graph = object()
    clf = ClassBalancedSelfTrainingClassifier(_RecordsFitParams()).fit(
        X, y_semi, graph=graph
    )
    labels, got_graph = clf.estimator_.seen_
    assert got_graph is graph and labels.shape == y_semi.shape
    np.testing.assert_array_equal(labels, clf.pseudo_labels_)
    assert (labels[10:] != -1).any() and (labels[10:] == -1).any()


def test_string_labels_and_a_pipeline_in_a_grid_search():
    X, y, y_semi = _blobs()
    names = np.array(["office", "corridor", "lab"])
    y_str = np.where(y_semi == -1, "-1", names[np.maximum(y_semi, 0)])
    clf = ClassBalancedSelfTrainingClassifier(
        LabeledOnlyClassifier(make_pipeline(StandardScaler(), LogisticRegression()))
    ).fit(X, y_str)
    assert set(clf.classes_) == set(names)
    assert set(clf.pseudo_labels_) <= set(names) | {"-1"}
    search = GridSearchCV(
        ClassBalancedSelfTrainingClassifier(_base()),
        {"fraction": [0.2, 0.8]},
        cv=3,
    ).fit(X, y)
    assert search.best_params_["fraction"] in (0.2, 0.8)


@pytest.mark.parametrize(
    "params, error",
    [
        ({"fraction": 0.0}, InvalidParameterError),
        ({"fraction": 1.5}, InvalidParameterError),
        ({"max_iter": -1}, InvalidParameterError),
    ],
)
def test_bad_parameters(params, error):
    X, _, y_semi = _blobs()
    with pytest.raises(error):
        ClassBalancedSelfTrainingClassifier(_base(), **params).fit(X, y_semi)


def test_no_labelled_row_is_a_clear_error():
    X, _, _ = _blobs(n=20)
    with pytest.raises(ValueError, match="no labelled row"):
        ClassBalancedSelfTrainingClassifier(_base()).fit(X, np.full(20, -1))
