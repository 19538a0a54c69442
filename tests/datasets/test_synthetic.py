"""Tests of the synthetic office buildings (sklearn_gvgplace.datasets._synthetic)."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from sklearn_gvgplace import NodeTable, PlaceGraph
from sklearn_gvgplace.datasets import (
    BUILDING_STYLES,
    make_buildings,
    make_office_building,
)
from sklearn_gvgplace.datasets._synthetic import _buildings as _synthetic
from sklearn_gvgplace.datasets._synthetic._floorplan import (
    CORRIDOR,
    ROOM_TYPES,
    _contacts,
    ensure_classes,
    place_doors,
    set_walls,
)
from sklearn_gvgplace.datasets._synthetic._layouts import make_plan

RES = 0.05
CROSS = ndimage.generate_binary_structure(2, 1)


@pytest.fixture(scope="module")
def buildings():
    """The default set, built once (the one full-size run of this file)."""
    with warnings.catch_warnings():
        # make_buildings warns when a building lacks a class: it must not.
        warnings.simplefilter("error", UserWarning)
        return make_buildings()


def _plan(style, seed, scale=0.5):
    plan, grid, labels, rooms, _ = _synthetic._generate(
        style,
        np.random.default_rng(seed),
        scale=scale,
        resolution=RES,
        clutter=0.0,
        noise=0.0,
    )
    return plan, grid, labels, rooms


def _cell(grid, i, j):
    """Array (row, col) of building cell (i, j) (cell units from the lower left)."""
    margin = int(round(-grid.origin[0] / grid.resolution))
    return grid.shape[0] - 1 - (margin + j), margin + i


# ------------------------------------------------------------------ the set
def test_make_buildings_is_varied_and_complete(buildings):
    assert len(buildings) == 6
    names = [g.name for g in buildings]
    assert len(set(names)) == 6
    for i, g in enumerate(buildings):
        style = BUILDING_STYLES[i % len(BUILDING_STYLES)]
        assert g.name == f"office-{i}-{style}"
        assert isinstance(g, PlaceGraph)
        # Every building holds nodes of all three classes.
        assert {1, 2, 3} <= set(np.unique(g.labels).tolist())
        # A few hundred to about 1,500 nodes per building.
        assert 300 <= g.n_nodes <= 1600, (g.name, g.n_nodes)
        assert g.scans.shape == (g.n_nodes, 180)
        assert np.all((g.scans >= 0) & ((g.scans <= 30.0) | np.isinf(g.scans)))
        # No node stands on an obstacle: its beams do not all return at once.
        assert np.all(np.median(g.scans, axis=1) > 0.2)
        assert g.grid.resolution == RES
        assert g.label_raster.shape == g.grid.shape
        # Labels only on free cells.
        assert not np.any((g.label_raster > 0) & ~g.grid.free)
        xmin, xmax, ymin, ymax = g.grid.extent
        assert 14 <= xmax - xmin <= 90 and 10 <= ymax - ymin <= 60
    X = NodeTable.from_graphs(buildings)
    assert len(X) == sum(g.n_nodes for g in buildings)
    assert sorted(set(X.map_ids.tolist())) == list(range(6))


def test_node_labels_follow_the_label_raster(buildings):
    for g in buildings[:3]:
        rows, cols = g.grid.world_to_cell(g.positions)
        cell = g.label_raster[rows, cols]
        on_class = cell > 0
        np.testing.assert_array_equal(g.labels[on_class], cell[on_class])
        # Nodes off the raster's classes (doorways) are labelled by their
        # neighbourhood or stay -1; they are a small minority.
        assert on_class.mean() > 0.9
        # The room kind of a node agrees with its class.
        kinds = g.node_attrs["category"]
        for kind, rt in ROOM_TYPES.items():
            sel = (kinds == kind) & on_class
            assert np.all(g.labels[sel] == rt.label), kind
        assert set(np.unique(kinds)) <= set(ROOM_TYPES) | {"doorway", "none"}


@pytest.mark.parametrize("style", ["corridor", "ring", "open_lab"])
def test_doorway_depth_labels_the_zone_around_each_door(style):
    """``doorway_depth``: the nodes within half the depth of a wall gap are
    "doorway", more of them than with the gaps alone; nothing else changes."""
    kwargs = dict(scale=0.5, random_state=3, furniture=1.5)
    gaps = make_office_building(style, **kwargs)
    zone = make_office_building(style, doorway_depth=1.0, **kwargs)
    np.testing.assert_array_equal(zone.positions, gaps.positions)
    np.testing.assert_array_equal(zone.labels, gaps.labels)
    np.testing.assert_array_equal(zone.grid.data, gaps.grid.data)
    res = zone.grid.resolution
    rows, cols = zone.grid.world_to_cell(zone.positions)
    # The wall gaps: free cells of no class (label_raster is 0 there).
    gap = (zone.grid.data == 0) & (zone.label_raster == 0)
    near = (ndimage.distance_transform_edt(~gap) * res)[rows, cols]
    in_zone = zone.node_attrs["category"] == "doorway"
    in_gap = gaps.node_attrs["category"] == "doorway"
    assert np.all(near[in_zone] <= 0.5 + 1.5 * res)
    assert np.all(in_zone[in_gap]) and np.all(in_zone[near == 0])
    assert in_zone.sum() > in_gap.sum()
    # Outside the zone the room kinds are those of the gaps-only building.
    np.testing.assert_array_equal(
        zone.node_attrs["category"][~in_zone], gaps.node_attrs["category"][~in_zone]
    )


def test_classes_are_not_separable_by_one_number(buildings):
    """Room areas overlap between classes 1 and 2; mean range does not split them."""
    # Floor areas of the rooms, from the plans of the default set.
    seeds = np.random.RandomState(0).randint(_synthetic._SEED_MAX, size=6)
    plan_areas = {1: [], 2: []}
    for i, seed in enumerate(seeds):
        plan_seed = np.random.RandomState(seed).randint(_synthetic._SEED_MAX)
        style = BUILDING_STYLES[i % len(BUILDING_STYLES)]
        plan = _plan(style, plan_seed, scale=1.0)[0]
        assert plan.style == style
        for s in plan.spaces:
            if s.label in (1, 2):
                plan_areas[s.label].append(s.area(RES))
    a1, a2 = np.array(plan_areas[1]), np.array(plan_areas[2])
    assert (a1 > a2.min()).sum() >= 5 and (a2 < a1.max()).sum() >= 3
    # Free areas of the rooms as the grid has them (furniture taken out).
    areas = {1: [], 2: []}
    for g in buildings:
        for c in (1, 2):
            comp, n = ndimage.label(g.label_raster == c, structure=CROSS)
            a = np.bincount(comp.ravel())[1:] * RES**2
            areas[c].extend(a[a > 2.0].tolist())
    f1, f2 = np.array(areas[1]), np.array(areas[2])
    assert f1.size > 50 and f2.size > 10
    assert f1.max() > np.percentile(f2, 10)
    # The best single threshold on the mean range is far from perfect.
    m = np.concatenate(
        [np.where(np.isfinite(g.scans), g.scans, 30.0).mean(axis=1) for g in buildings]
    )
    y = np.concatenate([g.labels for g in buildings])
    v = np.concatenate([m[y == 1], m[y == 2]])
    t = np.concatenate([np.zeros((y == 1).sum()), np.ones((y == 2).sum())])
    t = t[np.argsort(v)]
    below_1 = np.cumsum(1 - t)  # class-1 nodes at or below each threshold
    above_2 = t.sum() - np.cumsum(t)  # class-2 nodes above it
    acc = (below_1 + above_2) / t.size
    assert max(acc.max(), 1 - acc.min()) < 0.9


# --------------------------------------------------------- determinism
def test_same_seed_same_building_different_seed_different():
    a = make_office_building("loop", scale=0.4, random_state=3)
    b = make_office_building("loop", scale=0.4, random_state=3)
    c = make_office_building("loop", scale=0.4, random_state=4)
    assert a.grid == b.grid
    np.testing.assert_array_equal(a.label_raster, b.label_raster)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.headings, b.headings)
    np.testing.assert_array_equal(a.scans, b.scans)
    np.testing.assert_array_equal(a.labels, b.labels)
    assert a.grid != c.grid
    assert a.n_nodes != c.n_nodes or not np.array_equal(a.positions, c.positions)


def test_style_none_is_picked_by_the_seed():
    a = make_office_building(scale=0.3, random_state=11)
    b = make_office_building(scale=0.3, random_state=11)
    assert a.name == b.name
    assert a.name.removeprefix("office-") in BUILDING_STYLES
    assert a.grid == b.grid
    styles = {
        make_office_building(scale=0.2, random_state=s, clutter=0.0).name
        for s in range(8)
    }
    assert len(styles) >= 2


def test_make_buildings_is_deterministic():
    a = make_buildings(2, scale=0.25, random_state=5)
    b = make_buildings(2, scale=0.25, random_state=5)
    for g, h in zip(a, b):
        assert g.name == h.name and g.grid == h.grid
        np.testing.assert_array_equal(g.scans, h.scans)


# ------------------------------------------------------- geometry checks
@pytest.mark.parametrize("style", BUILDING_STYLES)
@pytest.mark.parametrize("seed", [0, 1])
def test_doors_and_walls_have_plausible_widths(style, seed):
    plan, grid, _, _ = _plan(style, seed)
    free = grid.free
    assert plan.doors
    for d in plan.doors:
        kinds = {plan.spaces[d.a].kind, plan.spaces[d.b].kind}
        # Width of the gap, measured on the grid along the wall's middle line.
        mid = (d.lo + d.hi) // 2
        n_along = plan.size[1] if d.side in ("W", "E") else plan.size[0]
        along = np.arange(max(d.lo - 40, 0), min(d.hi + 40, n_along))
        if d.side in ("W", "E"):
            r, c = _cell(grid, d.fixed, along)
            r2, c2 = _cell(grid, d.fixed - 1, along)
        else:
            r, c = _cell(grid, along, d.fixed)
            r2, c2 = _cell(grid, along, d.fixed - 1)
        line = np.r_[free[r, c] & free[r2, c2], False]
        k = mid - along[0]
        assert line[k]
        lo = k - np.argmin(line[k::-1])
        hi = k + np.argmin(line[k:])
        width = (hi - lo - 1) * RES  # lo and hi are the wall cells around the gap
        top = 5.0 if "open_lab" in kinds else 2.2 if "lab" in kinds else 1.2
        assert 0.8 - 1e-9 <= width <= top + 1e-9, (style, kinds, width)
    # Interior walls: the occupied run across a shared boundary away from doors.
    n_checked = 0
    spaces = plan.spaces
    for a in range(len(spaces)):
        for b in range(a + 1, len(spaces)):
            if spaces[a].solid or spaces[b].solid:
                continue
            if spaces[a].label == CORRIDOR and spaces[b].label == CORRIDOR:
                continue
            for side, fixed, lo, hi in _contacts(spaces[a].rect, spaces[b].rect):
                if hi - lo < 40:
                    continue
                mid = (lo + hi) // 2
                if any(
                    d.fixed == fixed and d.lo - 20 <= mid <= d.hi + 20
                    for d in plan.doors
                ):
                    continue
                across = np.arange(fixed - 10, fixed + 10)
                if side in ("W", "E"):
                    r, c = _cell(grid, across, mid)
                else:
                    r, c = _cell(grid, mid, across)
                occ = grid.occupied[r, c]
                assert occ[10] or occ[9]
                thickness = occ.sum() * RES
                assert 0.1 - 1e-9 <= thickness <= 0.3 + 1e-9, (side, thickness)
                n_checked += 1
    assert n_checked >= 5
    # The exterior wall, 0.2-0.3 m thick: the occupied run in from the edge.
    known_rows = np.flatnonzero((grid.data >= 0).any(axis=1))
    row = grid.data[known_rows[len(known_rows) // 2]]
    first = np.argmax(row >= 0)
    run = np.argmax(row[first:] == 0)
    assert 0.2 - 1e-9 <= run * RES <= 0.3 + 1e-9


@pytest.mark.parametrize("style", BUILDING_STYLES)
def test_every_room_is_reachable(style):
    """All free space is one 4-connected region, and every room keeps its area."""
    for seed in (0, 1):
        plan, grid, labels, rooms, _ = _synthetic._generate(
            style,
            np.random.default_rng(seed),
            scale=0.5,
            resolution=RES,
            clutter=1.0,
            noise=1.0,
        )
        comp, n = ndimage.label(grid.free, structure=CROSS)
        assert n == 1
        assert np.all(grid.free[labels > 0])
        inside = np.zeros(grid.shape, dtype=bool)
        n_pocket = 0
        for k, s in enumerate(plan.spaces):
            if s.solid:
                continue
            i0, j0, i1, j1 = s.interior()
            area = (i1 - i0) * (j1 - j0)
            # Furniture takes part of a room; a room cut off would lose all.
            assert (rooms == k).sum() >= 0.25 * area, (style, seed, s.kind)
            r0, c0 = _cell(grid, i0, j1 - 1)
            inside[r0 : r0 + (j1 - j0), c0 : c0 + (i1 - i0)] = True
        n_pocket = (inside & grid.unknown).sum()
        assert n_pocket < 0.03 * grid.free.sum()
        # Classes 1, 2 and 3 in every style.
        assert set(np.unique(labels).tolist()) == {0, 1, 2, 3}


def test_scale_shrinks_the_building():
    big = make_office_building("T", scale=1.0, random_state=0)
    small = make_office_building("T", scale=0.5, random_state=0)
    assert 0.15 * big.n_nodes < small.n_nodes < 0.5 * big.n_nodes
    assert small.grid.data.size < 0.5 * big.grid.data.size


def test_clutter_and_wall_noise_can_be_turned_off():
    full = make_office_building("corridor", scale=0.4, random_state=2)
    bare = make_office_building(
        "corridor", scale=0.4, random_state=2, clutter=0.0, wall_noise=0.0
    )
    assert bare.grid.occupied.sum() < full.grid.occupied.sum()
    # Without furniture every room is plain free space: no pocket is cut off.
    assert not np.any((bare.grid.data == -1) & (bare.label_raster > 0))
    assert {1, 2, 3} <= set(bare.labels.tolist())


def test_parameters_reach_the_graph():
    g = make_office_building(
        "open_lab",
        scale=0.3,
        random_state=0,
        n_beams=90,
        max_range=12.0,
        noise_std=0.0,
        resolution=0.1,
        name="lab-building",
        gvg_params={"node_spacing": 1.0},
    )
    assert g.name == "lab-building"
    assert g.scans.shape == (g.n_nodes, 90)
    assert g.max_range == 12.0 and g.grid.resolution == 0.1
    assert np.all(np.isinf(g.scans) | (g.scans <= 12.0))
    assert {"clearance", "category", "room"} <= set(g.node_attrs)


# ------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"style": "castle"}, "style"),
        ({"scale": 0.0}, "scale"),
        ({"resolution": 1.0}, "resolution"),
        ({"clutter": 2.0}, "clutter"),
        ({"gvg_params": {"labels": None}}, "labels"),
    ],
)
def test_make_office_building_rejects_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_office_building(random_state=0, **kwargs)


@pytest.mark.parametrize(
    "args, kwargs, match",
    [
        ((0,), {}, "n_buildings"),
        ((2,), {"style": "loop"}, "style"),
        ((2,), {"name": "x"}, "name"),
    ],
)
def test_make_buildings_rejects_bad_input(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_buildings(*args, **kwargs)


def test_make_buildings_names_a_missing_class(monkeypatch):
    real = _synthetic.make_office_building

    def no_group_space(style, **kwargs):
        g = real(style, **kwargs)
        return g.with_labels(np.where(g.labels == 2, 1, g.labels))

    monkeypatch.setattr(_synthetic, "make_office_building", no_group_space)
    with pytest.warns(UserWarning, match=r"office-0-corridor.*class 2"):
        make_buildings(1, scale=0.2, random_state=0)


# ------------------------------------------------------- plan invariants
@settings(max_examples=25, deadline=None)
@given(
    style=st.sampled_from(BUILDING_STYLES),
    seed=st.integers(0, 2**31 - 2),
    scale=st.floats(0.2, 1.2),
)
def test_plans_tile_the_footprint_and_connect_every_room(style, seed, scale):
    rng = np.random.default_rng(seed)
    plan = make_plan(style, rng, scale, RES)
    ensure_classes(plan, rng)
    set_walls(plan, rng)
    place_doors(plan, rng)
    fp = plan.footprint_mask()
    cover = np.zeros(fp.shape, dtype=np.int64)
    spaces = plan.spaces
    for s in spaces:
        i0, j0, i1, j1 = s.rect
        assert 0 <= i0 < i1 <= plan.size[0] and 0 <= j0 < j1 <= plan.size[1]
        assert fp[j0:j1, i0:i1].all(), "a space sticks out of the footprint"
        if s.label != CORRIDOR:
            cover[j0:j1, i0:i1] += 1
    corridor = np.zeros(fp.shape, dtype=bool)
    for s in spaces:
        if s.label == CORRIDOR:
            i0, j0, i1, j1 = s.rect
            corridor[j0:j1, i0:i1] = True
    # Rooms never overlap each other or a corridor; together they fill the
    # footprint.
    assert cover.max() <= 1
    assert not np.any(corridor & (cover > 0))
    assert np.all(corridor | (cover == 1) | ~fp)
    assert {s.label for s in spaces} >= {1, 2, 3}
    # Doors sit on a boundary their two spaces share, and connect every room
    # to the corridors.
    adj = {k: set() for k in range(len(spaces))}
    for d in plan.doors:
        on = [
            c
            for c in _contacts(spaces[d.a].rect, spaces[d.b].rect)
            if c[0] == d.side and c[1] == d.fixed
        ]
        assert on and on[0][2] <= d.lo < d.hi <= on[0][3]
        adj[d.a].add(d.b)
        adj[d.b].add(d.a)
    reached = {k for k, s in enumerate(spaces) if s.label == CORRIDOR}
    todo = list(reached)
    while todo:
        k = todo.pop()
        for m in adj[k] - reached:
            reached.add(m)
            todo.append(m)
    rooms = {k for k, s in enumerate(spaces) if s.label != CORRIDOR and not s.solid}
    assert rooms <= reached
