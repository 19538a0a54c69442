"""Rooms of an occupancy grid: its free space split at the narrow passages."""

import numbers

import numpy as np
from scipy import ndimage

from .._graph import OccupancyGrid, PlaceGraph
from ._extract import _clearance_map

__all__ = [
    "ROOM_SHAPE_FEATURES",
    "ROOM_TOPOLOGY_FEATURES",
    "node_doorways",
    "node_rooms",
    "room_shapes",
    "room_topology",
    "segment_rooms",
]

# Rooms of a map above which room_topology samples the betweenness' sources.
_EXACT_BETWEENNESS_ROOMS = 500

# Clearance levels, in metres, at which the free space is cut into pieces.
_LEVEL_STEP = 0.1

# Highest clearance level of segment_rooms, in metres.
_MAX_CLEARANCE = 3.0


def _check_length(value, name, *, allow_zero=False, caller="segment_rooms"):
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not np.isfinite(value)
        or value < 0
        or (value == 0 and not allow_zero)
    ):
        sign = ">= 0" if allow_zero else "> 0"
        raise ValueError(
            f"{caller}: {name} must be a finite number {sign}, got {value!r}."
        )
    return float(value)


def segment_rooms(
    grid, *, door_width=0.9, max_room_area=20.0, max_clearance=_MAX_CLEARANCE
):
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
    return _segment_rooms(
        grid,
        door_width=door_width,
        max_room_area=max_room_area,
        max_clearance=max_clearance,
    )[0]


def _clearance(grid):
    """The free cells of ``grid`` with one ring of obstacle around them (the
    world outside blocks), and the clearance of those cells in metres."""
    free = np.pad(~grid.obstacle_mask(unknown="occupied"), 1, constant_values=False)
    return free, _clearance_map(free, grid.resolution)


def _segment_rooms(grid, *, door_width, max_room_area, max_clearance=_MAX_CLEARANCE):
    """:func:`segment_rooms` and the grid's clearance it was computed from
    (so that :func:`room_shapes` of the same map need not compute it again)."""
    from skimage.segmentation import watershed

    if not isinstance(grid, OccupancyGrid):
        raise ValueError(
            f"segment_rooms expects an OccupancyGrid, got {type(grid).__name__}."
        )
    door_width = _check_length(door_width, "door_width")
    max_room_area = _check_length(max_room_area, "max_room_area")
    max_clearance = _check_length(max_clearance, "max_clearance")
    res = grid.resolution
    # One ring of obstacle around the grid: the world outside blocks. Whole-
    # grid temporaries of a few bytes a cell, as in extract_gvg.
    free, clearance = _clearance(grid)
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
    return (
        rooms[1:-1, 1:-1].astype(np.int32, copy=False),
        clearance[1:-1, 1:-1],
    )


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


def _disc_offsets(radius_m, res, *, strict):
    """Cell offsets (rows, cols) of the disc of ``radius_m`` metres around a cell."""
    r = int(np.ceil(radius_m / res))
    dr, dc = np.mgrid[-r : r + 1, -r : r + 1]
    dist = np.hypot(dr, dc) * res
    inside = dist < radius_m if strict else dist <= radius_m
    return dr[inside], dc[inside]


def _distinct_per_row(values, n_keep):
    """The first ``n_keep`` distinct positive values of each row, 0-padded."""
    values = np.sort(values, axis=1)
    new = np.ones(values.shape, dtype=bool)
    new[:, 1:] = values[:, 1:] != values[:, :-1]
    new &= values > 0
    rank = np.cumsum(new, axis=1) - 1
    keep = new & (rank < n_keep)
    out = np.zeros((values.shape[0], n_keep), dtype=np.int64)
    rows = np.nonzero(keep)[0]
    out[rows, rank[keep]] = values[keep]
    return out, new.sum(axis=1)


