"""Scores that ignore the unlabelled rows (y == -1)."""

import numpy as np
from sklearn.metrics import accuracy_score, confusion_matrix, make_scorer

from ..utils import labeled_mask

__all__ = ["labeled_accuracy", "labeled_accuracy_score", "labeled_confusion_matrix"]


def _labeled_rows(y_true, y_pred, sample_weight=None):
    """The rows of ``y_true != -1`` of both label arrays (and of the weights)."""
    y_true = np.asarray(y_true)
    y_pred = np.asarray(y_pred)
    if y_true.shape != y_pred.shape:
        raise ValueError(
            f"y_true has shape {y_true.shape} but y_pred has shape {y_pred.shape}."
        )
    keep = labeled_mask(y_true)
    if sample_weight is not None:
        sample_weight = np.asarray(sample_weight)[keep]
    return y_true[keep], y_pred[keep], sample_weight


def labeled_accuracy_score(y_true, y_pred, *, sample_weight=None):
    """Accuracy over the rows whose true label is not -1.

    Semi-supervised data mark unlabelled rows with -1 (scikit-learn's
    convention); plain accuracy would count them as errors.

    Parameters
    ----------
    y_true : array-like of shape (n_samples,)
        True labels, -1 for unlabelled rows.
    y_pred : array-like of shape (n_samples,)
        Predicted labels.
    sample_weight : array-like of shape (n_samples,), default=None

    Returns
    -------
    score : float
        NaN when no row is labelled.

    Examples
    --------
    >>> from sklearn_gvgplace.metrics import labeled_accuracy_score
    >>> labeled_accuracy_score([1, 2, -1, -1], [1, 3, 1, 2])
    0.5
    """
    y_true, y_pred, sample_weight = _labeled_rows(y_true, y_pred, sample_weight)
    if y_true.size == 0:
        return float("nan")
    return float(accuracy_score(y_true, y_pred, sample_weight=sample_weight))


def labeled_confusion_matrix(y_true, y_pred, *, labels=None, sample_weight=None):
    """Confusion matrix over the rows whose true label is not -1.

    Examples
    --------
    >>> from sklearn_gvgplace.metrics import labeled_confusion_matrix
    >>> labeled_confusion_matrix([1, 2, -1], [1, 1, 2], labels=[1, 2]).tolist()
    [[1, 0], [1, 0]]
    """
    y_true, y_pred, sample_weight = _labeled_rows(y_true, y_pred, sample_weight)
    return confusion_matrix(y_true, y_pred, labels=labels, sample_weight=sample_weight)


#: Scorer for ``cross_validate`` / ``GridSearchCV``: accuracy on labelled rows.
labeled_accuracy = make_scorer(labeled_accuracy_score)
