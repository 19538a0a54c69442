"""Generalized Voronoi graph (GVG) extraction from an occupancy grid."""

import numbers
import time

import numpy as np
from scipy import ndimage

from .._graph import OccupancyGrid, PlaceGraph
from ._skeleton_graph import merge_junctions, prune_spurs, sample_nodes

__all__ = ["extract_gvg"]

_EIGHT = np.ones((3, 3), dtype=bool)
# Cells per block of rows when the clearance is computed from the feature
# transform: a few MB of float64 temporaries whatever the map size.
_CLEARANCE_BLOCK_CELLS = 1 << 20


def _check_number(value, name, *, positive=False, integer=False):
    """A finite real (or integer) >= 0 (> 0 if ``positive``), else ValueError."""
    kind = numbers.Integral if integer else numbers.Real
    if (
        isinstance(value, bool)
        or not isinstance(value, kind)
        or not np.isfinite(value)
        or value < 0
        or (positive and value == 0)
    ):
        what = "an integer" if integer else "a number"
        sign = "> 0" if positive else ">= 0"
        raise ValueError(f"extract_gvg: {name} must be {what} {sign}, got {value!r}.")
    return int(value) if integer else float(value)


def _same_origin(origin, grid_origin):
    try:
        origin = tuple(float(v) for v in origin)
    except (TypeError, ValueError):
        return False
    if len(origin) not in (2, 3):
        return False
    return np.allclose(origin + (0.0,) * (3 - len(origin)), grid_origin)


def _as_grid(occupied, resolution, origin, unknown):
    """The OccupancyGrid of the input and its obstacle mask."""
    if unknown not in ("occupied", "free"):
        raise ValueError(
            f"extract_gvg: unknown must be 'occupied' or 'free', got {unknown!r}."
        )
    if isinstance(occupied, OccupancyGrid):
        grid = occupied
        if resolution is not None and not np.isclose(resolution, grid.resolution):
            raise ValueError(
                f"extract_gvg: resolution={resolution!r} disagrees with the grid's "
                f"resolution {grid.resolution}; leave it None for an OccupancyGrid."
            )
        if origin is not None and not _same_origin(origin, grid.origin):
            raise ValueError(
                f"extract_gvg: origin={origin!r} disagrees with the grid's origin "
                f"{grid.origin}; leave it None for an OccupancyGrid."
            )
        return grid, grid.obstacle_mask(unknown)
    mask = np.asarray(occupied)
    if mask.ndim != 2 or mask.size == 0:
        raise ValueError(
            "extract_gvg: occupied must be a non-empty 2-D boolean array "
            f"(True = obstacle) or an OccupancyGrid, got shape {mask.shape}."
        )
    if mask.dtype != bool:
        if not np.issubdtype(mask.dtype, np.number) or not np.all(
            (mask == 0) | (mask == 1)
        ):
            raise ValueError(
                "extract_gvg: occupied must be boolean (True = obstacle); for "
                "ROS-style values (-1 unknown, 0 free, 100 occupied) pass an "
                f"OccupancyGrid. Got dtype {mask.dtype}."
            )
        mask = mask.astype(bool)
    if resolution is None:
        raise ValueError(
            "extract_gvg: resolution (metres per cell) is required when occupied "
            "is an array."
        )
    _check_number(resolution, "resolution", positive=True)
    if origin is None:
        origin = (0.0, 0.0, 0.0)
    try:
        origin = tuple(float(v) for v in origin)
    except (TypeError, ValueError):
        raise ValueError(
            f"extract_gvg: origin must be (x, y) or (x, y, yaw), got {origin!r}."
        ) from None
    if len(origin) not in (2, 3) or not np.all(np.isfinite(origin)):
        raise ValueError(
            f"extract_gvg: origin must be finite (x, y) or (x, y, yaw), got {origin!r}."
        )
    return OccupancyGrid.from_occupied(mask, float(resolution), origin), mask


