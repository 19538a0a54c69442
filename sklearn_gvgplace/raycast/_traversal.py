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

from ..utils import check_ranges
from ..utils._sensor import P_HIT, P_MAX, P_MIN, P_MISS

# Two boundary crossings closer than this (in cells) are one corner crossing.
# Accumulated rounding of the crossing parameters is ~1e-13 cells over a
# 30 m beam, far below it; 1e-9 cells is ~5e-11 m at 0.05 m resolution.
_TIE_EPS = 1e-9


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


@njit(cache=True, nogil=True, inline="always")
def _axis_steps(cell, start, direction):
    """Along one axis: step (-1, 0, 1), parameter between boundary crossings,
    and parameter of the first crossing after ``cell`` (from ``start``)."""
    if direction > 0.0:
        return 1, 1.0 / direction, (cell + 1.0 - start) / direction
    if direction < 0.0:
        return -1, -1.0 / direction, (cell - start) / direction
    return 0, np.inf, np.inf


@njit(cache=True, nogil=True)
def _traversal_start(H, W, su, sv, du, dv, t0):
    """First cell and crossing parameters of a ray entering the grid at ``t0``.

    Returns ``(b, c, sx, sy, tmx, tmy, dtx, dty)``: the cell (``b`` counts rows
    from the bottom, array row ``H - 1 - b``), the step directions in ``u`` and
    ``v``, the parameters of the next column and row boundary crossings and the
    parameter increments between crossings. The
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
    sx, dtx, tmx = _axis_steps(c, su, du)
    sy, dty, tmy = _axis_steps(b, sv, dv)
    # Entering from outside, rounding of the entry point can put a crossing
    # before the entry (by a lot when the ray is nearly parallel to that axis):
    # it then happens at the entry.
    tmx = max(tmx, t0)
    tmy = max(tmy, t0)
    return b, c, sx, sy, tmx, tmy, dtx, dty


@njit(cache=True, nogil=True)
def _ray_first_hit(grid, threshold, su, sv, du, dv, t_max):
    """Parameter at which a ray enters the first cell with ``grid > threshold``.

    Parameters
    ----------
    grid : ndarray of shape (H, W), C-contiguous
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
    # A flat index into the C-ordered grid, stepped along with (b, c).
    flat = grid.reshape(-1)
    idx = (H - 1 - b) * W + c
    srow = -sy * W
    t = t0
    while True:
        if flat[idx] > threshold:
            return t
        if tmx < tmy - _TIE_EPS:
            t = tmx
            c += sx
            idx += sx
            tmx += dtx
            if c < 0 or c >= W:
                return np.inf
        elif tmy < tmx - _TIE_EPS:
            t = tmy
            b += sy
            idx += srow
            tmy += dty
            if b < 0 or b >= H:
                return np.inf
        else:
            # Through a corner: the ray touches both side neighbours.
            t = min(tmx, tmy)
            if t > t_max:
                return np.inf
            inside_c = 0 <= c + sx < W
            inside_r = 0 <= b + sy < H
            if inside_c and flat[idx + sx] > threshold:
                return t
            if inside_r and flat[idx + srow] > threshold:
                return t
            if not (inside_c and inside_r):
                return np.inf
            c += sx
            b += sy
            idx += sx + srow
            tmx += dtx
            tmy += dty
        if t > t_max:
            return np.inf


@njit(cache=True, nogil=True, inline="always")
def _clamped_add(flat, idx, delta, l_min, l_max):
    flat[idx] = min(max(flat[idx] + delta, l_min), l_max)


