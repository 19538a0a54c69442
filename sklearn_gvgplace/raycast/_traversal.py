"""Exact grid traversal (Amanatides & Woo 1987) for ray casting and mapping.

Internal coordinates ("cell coordinates")
-----------------------------------------
The numba kernels work in cell units on an (H, W) array laid out as a ROS
map_server image (row 0 is the top of the map):

* ``u = (x - origin_x) / resolution`` is the column coordinate: column ``c``
  covers ``c <= u < c + 1``;
* ``v = (y - origin_y) / resolution`` is the row coordinate counted from the
  bottom: ``b <= v < b + 1`` is array row ``H - 1 - b``;
* a world direction ``(cos a, sin a)`` is ``(du, dv) = (cos a, sin a)``;
* a parameter ``t`` along the ray is a distance in cells (metres / resolution).

Every cell the segment passes through is visited, in order, through 4-connected
steps, so a ray can never slip between the cells of a one-cell-thick diagonal
wall. When the ray passes (to within ``_TIE_EPS`` cells) through a cell
corner, both side neighbours of the corner are looked at before the diagonal
step, which makes the result independent of rounding at the corner.
"""

import math

import numpy as np
from numba import njit, prange

# Two boundary crossings closer than this (in cells) are one corner crossing.
# Accumulated rounding of the crossing parameters is ~1e-13 cells over a
# 30 m beam, far below it; 1e-9 cells is ~5e-11 m at 0.05 m resolution.
_TIE_EPS = 1e-9

# Probabilities of the inverse sensor model (Thrun et al., Probabilistic
# Robotics, ch. 9) and the clamping bounds of OctoMap (Hornung et al. 2013).
P_HIT = 0.7
P_MISS = 0.4
P_MIN = 0.1192
P_MAX = 0.971


@njit(cache=True, nogil=True)
def _clip_to_grid(H, W, su, sv, du, dv, t_end):
    """Clip the segment ``s + t d``, ``0 <= t <= t_end``, to ``[0, W] x [0, H]``.

    Returns ``(t0, t1)``; the segment misses the grid when ``t0 > t1``.
    """
    t0 = 0.0
    t1 = t_end
    if du != 0.0:
        ta = (0.0 - su) / du
        tb = (W - su) / du
        if ta > tb:
            ta, tb = tb, ta
        t0 = max(t0, ta)
        t1 = min(t1, tb)
    elif su < 0.0 or su >= W:
        return 1.0, 0.0
    if dv != 0.0:
        ta = (0.0 - sv) / dv
        tb = (H - sv) / dv
        if ta > tb:
            ta, tb = tb, ta
        t0 = max(t0, ta)
        t1 = min(t1, tb)
    elif sv < 0.0 or sv >= H:
        return 1.0, 0.0
    return t0, t1


@njit(cache=True, nogil=True)
def _traversal_start(H, W, su, sv, du, dv, t0):
    """First cell and crossing parameters of a ray entering the grid at ``t0``.

    Returns ``(b, c, sx, sy, tmx, tmy, dtx, dty)``: the cell (``b`` counts rows
    from the bottom, array row ``H - 1 - b``), the step directions in ``u`` / ``v``, the parameters of the next column / row
    boundary crossings and the parameter increments between crossings. The
    crossings are measured from the ray's start ``(su, sv)``, not from the
    entry point, so that ranges are distances from the start.
    """
    pu = su + t0 * du
    pv = sv + t0 * dv
    c = int(math.floor(pu))
    b = int(math.floor(pv))
    # An entry on the far boundary (u == W) or a rounding crumb belongs to
    # the edge cell.
    c = min(max(c, 0), W - 1)
    b = min(max(b, 0), H - 1)
    if du > 0.0:
        sx = 1
        dtx = 1.0 / du
        tmx = (c + 1.0 - su) / du
    elif du < 0.0:
        sx = -1
        dtx = -1.0 / du
        tmx = (c - su) / du
    else:
        sx = 0
        dtx = np.inf
        tmx = np.inf
    if dv > 0.0:
        sy = 1
        dty = 1.0 / dv
        tmy = (b + 1.0 - sv) / dv
    elif dv < 0.0:
        sy = -1
        dty = -1.0 / dv
        tmy = (b - sv) / dv
    else:
        sy = 0
        dty = np.inf
        tmy = np.inf
    return b, c, sx, sy, tmx, tmy, dtx, dty


