"""Transductive cross-validation: the test maps take part in training, unlabelled."""

import time
import traceback
import warnings
from collections import Counter
from numbers import Real

import numpy as np
from joblib import Parallel, delayed
from sklearn.base import clone, is_classifier
from sklearn.exceptions import FitFailedWarning
from sklearn.metrics import check_scoring
from sklearn.model_selection import check_cv
from sklearn.utils import _safe_indexing

from ..utils import UNLABELED

__all__ = ["transductive_cross_validate"]


def _scorer(estimator, scoring):
    """One callable giving a dict of scores, and the names it gives (None: unknown)."""
    if scoring is None or isinstance(scoring, str) or callable(scoring):
        single = check_scoring(estimator, scoring=scoring)

        def score(est, X, y):
            value = single(est, X, y)
            # A callable may return a dict of scores, as in cross_validate.
            return value if isinstance(value, dict) else {"score": value}

        return score, None
    if isinstance(scoring, list | tuple | set):
        scorers = {name: check_scoring(estimator, scoring=name) for name in scoring}
    elif isinstance(scoring, dict):
        scorers = {
            name: check_scoring(estimator, scoring=s) for name, s in scoring.items()
        }
    else:
        raise ValueError(
            "scoring must be None, a string, a callable, a list or a dict; got "
            f"{scoring!r}."
        )

    def score(est, X, y):
        return {name: s(est, X, y) for name, s in scorers.items()}

    return score, list(scorers)


def _hide_labels(y, rows):
    """A copy of ``y`` whose ``rows`` carry the unlabelled marker of its dtype."""
    kind = y.dtype.kind
    if kind in "US":
        # Widen the strings so that "-1" is not cut to "-".
        marker = str(UNLABELED) if kind == "U" else str(UNLABELED).encode()
        out = y.astype(np.result_type(y.dtype, np.asarray(marker).dtype))
    elif kind in "bu":
        marker = UNLABELED
        out = y.astype(np.promote_types(y.dtype, np.int8))
    else:
        marker = UNLABELED
        out = y.copy()
    out[rows] = marker
    return out


def _outside(rows, n):
    mask = np.ones(n, dtype=bool)
    mask[rows] = False
    return mask


def _fit_and_score(
    estimator,
    X,
    y,
    train,
    test,
    scorer,
    params,
    return_train_score,
    score_on,
    error_score,
):
    n = y.shape[0]
    result = {"estimator": estimator, "fit_error": None, "train": None}
    start = time.perf_counter()
    try:
        estimator.fit(X, _hide_labels(y, _outside(train, n)), **params)
    except Exception:
        if error_score == "raise":
            raise
        result["fit_time"] = time.perf_counter() - start
        result["score_time"] = 0.0
        result["test"] = None
        result["fit_error"] = traceback.format_exc()
        return result
    result["fit_time"] = time.perf_counter() - start

    def score(rows):
        if score_on == "all":
            # The predictions on every row, scored on `rows` only.
            return scorer(estimator, X, _hide_labels(y, _outside(rows, n)))
        return scorer(estimator, _safe_indexing(X, rows), y[rows])

    start = time.perf_counter()
    result["test"] = score(test)
    result["score_time"] = time.perf_counter() - start
    if return_train_score:
        result["train"] = score(train)
    return result


def _warn_fit_failures(results, error_score):
    failed = [r["fit_error"] for r in results if r["fit_error"] is not None]
    if not failed:
        return
    details = "\n".join(
        f"{'-' * 80}\n{count} fits failed with the following error:\n{error}"
        for error, count in Counter(failed).items()
    )
    warnings.warn(
        f"\n{len(failed)} fits failed out of a total of {len(results)}.\n"
        f"The score on these train-test partitions will be set to {error_score}.\n"
        "If these failures are not expected, you can try to debug them by "
        "setting error_score='raise'.\n\nBelow are more details about the "
        f"failures:\n{details}",
        FitFailedWarning,
        stacklevel=3,
    )


