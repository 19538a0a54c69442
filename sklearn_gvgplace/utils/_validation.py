"""Checks of laser ranges shared by the classifiers, features and simulator."""

import numpy as np

__all__ = ["check_ranges"]


def check_ranges(X, *, max_range=None, name="X", row_name="row"):
    """Reject NaN and negative ranges; read ``inf`` and beyond as ``max_range``.

    A range of ``inf`` or beyond ``max_range`` is a beam without a return (as
    in a ROS ``LaserScan``).

    Parameters
    ----------
    X : ndarray of shape (n_scans, n_beams)
        Ranges in metres.
    max_range : float, default=None
        Clip to this range; None keeps the values as they are.
    name : str, default="X"
        Argument name for the error messages.
    row_name : str, default="row"
        What a row is, for the error messages (``"scan"``, ``"node"``).

    Returns
    -------
    X : ndarray
        ``X`` itself when ``max_range`` is None, else a clipped copy.

    Raises
    ------
    ValueError
        Naming the row and beam of the first NaN or negative range.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace.utils import check_ranges
    >>> check_ranges(np.array([[1.0, np.inf]]), max_range=30.0).tolist()
    [[1.0, 30.0]]
    """
    X = np.asarray(X)
    nan = np.isnan(X)
    if nan.any():
        i, k = np.argwhere(nan)[0]
        raise ValueError(
            f"Input {name} contains NaN at {row_name} {i}, beam {k}. Ranges must be "
            "numbers; use np.inf (or any value > max_range) for a beam without "
            "a return."
        )
    negative = X < 0
    if negative.any():
        i, k = np.argwhere(negative)[0]
        raise ValueError(
            f"Negative values in data passed to {name}: {row_name} {i}, beam {k} is "
            f"{X[i, k]:g}. Laser ranges must be non-negative (metres)."
        )
    return X if max_range is None else np.minimum(X, max_range)
