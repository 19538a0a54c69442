"""Fused scans: a local log-odds grid from neighbouring scans, then a virtual scan.

The per-node work of the paper's Section III-A, compiled with numba on top of the
exact traversal of :mod:`sklearn_gvgplace.raycast` (the same kernel that simulates
the scans): insert the scans of a node and of its neighbours into a local
occupancy grid by the known poses, then ray-cast a 360-degree scan from the node.
"""

import math

import numpy as np
from numba import njit

from ..raycast._traversal import _TIE_EPS, _insert_scan, _ray_first_hit
from ..utils._deprecation import renamed_parameter
from ..utils._sensor import DEFAULT_MAX_RANGE, P_HIT, P_MAX, P_MIN, P_MISS

__all__ = ["fuse_virtual_scans"]


@njit(cache=True, nogil=True)
def _clear_cells_at(grid, su, sv, value):
    """Set every cell that touches the point ``(su, sv)`` to ``value``.

    One cell, or the two (four) sharing an edge (a corner) the point lies on to
    within ``_TIE_EPS``: a ray starting on a boundary enters the neighbour at
    t = 0, so that cell must be cleared too.
    """
    H, W = grid.shape
    c_lo = max(int(math.floor(su - _TIE_EPS)), 0)
    c_hi = min(int(math.floor(su + _TIE_EPS)), W - 1)
    b_lo = max(int(math.floor(sv - _TIE_EPS)), 0)
    b_hi = min(int(math.floor(sv + _TIE_EPS)), H - 1)
    for b in range(b_lo, b_hi + 1):
        for c in range(c_lo, c_hi + 1):
            grid[H - 1 - b, c] = value


@njit(cache=True, nogil=True)
def _fuse_nodes(
    positions,
    ranges,
    angles,
    free_on_no_return,
    centers,
    indptr,
    indices,
    resolution,
    max_range,
    l_occ,
    l_free,
    l_min,
    l_max,
    virtual_angles,
    out,
):
    """Virtual scans of the nodes ``centers``; ``out`` (len(centers), k) in metres.

    The local grid of node i covers the bounding box of its own and its
    neighbours' positions and return points (plus two cells), capped at
    ``max_range`` around node i: beyond the returns nothing can be occupied, so
    a larger grid would only cost time. One buffer serves all nodes.
    """
    n_beams = ranges.shape[1]
    # One row of angles for all nodes (virtual scans), or one per node.
    shared_angles = angles.shape[0] == 1
    beam = (max_range, resolution, free_on_no_return)
    model = (l_occ, l_free, l_min, l_max)
    n_virtual = virtual_angles.shape[0]
    cos_v = np.cos(virtual_angles)
    sin_v = np.sin(virtual_angles)
    side = int(math.ceil(2.0 * max_range / resolution)) + 5
    buffer = np.empty(side * side, dtype=np.float32)
    t_virtual = max_range / resolution
    for row in range(centers.shape[0]):
        i = centers[row]
        cx = positions[i, 0]
        cy = positions[i, 1]
        xmin = cx
        xmax = cx
        ymin = cy
        ymax = cy
        for k in range(indptr[i], indptr[i + 1] + 1):
            j = i if k == indptr[i + 1] else indices[k]
            px = positions[j, 0]
            py = positions[j, 1]
            xmin = min(xmin, px)
            xmax = max(xmax, px)
            ymin = min(ymin, py)
            ymax = max(ymax, py)
            angle_row = 0 if shared_angles else j
            for b in range(n_beams):
                r = ranges[j, b]
                if r <= max_range:
                    ex = px + r * math.cos(angles[angle_row, b])
                    ey = py + r * math.sin(angles[angle_row, b])
                    xmin = min(xmin, ex)
                    xmax = max(xmax, ex)
                    ymin = min(ymin, ey)
                    ymax = max(ymax, ey)
        xmin = max(xmin, cx - max_range) - 2.0 * resolution
        xmax = min(xmax, cx + max_range) + 2.0 * resolution
        ymin = max(ymin, cy - max_range) - 2.0 * resolution
        ymax = min(ymax, cy + max_range) + 2.0 * resolution
        W = min(int(math.ceil((xmax - xmin) / resolution)), side)
        H = min(int(math.ceil((ymax - ymin) / resolution)), side)
        grid = buffer[: H * W].reshape(H, W)
        grid[:, :] = 0.0
        for k in range(indptr[i], indptr[i + 1] + 1):
            j = i if k == indptr[i + 1] else indices[k]
            su = (positions[j, 0] - xmin) / resolution
            sv = (positions[j, 1] - ymin) / resolution
            angle_row = 0 if shared_angles else j
            _insert_scan(grid, su, sv, ranges[j], angles[angle_row], beam, model)
        # The robot stood at every node: a return that lands in a node's own
        # cell (a wall closer than a cell, or rounding) is not an obstacle
        # there. Cleared after all insertions, so that the order of the
        # scans does not matter; the centre's rays then never start blocked.
        for k in range(indptr[i], indptr[i + 1] + 1):
            j = i if k == indptr[i + 1] else indices[k]
            su = (positions[j, 0] - xmin) / resolution
            sv = (positions[j, 1] - ymin) / resolution
            _clear_cells_at(grid, su, sv, l_min)
        su = (cx - xmin) / resolution
        sv = (cy - ymin) / resolution
        for b in range(n_virtual):
            t = _ray_first_hit(grid, 0.0, su, sv, cos_v[b], sin_v[b], t_virtual)
            out[row, b] = t * resolution


