"""Exact grid traversal: cast_rays and integrate_scans."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sklearn_gvgplace import OccupancyGrid
from sklearn_gvgplace.raycast import (
    P_HIT,
    P_MAX,
    P_MIN,
    P_MISS,
    cast_rays,
    integrate_scans,
    log_odds,
)
from sklearn_gvgplace.raycast._traversal import _cast_rays_kernel, _cast_rays_serial

SETTINGS = settings(max_examples=60, deadline=None)

# ---------------------------------------------------------------- oracles


def box_entry(su, sv, du, dv, lo_u, hi_u, lo_v, hi_v, strict):
    """Entry parameter of the ray into each box, inf where it misses.

    ``strict=False``: closed boxes (touching counts). ``strict=True``: open
    boxes (the ray must pass through the interior for a positive length).
    """
    with np.errstate(all="ignore"):
        t_lo, t_hi = np.zeros_like(lo_u), np.full_like(lo_u, np.inf)
        for s, d, lo, hi in ((su, du, lo_u, hi_u), (sv, dv, lo_v, hi_v)):
            if d == 0.0:
                inside = (lo < s) & (s < hi) if strict else (lo <= s) & (s <= hi)
                t_hi = np.where(inside, t_hi, -np.inf)
            else:
                ta, tb = (lo - s) / d, (hi - s) / d
                t_lo = np.maximum(t_lo, np.minimum(ta, tb))
                t_hi = np.minimum(t_hi, np.maximum(ta, tb))
    ok = t_lo < t_hi if strict else t_lo <= t_hi
    return np.where(ok, t_lo, np.inf)


def reference_range(occ, su, sv, a, eps=1e-7):
    """Bounds (in cells) on the exact first-hit distance, by brute force.

    The lower bound is the first contact with a closed occupied cell grown by
    ``eps``, the upper bound the first entry into an open cell shrunk by ``eps``.
    """
    H, _ = occ.shape
    rows, cols = np.nonzero(occ)
    b = (H - 1 - rows).astype(float)
    c = cols.astype(float)
    du, dv = np.cos(a), np.sin(a)
    if rows.size == 0:
        return np.inf, np.inf
    lower = box_entry(su, sv, du, dv, c - eps, c + 1 + eps, b - eps, b + 1 + eps, False)
    upper = box_entry(su, sv, du, dv, c + eps, c + 1 - eps, b + eps, b + 1 - eps, True)
    return lower.min(), upper.min()


# ------------------------------------------------------------- strategies


@st.composite
def grid_scenes(draw):
    """A small random grid, a resolution, an origin, starts and angles.

    Starts and angles mix generic floats with the nasty cases: starts on cell
    boundaries, corners and centres, outside the grid, and angles through cell
    corners and along the axes.
    """
    H = draw(st.integers(1, 10))
    W = draw(st.integers(1, 10))
    seed = draw(st.integers(0, 2**32 - 1))
    density = draw(st.sampled_from([0.0, 0.1, 0.3, 0.6]))
    rng = np.random.default_rng(seed)
    occ = rng.random((H, W)) < density
    res = draw(st.sampled_from([1.0, 0.05, 0.1, 0.37]))
    origin = (
        draw(st.sampled_from([0.0, -1.3, 2.5])),
        draw(st.sampled_from([0.0, 0.7, -4.0])),
    )
    coord = st.one_of(
        st.floats(-2.0, 12.0, allow_nan=False),
        st.integers(-1, 11).map(float),
        st.integers(-2, 23).map(lambda k: k / 2.0),
    )
    n = draw(st.integers(1, 4))
    starts = [(draw(coord), draw(coord)) for _ in range(n)]
    angles = []
    for su, sv in starts:
        row = []
        for _ in range(draw(st.integers(1, 6))):
            kind = draw(st.sampled_from(["any", "axis", "diag", "corner"]))
            if kind == "any":
                row.append(draw(st.floats(-np.pi, np.pi)))
            elif kind == "axis":
                row.append(draw(st.integers(-2, 2)) * np.pi / 2)
            elif kind == "diag":
                row.append(draw(st.integers(-4, 4)) * np.pi / 4)
            else:
                cu, cv = draw(st.integers(0, W)), draw(st.integers(0, H))
                if (cu, cv) == (su, sv):
                    cu += 1
                row.append(float(np.arctan2(cv - sv, cu - su)))
        angles.append(row)
    k = min(len(r) for r in angles)
    angles = np.array([r[:k] for r in angles])
    return occ, res, origin, np.array(starts), angles


# ------------------------------------------------------------------ tests


@SETTINGS
@given(grid_scenes(), st.sampled_from([np.inf, 3.0, 0.5]))
def test_matches_brute_force(scene, max_range_cells):
    """The traversal finds the first occupied cell the ray touches, exactly."""
    occ, res, origin, starts, angles = scene
    positions = starts * res + np.asarray(origin)
    max_range = max_range_cells * res
    ranges = cast_rays(occ, res, origin, positions, angles, max_range)
    assert ranges.shape == angles.shape
    tol = 1e-6
    for i, (su, sv) in enumerate(starts):
        for j, a in enumerate(angles[i]):
            lo, hi = reference_range(occ, su, sv, a)
            got = ranges[i, j] / res
            if np.isfinite(got):
                assert lo - tol <= got <= hi + tol, (su, sv, a, lo, got, hi)
                assert got <= max_range_cells + tol
            else:
                # No return: no open occupied cell is entered within range.
                assert hi >= min(max_range_cells, np.inf) - tol, (su, sv, a, hi)


def test_serial_and_parallel_kernels_agree():
    rng = np.random.default_rng(0)
    occ = rng.random((50, 70)) < 0.05
    pos = rng.uniform(-1, 8, (300, 2))
    ang = rng.uniform(-np.pi, np.pi, (300, 40))
    out_p = np.empty((300, 40))
    out_s = np.empty((300, 40))
    _cast_rays_kernel(occ, 0.5, 0.1, 0.0, 0.0, pos, ang, 30.0, out_p)
    _cast_rays_serial(occ, 0.5, 0.1, 0.0, 0.0, pos, ang, 30.0, out_s)
    np.testing.assert_array_equal(out_p, out_s)
    # The public function: broadcast angles equal tiled ones, both kernels.
    for n in (3, 300):
        shared = cast_rays(occ, 0.1, (0, 0), pos[:n], ang[0], 30.0)
        tiled = cast_rays(occ, 0.1, (0, 0), pos[:n], np.tile(ang[0], (n, 1)), 30.0)
        np.testing.assert_array_equal(shared, tiled)


@st.composite
def diagonal_walls(draw):
    """A one-cell-thick 8-connected diagonal wall, a start on one side, angles."""
    n = draw(st.integers(6, 25))
    anti = draw(st.booleans())
    off = draw(st.integers(-(n // 2), n // 2))
    occ = np.zeros((n, n), dtype=bool)
    for b in range(n):
        c = (off - b) if anti else (b + off)
        if 0 <= c < n:
            occ[n - 1 - b, c] = True

    # Signed distance (in cells, along the normal) to the line through the
    # wall's cell centres: u - v = off, or u + v = off + 1.
    def side(u, v):
        return (u + v - off - 1) if anti else (u - v - off)

    sign = draw(st.sampled_from([-1.0, 1.0]))
    coord = st.one_of(
        st.floats(0.0, float(n), allow_nan=False, exclude_max=True),
        st.integers(0, n - 1).map(float),
        st.integers(0, 2 * n - 1).map(lambda k: k / 2.0),
    )
    su, sv = draw(coord), draw(coord)
    assume(sign * side(su, sv) >= 1.0)  # strictly on one side, off the wall
    angles = []
    for _ in range(draw(st.integers(1, 8))):
        if draw(st.booleans()):
            angles.append(draw(st.floats(-np.pi, np.pi)))
        else:
            # Aim at a corner of the wall (corners lie on its centre line's
            # neighbours), or along the wall's normal through a corner.
            cu = draw(st.integers(0, n))
            cv = (off + 1 - cu) if anti else (cu - off)
            cv += draw(st.sampled_from([0, 1, -1]))
            if (cu, cv) == (su, sv):
                cv += 2
            angles.append(float(np.arctan2(cv - sv, cu - su)))
    return occ, off, anti, side, sign, su, sv, np.array(angles)


@SETTINGS
@given(diagonal_walls(), st.sampled_from([0.05, 1.0]))
def test_no_leak_through_diagonal_walls(scene, res):
    """A ray never reaches the far side of a one-cell-thick diagonal wall."""
    occ, off, anti, side, sign, su, sv, angles = scene
    ranges = cast_rays(occ, res, (0.0, 0.0), [[su * res, sv * res]], angles, np.inf)
    n = occ.shape[0]
    for a, r in zip(angles, ranges[0] / res):
        du, dv = np.cos(a), np.sin(a)
        if np.isfinite(r):
            end = (su + r * du, sv + r * dv)
        else:
            # The exit point from the grid.
            with np.errstate(all="ignore"):
                tx = max((0 - su) / du, (n - su) / du) if du else np.inf
                ty = max((0 - sv) / dv, (n - sv) / dv) if dv else np.inf
            t = min(tx, ty)
            end = (su + t * du, sv + t * dv)
        # Every point of the centre line lies in a (closed) wall cell, so the
        # ray must stop at the latest where it reaches the line.
        assert sign * side(*end) >= -1e-6, (su, sv, a, r, end)


def test_exact_corner_of_diagonal_wall():
    """Through the corner shared by two wall cells, perpendicular to the wall."""
    occ = np.zeros((4, 4), dtype=bool)
    occ[3, 0] = occ[2, 1] = occ[1, 2] = occ[0, 3] = True  # cells (b, b)
    # From the centre of cell (b=0, c=1) to the one of (b=1, c=0): through the
    # corner (1, 1) at 135 degrees.
    r = cast_rays(occ, 1.0, (0, 0), [[1.5, 0.5]], [3 * np.pi / 4], np.inf)
    np.testing.assert_allclose(r, [[np.sqrt(0.5)]])
    # The same corner from the other side, and at 45 degrees along the wall.
    r = cast_rays(occ, 1.0, (0, 0), [[0.5, 1.5]], [-np.pi / 4], np.inf)
    np.testing.assert_allclose(r, [[np.sqrt(0.5)]])
    # A ray through a corner that only grazes an occupied side neighbour
    # stops there, whichever way the rounding of cos and sin goes.
    for b, c in [(1, 0), (0, 1)]:
        graze = np.zeros((4, 4), dtype=bool)
        graze[3 - b, c] = True
        r = cast_rays(graze, 1.0, (0, 0), [[0.5, 0.5]], [np.pi / 4], np.inf)
        np.testing.assert_allclose(r, [[np.sqrt(0.5)]])
    # ... and a ray through a corner with an occupied diagonal cell only.
    graze = np.zeros((4, 4), dtype=bool)
    graze[2, 1] = True
    r = cast_rays(graze, 1.0, (0, 0), [[0.5, 0.5]], [np.pi / 4], np.inf)
    np.testing.assert_allclose(r, [[np.sqrt(0.5)]])


@st.composite
def rect_rooms(draw):
    res = draw(st.sampled_from([0.05, 0.1, 0.25]))
    w = draw(st.integers(4, 60))
    h = draw(st.integers(4, 60))
    ox = draw(st.floats(-50, 50))
    oy = draw(st.floats(-50, 50))
    fu = draw(st.floats(0.01, 0.99))
    fv = draw(st.floats(0.01, 0.99))
    angles = draw(st.lists(st.floats(-np.pi, np.pi), min_size=1, max_size=16))
    return res, w, h, ox, oy, fu, fv, np.array(angles)


@SETTINGS
@given(rect_rooms())
def test_rectangular_room(scene):
    res, w, h, ox, oy, fu, fv, angles = scene
    occ = np.ones((h + 2, w + 2), dtype=bool)
    occ[1:-1, 1:-1] = False  # free interior [res, (w + 1) res] x [res, (h + 1) res]
    px = ox + res * (1 + fu * w)
    py = oy + res * (1 + fv * h)
    ranges = cast_rays(occ, res, (ox, oy, 0.0), [[px, py]], angles, 1e6)[0]
    x0, x1, y0, y1 = ox + res, ox + (w + 1) * res, oy + res, oy + (h + 1) * res
    with np.errstate(all="ignore"):
        c, s = np.cos(angles), np.sin(angles)
        tx = np.where(c > 0, (x1 - px) / c, np.where(c < 0, (x0 - px) / c, np.inf))
        ty = np.where(s > 0, (y1 - py) / s, np.where(s < 0, (y0 - py) / s, np.inf))
    expected = np.minimum(tx, ty)
    # Walls are cell-aligned, so the traversal is exact up to rounding.
    np.testing.assert_allclose(ranges, expected, rtol=0, atol=1e-6 * max(1.0, res))


@SETTINGS
@given(
    st.floats(0.0, 0.5),
    st.floats(-np.pi, np.pi),
    st.lists(st.floats(-np.pi, np.pi), min_size=1, max_size=32),
    st.sampled_from([0.05, 0.1]),
)
def test_circular_room(rho, phi, angles, res):
    """Rasterised circle: the analytic distance within one cell."""
    R = 3.0
    n = int(np.ceil(2 * R / res)) + 4
    grid = OccupancyGrid.from_occupied(
        np.zeros((n, n), dtype=bool), res, (-n * res / 2,) * 2
    )
    rows, cols = np.indices(grid.shape)
    centres = grid.cell_to_world(rows.ravel(), cols.ravel())
    occ = (np.hypot(centres[:, 0], centres[:, 1]) > R).reshape(grid.shape)
    p = rho * R * np.array([np.cos(phi), np.sin(phi)])
    angles = np.array(angles)
    ranges = cast_rays(occ, res, grid.origin, [p], angles, 30.0)[0]
    d = np.column_stack([np.cos(angles), np.sin(angles)])
    pd = d @ p
    expected = -pd + np.sqrt(pd**2 - p @ p + R**2)
    assert np.all(np.abs(ranges - expected) <= res), np.max(np.abs(ranges - expected))


def test_row_zero_is_the_top_and_origin_is_lower_left():
    occ = np.zeros((5, 8), dtype=bool)
    occ[1, 6] = True  # one cell, second row from the top
    grid = OccupancyGrid.from_occupied(occ, 0.5, (10.0, -3.0))
    ((cx, cy),) = grid.cell_to_world([1], [6])
    pos = [[cx, cy], [10.1, cy], [cx, -2.9]]
    r = cast_rays(occ, 0.5, grid.origin, pos, [[0.0], [0.0], [np.pi / 2]], 99)
    np.testing.assert_allclose(r[:, 0], [0.0, cx - 0.25 - 10.1, cy - 0.25 + 2.9])


def test_start_inside_obstacle_is_zero():
    occ = np.zeros((6, 6), dtype=bool)
    occ[2:4, 2:4] = True
    ranges = cast_rays(occ, 0.1, (0, 0), [[0.25, 0.35]], np.linspace(-3, 3, 13), 5.0)
    np.testing.assert_array_equal(ranges, 0.0)


def test_leaving_the_grid_is_inf():
    occ = np.zeros((10, 10), dtype=bool)
    ranges = cast_rays(occ, 0.1, (0, 0), [[0.5, 0.5], [-3, 0.5]], [0.0, 1.0, 2.0], 30)
    assert np.all(np.isinf(ranges))


def test_start_outside_the_grid():
    occ = np.zeros((10, 10), dtype=bool)
    occ[:, 9] = True  # wall at x in [0.9, 1.0)
    ranges = cast_rays(occ, 0.1, (0, 0), [[-2.0, 0.55], [-2.0, 5.0]], [0.0], 30)
    np.testing.assert_allclose(ranges[:, 0], [2.9, np.inf])


def test_max_range_is_respected():
    occ = np.zeros((1, 100), dtype=bool)
    occ[0, 50] = True  # wall entered at x = 5.0
    for max_range, expected in [(4.9, np.inf), (5.0, 4.95), (30, 4.95)]:
        r = cast_rays(occ, 0.1, (0, 0), [[0.05, 0.05]], [0.0], max_range)
        np.testing.assert_allclose(r, [[expected]])
    r = cast_rays(occ, 0.1, (0, 0), [[0.05, 0.05]], [0.0], 4.94)
    assert np.isinf(r).all()


def test_empty_and_dtypes():
    occ = np.zeros((3, 3), dtype=np.uint8)
    occ[1, 1] = 1
    assert cast_rays(occ, 1.0, (0, 0), np.empty((0, 2)), [0.0, 1.0], 5).shape == (0, 2)
    r = cast_rays(occ, 1.0, (0, 0), [[0.5, 1.5]], [0.0], 5)
    np.testing.assert_allclose(r, [[0.5]])
    r32 = cast_rays(occ, 1.0, (0, 0), np.float32([[0.5, 1.5]]), np.float32([0.0]), 5)
    assert r32.dtype == np.float64


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"occupied": np.zeros(5, bool)}, "occupied"),
        ({"occupied": np.zeros((0, 3), bool)}, "occupied"),
        ({"occupied": np.full((3, 3), 100, np.int8)}, "boolean"),
        ({"resolution": 0.0}, "resolution"),
        ({"resolution": -1}, "resolution"),
        ({"resolution": np.nan}, "resolution"),
        ({"resolution": "a"}, "resolution"),
        ({"origin": (0.0, 0.0, 0.5)}, "yaw"),
        ({"origin": (0.0,)}, "origin"),
        ({"origin": (0.0, np.nan)}, "origin"),
        ({"positions": [[np.nan, 0.0]]}, "row 0"),
        ({"positions": [[0.0, 0.0], [1.0, np.inf]]}, "row 1"),
        ({"positions": [0.0, 0.0]}, "positions"),
        ({"angles": [[0.0], [1.0]]}, "angles"),
        ({"angles": [np.nan]}, "angles"),
        ({"max_range": 0.0}, "max_range"),
        ({"max_range": -5}, "max_range"),
        ({"max_range": np.nan}, "max_range"),
    ],
)
def test_cast_rays_validation(kwargs, match):
    args = dict(
        occupied=np.zeros((3, 3), bool),
        resolution=0.1,
        origin=(0.0, 0.0),
        positions=[[0.1, 0.1]],
        angles=[0.0],
        max_range=1.0,
    )
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        cast_rays(**args)


# --------------------------------------------------------- integrate_scans

L_OCC, L_FREE = log_odds(P_HIT), log_odds(P_MISS)
L_MIN, L_MAX = log_odds(P_MIN), log_odds(P_MAX)


def test_log_odds():
    assert log_odds(0.5) == 0.0
    assert L_OCC > 0 > L_FREE
    np.testing.assert_allclose(1 / (1 + np.exp(-log_odds([0.2, 0.7]))), [0.2, 0.7])
    for bad in (0.0, 1.0, -0.1, np.nan):
        with pytest.raises(ValueError, match="open interval"):
            log_odds(bad)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_integrate_single_beam(dtype):
    grid = np.zeros((3, 20), dtype=dtype)
    # Along the middle row, from the centre of column 2; return at x = 1.25
    # (column 12), resolution 0.1.
    integrate_scans(grid, 0.1, (0, 0), [[0.25, 0.15]], [0.0], [[1.0]], 5.0)
    row = grid[1]
    np.testing.assert_allclose(row[2:12], L_FREE, rtol=1e-6)
    np.testing.assert_allclose(row[12], L_OCC, rtol=1e-6)
    assert np.all(row[:2] == 0) and np.all(row[13:] == 0)
    assert np.all(grid[[0, 2]] == 0)


def test_integrate_no_return_marks_nothing_occupied():
    grid = np.zeros((1, 100))
    integrate_scans(grid, 0.1, (0, 0), [[0.05, 0.05]], [0.0, 0.0], [[np.inf, 7.0]], 4.0)
    # inf and 7 m > max_range: free up to 4 m (cells 0..40), nothing occupied
    assert np.all(grid <= 0)
    np.testing.assert_allclose(grid[0, :41], 2 * L_FREE)
    assert np.all(grid[0, 41:] == 0)
    # With an infinite max_range a beam without return runs to the edge.
    grid[:] = 0
    integrate_scans(grid, 0.1, (0, 0), [[0.05, 0.05]], [0.0], [[np.inf]], np.inf)
    np.testing.assert_allclose(grid, L_FREE)


def test_integrate_clamps():
    grid = np.zeros((1, 30))
    for _ in range(50):
        integrate_scans(grid, 0.1, (0, 0), [[0.05, 0.05]], [0.0], [[1.0]], 5.0)
    np.testing.assert_allclose(grid[0, :10], L_MIN)
    np.testing.assert_allclose(grid[0, 10], L_MAX)
    grid[:] = 0
    integrate_scans(
        grid,
        0.1,
        (0, 0),
        [[0.05, 0.05]],
        [0.0],
        [[1.0]],
        5.0,
        l_occ=10.0,
        l_free=-10.0,
        l_min=-1.0,
        l_max=2.0,
    )
    assert grid.min() == -1.0 and grid.max() == 2.0


def test_integrate_through_corners_frees_both_side_cells():
    grid = np.zeros((5, 5))
    # From the centre of cell (b=0, c=0) at 45 degrees, 4 cells long: through
    # the corners (1, 1), (2, 2) and (3, 3), ending in cell (3, 3).
    integrate_scans(grid, 1.0, (0, 0), [[0.5, 0.5]], [np.pi / 4], [[np.inf]], 4.0)
    b, c = np.nonzero(grid[::-1] < 0)  # rows counted from the bottom
    expected = {(k, k) for k in range(4)} | {(k, k + 1) for k in range(3)}
    expected |= {(k + 1, k) for k in range(3)}
    assert set(zip(b.tolist(), c.tolist())) == expected
    assert not (grid > 0).any()


def test_integrate_start_outside_and_end_outside():
    grid = np.zeros((4, 10))
    # From x = -1 into the grid, return at x = 0.55 (column 5).
    integrate_scans(grid, 0.1, (0, 0), [[-1.0, 0.15]], [0.0], [[1.55]], 5.0)
    np.testing.assert_allclose(grid[2, :5], L_FREE)
    np.testing.assert_allclose(grid[2, 5], L_OCC)
    # A return beyond the edge of the grid marks only free cells.
    grid[:] = 0
    integrate_scans(grid, 0.1, (0, 0), [[0.05, 0.05]], [0.0], [[3.0]], 5.0)
    np.testing.assert_allclose(grid[3], L_FREE)
    # A beam that misses the grid changes nothing.
    grid[:] = 0
    integrate_scans(grid, 0.1, (0, 0), [[-1.0, -1.0]], [np.pi], [[2.0]], 5.0)
    assert not grid.any()


@SETTINGS
@given(grid_scenes())
def test_cast_then_integrate_is_consistent(scene):
    """Inserting cast ranges marks the stopping cell occupied, the cells before free."""
    occ, res, origin, starts, angles = scene
    positions = starts * res + np.asarray(origin)
    ranges = cast_rays(occ, res, origin, positions, angles, 50 * res)
    for i, (su, sv) in enumerate(starts):
        # A start on a cell boundary is ambiguous (it touches two cells).
        if min(abs(su - round(su)), abs(sv - round(sv))) < 1e-6:
            continue
        for j, a in enumerate(angles[i]):
            r = ranges[i, j] / res
            if np.isfinite(r):
                eu, ev = su + r * np.cos(a), sv + r * np.sin(a)
                at_corner = max(abs(eu - round(eu)), abs(ev - round(ev))) < 1e-6
                if at_corner:
                    continue  # a return exactly at a corner touches 4 cells
            grid = np.zeros(occ.shape)
            integrate_scans(
                grid,
                res,
                origin,
                positions[i : i + 1],
                angles[i : i + 1, j : j + 1],
                ranges[i : i + 1, j : j + 1],
                50 * res,
            )
            assert np.all(occ[grid > 0]), (su, sv, a, r)
            assert not np.any(occ[grid < 0]), (su, sv, a, r)
            assert (grid > 0).sum() == (1 if np.isfinite(r) else 0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"log_odds": np.zeros((3, 3), np.int32)}, "float32 or float64"),
        ({"log_odds": np.zeros((3, 6))[:, ::2]}, "C-contiguous"),
        ({"log_odds": [[0.0]]}, "ndarray"),
        ({"ranges": [[np.nan]]}, "NaN"),
        ({"ranges": [[-1.0]]}, "non-negative"),
        ({"ranges": [[1.0, 2.0]]}, "shape"),
        ({"max_range": 0.0}, "max_range"),
        ({"l_min": 1.0, "l_max": 0.0}, "l_min"),
        ({"l_occ": np.nan}, "l_occ"),
        ({"origin": (0, 0, 1)}, "yaw"),
    ],
)
def test_integrate_validation(kwargs, match):
    args = dict(
        log_odds=np.zeros((3, 3)),
        resolution=0.1,
        origin=(0.0, 0.0),
        positions=[[0.1, 0.1]],
        angles=[0.0],
        ranges=[[0.1]],
        max_range=1.0,
    )
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        integrate_scans(**args)


def test_integrate_readonly_rejected():
    grid = np.zeros((3, 3))
    grid.flags.writeable = False
    with pytest.raises(ValueError, match="writeable"):
        integrate_scans(grid, 0.1, (0, 0), [[0.1, 0.1]], [0.0], [[0.1]], 1.0)
