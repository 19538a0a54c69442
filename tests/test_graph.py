"""The data model: PlaceGraph validation, networkx round trip, NodeTable indexing."""

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.model_selection import GroupKFold, ShuffleSplit
from sklearn.utils import _safe_indexing

from sklearn_gvgplace import NodeTable, OccupancyGrid, PlaceGraph


def random_graph(rng, n, name, n_beams=8):
    positions = rng.uniform(0, 10, size=(n, 2))
    pairs = {(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < 0.3}
    edges = np.array(sorted(pairs), dtype=np.int64).reshape(-1, 2)
    scans = rng.uniform(0.1, 5.0, size=(n, n_beams))
    labels = rng.integers(-1, 4, size=n)
    return PlaceGraph(
        positions,
        edges,
        scans=scans,
        labels=labels,
        name=name,
        node_attrs={"node_id": np.arange(n) + 100},
    )


@st.composite
def tables(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    sizes = draw(st.lists(st.integers(1, 7), min_size=1, max_size=4))
    rng = np.random.default_rng(seed)
    graphs = [random_graph(rng, n, f"m{k}") for k, n in enumerate(sizes)]
    return NodeTable.from_graphs(graphs), rng


def edge_set(positions, edges):
    """Edges as a set of unordered position pairs (independent of numbering)."""
    return {
        frozenset((tuple(positions[i]), tuple(positions[j]))) for i, j in edges.tolist()
    }


@settings(max_examples=60, deadline=None)
@given(tables(), st.data())
def test_indexing_is_the_induced_subgraph(table_rng, data):
    X, rng = table_rng
    n = len(X)
    kind = data.draw(st.sampled_from(["ints", "mask", "slice", "ellipsis", "empty"]))
    if kind == "ints":
        idx = rng.permutation(n)[: data.draw(st.integers(0, n))]
    elif kind == "mask":
        idx = rng.random(n) < 0.5
    elif kind == "slice":
        idx = slice(data.draw(st.integers(0, n)), None, data.draw(st.integers(1, 3)))
    elif kind == "ellipsis":
        idx = (np.sort(rng.permutation(n)[: n // 2]), Ellipsis)
    else:
        idx = np.array([], dtype=int)
    rows = np.arange(n)[idx[0] if isinstance(idx, tuple) else idx]
    sub = X[idx]

    assert len(sub) == rows.size == sub.shape[0]
    np.testing.assert_array_equal(sub.labels, X.labels[rows])
    np.testing.assert_array_equal(sub.map_ids, X.map_ids[rows])
    np.testing.assert_array_equal(sub.node_index, X.node_index[rows])
    np.testing.assert_array_equal(sub.positions, X.positions[rows])
    if rows.size:
        np.testing.assert_array_equal(sub.scans, X.scans[rows])
    # Edges: exactly those of X between selected rows, renumbered.
    keep = np.zeros(n, bool)
    keep[rows] = True
    e = X.edges
    expected = edge_set(X.positions, e[keep[e].all(axis=1)])
    assert edge_set(sub.positions, sub.edges) == expected
    assert sub.adjacency().shape == (rows.size, rows.size)
    # Per-map graphs keep their node attributes aligned.
    for g in sub.graphs:
        assert g.node_attrs["node_id"].shape == (g.n_nodes,)


def test_safe_indexing_and_splitters_keep_edges_within_maps():
    rng = np.random.default_rng(0)
    X = NodeTable.from_graphs([random_graph(rng, 12, f"m{k}") for k in range(4)])
    sub = _safe_indexing(X, np.arange(12, 24))
    assert sub.n_maps == 1 and sub.graphs[0].n_edges == X.graphs[1].n_edges
    for train, test in GroupKFold(n_splits=4).split(X, groups=X.map_ids):
        total = X[train].edges.shape[0] + X[test].edges.shape[0]
        assert total == X.edges.shape[0]
    # Unsorted indices (ShuffleSplit) work and keep the row order.
    train, _ = next(ShuffleSplit(random_state=0).split(np.zeros(len(X))))
    np.testing.assert_array_equal(X[train].labels, X.labels[train])


def test_repeated_rows_and_scalars_are_refused():
    X = NodeTable.from_graphs([random_graph(np.random.default_rng(1), 4, "a")])
    with pytest.raises(IndexError, match="repeated"):
        X[[0, 0]]
    with pytest.raises(IndexError, match="single"):
        X[0]
    with pytest.raises(IndexError, match="boolean"):
        X[np.ones(3, bool)]


def test_networkx_round_trip():
    g = random_graph(np.random.default_rng(2), 9, "rt")
    G = g.to_networkx()
    assert isinstance(G, nx.Graph) and G.number_of_edges() == g.n_edges
    back = PlaceGraph.from_networkx(G)
    np.testing.assert_array_equal(back.positions, g.positions)
    np.testing.assert_array_equal(back.scans, g.scans)
    np.testing.assert_array_equal(back.labels, g.labels)
    assert edge_set(back.positions, back.edges) == edge_set(g.positions, g.edges)
    assert back.name == "rt"


def test_from_networkx_relabels_arbitrary_ids():
    G = nx.Graph(name="ids")
    G.add_node("a", pos=(0, 0))
    G.add_node("b", pos=(1, 0))
    G.add_edge("a", "b")
    g = PlaceGraph.from_networkx(G)
    assert g.node_attrs["node_id"].tolist() == ["a", "b"]
    assert g.edges.tolist() == [[0, 1]]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(scans=[[1.0, np.nan], [1.0, 1.0]]), "node 0 has NaN ranges"),
        (dict(scans=[[1.0, 1.0], [1.0, -2.0]]), "node 1 has negative ranges"),
        (dict(scans=[[1.0], [1.0], [1.0]]), r"scans must have shape \(2, n_beams\)"),
        (dict(edges=[[0, 2]]), "outside"),
        (dict(edges=[[1, 1]]), "self-loop on node 1"),
        (dict(edges=[[0, 1], [1, 0]]), "more than once"),
        (dict(labels=[1, 2, 3]), "one value per node"),
        (dict(labels=[1, -4]), "node 1 has label -4"),
        (dict(positions=[[0, 0], [np.nan, 1]]), "node 1 has a non-finite position"),
        (dict(scans=[[1.0, 1.0], [1.0, 1.0]], beam_angles=[0.0]), "beam_angles"),
    ],
)
def test_validation_names_map_and_node(kwargs, message):
    args = dict(positions=[[0, 0], [1, 0]], edges=[[0, 1]])
    args.update(kwargs)
    positions, edges = args.pop("positions"), args.pop("edges")
    with pytest.raises(ValueError, match=message) as info:
        PlaceGraph(positions, edges, name="bad", **args)
    assert "'bad'" in str(info.value)


def test_inf_means_no_return():
    g = PlaceGraph([[0, 0]], [], scans=[[1.0, np.inf, 40.0]], max_range=30.0)
    assert g.no_return().tolist() == [[False, True, True]]


def test_node_table_requires_one_scan_layout():
    a = PlaceGraph([[0, 0]], [], scans=np.ones((1, 180)), name="a")
    b = PlaceGraph([[0, 0]], [], scans=np.ones((1, 90)), name="b")
    with pytest.raises(ValueError, match="'b' has 90 beams"):
        NodeTable.from_graphs([a, b])
    with pytest.raises(ValueError, match="no scans"):
        NodeTable.from_graphs([PlaceGraph([[0, 0]], [], name="c")])


def test_to_frame_and_to_graphs():
    pytest.importorskip("pandas")
    rng = np.random.default_rng(3)
    X = NodeTable.from_graphs([random_graph(rng, 5, "a"), random_graph(rng, 3, "b")])
    frame = X.to_frame()
    assert len(frame) == 8 and set(frame["map"]) == {"a", "b"}
    graphs = X[np.arange(3, 8)].to_graphs()
    assert [g.n_nodes for g in graphs] == [2, 3]


def test_occupancy_grid_conventions():
    data = np.full((3, 4), 0, dtype=np.int8)
    data[0, 0] = 100
    data[2, 3] = -1
    grid = OccupancyGrid(data, 0.5, origin=(1.0, 2.0))
    # Row 0 is the top: the occupied cell's centre has the largest y.
    np.testing.assert_allclose(grid.cell_to_world([0], [0]), [[1.25, 3.25]])
    rows, cols = grid.world_to_cell([[1.25, 3.25], [2.9, 2.1]])
    assert rows.tolist() == [0, 2] and cols.tolist() == [0, 3]
    assert grid.obstacle_mask("occupied").sum() == 2
    assert grid.obstacle_mask("free").sum() == 1
    with pytest.raises(ValueError, match="resolution"):
        OccupancyGrid(data, -1.0)
    with pytest.raises(ValueError, match=r"\[-1, 100\]"):
        OccupancyGrid(data.astype(int) + 200, 0.5)
