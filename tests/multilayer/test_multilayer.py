"""MultiLayerGVGTransformer: layering invariants, fused scans, adjacency (eq. 7)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn import config_context
from sklearn.base import clone
from sklearn.pipeline import Pipeline

from sklearn_gvgplace import NodeTable, PlaceGraph
from sklearn_gvgplace.multilayer import (
    Layer,
    LayeredGraph,
    MultiLayerGVGTransformer,
    coarsen_graph,
    graph_weights,
)
from sklearn_gvgplace.raycast import cast_rays


@st.composite
def graphs(draw, max_nodes=25):
    """Random trees, forests and graphs with loops."""
    n = draw(st.integers(1, max_nodes))
    seed = draw(st.integers(0, 2**32 - 1))
    kind = draw(st.sampled_from(["tree", "forest", "loops"]))
    rng = np.random.default_rng(seed)
    edges = set()
    for v in range(1, n):
        if kind == "forest" and rng.random() < 0.2:
            continue
        edges.add((int(rng.integers(0, v)), v))
    if kind == "loops":
        for _ in range(draw(st.integers(0, n))):
            a, b = sorted(rng.choice(n, 2, replace=True).tolist())
            if a != b:
                edges.add((a, b))
    edges = np.array(sorted(edges), dtype=np.int64).reshape(-1, 2)
    positions = np.cumsum(rng.uniform(0.3, 0.7, (n, 2)), axis=0)
    scans = rng.uniform(0.5, 8.0, (n, 180))
    scans[rng.random((n, 180)) < 0.05] = np.inf
    return PlaceGraph(
        positions, edges, scans=scans, headings=rng.uniform(-np.pi, np.pi, n)
    )


@settings(max_examples=60, deadline=None)
@given(graphs())
def test_coarsening_invariants(g):
    n_layers = 4
    n, edges = g.n_nodes, g.edges
    for _ in range(n_layers):
        kept, parent, next_edges = coarsen_graph(n, edges)
        degree = np.bincount(edges.ravel(), minlength=n)
        assert kept.size <= n
        # Every node of degree > 1 is kept; a kept node is its own parent.
        assert set(np.flatnonzero(degree > 1)) <= set(kept.tolist())
        np.testing.assert_array_equal(parent[kept], np.arange(kept.size))
        # A removed node's parent is its neighbour.
        for v in np.setdiff1d(np.arange(n), kept):
            nbrs = edges[(edges == v).any(axis=1)].ravel()
            assert kept[parent[v]] in set(nbrs.tolist()) - {v}
        # Edges of the next layer are exactly the edges between kept nodes.
        both = np.isin(edges, kept).all(axis=1)
        expected = {tuple(sorted(e)) for e in edges[both].tolist()}
        got = {tuple(sorted(kept[e].tolist())) for e in next_edges}
        assert got == expected
        # Every connected component keeps at least one node.
        n, edges = kept.size, next_edges
        assert n >= 1


@settings(max_examples=25, deadline=None)
@given(graphs(max_nodes=15), st.integers(1, 4))
def test_layered_graph_invariants(g, n_layers):
    X = NodeTable.from_graphs([g])
    layered = MultiLayerGVGTransformer(n_layers=n_layers).fit_transform(X)
    sizes = [layer.n_nodes for layer in layered.layers]
    assert sizes[0] == len(X) == len(layered)
    assert all(a >= b for a, b in zip(sizes, sizes[1:]))
    for level, layer in enumerate(layered.layers):
        anc = layered.ancestors(level)
        assert anc.shape == (len(X),) and anc.min() >= 0 and anc.max() < layer.n_nodes
        # The ancestor maps compose: ancestor in l+1 = parent of ancestor in l.
        if layer.parent is not None:
            np.testing.assert_array_equal(
                layer.parent[anc], layered.ancestors(level + 1)
            )
            # A kept node's parent is itself (the same layer-1 row).
            up = layered.layers[level + 1]
            is_kept = np.isin(layer.node_index, up.node_index)
            np.testing.assert_array_equal(
                up.node_index[layer.parent[is_kept]], layer.node_index[is_kept]
            )
        S = layer.adjacency
        assert S.shape == (layer.n_nodes, layer.n_nodes)
        assert abs(S - S.T).max() == 0 if S.nnz else True
        assert np.all(S.diagonal() == 0)
        q = layer.completeness
        assert np.all((q >= 0) & (q <= 1))
        feats = layer.features
        assert np.all(np.isfinite(feats)) and feats.dtype == np.float32
        if level == 0:
            np.testing.assert_allclose(q, 0.5)
            assert feats.shape[1] == 180
        else:
            assert feats.shape[1] == 360
            assert np.all((feats > 0) & (feats <= 30.0))
            # q counts the beams of r; a node without any return has q = 0 and
            # max_range everywhere.
            n_hits = np.isfinite(layer.ranges).sum(axis=1)
            np.testing.assert_allclose(q, n_hits / 360)
            empty = n_hits == 0
            assert np.all(feats[empty] == 30.0)
            # r-hat equals r wherever r has a return.
            hit = np.isfinite(layer.ranges)
            np.testing.assert_allclose(feats[hit], layer.ranges[hit], rtol=1e-5)


@settings(max_examples=40, deadline=None)
@given(graphs(max_nodes=12), st.floats(0, 2), st.floats(0, 2))
def test_adjacency_equals_eq7(g, alpha, beta):
    X = NodeTable.from_graphs([g])
    layer = (
        MultiLayerGVGTransformer(n_layers=1, alpha=alpha, beta=beta)
        .fit_transform(X)
        .layers[0]
    )
    S = layer.adjacency.toarray()
    expected = np.zeros_like(S)
    x = np.minimum(g.scans, 30.0) / 30.0
    for i, j in g.edges:
        d = max(np.linalg.norm(g.positions[i] - g.positions[j]), 0.05)
        dx = max(np.sum((x[i] - x[j]) ** 2), 1e-2)
        expected[i, j] = expected[j, i] = alpha / d + beta / dx
    np.testing.assert_allclose(S, expected, rtol=1e-6)


def test_graph_weights_guards_identical_nodes():
    S = graph_weights(2, [[0, 1]], np.zeros((2, 2)), np.ones((2, 5)))
    assert np.isfinite(S.toarray()).all()
    np.testing.assert_allclose(S[0, 1], (2 / 3) / 0.05 + (1 / 3) / 1e-2)


def test_paper_figure_2():
    # v1 joined to v2, v5 and v6; v2 to v3 and v4; v6 to v7 and v8 (0-based).
    edges = [[0, 1], [0, 4], [0, 5], [1, 2], [1, 3], [5, 6], [5, 7]]
    rng = np.random.default_rng(0)
    g = PlaceGraph(rng.uniform(0, 5, (8, 2)), edges, scans=rng.uniform(1, 5, (8, 180)))
    layered = MultiLayerGVGTransformer(n_layers=3).fit_transform(
        NodeTable.from_graphs([g])
    )
    l2, l3 = layered.layers[1], layered.layers[2]
    assert l2.node_index.tolist() == [0, 1, 5]  # {v1, v2, v6}
    # Tree children: v1 <- (v1, v5), v2 <- (v2, v3, v4), v6 <- (v6, v7, v8).
    assert layered.layers[0].parent.tolist() == [0, 1, 1, 1, 0, 2, 2, 2]
    assert l3.node_index.tolist() == [0]  # {v1}
    assert l2.parent.tolist() == [0, 0, 0]


def rectangle_room(width=8.0, height=5.0, res=0.05, wall=3):
    h, w = int(height / res) + 2 * wall, int(width / res) + 2 * wall
    occ = np.zeros((h, w), dtype=bool)
    occ[:wall], occ[-wall:], occ[:, :wall], occ[:, -wall:] = True, True, True, True
    origin = (-wall * res, -wall * res)
    return occ, origin


def analytic_rectangle_ranges(p, angles, width, height):
    c, s = np.cos(angles), np.sin(angles)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (width - p[0]) / c, np.where(c < 0, -p[0] / c, np.inf))
        ty = np.where(s > 0, (height - p[1]) / s, np.where(s < 0, -p[1] / s, np.inf))
    return np.minimum(tx, ty)


def test_fused_scan_matches_rectangular_room():
    occ, origin = rectangle_room()
    positions = np.array([[2.0, 2.5], [4.0, 2.5], [6.0, 2.5]])
    headings = np.array([np.pi, np.pi / 2, 0.0])  # facing different ways
    beams = np.deg2rad(np.arange(180) - 89.5)
    ranges = cast_rays(occ, 0.05, origin, positions, headings[:, None] + beams, 30.0)
    g = PlaceGraph(positions, [[0, 1], [1, 2]], headings=headings, scans=ranges)
    layered = MultiLayerGVGTransformer(n_layers=2).fit_transform(
        NodeTable.from_graphs([g])
    )
    mid = layered.layers[1]
    assert mid.node_index.tolist() == [1]
    assert mid.completeness[0] > 0.5
    r = mid.ranges[0]
    hit = np.isfinite(r)
    expected = analytic_rectangle_ranges(
        positions[1], np.deg2rad(np.arange(360))[hit], 8.0, 5.0
    )
    np.testing.assert_allclose(r[hit], expected, atol=2 * 0.05 * np.sqrt(2))


def test_single_node_and_edgeless_maps():
    rng = np.random.default_rng(1)
    lone = PlaceGraph([[0.0, 0.0]], [], scans=rng.uniform(1, 3, (1, 180)), name="a")
    free = PlaceGraph(
        rng.uniform(0, 9, (3, 2)), [], scans=rng.uniform(1, 3, (3, 180)), name="b"
    )
    layered = MultiLayerGVGTransformer(n_layers=3).fit_transform(
        NodeTable.from_graphs([lone, free])
    )
    assert [layer.n_nodes for layer in layered.layers] == [4, 4, 4]
    np.testing.assert_array_equal(layered.ancestors(2), np.arange(4))


def test_rows_in_any_order_keep_alignment():
    rng = np.random.default_rng(2)
    maps = [
        PlaceGraph(
            np.cumsum(rng.uniform(0.3, 0.6, (6, 2)), 0),
            [[k, k + 1] for k in range(5)],
            scans=rng.uniform(1, 3, (6, 180)),
            labels=rng.integers(1, 4, 6),
            name=f"m{k}",
        )
        for k in range(2)
    ]
    X = NodeTable.from_graphs(maps)
    perm = rng.permutation(len(X))
    Xp = X[perm]
    trans = MultiLayerGVGTransformer(n_layers=3)
    ref, got = trans.fit_transform(X), trans.fit_transform(Xp)
    np.testing.assert_array_equal(got.features(0), ref.features(0)[perm])
    for level in range(3):
        # The ancestor of every row is the same layer-1 node, whatever the order.
        a_ref = ref.layers[level].node_index[ref.ancestors(level)][perm]
        a_got = perm[got.layers[level].node_index[got.ancestors(level)]]
        np.testing.assert_array_equal(a_got, a_ref)
    np.testing.assert_array_equal(got.layer_labels(Xp.labels, 0), Xp.labels)


@settings(max_examples=30, deadline=None)
@given(
    st.lists(graphs(max_nodes=10), min_size=1, max_size=3),
    st.integers(1, 3),
    st.integers(0, 2**32 - 1),
    st.sampled_from([None, 2.0]),
)
def test_joined_layers_are_each_maps_layers_in_row_order(
    maps, n_layers, seed, map_scale
):
    """The table's layers are every map's own layers, joined: layer 0 in the
    table's row order (any permutation), the layers above map after map; with
    ``map_scale``, each map scaled by its own factor."""
    table = NodeTable.from_graphs(maps)
    perm = np.random.default_rng(seed).permutation(len(table))
    X = table[perm]
    trans = MultiLayerGVGTransformer(n_layers=n_layers, map_scale=map_scale)
    got = trans.fit_transform(X)
    # The table's maps (sub-graphs in the table's node order) one by one.
    own = [trans.fit_transform(NodeTable.from_graphs([g])) for g in X.graphs]
    # Row of the table of each map's node, in the maps' concatenation order.
    offsets = np.cumsum([0] + [g.n_nodes for g in X.graphs])
    row_of = np.empty(len(X), dtype=np.int64)
    row_of[X._row_pos] = np.arange(len(X))
    for level in range(n_layers):
        layer = got.layers[level]
        parts = [o.layers[level] for o in own]
        starts = np.cumsum([0] + [p.n_nodes for p in parts])
        dest = np.concatenate(
            [
                row_of[o + np.arange(p.n_nodes)]
                if level == 0
                else s + np.arange(p.n_nodes)
                for p, o, s in zip(parts, offsets, starts)
            ]
        )
        for key in ("features", "ranges", "angles", "completeness", "positions"):
            joined = np.concatenate([getattr(p, key) for p in parts])
            np.testing.assert_array_equal(getattr(layer, key)[dest], joined, key)
        # Node index: the table row of each node's layer-1 node.
        np.testing.assert_array_equal(
            layer.node_index[dest],
            np.concatenate([row_of[o + p.node_index] for p, o in zip(parts, offsets)]),
        )
        if level + 1 < n_layers:
            up = np.cumsum([0] + [o.layers[level + 1].n_nodes for o in own])
            np.testing.assert_array_equal(
                layer.parent[dest],
                np.concatenate([p.parent + u for p, u in zip(parts, up)]),
            )
        else:
            assert layer.parent is None
        # The same weighted edges, between the same nodes.
        expected = np.zeros((layer.n_nodes, layer.n_nodes))
        for p, lo in zip(parts, starts):
            idx = dest[lo : lo + p.n_nodes]
            expected[np.ix_(idx, idx)] = p.adjacency.toarray()
        np.testing.assert_array_equal(layer.adjacency.toarray(), expected)


def test_layer_ranges_are_held_as_bits_and_made_on_first_access():
    features = np.array([[1, 2, 30, 5], [3, 30, 4, 30]], dtype=np.float32)
    ranges = np.where(features == 30, np.inf, features).astype(np.float32)
    ranges[1, 3] = 30.0  # a return at exactly the sensor's range

    def layer(ranges):
        return Layer(
            features=features,
            adjacency=None,
            completeness=np.ones(2),
            node_index=np.arange(2),
            parent=None,
            positions=np.zeros((2, 2)),
            edges=np.empty((0, 2), dtype=np.int64),
            ranges=ranges,
            angles=features,
        )

    compact = layer(ranges)
    assert compact._ranges is None and compact._no_return.nbytes == 2
    out = compact.ranges
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, ranges)
    assert compact.ranges is out  # made once
    # A finite range that is not its feature cannot be rebuilt: kept as given.
    other = ranges.copy()
    other[0, 0] = 1.5
    assert layer(other).ranges is other
    float64 = ranges.astype(np.float64)
    assert layer(float64).ranges is float64
    # The transformer's layers are all held compactly.
    from sklearn_gvgplace.datasets import make_office_building

    X = NodeTable.from_graphs([make_office_building(scale=0.3, random_state=0)])
    layered = MultiLayerGVGTransformer(n_layers=3).fit_transform(X)
    assert all(level._ranges is None for level in layered.layers)


def test_bad_input_and_api():
    with pytest.raises(ValueError, match="expects a NodeTable"):
        MultiLayerGVGTransformer().fit(np.ones((3, 180)))
    g = PlaceGraph([[0, 0]], [], scans=np.ones((1, 180)))
    with pytest.raises(ValueError, match="n_layers"):
        MultiLayerGVGTransformer(n_layers=0).fit(NodeTable.from_graphs([g]))
    trans = MultiLayerGVGTransformer(n_layers=2, n_jobs=2)
    assert clone(trans).get_params() == trans.get_params()
    # The output is no array: set_output is not offered and a global pandas
    # output configuration leaves it alone.
    assert not hasattr(trans, "set_output")
    with config_context(transform_output="pandas"):
        out = Pipeline([("gvg", trans)]).fit_transform(NodeTable.from_graphs([g]))
    assert isinstance(out, LayeredGraph)
    assert trans.__sklearn_tags__().requires_fit is False


def test_parallel_maps_equal_serial():
    from sklearn_gvgplace.datasets import make_office_building

    X = NodeTable.from_graphs(
        [make_office_building(scale=0.3, random_state=s) for s in range(3)]
    )
    serial = MultiLayerGVGTransformer(n_layers=3).fit_transform(X)
    parallel = MultiLayerGVGTransformer(n_layers=3, n_jobs=2).fit_transform(X)
    for a, b in zip(serial.layers, parallel.layers):
        np.testing.assert_array_equal(a.features, b.features)
        np.testing.assert_array_equal(a.completeness, b.completeness)
        np.testing.assert_array_equal(a.node_index, b.node_index)
        assert (a.adjacency != b.adjacency).nnz == 0


@settings(max_examples=60, deadline=None)
@given(graphs(max_nodes=20), st.floats(0.1, 3.0))
def test_radius_neighbourhoods_are_bounded_shortest_paths(g, radius):
    from scipy.sparse.csgraph import shortest_path

    from sklearn_gvgplace.multilayer import neighbor_lists

    n, edges, pos = g.n_nodes, g.edges, g.positions
    indptr, indices = neighbor_lists(n, edges, positions=pos, radius=radius)
    direct_ptr, direct = neighbor_lists(n, edges)
    lengths = np.linalg.norm(pos[edges[:, 0]] - pos[edges[:, 1]], axis=1)
    dense = np.zeros((n, n))
    dense[edges[:, 0], edges[:, 1]] = lengths
    geodesic = shortest_path(dense, directed=False)
    for i in range(n):
        got = indices[indptr[i] : indptr[i + 1]]
        assert np.all(np.diff(got) > 0), "sorted, no duplicates"
        within = set(np.flatnonzero(geodesic[i] <= radius).tolist()) - {i}
        # The neighbours always, and exactly the nodes within the radius besides.
        assert set(got.tolist()) == within | set(
            direct[direct_ptr[i] : direct_ptr[i + 1]]
        )


def test_fusion_radius_widens_the_receptive_field():
    from sklearn_gvgplace.datasets import make_office_building

    X = NodeTable.from_graphs([make_office_building(scale=0.4, random_state=0)])
    paper = MultiLayerGVGTransformer(n_layers=3).fit_transform(X)
    # A radius shorter than every edge fuses the neighbours only: the paper's.
    tiny = MultiLayerGVGTransformer(n_layers=3, fusion_radius=1e-3).fit_transform(X)
    wide = MultiLayerGVGTransformer(n_layers=3, fusion_radius=[1.0, 3.0])
    wide = wide.fit_transform(X)
    for level in range(3):
        np.testing.assert_array_equal(tiny.features(level), paper.features(level))
        # The node sets and the confidence trees do not depend on the radius.
        np.testing.assert_array_equal(
            wide.layers[level].node_index, paper.layers[level].node_index
        )
    for level in (1, 2):
        # More scans in each local grid: more of every virtual scan hits.
        assert wide.completeness(level).mean() > paper.completeness(level).mean()
        assert np.all(np.isfinite(wide.features(level)))


@pytest.mark.parametrize("n_layers", [1, 2, 4])
def test_growing_fusion_radius_is_one_metre_more_per_layer(n_layers):
    from sklearn_gvgplace.datasets import make_office_building

    X = NodeTable.from_graphs([make_office_building(scale=0.4, random_state=0)])
    growing = MultiLayerGVGTransformer(n_layers=n_layers, fusion_radius="growing")
    radii = [float(k) for k in range(1, n_layers)] or None
    explicit = MultiLayerGVGTransformer(n_layers=n_layers, fusion_radius=radii)
    a, b = growing.fit_transform(X), explicit.fit_transform(X)
    for level in range(n_layers):
        np.testing.assert_array_equal(a.features(level), b.features(level))
        np.testing.assert_array_equal(a.completeness(level), b.completeness(level))
    if n_layers > 1:
        paper = MultiLayerGVGTransformer(n_layers=n_layers).fit_transform(X)
        assert not np.array_equal(a.features(1), paper.features(1))


def _scaled_map(g, k):
    """The same map k times as large: positions and ranges times k."""
    return PlaceGraph(g.positions * k, g.edges, scans=g.scans * k, headings=g.headings)


@settings(max_examples=40, deadline=None)
@given(graphs(max_nodes=12), st.floats(0.3, 3.0), st.floats(0.5, 4.0))
def test_map_scale_reads_every_map_at_the_same_scale(g, k, reference):
    """Layer 1 of a map and of the same map k times as large are equal under
    ``map_scale``; each map's typical range becomes the reference; beams
    without a return still read ``max_range``; the graph weights stay those
    of the map in metres; ratios of ranges within the map are kept."""
    trans = MultiLayerGVGTransformer(n_layers=2, map_scale=reference)
    small = trans.fit_transform(NodeTable.from_graphs([g]))
    large = trans.fit_transform(NodeTable.from_graphs([_scaled_map(g, k)]))
    metres = MultiLayerGVGTransformer(n_layers=2).fit_transform(
        NodeTable.from_graphs([g])
    )
    # The random scans return at most 8 m: with a reference of 4 m, no
    # return is scaled past max_range here.
    np.testing.assert_allclose(
        large.features(0), small.features(0), rtol=1e-5, atol=1e-5
    )
    ranges = small.layers[0].ranges
    no_return = ~np.isfinite(g.scans)
    np.testing.assert_array_equal(np.isinf(ranges), no_return)
    np.testing.assert_array_equal(small.features(0)[no_return], trans.max_range)
    seen = ~no_return.all(axis=1)
    typical = np.median(np.nanmedian(np.where(no_return, np.nan, ranges)[seen], axis=1))
    np.testing.assert_allclose(typical, reference, rtol=1e-5)
    factor = reference / np.median(
        np.nanmedian(np.where(no_return, np.nan, g.scans)[seen], axis=1)
    )
    np.testing.assert_allclose(
        ranges[~no_return], g.scans[~no_return] * factor, rtol=1e-5
    )
    # Above layer 1: the fusion is in metres, its ranges scaled after it.
    above = metres.layers[1].ranges
    np.testing.assert_array_equal(np.isinf(small.layers[1].ranges), np.isinf(above))
    hit = np.isfinite(above)
    np.testing.assert_allclose(
        small.layers[1].ranges[hit], above[hit] * factor, rtol=1e-5
    )
    for level in (0, 1):
        np.testing.assert_array_equal(
            small.layers[level].adjacency.toarray(),
            metres.layers[level].adjacency.toarray(),
        )


def test_map_scale_turns_returns_beyond_max_range_into_no_return():
    scans = np.array([[1.0, 2.0, 3.0, 20.0, np.inf]] * 3)
    g = PlaceGraph(
        [[0, 0], [1, 0], [2, 0]],
        [[0, 1], [1, 2]],
        scans=scans,
        beam_angles=np.linspace(-1, 1, 5),
    )
    # The typical range is 2.5 m (median of 1, 2, 3, 20): times 4 at 10 m.
    out = MultiLayerGVGTransformer(n_layers=1, map_scale=10.0, max_range=30.0)
    layer = out.fit_transform(NodeTable.from_graphs([g])).layers[0]
    np.testing.assert_allclose(layer.features[0], [4, 8, 12, 30, 30])
    np.testing.assert_array_equal(layer.ranges[0], [4, 8, 12, np.inf, np.inf])
    with pytest.raises(ValueError, match="map_scale"):
        MultiLayerGVGTransformer(map_scale=0.0).fit(NodeTable.from_graphs([g]))


@pytest.mark.parametrize(
    "radius, match",
    [
        ([1.0], "one positive finite radius per coarsening step"),
        ([1.0, -2.0], "positive"),
        ([1.0, np.inf], "finite"),
        ([[1.0, 2.0]], "per coarsening step"),
    ],
)
def test_fusion_radius_is_validated(radius, match):
    g = PlaceGraph([[0, 0]], [], scans=np.ones((1, 180)))
    with pytest.raises(ValueError, match=match):
        MultiLayerGVGTransformer(n_layers=3, fusion_radius=radius).fit(
            NodeTable.from_graphs([g])
        )
    with pytest.raises(ValueError, match="fusion_radius"):
        MultiLayerGVGTransformer(fusion_radius=0.0).fit(NodeTable.from_graphs([g]))
    with pytest.raises(ValueError, match="fusion_radius"):
        MultiLayerGVGTransformer(fusion_radius="grow").fit(NodeTable.from_graphs([g]))


def test_shared_angles_equal_per_node_angles_and_layers_are_float32():
    from sklearn_gvgplace.datasets import make_office_building
    from sklearn_gvgplace.multilayer import fuse_virtual_scans, neighbor_lists

    g = make_office_building(scale=0.4, random_state=1)
    layered = MultiLayerGVGTransformer(n_layers=2).fit_transform(
        NodeTable.from_graphs([g])
    )
    top = layered.layers[1]
    ranges = top.ranges.astype(np.float64)
    angles = 2 * np.pi * np.arange(360) / 360
    indptr, indices = neighbor_lists(top.n_nodes, top.edges)
    kwargs = dict(free_on_no_return=False, n_virtual_beams=90)
    centers = np.arange(top.n_nodes)
    shared = fuse_virtual_scans(
        top.positions, ranges, angles, centers, indptr, indices, **kwargs
    )
    per_node = fuse_virtual_scans(
        top.positions,
        ranges,
        np.tile(angles, (top.n_nodes, 1)),
        centers,
        indptr,
        indices,
        **kwargs,
    )
    np.testing.assert_array_equal(shared, per_node)
    for layer in layered.layers:
        # Stored in float32 (half the memory); the weights come from float64.
        assert layer.features.dtype == layer.ranges.dtype == np.float32
        assert layer.angles.dtype == np.float32
        assert layer.adjacency.dtype == np.float64
    # Above layer 1, one row of angles is shared by every node.
    assert top.angles.strides[0] == 0


@pytest.mark.parametrize("resolution", [0.05, 0.1])
def test_a_return_inside_a_nodes_own_cell_does_not_blind_its_virtual_scan(resolution):
    # Regression (a CI draw of test_layered_graph_invariants): a virtual scan
    # whose only return lies closer than a cell marked the node's own cell
    # occupied, and every beam of the next layer's scan had range 0.
    from sklearn_gvgplace.multilayer import fuse_virtual_scans, neighbor_lists

    positions = np.array([[0.0, 0.0], [1.0, 0.0]])
    angles = np.linspace(-np.pi, np.pi, 8, endpoint=False)
    ranges = np.full((2, 8), 2.0)
    ranges[1] = np.inf
    ranges[1, 7] = 0.3 * resolution
    indptr, indices = neighbor_lists(2, np.array([[0, 1]]))
    virtual = fuse_virtual_scans(
        positions,
        ranges,
        angles,
        [0, 1],
        indptr,
        indices,
        free_on_no_return=False,
        resolution=resolution,
        n_virtual_beams=36,
    )
    assert np.all(virtual > 0)
    # Node 0 sees its own returns at 2 m (and node 1's cell is no wall for it).
    assert virtual[0][np.isfinite(virtual[0])].min() > 1.0
    # Node 1 still sees node 0's returns.
    assert np.isfinite(virtual[1]).any()


@pytest.mark.parametrize("origin", [(0.0, 0.0), (0.025, 0.0), (0.0125, 0.0375)])
def test_virtual_scans_from_a_cell_boundary_are_positive(origin):
    # A node on a cell edge or corner of its local grid whose every return is
    # closer than a cell: no beam may start blocked.
    from sklearn_gvgplace.multilayer import fuse_virtual_scans

    angles = 2 * np.pi * np.arange(720) / 720
    ranges = np.full((1, 720), 0.004)
    virtual = fuse_virtual_scans(
        np.array([origin]),
        ranges,
        angles,
        [0],
        np.array([0, 0]),
        np.array([], dtype=np.int64),
        free_on_no_return=False,
        resolution=0.025,
        n_virtual_beams=360,
    )
    assert np.all(virtual > 0)
