"""Rooms of an occupancy grid: its free space split at the narrow passages."""

import numbers

import numpy as np
from scipy import ndimage

from .._graph import OccupancyGrid, PlaceGraph
from ._extract import _clearance_map

__all__ = ["node_rooms", "segment_rooms"]

# Clearance levels, in metres, at which the free space is cut into pieces.
_LEVEL_STEP = 0.1


def _check_length(value, name, *, allow_zero=False):
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not np.isfinite(value)
        or value < 0
        or (value == 0 and not allow_zero)
    ):
        sign = ">= 0" if allow_zero else "> 0"
        raise ValueError(
            f"segment_rooms: {name} must be a finite number {sign}, got {value!r}."
        )
    return float(value)


def segment_rooms(grid, *, door_width=0.9, max_room_area=20.0, max_clearance=3.0):
    """Split the free space of a map into rooms at its doors and narrow passages.

    A morphological room segmentation. The free space is eroded step by
    step: at clearance level t (from ``door_width / 2`` up to
    ``max_clearance``, 0.1 m apart), the cells farther than t from every
    obstacle fall into connected pieces. A piece that is no larger than
    ``max_room_area`` becomes the seed of a room, and the space it covers
    (the cells within t of it) is taken out of the higher levels; larger
    pieces (corridors, halls, open-plan floors) are eroded further until they
    split into room-sized pieces or vanish. What is left of the free space
    wider than a door seeds one more region per connected piece (the
    corridors). Every free cell then joins the seed it is reached from first
    when the free space is flooded from the seeds in order of clearance (a
    watershed on the distance map), so rooms meet at the narrowest point
    between them: in the doorway.

    Furniture splits a room into several regions where it leaves only narrow
    gaps, which is harmless for what the regions serve here: nodes of one
    region are in one place.

    Parameters
    ----------
    grid : OccupancyGrid
        The map. Unknown cells count as obstacles, and so does the world
        outside the grid.
    door_width : float, default=0.9
        Passages narrower than this (in metres) separate rooms; wider ones
        may join them.
    max_room_area : float, default=20.0
        Largest area in square metres of a piece of eroded free space that
        is taken as one room (the room itself is larger: the piece is grown
        back by its level).
    max_clearance : float, default=3.0
        Highest clearance level in metres; spaces still larger than
        ``max_room_area`` at this level are left to the corridors' seeds.

    Returns
    -------
    rooms : ndarray of shape grid.shape, dtype int32
        Room of every cell, numbered 1, 2, ... ; 0 for obstacles, unknown
        cells and free cells no seed reaches (pockets narrower than a door).

    See Also
    --------
    node_rooms : the room of each node of a place graph.

    Examples
    --------
    Two 4 m x 4 m rooms joined by a 0.8 m door:

    >>> import numpy as np
    >>> from sklearn_gvgplace import OccupancyGrid
    >>> from sklearn_gvgplace.gvg import segment_rooms
    >>> occ = np.ones((90, 170), dtype=bool)
    >>> occ[5:85, 5:85] = occ[5:85, 86:166] = False   # two rooms, 0.05 m cells
    >>> occ[37:53, 85] = False                         # the door
    >>> rooms = segment_rooms(OccupancyGrid.from_occupied(occ, resolution=0.05))
    >>> np.unique(rooms).tolist(), int(rooms[45, 40]), int(rooms[45, 120])
    ([0, 1, 2], 1, 2)
    """
    from skimage.segmentation import watershed

    if not isinstance(grid, OccupancyGrid):
        raise ValueError(
            f"segment_rooms expects an OccupancyGrid, got {type(grid).__name__}."
        )
    door_width = _check_length(door_width, "door_width")
    max_room_area = _check_length(max_room_area, "max_room_area")
    max_clearance = _check_length(max_clearance, "max_clearance")
    res = grid.resolution
    # One ring of obstacle around the grid: the world outside blocks.
    free = np.pad(~grid.obstacle_mask(unknown="occupied"), 1, constant_values=False)
    # Whole-grid temporaries of a few bytes a cell, as in extract_gvg.
    clearance = _clearance_map(free, res)
    seeds = np.zeros(free.shape, dtype=np.int32)
    covered = np.zeros(free.shape, dtype=bool)
    n_seeds = 0
    lowest = door_width / 2
    cell_area = res * res
    for level in np.arange(lowest, max(max_clearance, lowest) + 1e-9, _LEVEL_STEP):
        pieces, n = ndimage.label((clearance > level) & ~covered)
        if n == 0:
            break
        area = np.bincount(pieces.ravel(), minlength=n + 1)[1:] * cell_area
        boxes = ndimage.find_objects(pieces)
        # The cells within `level` of a seed lie within this many of its box.
        margin = int(np.ceil(level / res)) + 1
        for k in np.flatnonzero(area <= max_room_area):
            rows, cols = boxes[k]
            box = (
                slice(max(rows.start - margin, 0), rows.stop + margin),
                slice(max(cols.start - margin, 0), cols.stop + margin),
            )
            piece = pieces[box] == k + 1
            n_seeds += 1
            seeds[box][piece] = n_seeds
            reach = ndimage.distance_transform_edt(~piece) * res <= level + res
            covered[box] |= reach & free[box]
    # The rest of the space wider than a door: the corridors and halls.
    pieces, n = ndimage.label((clearance > lowest) & ~covered)
    rest = pieces > 0
    seeds[rest] = pieces[rest] + n_seeds
    rooms = watershed(-clearance, seeds, mask=free)
    return rooms[1:-1, 1:-1].astype(np.int32, copy=False)


def node_rooms(graph, rooms=None, **params):
    """The room of each node of a place graph.

    Parameters
    ----------
    graph : PlaceGraph
        A map with its ``grid``.
    rooms : ndarray of shape graph.grid.shape, default=None
        A segmentation of the grid (:func:`segment_rooms`); None computes it.
    **params : dict
        Parameters of :func:`segment_rooms` when ``rooms`` is None.

    Returns
    -------
    room : ndarray of shape (n_nodes,), dtype int64
        Room of each node (1, 2, ...); 0 for a node that is outside the
        grid or on a cell of no room.

    Examples
    --------
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> from sklearn_gvgplace.gvg import node_rooms
    >>> g = make_office_building("corridor", scale=0.4, random_state=0)
    >>> room = node_rooms(g)
    >>> room.shape == (g.n_nodes,), bool((room > 0).mean() > 0.9)
    (True, True)
    """
    if not isinstance(graph, PlaceGraph):
        raise ValueError(
            f"node_rooms expects a PlaceGraph, got {type(graph).__name__}."
        )
    if graph.grid is None:
        raise ValueError(
            f"map {graph.name!r} has no occupancy grid, so it has no rooms."
        )
    if rooms is None:
        rooms = segment_rooms(graph.grid, **params)
    elif params:
        raise TypeError(
            "node_rooms: give rooms or segment_rooms' parameters, not both."
        )
    rooms = np.asarray(rooms)
    if rooms.shape != graph.grid.shape:
        raise ValueError(
            f"map {graph.name!r}: rooms has shape {rooms.shape}, the grid "
            f"{graph.grid.shape}."
        )
    rows, cols = graph.grid.world_to_cell(graph.positions)
    h, w = rooms.shape
    inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    room = np.zeros(graph.n_nodes, dtype=np.int64)
    room[inside] = rooms[rows[inside], cols[inside]]
    return room
