"""How far confidence is from accuracy, over the labelled rows."""

import numpy as np

from ..utils import labeled_mask

__all__ = ["expected_calibration_error", "reliability_bins"]


def reliability_bins(correct, confidence, *, n_bins=10):
    """Accuracy against confidence in equal-width bins, and their ECE.

    Parameters
    ----------
    correct : array-like of bool, shape (n_samples,)
        Whether each prediction is right.
    confidence : array-like of shape (n_samples,)
        The probability the model gave its prediction, in [0, 1].
    n_bins : int, default=10
        Equal-width bins on [0, 1] (empty bins are left out).

    Returns
    -------
    summary : dict
        ``ece``: the expected calibration error, the mean over bins of
        ``|accuracy - mean confidence|`` weighted by the bins' shares of
        rows; ``bins``: per non-empty bin ``confidence`` (mean), ``accuracy``
        and ``count``; ``n``: the number of rows.

    Examples
    --------
    >>> from sklearn_gvgplace.metrics import reliability_bins
    >>> s = reliability_bins([True, True, True, False], [0.9, 0.9, 0.6, 0.6])
    >>> round(s["ece"], 3), [b["count"] for b in s["bins"]]
    (0.2, [2, 2])
    """
    correct = np.asarray(correct, dtype=bool).ravel()
    confidence = np.asarray(confidence, dtype=np.float64).ravel()
    if correct.shape != confidence.shape:
        raise ValueError(
            f"correct has {correct.size} rows but confidence has {confidence.size}."
        )
    if confidence.size == 0:
        raise ValueError("reliability_bins: no rows.")
    if not np.all((confidence >= 0) & (confidence <= 1)):
        raise ValueError("confidence must lie in [0, 1] (no NaN).")
    if int(n_bins) < 1:
        raise ValueError(f"n_bins must be a positive integer; got {n_bins!r}.")
    n_bins = int(n_bins)
    edges = np.linspace(0.0, 1.0, n_bins + 1)
    which = np.clip(np.digitize(confidence, edges[1:-1]), 0, n_bins - 1)
    bins, ece = [], 0.0
    for b in range(n_bins):
        rows = which == b
        if not rows.any():
            continue
        accuracy, mean_conf = (
            float(correct[rows].mean()),
            float(confidence[rows].mean()),
        )
        ece += rows.mean() * abs(accuracy - mean_conf)
        bins.append(
            {"confidence": mean_conf, "accuracy": accuracy, "count": int(rows.sum())}
        )
    return {"ece": float(ece), "bins": bins, "n": int(confidence.size)}


def expected_calibration_error(y_true, y_proba, *, labels=None, n_bins=10):
    """Expected calibration error of class probabilities, labelled rows only.

    The gap between how sure a classifier is of its predicted class and how
    often that class is right, averaged over equal-width confidence bins
    weighted by their shares of rows (0 is perfect). Rows with
    ``y_true == -1`` are left out.

    Parameters
    ----------
    y_true : array-like of shape (n_samples,)
        True labels, -1 for unlabelled rows.
    y_proba : array-like of shape (n_samples, n_classes)
        Probabilities, columns in the order of ``labels``.
    labels : array-like of shape (n_classes,), default=None
        The classes of the columns (an estimator's ``classes_``); None means
        the sorted labels of ``y_true``, which must then be ``n_classes``.
    n_bins : int, default=10

    Returns
    -------
    ece : float
        In [0, 1].

    Examples
    --------
    >>> from sklearn_gvgplace.metrics import expected_calibration_error
    >>> proba = [[0.9, 0.1], [0.9, 0.1], [0.4, 0.6], [0.4, 0.6], [0.5, 0.5]]
    >>> round(expected_calibration_error([1, 2, 2, 2, -1], proba), 3)
    0.4
    """
    y_true = np.asarray(y_true)
    y_proba = np.asarray(y_proba, dtype=np.float64)
    if y_proba.ndim != 2 or y_proba.shape[0] != y_true.shape[0]:
        raise ValueError(
            f"y_proba must have shape (n_samples, n_classes) with n_samples = "
            f"{y_true.shape[0]}; got {y_proba.shape}."
        )
    keep = labeled_mask(y_true)
    labels = np.unique(y_true[keep]) if labels is None else np.asarray(labels)
    if labels.shape[0] != y_proba.shape[1]:
        raise ValueError(
            f"y_proba has {y_proba.shape[1]} columns but there are "
            f"{labels.shape[0]} labels {labels.tolist()}; pass labels=classes_."
        )
    predicted = labels[y_proba[keep].argmax(axis=1)]
    summary = reliability_bins(
        predicted == y_true[keep], y_proba[keep].max(axis=1), n_bins=n_bins
    )
    return summary["ece"]
