"""The classifier of the rooms' shapes that ConfidenceTreeFuser(room_shape) fits."""

import numpy as np

__all__ = []

# Probabilities are floored before the logarithm, as in the room vote.
_PROBA_FLOOR = 1e-6


def fit_room_shape_classifier(
    shapes, rooms, codes, n_classes, *, weight="rooms", estimator=None
):
    """Fit the classifier of the rooms' shapes on the rooms of labelled rows.

    Each room that holds labelled rows takes their majority class (ties: the
    first); a logistic regression on the standardised shapes learns it.

    Parameters
    ----------
    shapes : ndarray of shape (n_rooms, n_features)
        Row ``r``: the shape of room ``r``.
    rooms : ndarray of shape (n_rows,)
        Room of each labelled row (negative: none).
    codes : ndarray of shape (n_rows,)
        Class of each labelled row, as an index into the classes.
    n_classes : int
    weight : {"rooms", "nodes"}, default="rooms"
        What each training room counts for: one (``"rooms"``), or its
        number of labelled rows (``"nodes"``), so that a large room outweighs
        the slivers a furnished map's segmentation also makes; the prior is
        counted the same way.
    estimator : classifier, default=None
        A scikit-learn classifier (or pipeline) whose ``fit`` takes
        ``sample_weight`` (a pipeline's: ``<last step>__sample_weight``);
        None means the standardised logistic regression. Benchmarks use it
        to measure other models of the shapes.

    Returns
    -------
    classifier : Pipeline or None
        None when the rooms hold fewer than two classes.
    prior : ndarray of shape (n_classes,) or None
        Share of each class among the training rooms (each counted as
        ``weight`` says).
    n_room_classes : int
        Classes among the training rooms.
    """
    from sklearn.base import clone
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import Pipeline, make_pipeline
    from sklearn.preprocessing import StandardScaler

    inside = rooms >= 0
    ids, inverse = np.unique(rooms[inside], return_inverse=True)
    counts = np.zeros((ids.size, n_classes))
    np.add.at(counts, (inverse, codes[inside]), 1)
    room_label = counts.argmax(axis=1)
    n_room_classes = np.unique(room_label).size
    if n_room_classes < 2:
        return None, None, n_room_classes
    if weight == "nodes":
        room_weight = counts.sum(axis=1)
    elif weight == "rooms":
        room_weight = np.ones(ids.size)
    else:
        raise ValueError(f"weight must be 'rooms' or 'nodes', got {weight!r}.")
    if estimator is None:
        estimator = make_pipeline(StandardScaler(), LogisticRegression(max_iter=1000))
    classifier = clone(estimator)
    key = "sample_weight"
    if isinstance(classifier, Pipeline):
        key = f"{classifier.steps[-1][0]}__sample_weight"
    classifier.fit(shapes[ids], room_label, **{key: room_weight})
    prior = np.bincount(room_label, weights=room_weight, minlength=n_classes)
    prior /= room_weight.sum()
    return classifier, prior, n_room_classes


def room_shape_log_likelihood(classifier, prior, shapes, rooms, n_classes):
    """``log(q / prior)`` of every row's room: 0 for a row in no room and for
    the classes no training room had.

    Parameters
    ----------
    classifier, prior
        From :func:`fit_room_shape_classifier`.
    shapes : ndarray of shape (n_rooms, n_features)
        Row ``r``: the shape of room ``r`` (every room number of ``rooms``).
    rooms : ndarray of shape (n_rows,)
        Room of each row (negative: none).
    n_classes : int

    Returns
    -------
    log_likelihood : ndarray of shape (n_rows, n_classes)
    """
    out = np.zeros((rooms.size, n_classes))
    known = rooms >= 0
    if classifier is None or not known.any():
        return out
    seen = classifier.classes_
    q = np.clip(classifier.predict_proba(shapes), _PROBA_FLOOR, 1.0)
    ratio = np.zeros((shapes.shape[0], n_classes))
    ratio[:, seen] = np.log(q) - np.log(prior[seen])
    out[known] = ratio[rooms[known]]
    return out
