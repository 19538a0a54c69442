"""Tests of the room segmentation (sklearn_gvgplace.gvg)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sklearn_gvgplace import OccupancyGrid, PlaceGraph
from sklearn_gvgplace.gvg import (
    ROOM_SHAPE_FEATURES,
    ROOM_TOPOLOGY_FEATURES,
    node_doorways,
    node_rooms,
    room_shapes,
    room_topology,
    segment_rooms,
)

RES = 0.05
WALL = 2  # cells: 0.1 m walls
SETTINGS = settings(max_examples=20, deadline=None)


def cells(metres):
    return int(round(metres / RES))


def row_of_rooms(widths, height, doors, door_rows):
    """Rooms side by side (widths and height in metres), each wall between
    two of them with a door of ``doors[i]`` metres starting ``door_rows[i]``
    of the way down the wall. Returns the occupancy and each room's
    (row slice, column slice)."""
    h = cells(height)
    total = sum(cells(w) for w in widths) + WALL * (len(widths) + 1)
    occ = np.ones((h + 2 * WALL, total), dtype=bool)
    boxes, c = [], WALL
    for i, w in enumerate(widths):
        box = (slice(WALL, WALL + h), slice(c, c + cells(w)))
        occ[box] = False
        boxes.append(box)
        c += cells(w)
        if i < len(widths) - 1:
            d = max(cells(doors[i]), 1)
            top = WALL + int(door_rows[i] * (h - d))
            occ[top : top + d, c : c + WALL] = False
        c += WALL
    return occ, boxes


def interior(box):
    """The box without its outer 0.3 m."""
    margin = cells(0.3)
    rows, cols = box
    return (
        slice(rows.start + margin, rows.stop - margin),
        slice(cols.start + margin, cols.stop - margin),
    )


def same_partition(a, b):
    """Labels ``a`` and ``b`` (same shape) split the cells the same way, up
    to the labels' names; 0 stays 0."""
    if not np.array_equal(a == 0, b == 0):
        return False
    pairs = np.unique(np.stack([a[a > 0], b[b > 0]]), axis=1)
    return len(np.unique(pairs[0])) == len(np.unique(pairs[1])) == pairs.shape[1]


rooms_strategy = st.integers(2, 4).flatmap(
    lambda k: st.tuples(
        st.lists(st.floats(2.5, 6.0), min_size=k, max_size=k),
        st.floats(2.5, 6.0),
        st.lists(st.floats(0.5, 0.85), min_size=k - 1, max_size=k - 1),
        st.lists(st.floats(0.0, 1.0), min_size=k - 1, max_size=k - 1),
    )
)


@SETTINGS
@given(rooms_strategy)
def test_rooms_joined_by_doors_are_one_region_each(spec):
    occ, boxes = row_of_rooms(*spec)
    rooms = segment_rooms(OccupancyGrid.from_occupied(occ, RES))
    # Only free cells are in a room, and every free cell is in one.
    np.testing.assert_array_equal(rooms > 0, ~occ)
    inner = [np.unique(rooms[interior(box)]) for box in boxes]
    assert all(ids.size == 1 for ids in inner), inner
    assert len({int(ids[0]) for ids in inner}) == len(boxes)
    assert np.unique(rooms[rooms > 0]).size == len(boxes)


@SETTINGS
@given(rooms_strategy, st.integers(0, 7), st.integers(0, 7))
def test_segmentation_moves_with_the_map(spec, top, left):
    occ, _ = row_of_rooms(*spec)
    rooms = segment_rooms(OccupancyGrid.from_occupied(occ, RES))
    padded = np.pad(occ, ((top, 3), (left, 5)), constant_values=True)
    moved = segment_rooms(OccupancyGrid.from_occupied(padded, RES))
    window = moved[top : top + occ.shape[0], left : left + occ.shape[1]]
    assert same_partition(rooms, window)
    assert not moved[:top].any()


def test_door_width_decides_which_passages_separate_rooms():
    occ, boxes = row_of_rooms([3.0, 3.0], 3.0, [1.6], [0.5])
    grid = OccupancyGrid.from_occupied(occ, RES)
    joined = segment_rooms(grid)  # a 1.6 m opening is wider than 0.9 m
    assert np.unique(joined[joined > 0]).size == 1
    split = segment_rooms(grid, door_width=2.0)
    a, b = (np.unique(split[interior(box)]) for box in boxes)
    assert a.size == b.size == 1 and a[0] != b[0]


