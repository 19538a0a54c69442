"""Temperature scaling on held-out maps: MapCalibratedClassifierCV, fit_temperature."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.special import log_softmax, softmax
from sklearn.linear_model import LogisticRegression
from sklearn.naive_bayes import GaussianNB

from sklearn_gvgplace import NodeTable, make_gvg_pipeline
from sklearn_gvgplace.baselines import LabeledOnlyClassifier
from sklearn_gvgplace.calibration import MapCalibratedClassifierCV, fit_temperature
from sklearn_gvgplace.calibration._held_out import _scaled_proba
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.metrics import expected_calibration_error
from sklearn_gvgplace.persistence import load_model, save_model

FAST = dict(hidden_layer_sizes=(24, 8), pretrain_epochs=2, finetune_epochs=5)


def _log_loss(proba, y_index):
    return -np.log(np.clip(proba[np.arange(len(y_index)), y_index], 1e-12, 1)).mean()


def test_fit_temperature_recovers_the_temperature_of_the_data():
    rng = np.random.default_rng(0)
    logits = rng.normal(scale=3.0, size=(6000, 4))
    # Labels drawn at temperature 2: the probabilities softmax(logits) are
    # over-confident by exactly that factor.
    truth = softmax(logits / 2.0, axis=1)
    y = np.array([rng.choice(4, p=p) for p in truth])
    found = fit_temperature(softmax(logits, axis=1), y)
    assert found == pytest.approx(2.0, rel=0.1)


@settings(max_examples=40, deadline=None)
@given(
    proba=arrays(
        np.float64,
        st.tuples(st.integers(2, 40), st.integers(2, 5)),
        elements=st.floats(0.01, 1.0),
    ),
    seed=st.integers(0, 2**16),
)
def test_the_fitted_temperature_never_loses_log_loss_and_keeps_every_argmax(
    proba, seed
):
    proba = proba / proba.sum(axis=1, keepdims=True)
    y = np.random.default_rng(seed).integers(0, proba.shape[1], proba.shape[0])
    t = fit_temperature(proba, y)
    assert 1 / 20 - 1e-9 <= t <= 20 + 1e-9
    scaled = _scaled_proba(proba, t)
    np.testing.assert_allclose(scaled.sum(axis=1), 1.0)
    # T = 1 is inside the search range, so the optimum is no worse than it.
    assert _log_loss(scaled, y) <= _log_loss(proba, y) + 1e-6
    top = proba.max(axis=1, keepdims=True)
    unique_top = (proba >= top - 1e-9).sum(axis=1) == 1
    np.testing.assert_array_equal(
        scaled.argmax(axis=1)[unique_top], proba.argmax(axis=1)[unique_top]
    )


def test_temperature_one_is_the_identity():
    proba = softmax(np.random.default_rng(1).normal(size=(10, 3)), axis=1)
    np.testing.assert_allclose(_scaled_proba(proba, 1.0), proba)
    np.testing.assert_allclose(
        np.log(_scaled_proba(proba, 2.0)), log_softmax(np.log(proba) / 2.0, axis=1)
    )


def test_fit_temperature_rejects_bad_input():
    with pytest.raises(ValueError, match="aligned"):
        fit_temperature(np.ones((3, 2)) / 2, [0, 1])
    with pytest.raises(ValueError, match="y_index"):
        fit_temperature(np.ones((2, 2)) / 2, [0, 2])
    with pytest.raises(ValueError, match="NaN"):
        fit_temperature(np.array([[np.nan, 1.0], [0.5, 0.5]]), [0, 1])


def _overconfident_data(seed=0):
    # Ten copies of two noisy features: naive Bayes counts the evidence ten
    # times and is far too sure of itself.
    rng = np.random.default_rng(seed)
    y = rng.integers(0, 2, 600)
    base = y[:, None] + rng.normal(scale=1.0, size=(600, 2))
    X = np.repeat(base, 10, axis=1) + rng.normal(scale=0.05, size=(600, 20))
    return X, y, np.repeat(np.arange(6), 100)


def test_an_overconfident_model_is_flattened_and_its_ece_falls_on_new_maps():
    X, y, maps = _overconfident_data(0)
    clf = MapCalibratedClassifierCV(LabeledOnlyClassifier(GaussianNB()), cv=3)
    clf.fit(X, y, groups=maps)
    assert clf.temperature_ > 2
    X_new, y_new, _ = _overconfident_data(1)
    raw = clf.estimator_.predict_proba(X_new)
    calibrated = clf.predict_proba(X_new)
    assert expected_calibration_error(
        y_new, calibrated, labels=clf.classes_
    ) < 0.5 * expected_calibration_error(y_new, raw, labels=clf.classes_)
    np.testing.assert_array_equal(clf.predict(X_new), clf.estimator_.predict(X_new))


def test_held_out_probabilities_come_from_models_that_did_not_see_those_labels():
    X, y, maps = _overconfident_data(0)
    y = y.copy()
    y[maps == 5] = -1  # a map with no labels: never held out, always in training
    clf = MapCalibratedClassifierCV(LabeledOnlyClassifier(LogisticRegression()))
    clf.fit(X, y, groups=maps)
    np.testing.assert_array_equal(clf.held_out_index_, np.flatnonzero(y != -1))
    np.testing.assert_allclose(clf.held_out_proba_.sum(axis=1), 1.0)
    # A model fitted on every label predicts its own training rows at least
    # as confidently as the held-out ones were predicted, on average.
    own = clf.estimator_.predict_proba(X[y != -1])
    held_correct = clf.held_out_proba_[np.arange(len(clf.held_out_index_)), y[y != -1]]
    own_correct = own[np.arange(len(own)), y[y != -1]]
    assert own_correct.mean() >= held_correct.mean() - 1e-3


def test_clear_errors():
    X, y, maps = _overconfident_data(0)
    clf = MapCalibratedClassifierCV(LabeledOnlyClassifier(LogisticRegression()), cv=7)
    with pytest.raises(
        ValueError, match="at least 7 maps with labelled rows; there are 6"
    ):
        clf.fit(X, y, groups=maps)
    with pytest.raises(ValueError, match="no labelled row"):
        clf.fit(X, np.full(600, -1), groups=maps)
    with pytest.raises(ValueError, match="groups must have one entry per row"):
        clf.fit(X, y, groups=maps[:10])
    with pytest.raises(ValueError, match="y has 10 labels but X has 600 rows"):
        clf.fit(X, y[:10])


def test_without_groups_rows_are_stratified_and_seeded():
    X, y, _ = _overconfident_data(0)
    a = MapCalibratedClassifierCV(LabeledOnlyClassifier(GaussianNB()), random_state=0)
    b = MapCalibratedClassifierCV(LabeledOnlyClassifier(GaussianNB()), random_state=0)
    assert a.fit(X, y).temperature_ == b.fit(X, y).temperature_


@pytest.fixture(scope="module")
def table():
    return NodeTable.from_graphs(
        make_buildings(n_buildings=3, scale=0.3, random_state=0)
    )


def test_the_gvg_pipeline_is_calibrated_on_held_out_maps_of_a_node_table(
    table, tmp_path
):
    pipe = make_gvg_pipeline(n_layers=2, random_state=0, **FAST)
    clf = MapCalibratedClassifierCV(pipe, cv=3).fit(table, table.labels)
    assert np.isfinite(clf.temperature_) and clf.temperature_ > 0
    assert clf.held_out_proba_.shape == (len(table), len(clf.classes_))
    proba = clf.predict_proba(table)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    np.testing.assert_array_equal(clf.predict(table), clf.estimator_.predict(table))
    # A model file holds the calibrated pipeline; no pickle involved.
    path = save_model(clf, tmp_path / "calibrated.gvgmodel")
    np.testing.assert_allclose(load_model(path).predict_proba(table), proba)
