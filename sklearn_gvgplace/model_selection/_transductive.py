"""Transductive cross-validation: the test maps take part in training, unlabelled."""

import time
from numbers import Real

import numpy as np
from joblib import Parallel, delayed
from sklearn.base import clone, is_classifier
from sklearn.metrics import check_scoring
from sklearn.model_selection import check_cv
from sklearn.utils import _safe_indexing

__all__ = ["transductive_cross_validate"]

UNLABELLED = -1


def _scorers(estimator, scoring):
    if scoring is None or isinstance(scoring, str) or callable(scoring):
        return {"score": check_scoring(estimator, scoring=scoring)}, True
    if isinstance(scoring, list | tuple | set):
        return {name: check_scoring(estimator, scoring=name) for name in scoring}, False
    if isinstance(scoring, dict):
        return {
            name: check_scoring(estimator, scoring=s) for name, s in scoring.items()
        }, False
    raise ValueError(
        "scoring must be None, a string, a callable, a list or a dict; got "
        f"{scoring!r}."
    )


def _fit_and_score(
    estimator,
    X,
    y,
    train,
    test,
    scorers,
    params,
    return_train_score,
    return_estimator,
    error_score,
):
    y_fit = np.array(y, copy=True)
    hidden = np.ones(y_fit.shape[0], dtype=bool)
    hidden[train] = False
    y_fit[hidden] = UNLABELLED
    result = {}
    start = time.perf_counter()
    try:
        estimator.fit(X, y_fit, **params)
    except Exception:
        if error_score == "raise":
            raise
        result["fit_time"] = time.perf_counter() - start
        result["score_time"] = 0.0
        result["test"] = {name: error_score for name in scorers}
        if return_train_score:
            result["train"] = {name: error_score for name in scorers}
        result["estimator"] = estimator
        return result
    result["fit_time"] = time.perf_counter() - start
    start = time.perf_counter()
    X_test, y_test = _safe_indexing(X, test), np.asarray(y)[test]
    result["test"] = {name: s(estimator, X_test, y_test) for name, s in scorers.items()}
    result["score_time"] = time.perf_counter() - start
    if return_train_score:
        X_train, y_train = _safe_indexing(X, train), np.asarray(y)[train]
        result["train"] = {
            name: s(estimator, X_train, y_train) for name, s in scorers.items()
        }
    result["estimator"] = estimator
    return result


def transductive_cross_validate(
    estimator,
    X,
    y,
    *,
    groups=None,
    cv=None,
    scoring=None,
    params=None,
    n_jobs=None,
    return_train_score=False,
    return_estimator=False,
    return_indices=False,
    error_score=np.nan,
):
    """Cross-validate a semi-supervised estimator transductively.

    For each split, the estimator is fitted on **all** rows of ``X``; only the
    training rows keep their labels, every other row is given as unlabelled
    (-1). This is the paper's set-up: the test maps take part in training,
    unlabelled. The test rows are then scored. The result has the form of
    :func:`sklearn.model_selection.cross_validate`.

    Parameters
    ----------
    estimator : estimator
        A semi-supervised estimator (it must accept -1 labels in ``fit``).
    X : NodeTable or array-like of shape (n_samples, ...)
        Rows; indexed with :func:`sklearn.utils._safe_indexing` for scoring.
    y : array-like of shape (n_samples,)
        Labels, -1 for rows that are unlabelled anyway.
    groups : array-like of shape (n_samples,), default=None
        Group of each row (the maps: ``X.map_ids``), for group splitters.
    cv : int, cross-validation generator or iterable, default=None
        As in ``cross_validate``; e.g. ``LeaveManyOut()`` for the paper's
        protocol or ``GroupKFold``.
    scoring : str, callable, list, tuple or dict, default=None
        As in ``cross_validate``. Use
        :data:`~sklearn_gvgplace.metrics.labelled_accuracy` so that rows
        unlabelled in ``y`` are not counted.
    params : dict, default=None
        Passed to ``fit``.
    n_jobs : int, default=None
        Splits run in parallel with joblib.
    return_train_score, return_estimator, return_indices : bool, default=False
        As in ``cross_validate``.
    error_score : "raise" or float, default=np.nan
        Score given to a split whose fit fails.

    Returns
    -------
    scores : dict of arrays
        ``fit_time``, ``score_time``, ``test_score`` (or ``test_<name>``), and
        optionally ``train_*``, ``estimator``, ``indices``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.semi_supervised import LabelSpreading
    >>> from sklearn_gvgplace.metrics import labelled_accuracy
    >>> from sklearn_gvgplace.model_selection import (LeaveManyOut,
    ...                                               transductive_cross_validate)
    >>> rng = np.random.default_rng(0)
    >>> X = np.r_[rng.normal(0, 1, (30, 2)), rng.normal(4, 1, (30, 2))]
    >>> y = np.r_[np.zeros(30, int), np.ones(30, int)]
    >>> groups = np.tile([0, 1, 2], 20)
    >>> res = transductive_cross_validate(LabelSpreading(), X, y, groups=groups,
    ...                                   cv=LeaveManyOut(), scoring=labelled_accuracy)
    >>> res["test_score"].round(2).tolist()
    [1.0, 1.0, 1.0]
    """
    y = np.asarray(y)
    if not (error_score == "raise" or isinstance(error_score, Real)):
        raise ValueError("error_score must be 'raise' or a number.")
    cv = check_cv(cv, y, classifier=is_classifier(estimator))
    splits = list(cv.split(X, y, groups))
    scorers, single = _scorers(estimator, scoring)
    results = Parallel(n_jobs=n_jobs)(
        delayed(_fit_and_score)(
            clone(estimator),
            X,
            y,
            train,
            test,
            scorers,
            params or {},
            return_train_score,
            return_estimator,
            error_score,
        )
        for train, test in splits
    )
    out = {
        "fit_time": np.array([r["fit_time"] for r in results]),
        "score_time": np.array([r["score_time"] for r in results]),
    }
    for name in scorers:
        key = "score" if single else name
        out[f"test_{key}"] = np.array([r["test"][name] for r in results])
        if return_train_score:
            out[f"train_{key}"] = np.array([r["train"][name] for r in results])
    if return_estimator:
        out["estimator"] = [r["estimator"] for r in results]
    if return_indices:
        out["indices"] = {
            "train": [train for train, _ in splits],
            "test": [test for _, test in splits],
        }
    return out