@njit(cache=True, nogil=True)
def _insert_ray(log_odds, su, sv, du, dv, t_end, is_hit, l_occ, l_free, l_min, l_max):
    """Inverse-sensor-model update of one beam on a log-odds grid, in place.

    Parameters
    ----------
    log_odds : ndarray of shape (H, W), float32 or float64, C-contiguous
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
    # An end point on the edge of the grid, where a beam from outside enters
    # its first cell, lies in the grid.
    t_stop = t_end + _TIE_EPS
    t0, t1 = _clip_to_grid(H, W, su, sv, du, dv, t_stop)
    if t0 > t1:
        return
    b, c, sx, sy, tmx, tmy, dtx, dty = _traversal_start(H, W, su, sv, du, dv, t0)
    flat = log_odds.reshape(-1)
    idx = (H - 1 - b) * W + c
    srow = -sy * W
    t = t0
    # Duplicate on purpose: the column and row branches mirror each other; a
    # helper for them would cost a call per crossed cell in this innermost loop.
    while True:
        if tmx < tmy - _TIE_EPS:
            if tmx > t_stop:
                break
            _clamped_add(flat, idx, l_free, l_min, l_max)
            t = tmx
            c += sx
            idx += sx
            tmx += dtx
            if c < 0 or c >= W:
                return
        elif tmy < tmx - _TIE_EPS:
            if tmy > t_stop:
                break
            _clamped_add(flat, idx, l_free, l_min, l_max)
            t = tmy
            b += sy
            idx += srow
            tmy += dty
            if b < 0 or b >= H:
                return
        else:
            t_exit = min(tmx, tmy)
            if t_exit > t_stop:
                break
            _clamped_add(flat, idx, l_free, l_min, l_max)
            t = t_exit
            inside_c = 0 <= c + sx < W
            inside_r = 0 <= b + sy < H
            if t_exit < t_end - _TIE_EPS:
                # The beam goes on past the corner: both side cells are touched.
                if inside_c:
                    _clamped_add(flat, idx + sx, l_free, l_min, l_max)
                if inside_r:
                    _clamped_add(flat, idx + srow, l_free, l_min, l_max)
            if not (inside_c and inside_r):
                return
            c += sx
            b += sy
            idx += sx + srow
            tmx += dtx
            tmy += dty
    # The beam ends in this cell.
    if is_hit:
        _clamped_add(flat, idx, l_occ, l_min, l_max)
    elif t < t_end:
        _clamped_add(flat, idx, l_free, l_min, l_max)


@njit(cache=True, nogil=True)
def _insert_scan(log_odds, su, sv, ranges, angles, beam, log_odds_model):
    """Insert one scan, taken at grid point ``(su, sv)``, into ``log_odds``.

    ``beam`` is ``(max_range, resolution, free_on_no_return)``: a beam without
    return (``inf`` or beyond ``max_range``) clears its cells up to
    ``max_range`` when ``free_on_no_return``, and is skipped otherwise.
    ``log_odds_model`` is ``(l_occ, l_free, l_min, l_max)`` of
    :func:`_insert_ray`.
    """
    max_range, resolution, free_on_no_return = beam
    l_occ, l_free, l_min, l_max = log_odds_model
    for j in range(ranges.shape[0]):
        rng = ranges[j]
        is_hit = rng <= max_range and rng < np.inf
        if not is_hit and not free_on_no_return:
            continue
        t_end = (rng if is_hit else max_range) / resolution
        a = angles[j]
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


@njit(cache=True, parallel=True)
def _cast_rays_kernel(
    grid, threshold, resolution, ox, oy, positions, angles, max_range, out
):
    """Cast ``out.size`` rays in parallel; world units in and out.

    Parameters
    ----------
    grid : ndarray of shape (H, W), C-contiguous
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
def _cast_rays_serial(
    grid, threshold, resolution, ox, oy, positions, angles, max_range, out
):
    """Single-threaded :func:`_cast_rays_kernel` (same arguments), for small
    calls and for callers that parallelise at a coarser level."""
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
    log_odds : ndarray of shape (H, W), float32 or float64, C-contiguous
        Updated in place.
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
    n, k = ranges.shape
    shared = angles.shape[0] == 1
    beam = (max_range, resolution, True)
    model = (l_occ, l_free, l_min, l_max)
    for i in range(n):
        su = (positions[i, 0] - ox) / resolution
        sv = (positions[i, 1] - oy) / resolution
        row = angles[0] if shared else angles[i]
        _insert_scan(log_odds, su, sv, ranges[i], row, beam, model)


