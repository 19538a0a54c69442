"""Tests of the GVG extraction (sklearn_gvgplace.gvg)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from scipy.sparse import csgraph

from sklearn_gvgplace._graph import OccupancyGrid, PlaceGraph
from sklearn_gvgplace.gvg import extract_gvg
from sklearn_gvgplace.gvg._extract import _extract
from sklearn_gvgplace.gvg._skeleton_graph import _Branches, prune_spurs

RES = 0.05
SETTINGS = settings(max_examples=25, deadline=None)


def cells(metres, res=RES):
    return int(round(metres / res))


def n_components(graph):
    return csgraph.connected_components(graph.adjacency(), directed=False)[0]


def world_y(row, height, res=RES):
    """World y of the centre of row ``row`` (origin at 0)."""
    return (height - row - 0.5) * res


def corridor(length, width, margin=4, res=RES):
    """A straight horizontal corridor; returns the map and its free box (cells)."""
    nl, nw = cells(length, res), cells(width, res)
    occ = np.ones((nw + 2 * margin, nl + 2 * margin), dtype=bool)
    occ[margin : margin + nw, margin : margin + nl] = False
    return occ, (margin, margin + nw, margin, margin + nl)


def t_junction(bar_length, bar_width, stem_length, stem_width, stem_at):
    """A horizontal bar corridor with a stem going down from column ``stem_at``."""
    m = 4
    nl, nw = cells(bar_length), cells(bar_width)
    sl, sw = cells(stem_length), cells(stem_width)
    occ = np.ones((m + nw + sl + m, nl + 2 * m), dtype=bool)
    occ[m : m + nw, m : m + nl] = False
    c0 = m + stem_at - sw // 2
    occ[m + nw : m + nw + sl, c0 : c0 + sw] = False
    # geometric junction: bar centre line meets stem centre line
    h = occ.shape[0]
    junction = ((c0 + sw / 2) * RES, (h - m - nw / 2) * RES)
    return occ, junction


def room_off_corridor(room_w, room_d, door_w, door_at, wall=0.15):
    """A corridor (8 m x 1.6 m) with one room below it behind a door."""
    m = 4
    cl, cw = cells(8.0), cells(1.6)
    rw, rd, dw, wt = cells(room_w), cells(room_d), cells(door_w), cells(wall)
    occ = np.ones((m + cw + wt + rd + m, cl + 2 * m), dtype=bool)
    occ[m : m + cw, m : m + cl] = False
    r0 = m + cw + wt
    c0 = m + (cl - rw) // 2
    occ[r0 : r0 + rd, c0 : c0 + rw] = False
    d0 = c0 + int(door_at * (rw - dw))
    occ[m + cw : r0, d0 : d0 + dw] = False
    room = (r0, r0 + rd, c0, c0 + rw)
    return occ, room


def node_cells(graph):
    return graph.grid.world_to_cell(graph.positions)


# -- straight corridors ----------------------------------------------------------


@SETTINGS
@given(
    length=st.floats(3.0, 15.0),
    width=st.floats(0.7, 3.0),
    vertical=st.booleans(),
)
def test_straight_corridor_is_a_spanning_path(length, width, vertical):
    length = max(length, 2 * width + 1.0)
    occ, (r0, r1, c0, c1) = corridor(length, width)
    if vertical:
        occ = occ.T.copy()
    g = extract_gvg(occ, resolution=RES, origin=(0.0, 0.0))
    deg = g.degree()
    assert n_components(g) == 1
    assert deg.max() <= 2
    assert np.sum(deg == 1) == 2
    assert g.n_edges == g.n_nodes - 1
    along = g.positions[:, 1] if vertical else g.positions[:, 0]
    across = g.positions[:, 0] if vertical else g.positions[:, 1]
    true_length = (c1 - c0) * RES
    true_width = (r1 - r0) * RES
    # the medial axis of a rectangle stops about half a width from each end
    assert np.ptp(along) >= true_length - true_width - 0.3
    # and runs along the centre line
    if vertical:
        centre = (r0 + r1) / 2 * RES
    else:
        centre = world_y((r0 + r1 - 1) / 2, occ.shape[0])
    assert np.max(np.abs(across - centre)) <= 0.15 + 2 * RES


@pytest.mark.parametrize("spacing", [0.3, 0.5, 1.0])
def test_node_spacing(spacing):
    occ, _ = corridor(20.0, 1.5)
    g = extract_gvg(occ, resolution=RES, node_spacing=spacing)
    lengths = g.edge_lengths()
    assert abs(np.median(lengths) - spacing) <= 0.1 * spacing + RES
    assert lengths.max() <= 1.5 * spacing + 2 * RES
    # consecutive along the path: node count follows the arc length
    arc = lengths.sum()
    assert abs(g.n_nodes - 1 - arc / spacing) <= 0.1 * arc / spacing + 2


# -- junctions, loops, rooms -------------------------------------------------------


@SETTINGS
@given(
    bar_w=st.floats(1.0, 2.5),
    stem_w=st.floats(1.0, 2.5),
    stem_at=st.floats(0.3, 0.7),
)
def test_t_junction_has_one_meet_point(bar_w, stem_w, stem_at):
    bar_length = 12.0
    occ, junction = t_junction(bar_length, bar_w, 5.0, stem_w, cells(stem_at * 12.0))
    g = extract_gvg(occ, resolution=RES)
    deg = g.degree()
    assert n_components(g) == 1
    assert np.sum(deg == 3) == 1
    assert deg.max() == 3
    assert np.sum(deg == 1) == 3
    meet = g.positions[deg == 3][0]
    assert np.hypot(*(meet - junction)) <= 0.5 * max(bar_w, stem_w) + 0.2


def test_crossing_is_one_meet_point_of_degree_4():
    occ = np.ones((250, 250), dtype=bool)
    occ[110:140, 5:245] = False
    occ[5:245, 110:140] = False
    g = extract_gvg(occ, resolution=RES)
    deg = g.degree()
    assert np.sum(deg >= 3) == 1
    assert deg.max() == 4
    assert np.sum(deg == 1) == 4
    centre = g.positions[deg == 4][0]
    assert np.allclose(centre, [6.25, 6.25], atol=0.15)


@pytest.mark.parametrize("core", [1.0, 3.0, 8.0])
def test_rectangular_ring_is_a_cycle(core):
    w, m = cells(1.5), 4
    k = cells(core)
    size = 2 * m + 2 * w + k
    occ = np.ones((size, size + 20), dtype=bool)
    occ[m : size - m, m : size + 20 - m] = False
    occ[m + w : m + w + k, m + w : m + w + k + 20] = True
    g = extract_gvg(occ, resolution=RES)
    assert n_components(g) == 1
    assert np.all(g.degree() == 2)
    assert g.n_edges == g.n_nodes
    assert g.n_nodes >= 3


@SETTINGS
@given(inner=st.floats(0.3, 4.0), width=st.floats(0.7, 2.0))
def test_annulus_without_junction_is_a_cycle(inner, width):
    outer = inner + width
    n = cells(2 * outer) + 10
    yy, xx = (np.mgrid[:n, :n] - (n - 1) / 2) * RES
    r = np.hypot(xx, yy)
    occ = (r < inner) | (r > outer)
    g = extract_gvg(occ, resolution=RES)
    assert n_components(g) == 1
    assert np.all(g.degree() == 2)
    assert g.n_edges == g.n_nodes >= 3
    # the cycle runs around the middle of the ring
    centre = np.array([n * RES / 2, n * RES / 2])
    radius = np.hypot(*(g.positions - centre).T)
    assert np.all(np.abs(radius - (inner + outer) / 2) <= 0.2 + 2 * RES)


def test_small_loop_stays_a_cycle_with_coarse_spacing():
    n = 60
    yy, xx = (np.mgrid[:n, :n] - (n - 1) / 2) * RES
    r = np.hypot(xx, yy)
    occ = (r < 0.4) | (r > 1.2)  # circumference of the centre line ~5 m
    g = extract_gvg(occ, resolution=RES, node_spacing=10.0)
    assert np.all(g.degree() == 2)
    assert g.n_edges == g.n_nodes == 3


@SETTINGS
@given(
    room_w=st.floats(2.0, 6.0),
    room_d=st.floats(2.0, 6.0),
    door_w=st.floats(0.8, 1.2),
    door_at=st.floats(0.0, 1.0),
)
def test_single_door_room_keeps_its_dead_end(room_w, room_d, door_w, door_at):
    room_w = max(room_w, door_w + 0.2)
    occ, (r0, r1, c0, c1) = room_off_corridor(room_w, room_d, door_w, door_at)
    g = extract_gvg(occ, resolution=RES)
    rows, cols = node_cells(g)
    inside = (rows >= r0) & (rows < r1) & (cols >= c0) & (cols < c1)
    assert n_components(g) == 1  # the room is reached through its door
    assert inside.any()
    # the branch into the room ends in a dead end inside it, past the door (the
    # room's own spurs may be pruned if shorter than their junction's clearance)
    deg = g.degree()
    assert np.any(inside & (deg == 1))
    depth = (rows[inside & (deg == 1)] - r0).max() * RES
    assert depth >= 0.3


def test_short_notch_pruned_deep_alcove_kept():
    occ, (r0, r1, c0, c1) = corridor(12.0, 1.5)
    occ = np.pad(occ, ((0, 40), (0, 0)), constant_values=True)
    occ[r1 : r1 + cells(0.15), c0 + 60 : c0 + 80] = False  # 0.15 m deep notch
    occ[r1 : r1 + cells(1.5), c0 + 160 : c0 + 180] = False  # 1 m x 1.5 m alcove
    g = extract_gvg(occ, resolution=RES)
    deg = g.degree()
    assert np.sum(deg == 3) == 1
    meet = g.positions[deg == 3][0]
    assert abs(meet[0] - (c0 + 170) * RES) <= 0.3
    assert np.sum(deg == 1) == 3


def test_no_pruning_keeps_more():
    occ, room = room_off_corridor(4.0, 3.0, 1.0, 0.5)
    pruned = extract_gvg(occ, resolution=RES)
    raw = extract_gvg(occ, resolution=RES, prune_rounds=0)
    assert np.sum(raw.degree() == 1) >= np.sum(pruned.degree() == 1)
    assert raw.n_nodes >= pruned.n_nodes


# -- invariants on random maps -----------------------------------------------------


@st.composite
def random_maps(draw):
    h = draw(st.integers(30, 120))
    w = draw(st.integers(30, 120))
    occ = np.zeros((h, w), dtype=bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    for _ in range(draw(st.integers(0, 12))):
        r = draw(st.integers(0, h - 1))
        c = draw(st.integers(0, w - 1))
        occ[r : r + draw(st.integers(1, 25)), c : c + draw(st.integers(1, 25))] = True
    res = draw(st.sampled_from([0.05, 0.1]))
    return occ, res


@SETTINGS
@given(data=random_maps(), spacing=st.floats(0.2, 1.5), rounds=st.integers(0, 3))
def test_nodes_on_free_cells_with_clearance(data, spacing, rounds):
    occ, res = data
    if ndimage.distance_transform_edt(np.pad(~occ, 1)).max() * res < 0.25:
        with pytest.raises(ValueError, match="clearance"):
            extract_gvg(occ, resolution=res, min_speck_area=0.0)
        return
    origin = (-3.0, 7.5)
    g = extract_gvg(
        occ,
        resolution=res,
        origin=origin,
        node_spacing=spacing,
        prune_rounds=rounds,
        min_speck_area=0.0,
    )
    assert isinstance(g, PlaceGraph) and g.n_nodes > 0
    rows, cols = node_cells(g)
    assert np.all(~occ[rows, cols])
    clearance = ndimage.distance_transform_edt(np.pad(~occ, 1))[1:-1, 1:-1] * res
    assert np.all(clearance[rows, cols] >= 0.25 - 1e-9)
    assert np.allclose(g.node_attrs["clearance"], clearance[rows, cols])
    # a valid graph: no self-loops, every undirected edge once
    e = np.sort(g.edges, axis=1)
    assert np.all(e[:, 0] != e[:, 1])
    assert len(np.unique(e, axis=0)) == len(e)
    assert np.all(g.labels == -1)
    # positions are cell centres of the grid, in the world frame
    expected = g.grid.cell_to_world(rows, cols)
    assert np.allclose(g.positions, expected)


def test_deterministic_and_origin_shift():
    occ, _ = room_off_corridor(4.0, 3.0, 1.0, 0.3)
    a = extract_gvg(occ, resolution=RES)
    b = extract_gvg(occ, resolution=RES, origin=(10.0, -2.0))
    assert np.array_equal(a.edges, b.edges)
    assert np.allclose(b.positions - a.positions, [10.0, -2.0])


def test_branch_tracing_covers_every_edge():
    rng = np.random.default_rng(0)
    occ = rng.random((80, 80)) < 0.02
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    g, _ = _extract(occ, 0.05, prune_rounds=0, merge_distance=0.0)
    from skan.csr import skeleton_to_csgraph
    from skimage.morphology import skeletonize

    adj, _ = skeleton_to_csgraph(skeletonize(~occ))
    br = _Branches(adj)
    first = np.zeros(br.pix.size, dtype=bool)
    first[br.ptr[:-1]] = True
    a, b = br.pix[:-1][~first[1:]], br.pix[1:][~first[1:]]
    traced = set(zip(np.minimum(a, b).tolist(), np.maximum(a, b).tolist()))
    coo = adj.tocoo()
    up = coo.row < coo.col
    assert traced == set(zip(coo.row[up].tolist(), coo.col[up].tolist()))
    assert len(a) == up.sum()  # each edge once
    assert np.isclose(br.length.sum(), adj.sum() / 2)


def _pixel_graph(image, res=RES):
    from skan.csr import skeleton_to_csgraph

    adj, (rows, cols) = skeleton_to_csgraph(image, spacing=res)
    coords = np.column_stack([rows, cols])
    return adj, coords, np.full(len(rows), 0.3)


def _pruned_pixels(image, spur_length=0.5, rounds=3):
    adj, coords, clearance = _pixel_graph(image)
    adj, coords, _, _ = prune_spurs(adj, coords, clearance, spur_length, rounds)
    out = np.zeros_like(image)
    out[coords[:, 0], coords[:, 1]] = True
    return out


def test_prune_short_spur_keeps_long_dead_end():
    img = np.zeros((40, 60), dtype=bool)
    img[20, 5:55] = True  # the main line
    img[21:26, 30] = True  # a 0.25 m spur: pruned
    img[5:20, 15] = True  # a 0.7 m dead end: kept
    out = _pruned_pixels(img)
    assert out[20, 5:55].all()
    assert not out[21:26, 30].any()
    assert out[5:20, 15].all()


def test_prune_star_of_short_spurs_keeps_the_longest():
    img = np.zeros((30, 30), dtype=bool)
    img[15, 15:22] = True  # 6 pixels east: the longest
    img[10:15, 15] = True  # 5 north
    img[15, 11:15] = True  # 4 west
    out = _pruned_pixels(img)
    assert out[15, 15:22].all()
    assert out.sum() == 7


def test_prune_drops_short_fragments_unless_alone():
    img = np.zeros((30, 60), dtype=bool)
    img[5, 5:55] = True
    img[20, 10:15] = True  # a 0.2 m fragment
    img[25, 40] = True  # a lone pixel
    out = _pruned_pixels(img)
    assert out.sum() == 50 and out[5, 5:55].all()
    alone = np.zeros((30, 60), dtype=bool)
    alone[20, 10:15] = True
    alone[25, 40] = True
    out = _pruned_pixels(alone)
    assert out.sum() == 5 and out[20, 10:15].all()
    assert _pruned_pixels(alone, rounds=0).sum() == 6


def test_tiny_free_pocket_has_no_node():
    occ, _ = corridor(6.0, 1.5)
    occ = np.pad(occ, ((0, 20), (0, 0)), constant_values=True)
    occ[-12:-6, 20:40] = False  # 0.3 m wide pocket: clearance < 0.25 m
    g = extract_gvg(occ, resolution=RES)
    rows, _ = node_cells(g)
    assert np.all(rows < occ.shape[0] - 20)
    assert n_components(g) == 1


# -- labels ------------------------------------------------------------------------


def test_labels_from_raster():
    occ, (r0, r1, c0, c1) = room_off_corridor(4.0, 3.0, 1.0, 0.5)
    raster = np.zeros(occ.shape, dtype=np.int64)
    raster[:r0][~occ[:r0]] = 3  # corridor (and the door's corridor half)
    raster[r0:r1, c0:c1] = 1
    door_rows = slice(r0 - cells(0.15), r0)
    raster[door_rows] = 0  # the doorway itself is unlabelled
    g = extract_gvg(occ, resolution=RES, labels=raster, name="office")
    rows, cols = node_cells(g)
    own = raster[rows, cols]
    assert np.array_equal(g.labels[own > 0], own[own > 0])
    assert set(np.unique(g.labels)) == {1, 3}
    assert np.all(g.labels[(rows >= r0) & (rows < r1)] == 1)
    assert np.all(g.labels[rows < r0 - cells(0.5)] == 3)
    assert g.label_raster is not None and g.label_raster.shape == occ.shape
    assert g.name == "office"


def test_unlabelled_neighbourhood_gives_minus_one():
    occ, (r0, r1, c0, c1) = corridor(6.0, 1.5)
    raster = np.zeros(occ.shape, dtype=np.int64)
    raster[:, : c0 + 20] = 2  # only the left end is labelled
    g = extract_gvg(occ, resolution=RES, labels=raster, label_radius=0.5)
    x = g.positions[:, 0]
    assert np.all(g.labels[x < (c0 + 20) * RES] == 2)
    assert np.all(g.labels[x > (c0 + 20) * RES + 0.5 + RES] == -1)
    near = (x > (c0 + 20) * RES) & (x < (c0 + 20) * RES + 0.5 - RES)
    assert np.all(g.labels[near] == 2)


def test_labels_none_and_class_names():
    occ, _ = corridor(6.0, 1.5)
    g = extract_gvg(occ, resolution=RES, class_names={1: "a", 2: "b"})
    assert np.all(g.labels == -1)
    assert g.class_names == {1: "a", 2: "b"}
    assert g.scans is None


# -- OccupancyGrid input -----------------------------------------------------------


def test_occupancy_grid_input_and_unknown():
    occ, (r0, r1, c0, c1) = corridor(10.0, 1.5)
    data = np.where(occ, 100, 0).astype(np.int8)
    data[r0:r1, c0 + 100 :] = -1  # the right half of the corridor is unknown
    data[r0:r1, -2:] = 100
    grid = OccupancyGrid(data, resolution=RES, origin=(1.0, 2.0, 0.0))
    blocked = extract_gvg(grid)
    open_ = extract_gvg(grid, unknown="free")
    assert blocked.grid is grid and open_.grid is grid
    assert blocked.positions[:, 0].max() < 1.0 + (c0 + 100) * RES
    assert open_.positions[:, 0].max() > 1.0 + (c0 + 150) * RES
    assert np.all(blocked.positions[:, 1] > 2.0)
    same = extract_gvg(grid, resolution=RES, origin=(1.0, 2.0))
    assert np.array_equal(same.edges, blocked.edges)


def test_specks_are_removed():
    occ, (r0, r1, c0, c1) = corridor(10.0, 2.0)
    centre = (r0 + r1) // 2
    occ[centre, c0 + 50] = True  # one-cell speck on the centre line
    occ[centre - 1 : centre + 1, c0 + 120] = True  # two cells
    g = extract_gvg(occ, resolution=RES)
    assert g.degree().max() <= 2 and n_components(g) == 1
    kept = extract_gvg(occ, resolution=RES, min_speck_area=0.0)
    # kept specks cut the centre line or make it go round them
    assert kept.degree().max() > 2 or n_components(kept) > 1


# -- invalid input -----------------------------------------------------------------


@pytest.mark.parametrize(
    "occ, kwargs, match",
    [
        (np.zeros(10, dtype=bool), {}, "2-D"),
        (np.zeros((4, 4, 4), dtype=bool), {}, "2-D"),
        (np.zeros((0, 5), dtype=bool), {}, "2-D"),
        (np.ones((20, 20), dtype=bool), {}, "no free cell"),
        (np.full((20, 20), 100), {}, "boolean"),
        (np.full((20, 20), "a"), {}, "boolean"),
        (np.zeros((20, 20), dtype=bool), {"resolution": None}, "resolution"),
        (np.zeros((20, 20), dtype=bool), {"resolution": 0.0}, "resolution"),
        (np.zeros((20, 20), dtype=bool), {"resolution": -0.05}, "resolution"),
        (np.zeros((20, 20), dtype=bool), {"resolution": np.nan}, "resolution"),
        (np.zeros((20, 20), dtype=bool), {"resolution": np.inf}, "resolution"),
        (np.zeros((20, 20), dtype=bool), {"resolution": "5cm"}, "resolution"),
        (np.zeros((20, 20), dtype=bool), {"resolution": True}, "resolution"),
        (np.zeros((20, 20), dtype=bool), {"origin": (0.0,)}, "origin"),
        (np.zeros((20, 20), dtype=bool), {"origin": (0.0, np.nan)}, "origin"),
        (np.zeros((20, 20), dtype=bool), {"origin": "here"}, "origin"),
        (np.zeros((20, 20), dtype=bool), {"node_spacing": 0.0}, "node_spacing"),
        (np.zeros((20, 20), dtype=bool), {"min_clearance": -1}, "min_clearance"),
        (np.zeros((20, 20), dtype=bool), {"prune_rounds": 1.5}, "prune_rounds"),
        (np.zeros((20, 20), dtype=bool), {"spur_length": np.nan}, "spur_length"),
        (np.zeros((20, 20), dtype=bool), {"unknown": "maybe"}, "unknown"),
        (np.zeros((20, 20), dtype=bool), {"labels": np.zeros((3, 3))}, "shape"),
        (
            np.zeros((20, 20), dtype=bool),
            {"labels": np.full((20, 20), 0.5)},
            "integer",
        ),
        # 1 m x 1 m at 0.05 m: the free space never reaches 2 m of clearance
        (np.zeros((20, 20), dtype=bool), {"min_clearance": 2.0}, "clearance"),
    ],
)
def test_invalid_input(occ, kwargs, match):
    kwargs = {"resolution": RES, **kwargs}
    with pytest.raises(ValueError, match=match):
        extract_gvg(occ, name="bad", **kwargs)


def test_grid_with_conflicting_resolution():
    grid = OccupancyGrid.from_occupied(np.zeros((20, 20), dtype=bool), 0.05)
    with pytest.raises(ValueError, match="resolution"):
        extract_gvg(grid, resolution=0.1)
    with pytest.raises(ValueError, match="origin"):
        extract_gvg(grid, origin=(1.0, 0.0))
    all_unknown = OccupancyGrid(np.full((20, 20), -1), 0.05)
    with pytest.raises(ValueError, match="no free cell"):
        extract_gvg(all_unknown)
    assert extract_gvg(all_unknown, unknown="free").n_nodes > 0


def test_timings_cover_the_stages():
    occ, _ = corridor(6.0, 1.5)
    g, timings = _extract(occ, RES)
    assert {"distance transform", "skeletonize", "pixel graph (skan)"} <= set(timings)
    assert all(t >= 0 for t in timings.values())


@pytest.mark.parametrize("block_cells", [1, 7, 1 << 20])
def test_clearance_in_row_blocks_equals_scipy(monkeypatch, block_cells):
    # Blocks of one row, of a few rows with a partial last block, and one block.
    from sklearn_gvgplace.gvg import _extract as extract_module

    monkeypatch.setattr(extract_module, "_CLEARANCE_BLOCK_CELLS", block_cells)
    rng = np.random.default_rng(0)
    for shape in [(1, 1), (1, 9), (9, 1), (23, 31)]:
        for p_obstacle in (0.02, 0.5):
            free = rng.random(shape) > p_obstacle
            free[0, 0] = False
            expected = ndimage.distance_transform_edt(free) * RES
            got = extract_module._clearance_map(free, RES)
            assert got.dtype == np.float64
            np.testing.assert_array_equal(got, expected)