def test_a_corridor_with_rooms_along_it():
    # A 20 m x 2 m corridor with three 4 m x 4 m rooms above it, 0.8 m doors.
    occ = np.ones((cells(6.4), cells(20.4)), dtype=bool)
    corridor = (slice(cells(4.3), cells(6.3)), slice(WALL, cells(20.3)))
    occ[corridor] = False
    room_boxes = []
    for k in range(3):
        c0 = cells(1.0 + 6.0 * k)
        box = (slice(WALL, cells(4.1)), slice(c0, c0 + cells(4.0)))
        occ[box] = False
        occ[cells(4.1) : cells(4.3), c0 + cells(1.6) : c0 + cells(2.4)] = False
        room_boxes.append(box)
    rooms = segment_rooms(OccupancyGrid.from_occupied(occ, RES))
    ids = [np.unique(rooms[interior(box)]) for box in [corridor, *room_boxes]]
    assert all(i.size == 1 for i in ids)
    assert len({int(i[0]) for i in ids}) == 4
    assert np.unique(rooms[rooms > 0]).size == 4


def test_unknown_cells_and_the_grid_border_block():
    occ, boxes = row_of_rooms([3.0, 3.0], 3.0, [0.6], [0.5])
    data = np.where(occ, 100, 0).astype(np.int8)
    # Unknown cells close the door: nothing joins the two rooms.
    door = ~occ[:, boxes[0][1].stop : boxes[1][1].start].all(axis=0)
    data[:, boxes[0][1].stop : boxes[1][1].start][:, door] = -1
    rooms = segment_rooms(OccupancyGrid(data, RES))
    assert rooms[data == -1].max() == 0
    # A room that touches the grid's edge is cut there, as by a wall.
    edge = segment_rooms(OccupancyGrid.from_occupied(occ[WALL:, WALL:], RES))
    assert np.unique(edge[edge > 0]).size == 2


@pytest.mark.parametrize(
    "params, message",
    [
        ({"door_width": 0}, "door_width must be a finite number > 0"),
        ({"door_width": -1.0}, "door_width"),
        ({"door_width": float("nan")}, "door_width"),
        ({"door_width": True}, "door_width"),
        ({"max_room_area": "big"}, "max_room_area"),
        ({"max_clearance": float("inf")}, "max_clearance"),
    ],
)
def test_bad_parameters_are_named(params, message):
    grid = OccupancyGrid.from_occupied(np.zeros((10, 10), bool), RES)
    with pytest.raises(ValueError, match=message):
        segment_rooms(grid, **params)


def test_segment_rooms_wants_a_grid():
    with pytest.raises(ValueError, match="expects an OccupancyGrid, got ndarray"):
        segment_rooms(np.zeros((10, 10), bool))


