"""The doorway rule: a node where rooms of different labels meet is a doorway."""

import numbers

import numpy as np

__all__ = ["doorway_rule"]


def doorway_rule(proba, rooms, door_rooms, *, doorway, confidence=0.6):
    """Make doorways of the nodes where rooms of different labels meet.

    Each room is labelled by the argmax of the mean probabilities of its
    rows. A row whose ``door_rooms`` (the rooms meeting in the narrow
    passage it stands in, :func:`~sklearn_gvgplace.gvg.node_doorways`)
    carry two labels or more is a doorway: its probabilities become
    ``confidence * e + (1 - confidence) * p``, with ``e`` the doorway
    class, so that the doorway is its most probable class. Rooms without
    rows have no label and do not count.

    The networks rarely learn doorways: they are a few per cent of any
    building's nodes, and a node in a door sees much what the nodes beside
    it see. What makes a door is where it is, between two places.

    Parameters
    ----------
    proba : array-like of shape (n_rows, n_classes)
        Class probabilities of the rows (rows summing to 1), after the room
        vote if any.
    rooms : array-like of shape (n_rows,)
        Room of each row, any integers; negative for a row in no room.
    door_rooms : array-like of shape (n_rows, n_door_rooms)
        Rooms meeting at each row, in the numbering of ``rooms``; negative
        entries are padding.
    doorway : int
        Column of ``proba`` that is the doorway class.
    confidence : float in (0.5, 1], default=0.6
        Probability of the doorway class that a doorway row gets at least
        (how often the rule is right).

    Returns
    -------
    proba : ndarray of shape (n_rows, n_classes)
        Rows sum to 1.

    See Also
    --------
    ConfidenceTreeFuser : applies it after the fusion (``doorway_class``).
    room_vote : the vote of a room's rows, which comes before.

    Examples
    --------
    Room 0 (two rows) leans to class 0, room 1 to class 1; the third row
    stands where they meet. Class 2 is the doorway:

    >>> import numpy as np
    >>> from sklearn_gvgplace.fusion import doorway_rule
    >>> p = np.array([[0.8, 0.1, 0.1], [0.6, 0.3, 0.1], [0.3, 0.6, 0.1]])
    >>> doorway_rule(p, [0, 0, 1], [[-1, -1], [-1, -1], [0, 1]],
    ...              doorway=2).round(2).tolist()
    [[0.8, 0.1, 0.1], [0.6, 0.3, 0.1], [0.12, 0.24, 0.64]]
    """
    proba = np.asarray(proba, dtype=np.float64)
    rooms = np.asarray(rooms)
    door_rooms = np.asarray(door_rooms)
    if (
        proba.ndim != 2
        or rooms.shape != proba.shape[:1]
        or door_rooms.ndim != 2
        or door_rooms.shape[0] != proba.shape[0]
    ):
        raise ValueError(
            "doorway_rule: proba must be (n_rows, n_classes), rooms (n_rows,) and "
            f"door_rooms (n_rows, n_door_rooms); got shapes {proba.shape}, "
            f"{rooms.shape} and {door_rooms.shape}."
        )
    if (
        isinstance(doorway, bool)
        or not isinstance(doorway, numbers.Integral)
        or not 0 <= doorway < proba.shape[1]
    ):
        raise ValueError(
            f"doorway_rule: doorway must be a column of proba (0 to "
            f"{proba.shape[1] - 1}), got {doorway!r}."
        )
    if (
        isinstance(confidence, bool)
        or not isinstance(confidence, numbers.Real)
        or not 0.5 < confidence <= 1
    ):
        raise ValueError(
            f"doorway_rule: confidence must be a number in (0.5, 1], got "
            f"{confidence!r}."
        )
    out = proba.copy()
    known = rooms >= 0
    candidates = np.flatnonzero((door_rooms >= 0).sum(axis=1) >= 2)
    if candidates.size == 0 or not known.any():
        return out
    # Each room's label: the argmax of its rows' mean probabilities. Rooms
    # are looked up by number, so that door_rooms may name any of them.
    numbers_, inverse = np.unique(rooms[known], return_inverse=True)
    sums = np.zeros((numbers_.size, proba.shape[1]))
    np.add.at(sums, inverse, proba[known])
    room_label = sums.argmax(axis=1)
    meeting = door_rooms[candidates]
    where = np.searchsorted(numbers_, meeting).clip(0, numbers_.size - 1)
    labelled = (meeting >= 0) & (numbers_[where] == meeting)
    labels = np.where(labelled, room_label[where], -1)
    # Two labels or more among a candidate's rooms: a labelled room whose
    # label is not the highest one there.
    highest = labels.max(axis=1, keepdims=True)
    differs = ((labels != highest) & labelled).any(axis=1)
    doors = candidates[differs]
    out[doors] *= 1 - confidence
    out[doors, doorway] += confidence
    return out