# --------------------------------------------------------------------------
# Public, validated entry points
# --------------------------------------------------------------------------

# Below this many rays the thread pool costs more than it saves.
_PARALLEL_MIN_RAYS = 4096


def log_odds(p):
    """Log-odds ``log(p / (1 - p))`` of a probability.

    Parameters
    ----------
    p : float or array-like
        Probabilities in the open interval (0, 1).

    Returns
    -------
    l : float or ndarray
        The log-odds, a float for a scalar input.

    Examples
    --------
    >>> from sklearn_gvgplace.raycast import P_HIT, P_MISS, log_odds
    >>> round(log_odds(P_HIT), 4), round(log_odds(P_MISS), 4)
    (0.8473, -0.4055)
    >>> log_odds([0.5, 0.9])
    array([0.        , 2.19722458])
    """
    arr = np.asarray(p, dtype=np.float64)
    if not np.all((arr > 0.0) & (arr < 1.0)):
        raise ValueError(
            f"log_odds: p must lie in the open interval (0, 1), got {p!r}."
        )
    out = np.log(arr / (1.0 - arr))
    return float(out) if out.ndim == 0 else out


def _check_positive(value, name, allow_inf=False):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number, got {value!r}.") from None
    if not (value > 0.0) or (not allow_inf and not np.isfinite(value)):
        kind = "a positive number" if allow_inf else "a positive finite number"
        raise ValueError(f"{name} must be {kind}, got {value!r}.")
    return value