def test_node_rooms_looks_each_node_up_in_its_cell():
    occ, boxes = row_of_rooms([3.0, 4.0], 3.0, [0.7], [0.2])
    grid = OccupancyGrid.from_occupied(occ, RES)
    rooms = segment_rooms(grid)
    centres = [
        grid.cell_to_world(
            [(b[0].start + b[0].stop) // 2], [(b[1].start + b[1].stop) // 2]
        )[0]
        for b in boxes
    ]
    outside = [-5.0, -5.0]  # off the grid
    g = PlaceGraph([*centres, outside], [[0, 1]], grid=grid, name="two rooms")
    room = node_rooms(g)
    assert room[0] > 0 and room[1] > 0 and room[0] != room[1] and room[2] == 0
    np.testing.assert_array_equal(node_rooms(g, rooms), room)
    with pytest.raises(TypeError, match="not both"):
        node_rooms(g, rooms, door_width=0.5)
    with pytest.raises(ValueError, match="'two rooms': rooms has shape"):
        node_rooms(g, rooms[1:])
    with pytest.raises(ValueError, match="'bare' has no occupancy grid"):
        node_rooms(PlaceGraph([[0, 0]], [], name="bare"))


def door_and_centre_nodes(occ, boxes, spec):
    """World positions of each door's middle and each room's centre."""
    widths, height, doors, door_rows = spec
    h = cells(height)
    grid = OccupancyGrid.from_occupied(occ, RES)
    door_cells = []
    for i in range(len(boxes) - 1):
        d = max(cells(doors[i]), 1)
        top = WALL + int(door_rows[i] * (h - d))
        door_cells.append((top + d // 2, boxes[i][1].stop + WALL // 2))
    centres = [
        ((b[0].start + b[0].stop) // 2, (b[1].start + b[1].stop) // 2) for b in boxes
    ]
    rows, cols = zip(*door_cells, *centres)
    return grid, grid.cell_to_world(list(rows), list(cols))


@SETTINGS
@given(rooms_strategy)
def test_a_node_in_a_door_is_between_the_two_rooms_it_joins(spec):
    occ, boxes = row_of_rooms(*spec)
    grid, positions = door_and_centre_nodes(occ, boxes, spec)
    g = PlaceGraph(positions, [], grid=grid)
    rooms = segment_rooms(grid)
    doors = node_doorways(g, rooms)
    n_doors = len(boxes) - 1
    centre_room = [int(rooms[interior(b)][0, 0]) for b in boxes]
    for i in range(n_doors):
        # The rooms on either side, and no other.
        assert set(doors[i][doors[i] > 0]) == {centre_room[i], centre_room[i + 1]}
    # A room's centre is 1.25 m or more from any wall: no passage.
    assert not doors[n_doors:].any()
    # Sorted, 0-padded rows.
    assert np.all(doors[:n_doors, 2:] == 0)
    assert np.all(doors[:n_doors, 0] < doors[:n_doors, 1])


def test_doorways_need_a_narrow_passage_and_two_rooms():
    # Two rooms joined by a 0.8 m door. A node by a wall, away from the door,
    # is in a narrow passage with one room only; one off the grid is none.
    occ, boxes = row_of_rooms([3.0, 3.0], 3.0, [0.8], [0.5])
    grid = OccupancyGrid.from_occupied(occ, RES)
    rooms = segment_rooms(grid)
    by_wall = grid.cell_to_world([boxes[0][0].start + 4], [boxes[0][1].start + 20])[0]
    g = PlaceGraph([by_wall, [-5.0, -5.0]], [], grid=grid, name="m")
    np.testing.assert_array_equal(node_doorways(g, rooms), np.zeros((2, 4), int))
    # A wider reach from beside the door finds both rooms; a clearance below
    # the node's distance to the wall does not make it a passage.
    h = cells(3.0)
    top = WALL + int(0.5 * (h - cells(0.8)))
    beside = grid.cell_to_world([top + cells(0.4)], [boxes[0][1].stop - 6])[0]
    g = PlaceGraph([beside], [], grid=grid, name="m")
    assert not node_doorways(g, rooms, reach=0.2).any()
    assert set(node_doorways(g, rooms, reach=0.6)[0]) - {0} == {1, 2}
    assert not node_doorways(g, rooms, reach=0.6, max_clearance=0.2).any()
    assert node_doorways(g, rooms, max_rooms=2).shape == (1, 2)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"reach": 0}, "node_doorways: reach must be a finite number > 0"),
        ({"max_clearance": float("nan")}, "max_clearance"),
        ({"max_rooms": 1}, "max_rooms must be an int >= 2"),
        ({"max_rooms": 2.5}, "max_rooms"),
    ],
)
def test_node_doorways_names_bad_parameters(params, message):
    occ, _ = row_of_rooms([3.0, 3.0], 3.0, [0.8], [0.5])
    grid = OccupancyGrid.from_occupied(occ, RES)
    g = PlaceGraph([[1.0, 1.0]], [], grid=grid)
    with pytest.raises(ValueError, match=message):
        node_doorways(g, segment_rooms(grid), **params)
    with pytest.raises(ValueError, match="rooms has shape"):
        node_doorways(g, np.zeros((3, 3), int))
    with pytest.raises(ValueError, match="with an occupancy grid"):
        node_doorways(PlaceGraph([[0, 0]], [], name="bare"), np.zeros((3, 3), int))