def _logit(p):
    return math.log(p / (1.0 - p))


@renamed_parameter("centres", "centers", since="0.2.0", removed="0.4.0")
def fuse_virtual_scans(
    positions,
    ranges,
    angles,
    centers,
    indptr,
    indices,
    *,
    free_on_no_return,
    resolution=0.05,
    max_range=DEFAULT_MAX_RANGE,
    n_virtual_beams=360,
    p_hit=P_HIT,
    p_miss=P_MISS,
    p_min=P_MIN,
    p_max=P_MAX,
):
    """Virtual 360-degree scans of ``centers`` fused from their neighbourhoods.

    Parameters
    ----------
    positions : ndarray of shape (n, 2)
        Node positions in metres.
    ranges : ndarray of shape (n, k)
        Ranges of the layer's scans; ``inf`` (or beyond ``max_range``) for a beam
        without return.
    angles : ndarray of shape (n, k) or (k,)
        Absolute beam angles in radians, per node or the same for all.
    centers : ndarray of shape (m,)
        Nodes to compute a virtual scan for.
    indptr, indices : ndarray
        Neighbour lists (CSR) of the layer's graph: node i's neighbours are
        ``indices[indptr[i]:indptr[i + 1]]``.
    free_on_no_return : bool
        Whether a beam without return marks free cells up to ``max_range``
        (true for a real sensor; false for a virtual scan, whose missing beams
        mean "unknown", not "free").
    resolution, max_range : float
        Cell size of the local grids and maximum range, in metres.
    n_virtual_beams : int
        Beams of the virtual scan, evenly spread over 360 degrees from angle 0.
    p_hit, p_miss, p_min, p_max : float
        Inverse sensor model (probability of a return cell and of a traversed
        cell) and clamping bounds of the log-odds grid.

    Returns
    -------
    virtual : ndarray of shape (m, n_virtual_beams)
        Ranges in metres of the beams that hit an occupied cell (log-odds > 0),
        ``inf`` for the others; every range is > 0.

    Notes
    -----
    The robot stood at every node, so the cells touching the position of a
    node whose scan is inserted are free whatever the returns say: a return
    closer than a cell (or one rounded into the node's cell) does not put the
    node inside an obstacle, and no virtual beam starts blocked.
    """
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    ranges = np.ascontiguousarray(ranges, dtype=np.float64)
    angles = np.asarray(angles, dtype=np.float64)
    if angles.ndim == 1 or angles.strides[0] == 0:
        # The same angles for every node: one row serves all (kept apart by
        # the kernel), not a copy per node.
        angles = np.broadcast_to(np.atleast_2d(angles)[:1], (1, ranges.shape[1]))
    else:
        angles = np.broadcast_to(angles, ranges.shape)
    angles = np.ascontiguousarray(angles, dtype=np.float64)
    centers = np.ascontiguousarray(centers, dtype=np.int64)
    virtual_angles = 2.0 * np.pi * np.arange(n_virtual_beams) / n_virtual_beams
    out = np.empty((centers.size, n_virtual_beams), dtype=np.float64)
    if centers.size:
        _fuse_nodes(
            positions,
            ranges,
            angles,
            bool(free_on_no_return),
            centers,
            np.ascontiguousarray(indptr, dtype=np.int64),
            np.ascontiguousarray(indices, dtype=np.int64),
            float(resolution),
            float(max_range),
            _logit(p_hit),
            _logit(p_miss),
            _logit(p_min),
            _logit(p_max),
            virtual_angles,
            out,
        )
    return out