def node_doorways(graph, rooms, *, reach=0.5, max_clearance=0.7, max_rooms=4):
    """The rooms each node may be a doorway between.

    A node is a doorway candidate when it stands in a narrow passage (an
    obstacle closer than ``max_clearance``) and the free cells within
    ``reach`` of it belong to two rooms or more: the rooms meet there, at a
    door. Whether it is a doorway depends on what the rooms are, which only
    a classifier says: :func:`~sklearn_gvgplace.fusion.doorway_rule` calls
    a candidate a doorway when its rooms have different labels (an office
    and the corridor it opens on).

    Parameters
    ----------
    graph : PlaceGraph
        A map with its ``grid``.
    rooms : ndarray of shape graph.grid.shape
        A segmentation of the grid (:func:`segment_rooms`).
    reach : float, default=0.5
        Radius in metres around the node in which rooms are looked for.
    max_clearance : float, default=0.7
        A node is in a narrow passage when an obstacle (or an unknown cell,
        or the grid's edge) lies closer than this, in metres.
    max_rooms : int, default=4
        How many rooms are kept per node, the lowest numbers first.

    Returns
    -------
    door_rooms : ndarray of shape (n_nodes, max_rooms), dtype int64
        The rooms (numbers of ``rooms``) that meet at each candidate, padded
        with 0; a row of zeros for a node that is no candidate (not in a
        narrow passage, fewer than two rooms within reach, or outside the
        grid).

    See Also
    --------
    segment_rooms : the rooms of a grid.
    sklearn_gvgplace.fusion.doorway_rule : the doorways, given room labels.

    Examples
    --------
    Two rooms joined by a 0.8 m door; a node in the door and one in a room:

    >>> import numpy as np
    >>> from sklearn_gvgplace import OccupancyGrid, PlaceGraph
    >>> from sklearn_gvgplace.gvg import node_doorways, segment_rooms
    >>> occ = np.ones((90, 170), dtype=bool)
    >>> occ[5:85, 5:85] = occ[5:85, 86:166] = False
    >>> occ[37:53, 85] = False
    >>> grid = OccupancyGrid.from_occupied(occ, resolution=0.05)
    >>> g = PlaceGraph(grid.cell_to_world([45, 45], [85, 40]), [[0, 1]], grid=grid)
    >>> node_doorways(g, segment_rooms(grid)).tolist()
    [[1, 2, 0, 0], [0, 0, 0, 0]]
    """
    if not isinstance(graph, PlaceGraph) or graph.grid is None:
        raise ValueError(
            "node_doorways expects a PlaceGraph with an occupancy grid, got "
            f"{getattr(graph, 'name', type(graph).__name__)!r} without one."
        )
    reach = _check_length(reach, "reach", caller="node_doorways")
    max_clearance = _check_length(
        max_clearance, "max_clearance", caller="node_doorways"
    )
    if (
        isinstance(max_rooms, bool)
        or not isinstance(max_rooms, numbers.Integral)
        or max_rooms < 2
    ):
        raise ValueError(
            f"node_doorways: max_rooms must be an int >= 2, got {max_rooms!r}."
        )
    grid = graph.grid
    rooms = np.asarray(rooms)
    if rooms.shape != grid.shape:
        raise ValueError(
            f"map {graph.name!r}: rooms has shape {rooms.shape}, the grid {grid.shape}."
        )
    h, w = grid.shape
    res = grid.resolution
    rows, cols = grid.world_to_cell(graph.positions)
    out = np.zeros((graph.n_nodes, max_rooms), dtype=np.int64)
    inside = np.flatnonzero((rows >= 0) & (rows < h) & (cols >= 0) & (cols < w))
    if inside.size == 0:
        return out
    blocked = grid.obstacle_mask(unknown="occupied")
    near_r, near_c = _disc_offsets(max_clearance, res, strict=True)
    reach_r, reach_c = _disc_offsets(reach, res, strict=False)
    # Nodes in chunks: each looks at a few hundred cells around it.
    chunk = max(1, 2**21 // max(near_r.size, reach_r.size))
    for start in range(0, inside.size, chunk):
        nodes = inside[start : start + chunk]
        r = rows[nodes, None] + near_r
        c = cols[nodes, None] + near_c
        off_grid = (r < 0) | (r >= h) | (c < 0) | (c >= w)
        narrow = (off_grid | blocked[np.clip(r, 0, h - 1), np.clip(c, 0, w - 1)]).any(
            axis=1
        )
        nodes = nodes[narrow]
        if nodes.size == 0:
            continue
        r = np.clip(rows[nodes, None] + reach_r, 0, h - 1)
        c = np.clip(cols[nodes, None] + reach_c, 0, w - 1)
        found, n_found = _distinct_per_row(rooms[r, c], max_rooms)
        meeting = n_found >= 2
        out[nodes[meeting]] = found[meeting]
    return out


#: Names of the columns of :func:`room_shapes`.
ROOM_SHAPE_FEATURES = (
    "log_area",
    "max_clearance",
    "mean_clearance",
    "log_elongation",
    "solidity",
    "log_width",
)


def room_shapes(grid, rooms):
    """Shape features of the rooms of a map, in metres.

    What a room's outline says of what it is: corridors are long and
    narrow, offices small and compact, halls and labs large. One row per
    room, with the columns of :data:`ROOM_SHAPE_FEATURES`:

    - ``log_area``: natural log of the area in m²;
    - ``max_clearance``, ``mean_clearance``: the largest and the mean
      distance in metres from the room's cells to the nearest obstacle
      (half the width of its widest point, and how open it is);
    - ``log_elongation``: log of the ratio of the lengths of the major and
      minor axes of the ellipse with the room's second moments;
    - ``solidity``: area over the area of its convex hull;
    - ``log_width``: log of the minor axis' length in metres.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (unknown cells and the world outside the grid block, as in
        :func:`segment_rooms`).
    rooms : ndarray of shape grid.shape
        A segmentation of the grid (:func:`segment_rooms`): 0 for no room,
        rooms numbered from 1.

    Returns
    -------
    shapes : ndarray of shape (rooms.max(), 6)
        Row ``k`` describes room ``k + 1``; a number without cells gets a
        row of zeros.

    See Also
    --------
    segment_rooms : the rooms of a grid.
    sklearn_gvgplace.ConfidenceTreeFuser : classifies the rooms by their
        shapes (``room_shape``).

    Examples
    --------
    A 4 m x 4 m room and a 1.5 m x 12 m corridor joined by a door:

    >>> import numpy as np
    >>> from sklearn_gvgplace import OccupancyGrid
    >>> from sklearn_gvgplace.gvg import room_shapes, segment_rooms
    >>> occ = np.ones((90, 350), dtype=bool)
    >>> occ[5:85, 5:85] = False                  # the room
    >>> occ[30:60, 86:326] = False               # the corridor
    >>> occ[37:53, 85] = False                   # the door
    >>> grid = OccupancyGrid.from_occupied(occ, resolution=0.05)
    >>> shapes = room_shapes(grid, segment_rooms(grid))
    >>> np.exp(shapes[:, 0]).round(0).tolist()   # areas in m2
    [16.0, 18.0]
    >>> bool(shapes[1, 3] > shapes[0, 3] + 1)    # the corridor is elongated
    True
    """
    if not isinstance(grid, OccupancyGrid):
        raise ValueError(
            f"room_shapes expects an OccupancyGrid, got {type(grid).__name__}."
        )
    rooms = np.asarray(rooms)
    if rooms.shape != grid.shape or not np.issubdtype(rooms.dtype, np.integer):
        raise ValueError(
            f"room_shapes: rooms must be integers of the grid's shape "
            f"{grid.shape}, got {rooms.dtype} of shape {rooms.shape}."
        )
    return _room_shapes(rooms, _clearance(grid)[1][1:-1, 1:-1], grid.resolution)


def _room_shapes(rooms, clearance, res):
    """:func:`room_shapes` given the grid's clearance (checked input)."""
    from skimage.measure import regionprops

    shapes = np.zeros((int(rooms.max(initial=0)), len(ROOM_SHAPE_FEATURES)))
    for room in regionprops(np.maximum(rooms, 0), intensity_image=clearance):
        # Axes of one-cell-wide rooms are 0: count them one cell long.
        major = max(room.axis_major_length, 1.0) * res
        minor = max(room.axis_minor_length, 1.0) * res
        shapes[room.label - 1] = (
            np.log(room.area * res * res),
            room.intensity_max,
            room.intensity_mean,
            np.log(major / minor),
            room.solidity,
            np.log(minor),
        )
    return shapes


#: Names of the columns of :func:`room_topology`.
ROOM_TOPOLOGY_FEATURES = (
    "log_neighbours",
    "betweenness",
    "betweenness_rank",
)


def room_topology(rooms, *, resolution=None, min_area=0.0):
    """Where each room of a map lies in the graph of the rooms that touch.

    What a room's place among the others says of what it is, whatever the
    building's size: a corridor touches many rooms and lies on the way
    between them, an office or a lab touches one or two and lies on no
    one's way. Two rooms touch when cells of theirs are side by side (in a
    segmentation by :func:`segment_rooms` they meet in the doorway). One row
    per room, with the columns of :data:`ROOM_TOPOLOGY_FEATURES`:

    - ``log_neighbours``: ``log(1 + k)`` for a room that touches k others;
    - ``betweenness``: the share of shortest paths between two other rooms
      of the map that pass through it (normalised betweenness centrality;
      on maps of more than 500 rooms estimated from 500 source rooms drawn
      with a fixed seed, so the result is deterministic);
    - ``betweenness_rank``: its betweenness ranked among the map's rooms,
      from 0 (the least) to 1 (the most), ties sharing their mean rank: the
      same scale on every map.

    Furniture cuts slivers out of a cluttered room (pockets of a square
    metre between desks and cupboards), and each sliver it cuts adds to
    the rooms it touches, so that the middle of a lab full of benches
    touches as many regions as a corridor. With ``min_area > 0``, a region
    smaller than ``min_area`` square metres is counted as part of the
    neighbour it shares the longest boundary with (the smallest first, and
    on until every group is large enough or has no neighbour left), and
    every room takes the topology of its group.

    Parameters
    ----------
    rooms : ndarray of shape (n_rows, n_cols)
        A segmentation of a map's grid (:func:`segment_rooms`): 0 for no
        room, rooms numbered from 1.
    resolution : float, default=None
        Side of a cell in metres; needed when ``min_area > 0``.
    min_area : float, default=0.0
        Regions smaller than this, in square metres, join a neighbour
        before the topology is computed; 0 keeps every region as it is.

    Returns
    -------
    topology : ndarray of shape (rooms.max(), 3)
        Row ``k`` describes room ``k + 1``; a number without cells gets a
        row of zeros.

    See Also
    --------
    room_shapes : what the rooms' outlines say.
    sklearn_gvgplace.MultiLayerGVGTransformer : ``room_topology=True``
        gives them for every room of its output (``LayeredGraph.room_topology``).

    Examples
    --------
    A 1.5 m x 12 m corridor with three 4 m x 4 m offices along it:

    >>> import numpy as np
    >>> from sklearn_gvgplace import OccupancyGrid
    >>> from sklearn_gvgplace.gvg import room_topology, segment_rooms
    >>> occ = np.ones((120, 250), dtype=bool)
    >>> occ[5:35, 5:245] = False                 # the corridor
    >>> for x in (10, 90, 170):
    ...     occ[36:116, x:x + 70] = False        # an office
    ...     occ[35, x + 30:x + 46] = False       # its door
    >>> rooms = segment_rooms(OccupancyGrid.from_occupied(occ, resolution=0.05))
    >>> corridor = rooms[20, 120] - 1
    >>> topology = room_topology(rooms)
    >>> np.expm1(topology[:, 0]).round().astype(int).tolist()  # rooms touched
    [3, 1, 1, 1]
    >>> bool(topology[:, 2].argmax() == corridor)  # the corridor ranks first
    True

    A shelf in the first office cuts off a 1.2 m x 1.2 m pocket behind
    it, reached through a 0.4 m gap: the pocket is a region of its own, and
    the office touches two. Counted as part of the office, it leaves the
    office a dead end again:

    >>> occ[90:92, 10:36] = True                 # the shelf
    >>> occ[92:116, 34:36] = True                # its side
    >>> occ[90:92, 18:26] = False                # the gap
    >>> rooms = segment_rooms(OccupancyGrid.from_occupied(occ, resolution=0.05))
    >>> np.expm1(room_topology(rooms)[:, 0]).round().astype(int).tolist()
    [3, 2, 1, 1, 1]
    >>> merged = room_topology(rooms, resolution=0.05, min_area=4.0)
    >>> np.expm1(merged[:, 0]).round().astype(int).tolist()
    [3, 1, 1, 1, 1]
    """
    rooms = np.asarray(rooms)
    if rooms.ndim != 2 or not np.issubdtype(rooms.dtype, np.integer):
        raise ValueError(
            "room_topology: rooms must be a 2-D integer array (a segmentation "
            f"of a grid), got {rooms.dtype} of shape {rooms.shape}."
        )
    min_area = _check_length(
        min_area, "min_area", allow_zero=True, caller="room_topology"
    )
    if min_area > 0:
        if resolution is None:
            raise ValueError(
                f"room_topology: min_area={min_area} is in square metres and "
                "needs the grid's resolution (the side of a cell in metres)."
            )
        resolution = _check_length(resolution, "resolution", caller="room_topology")
    return _room_topology(rooms, resolution=resolution, min_area=min_area)


def _room_groups(n_rooms, edges, boundary, area, min_area):
    """The group of every room once each region smaller than ``min_area``
    has joined the neighbour it shares the longest boundary with.

    Regions are taken from the smallest; a group that is still too small
    joins on. Ties go to the larger neighbour, then to the lower number,
    so the result does not depend on the order of ``edges``.
    """
    group = np.arange(n_rooms)
    # Boundary length with each neighbouring group, for the groups' roots.
    touching = [{} for _ in range(n_rooms)]
    for (a, b), length in zip(edges.tolist(), boundary.tolist()):
        touching[a][b] = touching[b][a] = length
    group_area = area.astype(np.float64)

    def root(i):
        while group[i] != i:
            group[i] = group[group[i]]
            i = group[i]
        return i

    for room in np.argsort(area, kind="stable").tolist():
        if area[room] >= min_area:
            break
        small = root(room)
        if group_area[small] == 0 or group_area[small] >= min_area:
            continue
        if not touching[small]:
            continue
        into = max(
            touching[small],
            key=lambda k: (touching[small][k], group_area[k], -k),
        )
        group[small] = into
        group_area[into] += group_area[small]
        for other, length in touching[small].items():
            del touching[other][small]
            if other != into:
                touching[into][other] = touching[into].get(other, 0) + length
                touching[other][into] = touching[into][other]
        touching[small] = {}
    return np.array([root(i) for i in range(n_rooms)])


def _room_topology(rooms, *, resolution=None, min_area=0.0):
    """:func:`room_topology` of a checked segmentation."""
    import networkx as nx
    from scipy.stats import rankdata

    n_rooms = int(rooms.max(initial=0))
    out = np.zeros((n_rooms, len(ROOM_TOPOLOGY_FEATURES)))
    if n_rooms == 0:
        return out
    pairs = []
    for a, b in ((rooms[:-1], rooms[1:]), (rooms[:, :-1], rooms[:, 1:])):
        meet = (a > 0) & (b > 0) & (a != b)
        pairs.append(np.sort(np.stack([a[meet], b[meet]], axis=1), axis=1))
    edges, boundary = np.unique(np.concatenate(pairs), axis=0, return_counts=True)
    edges = edges - 1
    cells = np.bincount(rooms.ravel(), minlength=n_rooms + 1)[1:]
    present = cells > 0
    if min_area > 0:
        group = _room_groups(n_rooms, edges, boundary, cells * resolution**2, min_area)
        edges = group[edges]
        edges = np.unique(np.sort(edges[edges[:, 0] != edges[:, 1]], axis=1), axis=0)
    else:
        group = np.arange(n_rooms)
    graph = nx.Graph()
    graph.add_nodes_from(np.unique(group[present]).tolist())
    graph.add_edges_from(edges.tolist())
    n_present = graph.number_of_nodes()
    sources = (
        None if n_present <= _EXACT_BETWEENNESS_ROOMS else _EXACT_BETWEENNESS_ROOMS
    )
    centrality = nx.betweenness_centrality(graph, k=sources, seed=0, normalized=True)
    index = np.fromiter(centrality, dtype=np.int64, count=n_present)
    betweenness = np.fromiter(centrality.values(), dtype=np.float64, count=n_present)
    degree = np.array([graph.degree(i) for i in index], dtype=np.float64)
    rank = (rankdata(betweenness) - 1) / max(n_present - 1, 1)
    by_group = np.zeros((n_rooms, len(ROOM_TOPOLOGY_FEATURES)))
    by_group[index] = np.stack([np.log1p(degree), betweenness, rank], axis=1)
    out[present] = by_group[group[present]]
    return out
