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