def test_room_shapes_measure_the_rooms_in_metres():
    # A 4 m x 4 m room, a door, and a 1.5 m x 12 m corridor.
    occ = np.ones((90, 350), dtype=bool)
    occ[5:85, 5:85] = False
    occ[30:60, 86:326] = False
    occ[37:53, 85] = False
    grid = OccupancyGrid.from_occupied(occ, RES)
    rooms = segment_rooms(grid)
    shapes = room_shapes(grid, rooms)
    assert shapes.shape == (2, len(ROOM_SHAPE_FEATURES))
    room, corridor = shapes[rooms[45, 40] - 1], shapes[rooms[45, 200] - 1]
    col = {name: k for k, name in enumerate(ROOM_SHAPE_FEATURES)}
    assert np.exp(room[col["log_area"]]) == pytest.approx(16.0, abs=0.5)
    assert np.exp(corridor[col["log_area"]]) == pytest.approx(18.0, abs=0.5)
    # Half the width of the widest point, give or take a cell.
    assert room[col["max_clearance"]] == pytest.approx(2.0, abs=2 * RES)
    assert corridor[col["max_clearance"]] == pytest.approx(0.75, abs=2 * RES)
    assert corridor[col["log_elongation"]] > room[col["log_elongation"]] + 1.5
    assert np.exp(corridor[col["log_width"]]) < np.exp(room[col["log_width"]]) / 2
    assert 0.9 < room[col["solidity"]] <= 1.0


@SETTINGS
@given(rooms_strategy, st.integers(0, 7), st.integers(0, 7))
def test_room_shapes_do_not_depend_on_where_the_map_lies(spec, top, left):
    occ, _ = row_of_rooms(*spec)
    grid = OccupancyGrid.from_occupied(occ, RES)
    rooms = segment_rooms(grid)
    padded = np.pad(occ, ((top, 3), (left, 5)), constant_values=True)
    moved_grid = OccupancyGrid.from_occupied(padded, RES)
    moved = np.pad(rooms, ((top, 3), (left, 5)))
    np.testing.assert_allclose(
        room_shapes(moved_grid, moved), room_shapes(grid, rooms), atol=1e-9
    )
    # A room number without cells gets zeros.
    gap = np.where(rooms > 0, rooms + 1, 0)
    shapes = room_shapes(grid, gap)
    assert not shapes[0].any()
    np.testing.assert_allclose(shapes[1:], room_shapes(grid, rooms))


def test_room_shapes_names_bad_input():
    grid = OccupancyGrid.from_occupied(np.zeros((10, 10), bool), RES)
    with pytest.raises(ValueError, match="expects an OccupancyGrid"):
        room_shapes(np.zeros((10, 10)), np.zeros((10, 10), int))
    with pytest.raises(ValueError, match=r"integers of the grid's shape \(10, 10\)"):
        room_shapes(grid, np.zeros((9, 10), int))
    with pytest.raises(ValueError, match="integers"):
        room_shapes(grid, np.zeros((10, 10)))


@SETTINGS
@given(
    rooms_strategy,
    st.integers(0, 7),
    st.integers(0, 7),
    st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=20),
)
def test_doorways_do_not_depend_on_where_the_map_lies(spec, top, left, spots):
    occ, boxes = row_of_rooms(*spec)
    grid, doors_and_centres = door_and_centre_nodes(occ, boxes, spec)
    rooms = segment_rooms(grid)
    h, w = occ.shape
    cells = [grid.world_to_cell(doors_and_centres)]
    cells.append(
        (
            np.array([int(a * (h - 1)) for a, _ in spots]),
            np.array([int(b * (w - 1)) for _, b in spots]),
        )
    )
    rows = np.concatenate([c[0] for c in cells])
    cols = np.concatenate([c[1] for c in cells])
    g = PlaceGraph(grid.cell_to_world(rows, cols), [], grid=grid)
    # The same map and rooms with obstacle rows and columns around them.
    pad = ((top, 3), (left, 5))
    moved_grid = OccupancyGrid.from_occupied(
        np.pad(occ, pad, constant_values=True), RES
    )
    moved = PlaceGraph(
        moved_grid.cell_to_world(rows + top, cols + left), [], grid=moved_grid
    )
    np.testing.assert_array_equal(
        node_doorways(moved, np.pad(rooms, pad)), node_doorways(g, rooms)
    )


TOPOLOGY = {name: i for i, name in enumerate(ROOM_TOPOLOGY_FEATURES)}


