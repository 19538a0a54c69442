"""Laser scan simulation on occupancy grids and place graphs."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sklearn_gvgplace import OccupancyGrid, PlaceGraph
from sklearn_gvgplace.raycast import cast_rays, simulate_scans


def room_grid(w=120, h=80, res=0.05, origin=(0.0, 0.0, 0.0)):
    """A closed rectangular room of w x h cells, walls one cell thick."""
    occ = np.zeros((h, w), dtype=bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    return OccupancyGrid.from_occupied(occ, res, origin)


def star_graph(grid):
    """A hub with three neighbours, a pair, and an isolated node."""
    positions = [
        [3.0, 2.0],
        [4.0, 2.0],
        [3.0, 3.0],
        [2.0, 1.5],
        [5.0, 3.5],
        [5.5, 3.5],
        [1.0, 3.0],
    ]
    edges = [[0, 1], [0, 2], [0, 3], [4, 5]]
    return PlaceGraph(positions, edges, grid=grid, name="star")


def test_graph_source_shapes_and_defaults():
    grid = room_grid()
    g = simulate_scans(star_graph(grid), random_state=0)
    assert isinstance(g, PlaceGraph) and g.name == "star"
    assert g.scans.shape == (7, 180)
    np.testing.assert_allclose(g.beam_angles, np.deg2rad(np.arange(180) - 89.5))
    assert g.max_range == 30.0
    assert np.all(np.isfinite(g.scans)) and np.all(g.scans >= 0)
    # the room is at most 6 x 4 m: every beam returns within its diagonal
    assert g.scans.max() <= np.hypot(6, 4)
    g2 = simulate_scans(star_graph(grid), n_beams=90, fov=np.pi / 2, random_state=0)
    assert g2.scans.shape == (7, 90)
    np.testing.assert_allclose(np.diff(g2.beam_angles), np.pi / 180)
    np.testing.assert_allclose(g2.beam_angles.mean(), 0.0, atol=1e-12)


def test_grid_source_returns_ranges_and_headings():
    grid = room_grid()
    pos = np.array([[1.0, 1.0], [3.0, 2.0]])
    ranges, headings = simulate_scans(grid, pos, heading="zero", noise_std=0.0)
    assert ranges.shape == (2, 180) and headings.shape == (2,)
    np.testing.assert_array_equal(headings, 0.0)
    rel = np.deg2rad(np.arange(180) - 89.5)
    expected = cast_rays(grid.occupied, 0.05, (0, 0), pos, rel, 30.0)
    np.testing.assert_array_equal(ranges, expected)
    # "neighbor" without a graph: every position is isolated -> random heading
    _, h = simulate_scans(grid, pos, random_state=0)
    assert np.all(np.isfinite(h)) and np.all(np.abs(h) <= np.pi)


def test_determinism_with_random_state():
    g = star_graph(room_grid())
    a = simulate_scans(g, random_state=42)
    b = simulate_scans(g, random_state=42)
    np.testing.assert_array_equal(a.scans, b.scans)
    np.testing.assert_array_equal(a.headings, b.headings)
    c = simulate_scans(g, random_state=43)
    assert not np.array_equal(a.scans, c.scans)
    # the headings for a seed do not depend on the noise
    d = simulate_scans(g, noise_std=0.0, random_state=42)
    np.testing.assert_array_equal(a.headings, d.headings)
    rs = np.random.RandomState(0)
    e = simulate_scans(g, random_state=rs)
    f = simulate_scans(g, random_state=rs)
    assert not np.array_equal(e.scans, f.scans)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_neighbor_heading_points_at_a_neighbour(seed):
    g = simulate_scans(star_graph(room_grid()), noise_std=0.0, random_state=seed)
    for i in range(g.n_nodes):
        nbrs = g.neighbors(i)
        if nbrs.size == 0:
            continue
        d = g.positions[nbrs] - g.positions[i]
        bearings = np.arctan2(d[:, 1], d[:, 0])
        diff = np.angle(np.exp(1j * (bearings - g.headings[i])))
        assert np.min(np.abs(diff)) < 1e-12, (i, g.headings[i], bearings)


def test_neighbor_choice_varies_and_isolated_is_random():
    g = star_graph(room_grid())
    hub, isolated = set(), set()
    for seed in range(40):
        s = simulate_scans(g, noise_std=0.0, random_state=seed)
        hub.add(round(float(s.headings[0]), 6))
        isolated.add(round(float(s.headings[6]), 6))
    assert len(hub) == 3  # each of the hub's three neighbours gets picked
    assert len(isolated) > 30


def test_neighbor_at_the_same_position_gets_a_random_heading():
    g = PlaceGraph([[1.0, 1.0], [1.0, 1.0], [2.0, 1.0]], [[0, 1]], grid=room_grid())
    headings = [simulate_scans(g, random_state=s).headings[0] for s in range(10)]
    assert np.all(np.isfinite(headings)) and np.unique(headings).size == 10


def test_heading_policies():
    g = star_graph(room_grid())
    z = simulate_scans(g, heading="zero", noise_std=0.0)
    np.testing.assert_array_equal(z.headings, 0.0)
    r = simulate_scans(g, heading="random", random_state=0)
    assert np.all((r.headings >= -np.pi) & (r.headings < np.pi))
    assert np.unique(r.headings).size == g.n_nodes
    given_headings = np.linspace(-1, 1, g.n_nodes)
    a = simulate_scans(g, heading=given_headings, noise_std=0.0)
    np.testing.assert_array_equal(a.headings, given_headings)
    # turning the sensor by pi/2 is the same as casting at shifted angles
    expected = cast_rays(
        g.grid.occupied,
        0.05,
        (0, 0),
        g.positions,
        given_headings[:, None] + a.beam_angles[None, :],
        30.0,
    )
    np.testing.assert_array_equal(a.scans, expected)


def test_noise_statistics():
    grid = room_grid(400, 400, 0.05)  # 20 m x 20 m
    pos = np.random.default_rng(0).uniform(2, 18, (200, 2))
    clean, h = simulate_scans(
        grid, pos, noise_std=0.0, heading="random", random_state=1
    )
    noisy, h2 = simulate_scans(
        grid, pos, noise_std=0.05, heading="random", random_state=1
    )
    np.testing.assert_array_equal(h, h2)
    resid = (noisy - clean).ravel()
    assert resid.size == 36000
    # mean 0 and std 0.05 within ~5 standard errors
    assert abs(resid.mean()) < 5 * 0.05 / np.sqrt(resid.size)
    assert abs(resid.std() - 0.05) < 0.002
    assert np.all(noisy >= 0)


def test_no_return_stays_inf_and_noise_keeps_returns():
    grid = room_grid(1200, 40, 0.05)  # a 60 m long corridor
    pos = np.array([[1.0, 1.0], [59.0, 1.0]])
    ranges, _ = simulate_scans(
        grid,
        pos,
        heading=np.array([0.0, np.pi]),
        n_beams=1,
        fov=0.01,
        max_range=30.0,
        noise_std=1.0,
        random_state=0,
    )
    assert np.all(np.isinf(ranges))
    # a return near max_range stays a return (clipped to max_range)
    ranges, _ = simulate_scans(
        grid,
        pos[:1],
        heading=np.array([0.0]),
        n_beams=1,
        fov=0.01,
        max_range=59.0,
        noise_std=5.0,
        random_state=3,
    )
    assert np.isfinite(ranges).all() and ranges.max() <= 59.0


def test_unknown_cells():
    data = np.zeros((40, 200), dtype=np.int8)
    data[[0, -1], :] = 100
    data[:, [0, -1]] = 100
    data[:, 100:120] = -1  # an unknown band at x in [5, 6)
    grid = OccupancyGrid(data, 0.05)
    kw = dict(heading="zero", n_beams=1, fov=0.01, noise_std=0.0)
    stop, _ = simulate_scans(grid, [[1.0, 1.0]], unknown="occupied", **kw)
    through, _ = simulate_scans(grid, [[1.0, 1.0]], unknown="free", **kw)
    np.testing.assert_allclose(stop, [[4.0]], atol=1e-9)
    np.testing.assert_allclose(through, [[8.95]], atol=1e-9)


def test_errors():
    grid = room_grid()
    g = star_graph(grid)
    with pytest.raises(ValueError, match="no occupancy grid"):
        simulate_scans(PlaceGraph([[0, 0]], [], name="bare"))
    with pytest.raises(ValueError, match="positions must be None"):
        simulate_scans(g, [[1.0, 1.0]])
    with pytest.raises(ValueError, match="positions .* required"):
        simulate_scans(grid)
    with pytest.raises(ValueError, match="shape"):
        simulate_scans(grid, [1.0, 1.0])
    with pytest.raises(ValueError, match="node 1"):
        simulate_scans(grid, [[1.0, 1.0], [np.nan, 1.0]])
    with pytest.raises(ValueError, match="heading"):
        simulate_scans(g, heading=np.zeros(3))
    with pytest.raises(ValueError, match="heading"):
        simulate_scans(g, heading="north")
    with pytest.raises(ValueError, match="unknown"):
        simulate_scans(g, unknown="maybe")
    for bad in [
        dict(n_beams=0),
        dict(fov=0.0),
        dict(fov=7.0),
        dict(max_range=0.0),
        dict(noise_std=-1.0),
    ]:
        with pytest.raises(ValueError):
            simulate_scans(g, **bad)
    with pytest.raises(ValueError, match="source"):
        simulate_scans(np.zeros((3, 3)), [[0.0, 0.0]])
    rotated = OccupancyGrid(grid.data, 0.05, (0.0, 0.0, 0.3))
    with pytest.raises(ValueError, match="yaw"):
        simulate_scans(rotated, [[1.0, 1.0]])