def _check_origin(origin):
    try:
        o = np.asarray(origin, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        raise ValueError(
            f"origin must be (x, y) or (x, y, yaw) in metres, got {origin!r}."
        ) from None
    if o.shape not in ((2,), (3,)) or not np.all(np.isfinite(o)):
        raise ValueError(
            f"origin must be (x, y) or (x, y, yaw) of finite numbers, got {origin!r}."
        )
    if o.shape == (3,) and o[2] != 0.0:
        raise ValueError(
            f"origin has a non-zero yaw ({o[2]!r}); rotated maps are not supported, "
            "rotate the positions and angles into the map frame instead."
        )
    return float(o[0]), float(o[1])


def _check_occupied(occupied):
    grid = np.asarray(occupied)
    if grid.ndim != 2 or grid.shape[0] == 0 or grid.shape[1] == 0:
        raise ValueError(
            f"occupied must be a non-empty 2-D boolean array, got shape {grid.shape}."
        )
    if grid.dtype != np.bool_:
        if grid.dtype.kind not in "biu" or not np.all((grid == 0) | (grid == 1)):
            raise ValueError(
                "occupied must be a boolean array (True = the cell stops a ray), got "
                f"dtype {grid.dtype}; for a ROS map use OccupancyGrid.obstacle_mask()."
            )
        grid = grid.astype(np.bool_)
    return np.ascontiguousarray(grid)


def _check_positions(positions):
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 2:
        raise ValueError(f"positions must have shape (n, 2), got {pos.shape}.")
    bad = ~np.all(np.isfinite(pos), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"positions must be finite; row {i} is {pos[i].tolist()} "
            f"({int(bad.sum())} bad rows)."
        )
    return np.ascontiguousarray(pos)


def _check_angles(angles, n):
    ang = np.asarray(angles, dtype=np.float64)
    if ang.ndim == 1:
        ang = ang[None, :]
    elif ang.ndim != 2 or ang.shape[0] != n:
        raise ValueError(
            f"angles must have shape (k,) or (n, k) with n = {n} positions, "
            f"got {ang.shape}."
        )
    if not np.all(np.isfinite(ang)):
        i, j = np.argwhere(~np.isfinite(ang))[0]
        raise ValueError(f"angles must be finite; angles[{i}, {j}] is {ang[i, j]!r}.")
    return np.ascontiguousarray(ang)


def cast_rays(occupied, resolution, origin, positions, angles, max_range):
    """Ranges of laser beams on an occupancy grid by exact grid traversal.

    Each beam is followed through every grid cell it crosses (Amanatides & Woo
    1987), so, unlike Bresenham lines or ray marching, it never slips between
    the cells of a one-cell-thick diagonal wall. The kernel is compiled with
    numba and runs in parallel over the beams.

    Parameters
    ----------
    occupied : array-like of shape (H, W), bool
        True where a cell stops a beam, in ROS map_server layout: row 0 is the
        top of the map (largest y).
    resolution : float
        Cell size in metres.
    origin : tuple of 2 or 3 floats
        ``(x, y)`` or ``(x, y, yaw)`` in metres of the lower-left corner of the
        grid; cell ``(r, c)`` covers ``x`` in ``origin[0] + [c, c + 1) *
        resolution`` and ``y`` in ``origin[1] + [H - r - 1, H - r) *
        resolution``. A non-zero yaw raises a ValueError.
    positions : array-like of shape (n, 2)
        Beam origins in metres, inside or outside the grid.
    angles : array-like of shape (n, k) or (k,)
        Absolute beam angles in radians (counter-clockwise from the x axis); a
        1-D array is used for every position.
    max_range : float
        Maximum range in metres (``np.inf`` allowed).

    Returns
    -------
    ranges : ndarray of shape (n, k), float64
        Euclidean distance from the position to the point where the beam
        enters its first occupied cell; 0 when the position lies in an
        occupied cell; ``np.inf`` ("no return", as in ROS LaserScan) when the
        beam leaves the grid or passes ``max_range`` without a hit.

    Notes
    -----
    A beam through a cell corner (to within 1e-9 cells) is stopped when either
    cell beside the corner is occupied. Positions and ranges are float64; the
    grid is used as a C-contiguous boolean array, copied only if it is not one.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace.raycast import cast_rays
    >>> occupied = np.zeros((20, 20), dtype=bool)
    >>> occupied[:, 15] = True                    # a wall at x in [1.5, 1.6)
    >>> cast_rays(occupied, 0.1, (0.0, 0.0), [[0.55, 1.0]], [0.0, np.pi], 5.0)
    array([[0.95,  inf]])
    """
    grid = _check_occupied(occupied)
    resolution = _check_positive(resolution, "resolution")
    ox, oy = _check_origin(origin)
    pos = _check_positions(positions)
    ang = _check_angles(angles, pos.shape[0])
    max_range = _check_positive(max_range, "max_range", allow_inf=True)
    out = np.empty((pos.shape[0], ang.shape[1]), dtype=np.float64)
    kernel = _cast_rays_kernel if out.size >= _PARALLEL_MIN_RAYS else _cast_rays_serial
    kernel(grid, 0.5, resolution, ox, oy, pos, ang, max_range, out)
    return out


def integrate_scans(
    log_odds,
    resolution,
    origin,
    positions,
    angles,
    ranges,
    max_range,
    *,
    l_occ=None,
    l_free=None,
    l_min=None,
    l_max=None,
):
    """Insert laser scans into a log-odds occupancy grid, in place.

    The inverse sensor model of Thrun et al. (Probabilistic Robotics, ch. 9)
    on the cells each beam crosses (the traversal of :func:`cast_rays`): the
    cells before the one holding the return get ``l_free``, that cell gets
    ``l_occ``; a beam without return (``inf`` or above ``max_range``) adds
    ``l_free`` up to ``max_range`` or the edge of the grid and marks nothing
    occupied. Every update is clamped to ``[l_min, l_max]``. Beams may start
    outside the grid; the part outside is ignored.

    Parameters
    ----------
    log_odds : ndarray of shape (H, W), float32 or float64
        The grid, C-contiguous and writeable, ROS map_server layout (row 0 =
        top); updated in place.
    resolution : float
        Cell size in metres.
    origin : tuple of 2 or 3 floats
        Lower-left corner ``(x, y[, yaw])`` of the grid in metres; the yaw must
        be 0.
    positions : array-like of shape (n, 2)
        Sensor positions in metres.
    angles : array-like of shape (n, k) or (k,)
        Absolute beam angles in radians.
    ranges : array-like of shape (n, k)
        Measured ranges in metres, non-negative; ``inf`` = no return.
    max_range : float
        Sensor range in metres (``np.inf``: beams without return run to the
        edge of the grid).
    l_occ, l_free : float, default=log_odds(P_HIT), log_odds(P_MISS)
        Increments for the return cell and for traversed cells.
    l_min, l_max : float, default=log_odds(P_MIN), log_odds(P_MAX)
        Clamping bounds (OctoMap's defaults).

    Returns
    -------
    log_odds : ndarray of shape (H, W)
        The same array, updated.

    Notes
    -----
    For many calls on small grids (local maps), call the compiled kernel
    ``_integrate_scans_kernel`` of this module directly with float64
    C-contiguous arrays; it allocates nothing.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace.raycast import integrate_scans
    >>> grid = np.zeros((1, 10))
    >>> _ = integrate_scans(grid, 0.1, (0.0, 0.0), [[0.05, 0.05]], [0.0], [[0.5]], 5.0)
    >>> np.round(grid, 2)
    array([[-0.41, -0.41, -0.41, -0.41, -0.41,  0.85,  0.  ,  0.  ,  0.  ,  0.  ]])
    """
    if (
        not isinstance(log_odds, np.ndarray)
        or log_odds.ndim != 2
        or log_odds.dtype not in (np.float32, np.float64)
        or not log_odds.flags.c_contiguous
        or not log_odds.flags.writeable
    ):
        raise ValueError(
            "log_odds must be a writeable C-contiguous 2-D float32 or float64 "
            "ndarray (it is updated in place)."
        )
    if log_odds.size == 0:
        raise ValueError(f"log_odds must be non-empty, got shape {log_odds.shape}.")
    resolution = _check_positive(resolution, "resolution")
    ox, oy = _check_origin(origin)
    pos = _check_positions(positions)
    ang = _check_angles(angles, pos.shape[0])
    max_range = _check_positive(max_range, "max_range", allow_inf=True)
    rng = np.asarray(ranges, dtype=np.float64)
    if rng.shape != (pos.shape[0], ang.shape[1]):
        raise ValueError(
            f"ranges must have shape (n, k) = {(pos.shape[0], ang.shape[1])} to match "
            f"positions and angles, got {rng.shape}."
        )
    check_ranges(rng, name="ranges")
    rng = np.ascontiguousarray(rng)
    params = {
        "l_occ": _DEFAULT_L_OCC if l_occ is None else l_occ,
        "l_free": _DEFAULT_L_FREE if l_free is None else l_free,
        "l_min": _DEFAULT_L_MIN if l_min is None else l_min,
        "l_max": _DEFAULT_L_MAX if l_max is None else l_max,
    }
    for name, value in params.items():
        try:
            params[name] = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a number, got {value!r}.") from None
        if not np.isfinite(params[name]):
            raise ValueError(f"{name} must be finite, got {value!r}.")
    if not params["l_min"] < params["l_max"]:
        raise ValueError(
            f"l_min ({params['l_min']}) must be smaller than l_max ({params['l_max']})."
        )
    _integrate_scans_kernel(
        log_odds,
        resolution,
        ox,
        oy,
        pos,
        ang,
        rng,
        max_range,
        params["l_occ"],
        params["l_free"],
        params["l_min"],
        params["l_max"],
    )
    return log_odds


_DEFAULT_L_OCC = log_odds(P_HIT)
_DEFAULT_L_FREE = log_odds(P_MISS)
_DEFAULT_L_MIN = log_odds(P_MIN)
_DEFAULT_L_MAX = log_odds(P_MAX)