@SETTINGS
@given(rooms_strategy)
def test_room_topology_of_rooms_in_a_row_is_a_chain(spec):
    # k rooms side by side, each door joining two: a chain of k rooms.
    occ, boxes = row_of_rooms(*spec)
    rooms = segment_rooms(OccupancyGrid.from_occupied(occ, RES))
    topology = room_topology(rooms)
    assert topology.shape == (rooms.max(), len(ROOM_TOPOLOGY_FEATURES))
    order = [int(np.bincount(rooms[interior(b)].ravel()).argmax()) - 1 for b in boxes]
    k = len(boxes)
    touched = np.expm1(topology[order, TOPOLOGY["log_neighbours"]])
    np.testing.assert_allclose(touched, [1] + [2] * (k - 2) + [1])
    # Betweenness of room i of a chain: the pairs it lies between, 2 i (k-1-i),
    # over the (k-1)(k-2) ordered pairs of other rooms.
    i = np.arange(k)
    expected = 2 * i * (k - 1 - i) / max((k - 1) * (k - 2), 1)
    np.testing.assert_allclose(topology[order, TOPOLOGY["betweenness"]], expected)
    rank = topology[order, TOPOLOGY["betweenness_rank"]]
    assert rank[0] == rank[-1] == rank.min()
    assert rank.min() >= 0.0 and rank.max() <= 1.0


def test_room_topology_of_a_star_ranks_the_hub_first():
    # A hub touching four rooms that touch nothing else; ties share a rank.
    rooms = np.zeros((9, 9), dtype=np.int32)
    rooms[3:6, 3:6] = 1
    rooms[0:3, 3:6], rooms[6:9, 3:6] = 2, 3
    rooms[3:6, 0:3], rooms[3:6, 6:9] = 4, 5
    topology = room_topology(rooms)
    np.testing.assert_allclose(topology[0], [np.log(5), 1.0, 1.0])
    # The four leaves tie for ranks 1-4 of 5: mean rank 2.5, (2.5 - 1) / 4.
    np.testing.assert_allclose(topology[1:], [[np.log(2), 0.0, 0.375]] * 4)


@SETTINGS
@given(rooms_strategy, st.randoms(use_true_random=False))
def test_room_topology_follows_the_rooms_numbers(spec, rng):
    occ, _ = row_of_rooms(*spec)
    rooms = segment_rooms(OccupancyGrid.from_occupied(occ, RES))
    n = int(rooms.max())
    new_number = np.arange(1, n + 1)
    rng.shuffle(new_number)
    renumbered = np.where(rooms > 0, new_number[rooms - 1], 0)
    np.testing.assert_allclose(
        room_topology(renumbered)[new_number - 1], room_topology(rooms)
    )
    # A room number without cells gets zeros and changes no other row.
    gap = np.where(rooms > 0, rooms + 1, 0)
    topology = room_topology(gap)
    assert not topology[0].any()
    np.testing.assert_allclose(topology[1:], room_topology(rooms))


def test_room_topology_of_many_rooms_is_deterministic_and_bounded():
    # 30 x 30 rooms of 2 x 2 cells: more than the rooms whose betweenness is
    # computed exactly, so its sources are sampled, with a fixed seed.
    blocks = np.arange(1, 901).reshape(30, 30)
    rooms = np.kron(blocks, np.ones((2, 2), dtype=np.int64))
    first, second = room_topology(rooms), room_topology(rooms)
    np.testing.assert_array_equal(first, second)
    assert np.isfinite(first).all()
    assert (first[:, 1:] >= 0).all() and (first[:, 1:] <= 1).all()
    # Corner rooms touch two, edge rooms three, inner rooms four.
    touched = np.expm1(first[:, 0]).round().reshape(30, 30)
    assert touched[0, 0] == 2 and touched[0, 5] == 3 and touched[5, 5] == 4
    # The centre lies on more shortest paths than a corner.
    assert first[15 * 30 + 15, 1] > first[0, 1]


def test_room_topology_without_rooms_and_bad_input():
    assert room_topology(np.zeros((5, 5), dtype=int)).shape == (0, 3)
    with pytest.raises(ValueError, match="2-D integer array"):
        room_topology(np.zeros((5, 5)))
    with pytest.raises(ValueError, match="2-D integer array"):
        room_topology(np.zeros(5, dtype=int))


# A segmentation of a small grid into blocks of random sizes: the rows and
# columns are cut at random places and every block gets a number (a few
# numbers repeat, so some rooms are not rectangles; 0 is no room).
block_rooms_strategy = st.tuples(
    st.lists(st.integers(1, 5), min_size=1, max_size=6),
    st.lists(st.integers(1, 5), min_size=1, max_size=6),
    st.randoms(use_true_random=False),
)


