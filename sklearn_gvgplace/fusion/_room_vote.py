"""The room vote: the nodes of one room pool their class probabilities."""

import numbers

import numpy as np
from scipy.special import log_softmax

__all__ = ["room_vote"]

# Probabilities are floored before the logarithm: a class one node rules out
# (probability 0) must not veto it for the whole room.
_PROBA_FLOOR = 1e-6


def _check_share(value, name, upper=None):
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not np.isfinite(value)
        or value < 0
        or (upper is not None and value > upper)
    ):
        bounds = f"in [0, {upper}]" if upper is not None else ">= 0"
        raise ValueError(f"room_vote: {name} must be a number {bounds}, got {value!r}.")
    return float(value)


def room_vote(proba, rooms, *, weight=0.5, evidence=2.0, room_log_likelihood=None):
    """Mix each row's class probabilities with its room's pooled ones.

    The rows of a room (the nodes of one room of a map) pool their
    probabilities into the room's: the normalised product of the rows'
    probabilities, each raised to the power ``k / n`` for a room of ``n``
    rows, with ``k = min(evidence, n)``. That is, ``softmax(k * mean of
    log p)``: with ``k = 1`` the normalised geometric mean; larger ``k``
    count the room's nodes as ``k`` independent looks at the room, so that a
    room whose nodes agree is surer than any one of them. Neighbouring nodes
    see almost the same scene, so a room is worth a few looks, not one per
    node. Other evidence about the room (what its shape says,
    ``room_log_likelihood``) adds to the room's log-probabilities before
    the softmax. Each row then takes ``(1 - weight) * p + weight * room``.

    Parameters
    ----------
    proba : array-like of shape (n_rows, n_classes)
        Class probabilities of the rows (rows summing to 1).
    rooms : array-like of shape (n_rows,)
        Room of each row, any integers; rows with a negative room keep their
        own probabilities.
    weight : float in [0, 1], default=0.5
        Share of the room's probabilities: 0 changes nothing, 1 gives every
        row of a room the room's.
    evidence : float, default=2.0
        How many independent looks a room's nodes amount to (at most its
        number of nodes); 0 makes the room's probabilities uniform.
    room_log_likelihood : array-like of shape (n_rows, n_classes), default=None
        Log-likelihood ratio of each class given other evidence about the
        row's room (the same for the rows of one room: the rows' mean is
        used), added to the room's pooled log-probabilities. None adds
        nothing.

    Returns
    -------
    voted : ndarray of shape (n_rows, n_classes)
        Rows sum to 1.

    See Also
    --------
    ConfidenceTreeFuser : applies it after the fusion (``room_vote``).
    sklearn_gvgplace.gvg.node_rooms : the room of each node of a map.

    Examples
    --------
    Two nodes of one room lean the same way, a third node is in no room:

    >>> import numpy as np
    >>> from sklearn_gvgplace.fusion import room_vote
    >>> p = np.array([[0.7, 0.3], [0.6, 0.4], [0.2, 0.8]])
    >>> room_vote(p, [4, 4, -1], weight=1.0).round(3).tolist()
    [[0.778, 0.222], [0.778, 0.222], [0.2, 0.8]]
    >>> room_vote(p, [4, 4, -1], weight=1.0, evidence=1.0).round(3).tolist()
    [[0.652, 0.348], [0.652, 0.348], [0.2, 0.8]]
    """
    weight = _check_share(weight, "weight", upper=1)
    evidence = _check_share(evidence, "evidence")
    proba = np.asarray(proba, dtype=np.float64)
    rooms = np.asarray(rooms)
    if proba.ndim != 2 or rooms.shape != proba.shape[:1]:
        raise ValueError(
            f"room_vote: proba must be (n_rows, n_classes) with one room per row; "
            f"got shapes {proba.shape} and {rooms.shape}."
        )
    voted = proba.copy()
    known = rooms >= 0
    if weight == 0 or not known.any():
        return voted
    _, inverse, counts = np.unique(
        rooms[known], return_inverse=True, return_counts=True
    )
    log_p = np.log(np.clip(proba[known], _PROBA_FLOOR, 1.0))
    sums = np.zeros((counts.size, proba.shape[1]))
    np.add.at(sums, inverse, log_p)
    looks = np.minimum(evidence, counts)[:, None]
    logits = looks * sums / counts[:, None]
    if room_log_likelihood is not None:
        extra = np.asarray(room_log_likelihood, dtype=np.float64)
        if extra.shape != proba.shape or not np.all(np.isfinite(extra)):
            raise ValueError(
                "room_vote: room_log_likelihood must be finite, of the shape of "
                f"proba {proba.shape}; got shape {extra.shape}."
            )
        per_room = np.zeros_like(sums)
        np.add.at(per_room, inverse, extra[known])
        logits += per_room / counts[:, None]
    pooled = np.exp(log_softmax(logits, axis=1))
    voted[known] = (1 - weight) * proba[known] + weight * pooled[inverse]
    return voted