@njit(cache=True, nogil=True)
def _ray_first_hit(grid, threshold, su, sv, du, dv, t_max):
    """Parameter at which a ray enters the first cell with ``grid > threshold``.

    Parameters
    ----------
    grid : ndarray of shape (H, W)
        Any numeric or boolean 2-D array (boolean with ``threshold=0.5``, a
        log-odds grid with ``threshold=0.0``, ...).
    threshold : float
        A cell stops the ray when ``grid[H - 1 - b, c] > threshold``.
    su, sv : float
        Start of the ray in cell coordinates (see the module docstring); it may
        lie outside the grid.
    du, dv : float
        Unit direction in cell coordinates, ``(cos a, sin a)``.
    t_max : float
        Maximum range in cells.

    Returns
    -------
    t : float
        Distance in cells from the start to the point where the ray enters the
        first stopping cell (0 if the start lies in one), or ``inf`` when the
        ray leaves the grid or exceeds ``t_max`` without a hit.
    """
    H, W = grid.shape
    t0, t1 = _clip_to_grid(H, W, su, sv, du, dv, t_max)
    if t0 > t1:
        return np.inf
    b, c, sx, sy, tmx, tmy, dtx, dty = _traversal_start(H, W, su, sv, du, dv, t0)
    t = t0
    while True:
        if grid[H - 1 - b, c] > threshold:
            return t
        if tmx < tmy - _TIE_EPS:
            t = tmx
            c += sx
            tmx += dtx
            if c < 0 or c >= W:
                return np.inf
        elif tmy < tmx - _TIE_EPS:
            t = tmy
            b += sy
            tmy += dty
            if b < 0 or b >= H:
                return np.inf
        else:
            # Through a corner: the ray touches both side neighbours.
            t = min(tmx, tmy)
            if t > t_max:
                return np.inf
            c2 = c + sx
            b2 = b + sy
            inside_c = 0 <= c2 < W
            inside_r = 0 <= b2 < H
            if inside_c and grid[H - 1 - b, c2] > threshold:
                return t
            if inside_r and grid[H - 1 - b2, c] > threshold:
                return t
            if not (inside_c and inside_r):
                return np.inf
            c = c2
            b = b2
            tmx += dtx
            tmy += dty
        if t > t_max:
            return np.inf


@njit(cache=True, nogil=True)
def _clamped_add(log_odds, r, c, delta, l_min, l_max):
    v = log_odds[r, c] + delta
    if v < l_min:
        v = l_min
    elif v > l_max:
        v = l_max
    log_odds[r, c] = v


@njit(cache=True, nogil=True)
def _insert_ray(log_odds, su, sv, du, dv, t_end, is_hit, l_occ, l_free, l_min, l_max):
    """Inverse-sensor-model update of one beam on a log-odds grid, in place.

    Parameters
    ----------
    log_odds : ndarray of shape (H, W), float32 or float64
        Updated in place.
    su, sv, du, dv : float
        Start and unit direction of the beam in cell coordinates.
    t_end : float
        Length of the beam in cells: the measured range for a return, the
        maximum range for a beam without return.
    is_hit : bool
        Whether the beam ends in a return.
    l_occ, l_free, l_min, l_max : float
        Log-odds increments for the return cell and for traversed cells, and
        the clamping bounds.

    Notes
    -----
    Every cell the beam traverses before the cell that holds its end point
    gets ``l_free``; with a return, that cell gets ``l_occ``. A cell whose
    boundary the end point lies on (within ``_TIE_EPS``) counts as traversed,
    the next one holds the return, consistently with :func:`_ray_first_hit`,
    which reports the entry point of the stopping cell. At a corner crossing
    both side neighbours count as traversed when the beam goes beyond it.
    """
    H, W = log_odds.shape
    t0, t1 = _clip_to_grid(H, W, su, sv, du, dv, t_end)
    if t0 > t1:
        return
    b, c, sx, sy, tmx, tmy, dtx, dty = _traversal_start(H, W, su, sv, du, dv, t0)
    t_stop = t_end + _TIE_EPS
    t = t0
    while True:
        if tmx < tmy - _TIE_EPS:
            t_exit = tmx
            corner = False
        elif tmy < tmx - _TIE_EPS:
            t_exit = tmy
            corner = False
        else:
            t_exit = min(tmx, tmy)
            corner = True
        if t_exit > t_stop:
            # The beam ends in this cell.
            if is_hit:
                _clamped_add(log_odds, H - 1 - b, c, l_occ, l_min, l_max)
            elif t < t_end:
                _clamped_add(log_odds, H - 1 - b, c, l_free, l_min, l_max)
            return
        _clamped_add(log_odds, H - 1 - b, c, l_free, l_min, l_max)
        t = t_exit
        if corner:
            c2 = c + sx
            b2 = b + sy
            inside_c = 0 <= c2 < W
            inside_r = 0 <= b2 < H
            if t_exit < t_end - _TIE_EPS:
                if inside_c:
                    _clamped_add(log_odds, H - 1 - b, c2, l_free, l_min, l_max)
                if inside_r:
                    _clamped_add(log_odds, H - 1 - b2, c, l_free, l_min, l_max)
            if not (inside_c and inside_r):
                return
            c = c2
            b = b2
            tmx += dtx
            tmy += dty
        elif t_exit == tmx:
            c += sx
            tmx += dtx
            if c < 0 or c >= W:
                return
        else:
            b += sy
            tmy += dty
            if b < 0 or b >= H:
                return