def block_rooms(spec):
    heights, widths, rng = spec
    labels = np.array(
        [
            [rng.choice([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]) for _ in widths]
            for _ in heights
        ],
        dtype=np.int64,
    )
    return np.repeat(np.repeat(labels, heights, axis=0), widths, axis=1)


def room_neighbours(rooms):
    """Each room's set of touching rooms (4-neighbourhood of cells)."""
    touching = {}
    for a, b in ((rooms[:-1], rooms[1:]), (rooms[:, :-1], rooms[:, 1:])):
        meet = (a > 0) & (b > 0) & (a != b)
        for x, y in zip(a[meet].tolist(), b[meet].tolist()):
            touching.setdefault(x, set()).add(y)
            touching.setdefault(y, set()).add(x)
    return touching


@SETTINGS
@given(block_rooms_strategy, st.floats(0.5, 30.0))
def test_merging_slivers_keeps_what_it_should(spec, min_area):
    rooms = block_rooms(spec)
    plain = room_topology(rooms)
    # Without a minimum area the resolution changes nothing.
    np.testing.assert_array_equal(
        room_topology(rooms, resolution=0.3, min_area=0.0), plain
    )
    merged = room_topology(rooms, resolution=1.0, min_area=min_area)
    assert merged.shape == plain.shape and np.isfinite(merged).all()
    assert (merged[:, 1:] >= 0).all() and (merged[:, 1:] <= 1).all()
    area = np.bincount(rooms.ravel(), minlength=plain.shape[0] + 1)[1:]
    assert not merged[area == 0].any()
    touching = room_neighbours(rooms)
    for room in np.flatnonzero(area).tolist():
        neighbours = touching.get(room + 1, set())
        # A large room among large rooms keeps every neighbour.
        if area[room] >= min_area and all(area[k - 1] >= min_area for k in neighbours):
            assert merged[room, 0] == plain[room, 0]
        # A sliver touching one room only is part of it.
        if area[room] < min_area and len(neighbours) == 1:
            (only,) = neighbours
            np.testing.assert_array_equal(merged[room], merged[only - 1])


@SETTINGS
@given(block_rooms_strategy)
def test_merging_everything_leaves_no_neighbour(spec):
    # No group ever reaches an area above the whole map's: every piece of
    # touching rooms becomes one group, which touches nothing.
    rooms = block_rooms(spec)
    merged = room_topology(rooms, resolution=1.0, min_area=float(rooms.size + 1))
    present = np.bincount(rooms.ravel(), minlength=merged.shape[0] + 1)[1:] > 0
    np.testing.assert_array_equal(merged[present, :2], 0.0)


def test_a_sliver_joins_the_room_it_shares_most_boundary_with():
    # Rooms 1 and 3 (4 x 4 cells) with a 1 x 2 sliver (room 2) between
    # them, touching room 1 along 2 cells and room 3 along 1.
    rooms = np.zeros((4, 9), dtype=np.int64)
    rooms[:, 0:4] = 1
    rooms[0:2, 4] = 2
    rooms[:, 5:9] = 3
    rooms[0, 5] = 2
    rooms[:, 4][2:] = 1
    area_of = np.bincount(rooms.ravel())
    assert area_of[2] == 3
    merged = room_topology(rooms, resolution=1.0, min_area=4.0)
    # The sliver is part of room 1, which touches room 3: a chain of two.
    np.testing.assert_array_equal(merged[1], merged[0])
    np.testing.assert_allclose(np.expm1(merged[:, 0]), [1, 1, 1])
    # The same sliver at 0.1 m cells: 0.03 m2, and every room 0.16 m2 or
    # less, so all three join into one.
    tiny = room_topology(rooms, resolution=0.1, min_area=4.0)
    np.testing.assert_array_equal(tiny[:, :2], 0.0)


def test_room_topology_min_area_errors():
    rooms = np.ones((3, 3), dtype=np.int64)
    with pytest.raises(ValueError, match="needs the grid's resolution"):
        room_topology(rooms, min_area=4.0)
    with pytest.raises(ValueError, match="min_area must be a finite number >= 0"):
        room_topology(rooms, resolution=0.05, min_area=-1.0)
    with pytest.raises(ValueError, match="resolution must be a finite number > 0"):
        room_topology(rooms, resolution=0.0, min_area=4.0)
