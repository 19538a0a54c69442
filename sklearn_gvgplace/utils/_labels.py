"""The one rule for unlabelled rows (``y == -1``) in semi-supervised data."""

import numpy as np

__all__ = ["UNLABELED", "labeled_mask", "unlabeled_mask"]

#: The marker of an unlabelled row, as in :mod:`sklearn.semi_supervised`.
UNLABELED = -1


def unlabeled_mask(y):
    """Which rows of ``y`` carry the unlabelled marker -1.

    The package's single rule, used by every estimator, metric and splitter:

    - numeric ``y``: ``y == -1``;
    - string ``y`` (numpy dtype ``U`` or ``S``): the string ``"-1"``, which is
      what numpy makes of a ``-1`` in a list of strings;
    - object ``y``: the integer ``-1`` (the convention of
      :class:`sklearn.semi_supervised.SelfTrainingClassifier`) or the string
      ``"-1"``.

    Parameters
    ----------
    y : array-like of shape (n_samples,)

    Returns
    -------
    mask : ndarray of bool, shape (n_samples,)

    Examples
    --------
    >>> from sklearn_gvgplace.utils import unlabeled_mask
    >>> unlabeled_mask([1, -1, 2]).tolist()
    [False, True, False]
    >>> unlabeled_mask(["room", "-1"]).tolist()
    [False, True]
    """
    y = np.asarray(y)
    kind = y.dtype.kind
    if kind in "biuf":
        return np.asarray(y == UNLABELED, dtype=bool)
    if kind == "U":
        return np.asarray(y == str(UNLABELED), dtype=bool)
    if kind == "S":
        return np.asarray(y == str(UNLABELED).encode(), dtype=bool)
    return np.fromiter(
        (
            (isinstance(v, str) and v == str(UNLABELED))
            or (not isinstance(v, (str, bytes)) and bool(v == UNLABELED))
            for v in y.ravel()
        ),
        dtype=bool,
        count=y.size,
    ).reshape(y.shape)


def labeled_mask(y):
    """Which rows of ``y`` are labelled: ``~unlabeled_mask(y)``, the same rule.

    Examples
    --------
    >>> from sklearn_gvgplace.utils import labeled_mask
    >>> labeled_mask([1, -1, 2]).tolist()
    [True, False, True]
    """
    return ~unlabeled_mask(y)


def _check_semi_supervised_target(X, y, owner):
    """``y`` as a 1-d array of one label per row of X, its labelled rows and
    their classes; a clear error when y is None, misaligned or all -1."""
    from sklearn.utils.multiclass import check_classification_targets
    from sklearn.utils.validation import _num_samples, column_or_1d

    if y is None:
        raise ValueError(f"{owner} requires y to be passed, but the target y is None.")
    y = column_or_1d(y, warn=True)
    if y.shape[0] != _num_samples(X):
        raise ValueError(f"y has {y.shape[0]} labels but X has {_num_samples(X)} rows.")
    labeled = labeled_mask(y)
    if not labeled.any():
        raise ValueError("y has no labelled row: every entry is -1.")
    check_classification_targets(y[labeled])
    return y, labeled, np.unique(y[labeled])


def _align_proba_columns(proba, from_classes, to_classes):
    """``proba``'s columns (``from_classes``) moved to ``to_classes``, sorted;
    a class the model never saw gets probability 0."""
    from_classes = np.asarray(from_classes)
    if from_classes.shape == to_classes.shape and np.array_equal(
        from_classes, to_classes
    ):
        return proba
    out = np.zeros((proba.shape[0], to_classes.size))
    out[:, np.searchsorted(to_classes, from_classes)] = proba
    return out