def _score_arrays(results, which, names, error_score):
    """``{name: array over the splits}``; a failed split scores ``error_score``."""
    if names is None:
        done = [r[which] for r in results if r[which] is not None]
        names = list(done[0]) if done else ["score"]
    return {
        name: np.array(
            [error_score if r[which] is None else r[which][name] for r in results]
        )
        for name in names
    }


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
    score_on="test",
    return_train_score=False,
    return_estimator=False,
    return_indices=False,
    error_score=np.nan,
):
    """Cross-validate a semi-supervised estimator transductively.

    For each split, the estimator is fitted on **all** rows of ``X``; only the
    training rows keep their labels, every other row is given as unlabelled
    (:data:`~sklearn_gvgplace.utils.UNLABELED`). This is the paper's set-up:
    the test maps take part in training, unlabelled. The test rows are then
    scored. The result has the form of
    :func:`sklearn.model_selection.cross_validate`.

    Parameters
    ----------
    estimator : estimator
        A semi-supervised estimator (it must accept -1 labels in ``fit``).
    X : NodeTable, LayeredGraph or array-like of shape (n_samples, ...)
        Rows; indexed with :func:`sklearn.utils._safe_indexing` for scoring
        when ``score_on="test"``.
    y : array-like of shape (n_samples,)
        Labels, -1 for rows that are unlabelled anyway ("-1" for strings).
    groups : array-like of shape (n_samples,), default=None
        Group of each row (the maps: ``X.map_ids``), for group splitters.
    cv : int, cross-validation generator or iterable, default=None
        As in ``cross_validate``; e.g. ``LeaveManyOut()`` for the paper's
        protocol or ``GroupKFold``.
    scoring : str, callable, list, tuple or dict, default=None
        As in ``cross_validate`` (a callable may return a dict of scores). Use
        :data:`~sklearn_gvgplace.metrics.labeled_accuracy` so that rows
        unlabelled in ``y`` are not counted.
    params : dict, default=None
        Passed to ``fit``.
    n_jobs : int, default=None
        Splits run in parallel with joblib.
    score_on : {"test", "all"}, default="test"
        ``"test"``: the scorers get the test rows, ``X[test]`` and ``y[test]``,
        as in ``cross_validate``. ``"all"``: they get the whole ``X`` and ``y``
        with every row outside the test rows unlabelled, so that the
        estimator's predictions on the graph it was fitted on are scored on
        the test rows by a scorer that skips unlabelled rows; for an ``X``
        that cannot be indexed by row (a LayeredGraph).
    return_train_score, return_estimator, return_indices : bool, default=False
        As in ``cross_validate``.
    error_score : "raise" or float, default=np.nan
        Score given to a split whose fit fails, with a
        :class:`~sklearn.exceptions.FitFailedWarning`; ``"raise"`` raises
        the fit's error.

    Returns
    -------
    scores : dict of arrays
        ``fit_time``, ``score_time``, ``test_score`` (or ``test_<name>``), and
        optionally ``train_*``, ``estimator``, ``indices``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.semi_supervised import LabelSpreading
    >>> from sklearn_gvgplace.metrics import labeled_accuracy
    >>> from sklearn_gvgplace.model_selection import (LeaveManyOut,
    ...                                               transductive_cross_validate)
    >>> rng = np.random.default_rng(0)
    >>> X = np.r_[rng.normal(0, 1, (30, 2)), rng.normal(4, 1, (30, 2))]
    >>> y = np.r_[np.zeros(30, int), np.ones(30, int)]
    >>> groups = np.tile([0, 1, 2], 20)
    >>> res = transductive_cross_validate(LabelSpreading(), X, y, groups=groups,
    ...                                   cv=LeaveManyOut(), scoring=labeled_accuracy)
    >>> res["test_score"].round(2).tolist()
    [1.0, 1.0, 1.0]
    """
    y = np.asarray(y)
    if not (error_score == "raise" or isinstance(error_score, Real)):
        raise ValueError(
            f"error_score must be 'raise' or a number; got {error_score!r}."
        )
    if score_on not in ("test", "all"):
        raise ValueError(f"score_on must be 'test' or 'all'; got {score_on!r}.")
    cv = check_cv(cv, y, classifier=is_classifier(estimator))
    splits = list(cv.split(X, y, groups))
    scorer, names = _scorer(estimator, scoring)
    results = Parallel(n_jobs=n_jobs)(
        delayed(_fit_and_score)(
            clone(estimator),
            X,
            y,
            train,
            test,
            scorer,
            params or {},
            return_train_score,
            score_on,
            error_score,
        )
        for train, test in splits
    )
    _warn_fit_failures(results, error_score)
    out = {
        "fit_time": np.array([r["fit_time"] for r in results]),
        "score_time": np.array([r["score_time"] for r in results]),
    }
    for name, values in _score_arrays(results, "test", names, error_score).items():
        out[f"test_{name}"] = values
    if return_train_score:
        train_scores = _score_arrays(results, "train", names, error_score)
        for name, values in train_scores.items():
            out[f"train_{name}"] = values
    if return_estimator:
        out["estimator"] = [r["estimator"] for r in results]
    if return_indices:
        out["indices"] = {
            "train": [train for train, _ in splits],
            "test": [test for _, test in splits],
        }
    return out
