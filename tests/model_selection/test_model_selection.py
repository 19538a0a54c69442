"""transductive_cross_validate: failed fits, label hiding, and the paper protocol."""

import numpy as np
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.exceptions import FitFailedWarning
from sklearn.semi_supervised import LabelSpreading

from sklearn_gvgplace import ConfidenceTreeFuser, GraphRegularizedSAEClassifier
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.experiments import run_paper_protocol
from sklearn_gvgplace.metrics import labeled_accuracy, labeled_accuracy_score
from sklearn_gvgplace.model_selection import (
    LeaveManyOut,
    transductive_cross_validate,
)
from sklearn_gvgplace.utils import unlabeled_mask

FAST = dict(hidden_layer_sizes=(24, 8), pretrain_epochs=2, finetune_epochs=5)


class FailsOnGroup(ClassifierMixin, BaseEstimator):
    """LabelSpreading that fails when group ``bad`` (column 0 of X) is labelled."""

    def __init__(self, bad=1):
        self.bad = bad

    def fit(self, X, y):
        labelled = ~unlabeled_mask(y)
        if np.any(X[labelled, 0] == self.bad):
            raise ValueError("cannot learn from this group")
        self.model_ = LabelSpreading().fit(X[:, 1:], y)
        self.classes_ = self.model_.classes_
        return self

    def predict(self, X):
        return self.model_.predict(X[:, 1:])


class RecordsLabels(ClassifierMixin, BaseEstimator):
    """Keeps the labels it was fitted with; predicts the first class."""

    def fit(self, X, y):
        self.y_ = np.asarray(y)
        self.classes_ = np.unique(self.y_[~unlabeled_mask(self.y_)])
        return self

    def predict(self, X):
        return np.full(len(X), self.classes_[0])


def _toy():
    rng = np.random.default_rng(0)
    groups = np.tile([0, 1, 2], 20)
    y = np.tile([0, 1], 30)
    X = np.c_[groups, y[:, None] * 4 + rng.normal(0, 1, (60, 2))]
    return X, y, groups


def test_failed_fit_warns_and_scores_nan():
    X, y, groups = _toy()
    with pytest.warns(FitFailedWarning, match="1 fits failed out of a total of 3"):
        res = transductive_cross_validate(
            FailsOnGroup(),
            X,
            y,
            groups=groups,
            cv=LeaveManyOut(),
            scoring=labeled_accuracy,
            return_train_score=True,
        )
    assert np.isnan(res["test_score"][1]) and np.isnan(res["train_score"][1])
    assert np.isfinite(res["test_score"][[0, 2]]).all()
    # The warning gives the fit's error, and error_score sets the score.
    with pytest.warns(FitFailedWarning, match="cannot learn from this group"):
        res = transductive_cross_validate(
            FailsOnGroup(), X, y, groups=groups, cv=LeaveManyOut(), error_score=-1.0
        )
    assert res["test_score"][1] == -1.0


def test_error_score_raise_raises_the_fit_error():
    X, y, groups = _toy()
    with pytest.raises(ValueError, match="cannot learn from this group"):
        transductive_cross_validate(
            FailsOnGroup(), X, y, groups=groups, cv=LeaveManyOut(), error_score="raise"
        )
    with pytest.raises(ValueError, match="error_score"):
        transductive_cross_validate(FailsOnGroup(), X, y, error_score="ignore")
    with pytest.raises(ValueError, match="score_on"):
        transductive_cross_validate(FailsOnGroup(), X, y, score_on="train")


@pytest.mark.parametrize(
    "y, marker",
    [
        (np.array(["a", "b"] * 3), "-1"),  # "<U1" must not cut "-1" to "-"
        (np.array([1, 2] * 3, dtype=np.uint8), -1),
        (np.array([1.0, 2.0] * 3), -1),
        (np.array(["a", "b"] * 3, dtype=object), -1),
    ],
)
def test_hidden_rows_carry_the_unlabelled_marker(y, marker):
    X = np.zeros((6, 1))
    groups = np.repeat([0, 1, 2], 2)
    res = transductive_cross_validate(
        RecordsLabels(),
        X,
        y,
        groups=groups,
        cv=LeaveManyOut(train_groups=[0]),
        return_estimator=True,
    )
    seen = res["estimator"][0].y_
    assert unlabeled_mask(seen).tolist() == [False, False] + [True] * 4
    assert seen[2] == marker
    assert seen[:2].tolist() == y[:2].tolist()


def test_dict_scorer_and_scoring_on_all_rows():
    X, y, groups = _toy()

    def per_group(estimator, X_all, y_test):
        # score_on="all": every row, the non-test rows unlabelled.
        assert len(X_all) == len(X)
        pred = estimator.predict(X_all)
        return {
            f"g{g}": labeled_accuracy_score(y_test[groups == g], pred[groups == g])
            for g in range(3)
        }

    res = transductive_cross_validate(
        FailsOnGroup(bad=7),
        X,
        y,
        groups=groups,
        cv=LeaveManyOut(),
        scoring=per_group,
        score_on="all",
    )
    assert {"test_g0", "test_g1", "test_g2"} <= set(res)
    # The training group is unlabelled in the scorer's y: NaN.
    assert np.isnan(
        np.diag(np.c_[res["test_g0"], res["test_g1"], res["test_g2"]])
    ).all()


def test_run_paper_protocol_is_transductive_cross_validate():
    graphs = make_buildings(n_buildings=2, scale=0.3, random_state=0)
    results = run_paper_protocol(
        graphs,
        train_maps=(0, 1),
        n_layers=2,
        lambdas=(0.0,),
        classifier_params=FAST,
        baselines={},
    )
    layered = results["layered"]
    cv = transductive_cross_validate(
        ConfidenceTreeFuser(
            GraphRegularizedSAEClassifier(lambda_graph=0.0, random_state=0, **FAST)
        ),
        layered,
        np.asarray(results["labels"]),
        groups=layered.map_ids,
        cv=LeaveManyOut(),
        scoring=labeled_accuracy,
        score_on="all",
    )
    expected = [run["rows"][0]["fused lambda=0"] for run in results["runs"]]
    np.testing.assert_array_equal(cv["test_score"], expected)
