"""Grid geometry shared by the map loaders and the building generator.

Room outlines (polygons in metres) against points and grid cells, the crop of
a map to its known cells, and the connected obstacle components of a grid
(the specks a GVG node can sit on).
"""

import numpy as np
from scipy import ndimage

from .._graph import OccupancyGrid

__all__ = [
    "clear_specks_under",
    "component_areas",
    "crop_to_known",
    "label_by_rooms",
    "points_in_polygon",
    "rasterize_rooms",
    "small_obstacles",
]


def points_in_polygon(points, edges):
    """Even-odd test of ``points`` (n, 2) against a closed polygon's edges (k, 2, 2).

    A horizontal ray from each point crosses the boundary an odd number of
    times when the point is inside. Vectorised over points and edges.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace.datasets._grid_geometry import points_in_polygon
    >>> sq = np.array([[[0, 0], [1, 0]], [[1, 0], [1, 1]],
    ...                [[1, 1], [0, 1]], [[0, 1], [0, 0]]], float)
    >>> points_in_polygon([[0.5, 0.5], [1.5, 0.5]], sq).tolist()
    [True, False]
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    a = edges[None, :, 0, :]
    b = edges[None, :, 1, :]
    px = p[:, None, 0]
    py = p[:, None, 1]
    straddle = (a[..., 1] > py) != (b[..., 1] > py)
    dy = b[..., 1] - a[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = a[..., 0] + (py - a[..., 1]) * (b[..., 0] - a[..., 0]) / dy
    crossing = straddle & (px < x_cross)
    return (np.count_nonzero(crossing, axis=1) % 2).astype(bool)


def _polygon_area(edges):
    a, b = edges[:, 0], edges[:, 1]
    return 0.5 * abs(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]))


def label_by_rooms(positions, rooms):
    """Room name and category of each position: the smallest room holding it.

    Outlines overlap (a doorway's with its room's and the corridor's): the
    smallest-area room that contains a point wins, the most specific one.
    Points in no room get ``""``.
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    n = positions.shape[0]
    best = np.full(n, np.inf)
    names = np.full(n, "", dtype=object)
    cats = np.full(n, "", dtype=object)
    for name, category, edges in rooms:
        area = _polygon_area(edges)
        inside = points_in_polygon(positions, edges) & (area < best)
        best[inside] = area
        names[inside] = name
        cats[inside] = category
    return names.astype(str), cats.astype(str)


def rasterize_rooms(grid, rooms):
    """Index into ``rooms`` of the room holding each cell centre, -1 for none.

    Where outlines overlap the smallest room wins, as in
    :func:`label_by_rooms`. Only the cells in each room's bounding box are
    tested.
    """
    out = np.full(grid.shape, -1, dtype=np.int64)
    best = np.full(grid.shape, np.inf)
    h, w = grid.shape
    res = grid.resolution
    x0, y0 = grid.origin[:2]
    for k, (_, _, edges) in enumerate(rooms):
        pts = edges.reshape(-1, 2)
        c0 = int(np.clip(np.floor((pts[:, 0].min() - x0) / res), 0, w))
        c1 = int(np.clip(np.ceil((pts[:, 0].max() - x0) / res) + 1, 0, w))
        r0 = int(np.clip(h - np.ceil((pts[:, 1].max() - y0) / res) - 1, 0, h))
        r1 = int(np.clip(h - np.floor((pts[:, 1].min() - y0) / res), 0, h))
        if c1 <= c0 or r1 <= r0:
            continue
        rr, cc = np.mgrid[r0:r1, c0:c1]
        centres = grid.cell_to_world(rr.ravel(), cc.ravel())
        inside = np.zeros(centres.shape[0], dtype=bool)
        # Chunks keep the (points x edges) temporaries small.
        for start in range(0, centres.shape[0], 200_000):
            part = slice(start, start + 200_000)
            inside[part] = points_in_polygon(centres[part], edges)
        inside = inside.reshape(rr.shape)
        area = _polygon_area(edges)
        win = inside & (area < best[r0:r1, c0:c1])
        out[r0:r1, c0:c1][win] = k
        best[r0:r1, c0:c1][win] = area
    return out


def crop_to_known(grid, margin=5):
    """The grid cropped to the bounding box of its known cells plus ``margin``.

    World coordinates are unchanged (the origin moves with the crop). COLD
    maps are 25 M cells, more than 97 % of them unknown; the crop makes GVG
    extraction and ray casting fast and changes neither (the cells cut away
    are all unknown).
    """
    known = ~grid.unknown
    if not known.any():
        return grid
    rows = np.flatnonzero(known.any(axis=1))
    cols = np.flatnonzero(known.any(axis=0))
    h, w = grid.shape
    r0, r1 = max(rows[0] - margin, 0), min(rows[-1] + margin + 1, h)
    c0, c1 = max(cols[0] - margin, 0), min(cols[-1] + margin + 1, w)
    res = grid.resolution
    x0, y0, yaw = grid.origin
    return OccupancyGrid(
        grid.data[r0:r1, c0:c1].copy(),
        res,
        (x0 + c0 * res, y0 + (h - r1) * res, yaw),
    )


def component_areas(mask, resolution, connectivity=8):
    """Connected components of ``mask`` and the area of each, in square metres.

    Returns the component index of every cell (0 outside ``mask``) and the
    area of every index (``area[0]`` is that of the cells outside ``mask``).
    ``connectivity`` is 8 (obstacle specks touch at corners) or 4.
    """
    structure = np.ones((3, 3), dtype=bool) if connectivity == 8 else None
    comp, n_comp = ndimage.label(mask, structure=structure)
    area = np.bincount(comp.ravel(), minlength=n_comp + 1) * resolution**2
    return comp, area


def small_obstacles(grid, min_area):
    """Occupied 8-connected components smaller than ``min_area`` square metres."""
    comp, area = component_areas(grid.data == 100, grid.resolution)
    small = area < min_area
    small[0] = False
    return small[comp]


def clear_specks_under(grid, positions, unknown="occupied", max_area=0.01):
    """Free the small obstacle components that nodes sit on.

    :func:`~sklearn_gvgplace.gvg.extract_gvg` clears obstacle specks smaller
    than its ``min_speck_area`` (8-connected, default 0.01 m^2) before it
    thins the free space, so a GVG node can sit on one; a scan cast from
    inside an obstacle is all zeros. The specks under nodes (only those, and
    only up to ``max_area``) become free cells of the returned grid.
    """
    obstacle = grid.obstacle_mask(unknown)
    rows, cols = grid.world_to_cell(positions)
    on = obstacle[rows, cols]
    if not on.any():
        return grid
    comp, area = component_areas(obstacle, grid.resolution)
    ids = np.unique(comp[rows[on], cols[on]])
    ids = ids[area[ids] < max_area]
    if ids.size == 0:
        return grid
    data = grid.data.copy()
    data[np.isin(comp, ids)] = 0
    return OccupancyGrid(data, grid.resolution, grid.origin)