def _check_labels(labels, shape, name):
    if labels is None:
        return None
    labels = np.asarray(labels)
    if labels.shape != shape:
        raise ValueError(
            f"extract_gvg: map {name!r}: labels has shape {labels.shape}, the grid "
            f"{shape}; the label raster must be aligned with the grid."
        )
    if labels.dtype == bool:
        labels = labels.astype(np.int64)
    if not np.issubdtype(labels.dtype, np.integer):
        if not np.issubdtype(labels.dtype, np.number) or not np.all(
            np.isfinite(labels) & (labels == np.round(labels))
        ):
            raise ValueError(
                f"extract_gvg: map {name!r}: labels must hold integer class codes "
                f"(0 = none), got dtype {labels.dtype}."
            )
    return labels.astype(np.int64)


def _clearance_map(free, resolution):
    """Distance in metres from each cell to the nearest False cell of ``free``.

    The same numbers as ``ndimage.distance_transform_edt(free) * resolution``:
    the same feature transform and the same float64 arithmetic, but one block
    of rows at a time. scipy builds the distances from whole-grid int32 and
    float64 temporaries (about 40 bytes a cell on top of the result, 1.4 GB on
    a 300 m x 300 m map at 0.05 m); here only the feature transform (8 bytes
    a cell) is whole.
    """
    nearest = ndimage.distance_transform_edt(
        free, return_distances=False, return_indices=True
    )
    h, w = free.shape
    out = np.empty((h, w), dtype=np.float64)
    cols = np.arange(w, dtype=nearest.dtype)
    step = max(1, _CLEARANCE_BLOCK_CELLS // w)
    for r0 in range(0, h, step):
        r1 = min(r0 + step, h)
        rows = np.arange(r0, r1, dtype=nearest.dtype)[:, None]
        dr = (nearest[0, r0:r1] - rows).astype(np.float64)
        dc = (nearest[1, r0:r1] - cols).astype(np.float64)
        np.multiply(dr, dr, out=dr)
        np.multiply(dc, dc, out=dc)
        np.add(dr, dc, out=dr)
        np.sqrt(dr, out=out[r0:r1])
    out *= resolution
    return out


def _node_labels(raster, rows, cols, radius_cells):
    """Class of each node: its cell's, else the most common one nearby, else -1."""
    out = raster[rows, cols].copy()
    missing = np.flatnonzero(out <= 0)
    if missing.size == 0:
        return out
    h, w = raster.shape
    r = int(radius_cells)
    dr, dc = np.mgrid[-r : r + 1, -r : r + 1]
    disk = dr**2 + dc**2 <= radius_cells**2
    dr, dc = dr[disk], dc[disk]
    for i in missing:  # few nodes (doorways, wall-adjacent cells)
        rr, cc = rows[i] + dr, cols[i] + dc
        inside = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
        vals = raster[rr[inside], cc[inside]]
        vals = vals[vals > 0]
        if vals.size:
            codes, counts = np.unique(vals, return_counts=True)
            out[i] = codes[np.argmax(counts)]  # ties: the smallest code
        else:
            out[i] = -1
    return out


def _extract(occupied, resolution=None, origin=None, labels=None, **params):
    """`extract_gvg` that also returns the wall time of each stage (a dict)."""
    # Imported here: skan and scikit-image add ~0.5 s to the package import.
    from skan.csr import skeleton_to_csgraph
    from skimage.morphology import skeletonize

    timings = {}
    tic = time.perf_counter()
    # One set of defaults: those of the public signature.
    unexpected = set(params) - set(extract_gvg.__kwdefaults__)
    if unexpected:
        raise TypeError(f"extract_gvg() got unexpected arguments {sorted(unexpected)}.")
    params = {**extract_gvg.__kwdefaults__, **params}
    name = str(params["name"])
    unknown = params["unknown"]
    class_names = params["class_names"]
    grid, obstacle = _as_grid(occupied, resolution, origin, unknown)
    res = grid.resolution
    min_clearance = _check_number(params["min_clearance"], "min_clearance")
    spur_length = _check_number(params["spur_length"], "spur_length")
    prune_rounds = _check_number(params["prune_rounds"], "prune_rounds", integer=True)
    merge_distance = _check_number(params["merge_distance"], "merge_distance")
    node_spacing = _check_number(params["node_spacing"], "node_spacing", positive=True)
    min_speck_area = _check_number(params["min_speck_area"], "min_speck_area")
    label_radius = _check_number(params["label_radius"], "label_radius")
    labels = _check_labels(labels, grid.shape, name)

    free_rows = np.flatnonzero(~obstacle.all(axis=1))
    if free_rows.size == 0:
        raise ValueError(
            f"extract_gvg: map {name!r} has no free cell (every cell is an obstacle"
            + (
                " or unknown, and unknown='occupied')."
                if unknown == "occupied"
                else ")."
            )
        )
    free_cols = np.flatnonzero(~obstacle.all(axis=0))
    h, w = grid.shape
    # Work on the bounding box of the free space (one cell of margin), framed by
    # one ring of obstacle: the world outside the grid blocks the GVG.
    r0, r1 = max(free_rows[0] - 1, 0), min(free_rows[-1] + 2, h)
    c0, c1 = max(free_cols[0] - 1, 0), min(free_cols[-1] + 2, w)
    obst = np.pad(obstacle[r0:r1, c0:c1], 1, constant_values=True)
    timings["validate+crop"] = time.perf_counter() - tic

    tic = time.perf_counter()
    if min_speck_area > 0:
        comp, n_comp = ndimage.label(obst, structure=_EIGHT)
        area = np.bincount(comp.ravel(), minlength=n_comp + 1) * res**2
        speck = area < min_speck_area
        speck[0] = False
        obst &= ~speck[comp]
    free = ~obst
    timings["specks"] = time.perf_counter() - tic

    tic = time.perf_counter()
    clearance_map = _clearance_map(free, res)
    timings["distance transform"] = time.perf_counter() - tic

    # Thin the free space that has the clearance, rather than thinning all of it
    # and dropping the low-clearance pixels afterwards: the skeleton is the same
    # in the continuous limit (the medial axis of an eroded set is the part of
    # the medial axis with a larger radius), but the jagged free/unknown borders
    # of laser maps no longer grow combs of spurs (measured on a COLD map: 324
    # nodes instead of 460, half the skeletonize time; synthetic maps change
    # by < 1 %).
    tic = time.perf_counter()
    core = clearance_map >= min_clearance
    core &= free
    if not core.any():
        raise ValueError(
            f"extract_gvg: map {name!r} has no free space with clearance >= "
            f"min_clearance={min_clearance} m (the largest clearance is "
            f"{clearance_map.max():.3g} m); lower min_clearance."
        )
    timings["clearance core"] = time.perf_counter() - tic

    tic = time.perf_counter()
    skel = skeletonize(core)
    timings["skeletonize"] = time.perf_counter() - tic

    tic = time.perf_counter()
    adj, (prow, pcol) = skeleton_to_csgraph(skel, spacing=res)
    coords = np.column_stack([prow, pcol]).astype(np.int64)
    clearance = clearance_map[prow, pcol]
    timings["pixel graph (skan)"] = time.perf_counter() - tic

    # Prune before merging: where tiny spurs crowd (noisy walls), their junctions
    # sit closer than merge_distance, and merging them first chains them into
    # meet-points of degree 9 (measured on a COLD map, thinning all free space).
    tic = time.perf_counter()
    adj, coords, clearance, _ = prune_spurs(
        adj, coords, clearance, spur_length, prune_rounds
    )
    timings["prune spurs"] = time.perf_counter() - tic

    tic = time.perf_counter()
    adj, coords, clearance, _ = merge_junctions(
        adj, coords, clearance, merge_distance, res
    )
    timings["merge junctions"] = time.perf_counter() - tic

    tic = time.perf_counter()
    node_pixels, edges = sample_nodes(adj, node_spacing)
    timings["sample nodes"] = time.perf_counter() - tic

    tic = time.perf_counter()
    rows = coords[node_pixels, 0] - 1 + r0
    cols = coords[node_pixels, 1] - 1 + c0
    positions = grid.cell_to_world(rows, cols)
    node_labels = None
    if labels is not None:
        node_labels = _node_labels(labels, rows, cols, label_radius / res)
    graph = PlaceGraph(
        positions,
        edges,
        labels=node_labels,
        class_names=class_names,
        grid=grid,
        label_raster=labels,
        name=name,
        node_attrs={"clearance": clearance[node_pixels]},
    )
    timings["labels+assemble"] = time.perf_counter() - tic
    return graph, timings


def extract_gvg(
    occupied,
    resolution=None,
    origin=None,
    labels=None,
    *,
    min_clearance=0.25,
    spur_length=0.5,
    prune_rounds=3,
    merge_distance=0.2,
    node_spacing=0.5,
    min_speck_area=0.01,
    label_radius=0.5,
    unknown="occupied",
    name="map",
    class_names=None,
):
    """Extract the generalized Voronoi graph (GVG) of an occupancy grid.

    The GVG is the set of free points equidistant to their two (or more)
    nearest obstacles: the centre lines of corridors, rooms and doorways. It is
    approximated on the grid in these steps:

    1. obstacle specks (8-connected components) smaller than ``min_speck_area``
       become free;
    2. the Euclidean distance transform of the free space gives each free cell
       its *clearance*, the distance in metres from its centre to the centre of
       the nearest obstacle cell (cells outside the grid count as obstacles);
    3. cells with clearance below ``min_clearance`` are dropped (the branches
       that would run into corners go, and so do passages narrower than twice
       ``min_clearance``);
    4. the remaining free space is thinned to a one-pixel skeleton
       (:func:`skimage.morphology.skeletonize`, Zhang's method). Thinning the
       free space after step 3, not before it, gives the same skeleton on
       clean maps but no comb of spurs along the jagged free/unknown borders
       of laser maps;
    5. the skeleton becomes a pixel graph (:func:`skan.csr.skeleton_to_csgraph`,
       which reduces clusters of junction pixels to their spanning tree);
    6. spurs -- branches from a tip to a junction -- shorter than
       ``spur_length``, or shorter than the clearance at their junction, are
       pruned, in up to ``prune_rounds`` rounds (a junction left with two
       branches joins them, so the next round measures the joined branch). Only
       short spurs go: a dead end into a single-door room, an alcove or the end
       of a corridor is longer and stays, and a junction whose branches are all
       short spurs keeps its longest one. Isolated fragments (a component that
       is one tip-to-tip branch, or one pixel) shorter than ``spur_length`` are
       removed in the same rounds, unless nothing else is left;
    7. junctions joined by a branch shorter than ``merge_distance`` are merged
       into one *meet-point*, placed on the member pixel with the largest
       clearance;
    8. nodes are sampled along every branch every ``node_spacing`` metres of arc
       length (each branch is split into ``round(length / node_spacing)`` equal
       steps, on the nearest skeleton pixels); tips and meet-points are always
       nodes, and a closed loop without a junction becomes a cycle of at least
       three nodes. Edges join consecutive nodes along a branch.

    Free components with no skeleton pixel left (spaces too small for the
    clearance) or only a short fragment of one have no node.

    Parameters
    ----------
    occupied : ndarray of bool of shape (H, W) or OccupancyGrid
        The map. A boolean array holds True for obstacle cells; row 0 is the
        top of the map (the ROS ``map_server`` image convention). An
        :class:`~sklearn_gvgplace.OccupancyGrid` brings its own resolution and
        origin, and ``unknown`` decides what its unknown cells are.
    resolution : float, default=None
        Cell size in metres. Required for a boolean array; for an
        OccupancyGrid leave it None (or give the grid's own).
    origin : tuple of (x, y) or (x, y, yaw), default=None
        World pose in metres of the lower-left corner of the map. For a
        boolean array None means ``(0, 0, 0)``; for an OccupancyGrid leave it
        None (or give the grid's own).
    labels : ndarray of int of shape (H, W), default=None
        Label raster aligned with the grid: the class code of each cell,
        values <= 0 for "no class". A node takes the class of its cell; if that
        cell has none (a doorway or wall-adjacent pixel), the most common class
        among the cells within ``label_radius`` of it (ties: the smallest
        code); if there is none either, -1 (unlabelled). Without a raster all
        nodes are unlabelled (-1).
    min_clearance : float, default=0.25
        Smallest clearance in metres of a GVG pixel (and so of every node).
        0.25 m is below half the narrowest door; passages narrower than about
        twice this value cut the graph.
    spur_length : float, default=0.5
        Spurs shorter than this arc length in metres are pruned (spurs shorter
        than the clearance at their junction too).
    prune_rounds : int, default=3
        Maximal number of pruning rounds (0 disables pruning, of spurs and of
        fragments).
    merge_distance : float, default=0.2
        Junctions joined by a branch shorter than this length in metres are
        merged into one meet-point (0 disables merging).
    node_spacing : float, default=0.5
        Target arc length in metres between consecutive nodes along a branch.
    min_speck_area : float, default=0.01
        Obstacle components with a smaller area in square metres are removed
        before the extraction (at 0.05 m cells: components of 1 to 3 cells).
        0 keeps every obstacle.
    label_radius : float, default=0.5
        Radius in metres of the neighbourhood that labels a node whose own
        cell has no class in ``labels``.
    unknown : {"occupied", "free"}, default="occupied"
        For an OccupancyGrid: whether unknown cells block the GVG (as in
        tuw_voronoi_graph and ipa_room_segmentation) or count as free.
    name : str, default="map"
        Name of the map, used in error messages and kept by the graph.
    class_names : dict of int to str, default=None
        Class names of the graph; None gives the paper's three classes.

    Returns
    -------
    graph : PlaceGraph
        The GVG without scans: ``positions`` (n, 2) in world metres, ``edges``
        between consecutive nodes (each undirected edge once, no self-loops),
        ``labels`` (all -1 without a raster), ``grid`` (the OccupancyGrid of
        the input, unknown cells kept), ``label_raster=labels`` and the node
        attribute ``"clearance"`` (metres). Nodes are ordered row-major by
        their cell.

    Raises
    ------
    ValueError
        If ``occupied`` is not a non-empty 2-D boolean array or OccupancyGrid,
        ``resolution`` is missing, non-positive or not finite, a parameter is
        out of range, ``labels`` is not an integer raster of the grid's shape,
        the map has no free cell, or no free cell has ``min_clearance``.

    Examples
    --------
    A 1.5 m wide corridor, 10 m long, at 0.05 m per cell, with a dead-end
    branch into a room below it:

    >>> import numpy as np
    >>> from sklearn_gvgplace.gvg import extract_gvg
    >>> occ = np.ones((120, 220), dtype=bool)
    >>> occ[10:40, 10:210] = False      # the corridor
    >>> occ[45:110, 60:140] = False     # a 4 m x 3.25 m room
    >>> occ[40:45, 90:110] = False      # its 1 m door
    >>> g = extract_gvg(occ, resolution=0.05, origin=(0.0, 0.0))
    >>> g
    PlaceGraph(name='map', n_nodes=24, n_edges=23)
    >>> np.bincount(g.degree()).tolist()    # 3 dead ends, 1 meet-point
    [0, 3, 20, 1]
    >>> g.positions[g.degree() == 3]        # where the door branch leaves
    array([[4.975, 4.775]])
    >>> g.positions[g.degree() == 1][-1]    # the dead end inside the room
    array([4.975, 2.125])
    >>> bool(g.node_attrs["clearance"].min() >= 0.25)
    True
    """
    graph, _ = _extract(
        occupied,
        resolution,
        origin,
        labels,
        min_clearance=min_clearance,
        spur_length=spur_length,
        prune_rounds=prune_rounds,
        merge_distance=merge_distance,
        node_spacing=node_spacing,
        min_speck_area=min_speck_area,
        label_radius=label_radius,
        unknown=unknown,
        name=name,
        class_names=class_names,
    )
    return graph