@njit(cache=True, parallel=True)
def _cast_rays_kernel(grid, threshold, resolution, ox, oy, positions, angles, max_range, out):
    """Cast ``out.size`` rays in parallel; world units in and out.

    Parameters
    ----------
    grid : ndarray of shape (H, W)
        Stopping cells are those with ``grid > threshold``.
    threshold, resolution, ox, oy, max_range : float
        ``(ox, oy)`` is the lower-left corner of the grid in metres.
    positions : ndarray of shape (n, 2), float64
        Ray starts in metres.
    angles : ndarray of shape (1, k) or (n, k), float64
        Absolute beam angles in radians; a single row is used for every start.
    out : ndarray of shape (n, k), float64
        Receives the ranges in metres (``inf`` for no return).
    """
    H = grid.shape[0]
    n, k = out.shape
    shared = angles.shape[0] == 1
    t_max = max_range / resolution
    for idx in prange(n * k):
        i = idx // k
        j = idx - i * k
        a = angles[0, j] if shared else angles[i, j]
        su = (positions[i, 0] - ox) / resolution
        sv = (positions[i, 1] - oy) / resolution
        t = _ray_first_hit(grid, threshold, su, sv, math.cos(a), math.sin(a), t_max)
        out[i, j] = t * resolution


@njit(cache=True, nogil=True)
def _cast_rays_serial(grid, threshold, resolution, ox, oy, positions, angles, max_range, out):
    """Single-threaded :func:`_cast_rays_kernel` (same arguments), for small
    calls and for callers that parallelise at a coarser level."""
    H = grid.shape[0]
    n, k = out.shape
    shared = angles.shape[0] == 1
    t_max = max_range / resolution
    for i in range(n):
        su = (positions[i, 0] - ox) / resolution
        sv = (positions[i, 1] - oy) / resolution
        for j in range(k):
            a = angles[0, j] if shared else angles[i, j]
            t = _ray_first_hit(grid, threshold, su, sv, math.cos(a), math.sin(a), t_max)
            out[i, j] = t * resolution


@njit(cache=True, nogil=True)
def _integrate_scans_kernel(
    log_odds,
    resolution,
    ox,
    oy,
    positions,
    angles,
    ranges,
    max_range,
    l_occ,
    l_free,
    l_min,
    l_max,
):
    """Insert ``n`` scans of ``k`` beams into ``log_odds`` in place.

    Parameters
    ----------
    log_odds : ndarray of shape (H, W), float32 or float64
    resolution, ox, oy, max_range : float
    positions : ndarray of shape (n, 2), float64
        Sensor positions in metres.
    angles : ndarray of shape (1, k) or (n, k), float64
        Absolute beam angles in radians.
    ranges : ndarray of shape (n, k), float64
        Measured ranges in metres; ``inf`` or anything above ``max_range`` is a
        beam without return. Must be non-negative and not NaN.
    l_occ, l_free, l_min, l_max : float
        See :func:`_insert_ray`.
    """
    H = log_odds.shape[0]
    n, k = ranges.shape
    shared = angles.shape[0] == 1
    for i in range(n):
        su = (positions[i, 0] - ox) / resolution
        sv = (positions[i, 1] - oy) / resolution
        for j in range(k):
            a = angles[0, j] if shared else angles[i, j]
            rng = ranges[i, j]
            is_hit = rng <= max_range
            t_end = (rng if is_hit else max_range) / resolution
            _insert_ray(
                log_odds,
                su,
                sv,
                math.cos(a),
                math.sin(a),
                t_end,
                is_hit,
                l_occ,
                l_free,
                l_min,
                l_max,
            )
