"""MultiLayerGVGTransformer: the paper's multi-layer inputs (Section III-A)."""

import functools
from numbers import Integral, Real

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, _fit_context
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_is_fitted

from .._graph import NodeTable
from ..gvg import (
    ROOM_SHAPE_FEATURES,
    ROOM_TOPOLOGY_FEATURES,
    node_doorways,
    node_rooms,
)
from ..gvg._rooms import _room_shapes, _room_topology, _segment_rooms
from ..utils import symmetric_csr
from ..utils._parallel import parallel_starmap
from ..utils._sensor import DEFAULT_MAX_RANGE, P_HIT, P_MISS
from ._hierarchy import coarsen_graph, neighbor_lists
from ._virtual_scan import fuse_virtual_scans

__all__ = ["Layer", "LayeredGraph", "MultiLayerGVGTransformer", "graph_weights"]


class Layer:
    """One layer of a :class:`LayeredGraph` (all arrays indexed by layer node).

    Parameters
    ----------
    features, adjacency, completeness, node_index, parent, positions, edges, \
ranges, angles
        The attributes below, in this order.

    Attributes
    ----------
    features : ndarray of shape (n_nodes, n_features), float32
        Classifier inputs in metres: the raw ranges (no return = ``max_range``)
        at layer 1, the interpolated 360-value scans r-hat above.
    adjacency : scipy.sparse.csr_matrix of shape (n_nodes, n_nodes)
        The weights s_ij of eq. 7 on the layer's edges.
    completeness : ndarray of shape (n_nodes,)
        q of eq. 1 (0.5 at layer 1).
    node_index : ndarray of shape (n_nodes,)
        The layer-1 row each node is.
    parent : ndarray of shape (n_nodes,) or None
        Index of each node's parent in the next layer (None at the top).
    positions : ndarray of shape (n_nodes, 2)
        Node positions in metres.
    edges : ndarray of shape (n_edges, 2)
        The layer's edges.
    ranges : ndarray of shape (n_nodes, n_beams)
        The scans r the next layer is built from (``inf`` = no return). The
        transformer's layers hold them as their features plus one bit a beam
        for "no return" (a return's range is its feature, at every layer),
        and make the array on first access: a classifier, which reads the
        features only, never pays 4 bytes a beam and node for them.
    angles : ndarray of shape (n_nodes, n_beams), float32
        Absolute beam angles of ``ranges`` (above layer 1, one row shared by
        every node, as a broadcast view). The transform computes in float64
        and stores ranges and angles in float32, so the layers take half the
        memory.
    """

    def __init__(
        self,
        features,
        adjacency,
        completeness,
        node_index,
        parent,
        positions,
        edges,
        ranges,
        angles,
    ):
        self.features = features
        self.adjacency = adjacency
        self.completeness = completeness
        self.node_index = node_index
        self.parent = parent
        self.positions = positions
        self.edges = edges
        self.angles = angles
        self._ranges, self._no_return = ranges, None
        if ranges is not features:
            self._no_return = _no_return_bits(features, ranges)
            if self._no_return is not None:
                self._ranges = None

    @property
    def ranges(self):
        if self._ranges is None:
            n_beams = self.features.shape[1]
            no_return = np.unpackbits(self._no_return, axis=1, count=n_beams)
            self._ranges = np.where(no_return.view(bool), np.inf, self.features)
            self._ranges = self._ranges.astype(self.features.dtype, copy=False)
            self._no_return = None
        return self._ranges

    @property
    def n_nodes(self):
        return self.features.shape[0]

    def __repr__(self):
        return (
            f"Layer(n_nodes={self.n_nodes}, n_features={self.features.shape[1]}, "
            f"n_edges={len(self.edges)})"
        )


def _no_return_bits(features, ranges, chunk=4096):
    """The beams without a return, one bit each (``np.packbits`` by row), when
    ``ranges`` is exactly ``features`` where finite and ``+inf`` elsewhere;
    else None. A chunk of rows at a time: no full-size temporaries."""
    if not (
        isinstance(features, np.ndarray)
        and isinstance(ranges, np.ndarray)
        and features.shape == ranges.shape
        and features.dtype == ranges.dtype
        and features.ndim == 2
        and features.dtype.kind == "f"
    ):
        return None
    n, n_beams = ranges.shape
    bits = np.empty((n, (n_beams + 7) // 8), dtype=np.uint8)
    for start in range(0, n, chunk):
        rows = slice(start, start + chunk)
        r, f = ranges[rows], features[rows]
        no_return = r == np.inf
        if not np.all(no_return | (r == f)):
            return None
        bits[rows] = np.packbits(no_return, axis=1)
    return bits


def _median_returns(scans, max_range):
    """Each scan's median return (a range at most ``max_range``); NaN for a
    scan without any."""
    scans = np.asarray(scans, dtype=np.float64)
    returns = np.where(scans <= float(max_range), scans, np.nan)
    seen = ~np.all(np.isnan(returns), axis=1)
    medians = np.full(scans.shape[0], np.nan)
    medians[seen] = np.nanmedian(returns[seen], axis=1)
    return medians


class LayeredGraph:
    """The output of :class:`MultiLayerGVGTransformer`: L layers over the same rows.

    Layer 0 is the paper's layer 1: its rows are the rows of the input
    :class:`~sklearn_gvgplace.NodeTable`, in the same order. Layers are counted
    from 0 here, as Python does.

    Parameters
    ----------
    layers : list of Layer
        Bottom layer first.
    map_ids : ndarray of shape (n_rows,)
        Map of each layer-0 row.
    rooms : ndarray of shape (n_rows,) or callable, default=None
        Room of each layer-0 row, numbered across all maps (two rows share a
        number when they are in the same room of the same map); -1 for a row
        in no room. None when the rooms were not asked for
        (``MultiLayerGVGTransformer(room_door_width=None)``). A callable
        that returns them is called when ``rooms`` is first read, so that a
        fit that does not need them (no ``room_shape``) does not segment its
        maps.
    door_rooms : ndarray of shape (n_rows, n_door_rooms) or callable, default=None
        The rooms (numbered as ``rooms``) that meet in the narrow passage a
        layer-0 row stands in, padded with -1; a row of -1 for a row in no
        such passage (:func:`~sklearn_gvgplace.gvg.node_doorways`). None or
        a callable, as ``rooms``.
    room_shapes : ndarray of shape (n_rooms, 6) or callable, default=None
        Shape features of every room (:func:`~sklearn_gvgplace.gvg.room_shapes`),
        row ``r`` for room number ``r`` of ``rooms``. None or a callable, as
        ``rooms``.
    room_topology : ndarray of shape (n_rooms, 3) or callable, default=None
        Where every room lies among the rooms it touches
        (:func:`~sklearn_gvgplace.gvg.room_topology`), row ``r`` for room
        number ``r`` of ``rooms``; None unless asked for
        (``MultiLayerGVGTransformer(room_topology=True)``), or a callable, as
        ``rooms``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable, PlaceGraph
    >>> rng = np.random.default_rng(0)
    >>> g = PlaceGraph([[0, 0], [1, 0], [2, 0], [3, 0]], [[0, 1], [1, 2], [2, 3]],
    ...                scans=rng.uniform(1, 3, (4, 180)))
    >>> layered = MultiLayerGVGTransformer(n_layers=3).fit_transform(
    ...     NodeTable.from_graphs([g]))
    >>> [layer.n_nodes for layer in layered.layers]
    [4, 2, 1]
    >>> layered.ancestors(2).tolist()
    [0, 0, 0, 0]
    """

    def __init__(
        self,
        layers,
        map_ids,
        rooms=None,
        door_rooms=None,
        room_shapes=None,
        room_topology=None,
    ):
        self.layers = list(layers)
        self.map_ids = np.asarray(map_ids)
        self._rooms = rooms
        self._door_rooms = door_rooms
        self._room_shapes = room_shapes
        self._room_topology = room_topology

    def _read(self, name, dtype):
        """The array stored as ``_<name>``, made (once) if a callable stands in
        for it; None stays None."""
        value = getattr(self, f"_{name}")
        if callable(value):
            value = value()
        if value is not None:
            value = np.asarray(value, dtype=dtype)
        setattr(self, f"_{name}", value)
        return value

    @property
    def rooms(self):
        """Room of each layer-0 row (-1: none), or None; see Parameters."""
        return self._read("rooms", np.int64)

    @property
    def door_rooms(self):
        """Rooms meeting at each layer-0 row (-1: padding), or None; see
        Parameters."""
        return self._read("door_rooms", np.int64)

    @property
    def room_shapes(self):
        """Shape features of every room (row r: room r), or None; see
        Parameters."""
        return self._read("room_shapes", np.float64)

    @property
    def room_topology(self):
        """Where every room lies among the rooms it touches (row r: room r),
        or None; see Parameters."""
        return self._read("room_topology", np.float64)

    @property
    def n_layers(self):
        return len(self.layers)

    def __len__(self):
        return self.layers[0].n_nodes

    @property
    def shape(self):
        return (len(self),)

    def features(self, layer):
        return self.layers[layer].features

    def adjacency(self, layer):
        return self.layers[layer].adjacency

    def completeness(self, layer):
        return self.layers[layer].completeness

    def parents(self):
        """``parents[l][i]``: index in layer l+1 of the parent of node i of layer l."""
        return [layer.parent for layer in self.layers[:-1]]

    def ancestors(self, layer):
        """Index in ``layer`` of the ancestor of every layer-0 row, shape (n_rows,)."""
        self._check_layer(layer)
        index = np.arange(len(self))
        for lower in self.layers[:layer]:
            index = lower.parent[index]
        return index

    def layer_labels(self, y, layer):
        """Labels of the nodes of ``layer`` from the layer-0 labels ``y``.

        A node of a higher layer is a layer-0 node (the paper keeps nodes, it does
        not merge them), so it takes that node's label.
        """
        self._check_layer(layer)
        y = np.asarray(y)
        if y.shape[:1] != (len(self),):
            raise ValueError(
                f"y has {y.shape[:1]} values; the layered graph has {len(self)} rows."
            )
        return y[self.layers[layer].node_index]

    def spread_down(self, values, layer):
        """Values of the nodes of ``layer`` given to every layer-0 row below them."""
        return np.asarray(values)[self.ancestors(layer)]

    def _check_layer(self, layer):
        if not (isinstance(layer, Integral) and 0 <= layer < self.n_layers):
            raise ValueError(
                f"layer must be an integer in [0, {self.n_layers}), got {layer!r}."
            )

    def __repr__(self):
        sizes = [layer.n_nodes for layer in self.layers]
        return f"LayeredGraph(n_layers={self.n_layers}, nodes per layer={sizes})"


def graph_weights(
    n_nodes,
    edges,
    positions,
    features,
    *,
    alpha=2 / 3,
    beta=1 / 3,
    feature_scale=30.0,
    min_distance=0.05,
    min_feature_distance=1e-2,
):
    """The adjacency weights of the paper's eq. 7 on a graph's edges.

    ``s_ij = alpha / d_ij + beta / ||x_i - x_j||^2`` with ``d_ij`` the distance
    between the node positions in metres and ``x = features / feature_scale``:
    the ranges scaled by the maximum range, as the classifier sees them, so the
    two terms have comparable magnitudes. Guards: ``d_ij`` is floored at
    ``min_distance`` (two nodes at the same place) and ``||x_i - x_j||^2`` at
    ``min_feature_distance`` (identical scans), so no weight is infinite.

    Returns
    -------
    S : scipy.sparse.csr_matrix of shape (n_nodes, n_nodes)
        Symmetric, zero diagonal, nonzero only on the edges.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace.multilayer import graph_weights
    >>> S = graph_weights(2, [[0, 1]], np.array([[0., 0.], [2., 0.]]),
    ...                   np.array([[3.0], [6.0]]), feature_scale=3.0)
    >>> print(round(S[0, 1], 4), round(S[1, 0], 4), S[0, 0])
    0.6667 0.6667 0.0
    """
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    s = _edge_weights(
        edges,
        positions,
        features,
        alpha=alpha,
        beta=beta,
        feature_scale=feature_scale,
        min_distance=min_distance,
        min_feature_distance=min_feature_distance,
    )
    return symmetric_csr(n_nodes, edges[:, 0], edges[:, 1], s)


#: Edges per block of eq. 7's feature differences, so the temporaries stay
#: small on a big map.
_EDGE_BLOCK = 8192

# Rooms kept per node in a doorway (node_doorways' max_rooms).
_DOOR_ROOMS = 4


def _edge_weights(
    edges,
    positions,
    features,
    *,
    alpha,
    beta,
    feature_scale,
    min_distance,
    min_feature_distance,
):
    """The s_ij of eq. 7, one per edge (float64)."""
    i, j = edges[:, 0], edges[:, 1]
    d = np.linalg.norm(positions[i] - positions[j], axis=1)
    dx = np.empty(edges.shape[0])
    for start in range(0, edges.shape[0], _EDGE_BLOCK):
        block = slice(start, start + _EDGE_BLOCK)
        x_i = np.asarray(features[i[block]], dtype=np.float64) / feature_scale
        x_j = np.asarray(features[j[block]], dtype=np.float64) / feature_scale
        dx[block] = np.einsum("ij,ij->i", x_i - x_j, x_i - x_j)
    return alpha / np.maximum(d, min_distance) + beta / np.maximum(
        dx, min_feature_distance
    )


def _interpolate_circular(virtual, max_range):
    """r-hat: missing beams filled by circular linear interpolation of the hits."""
    n, k = virtual.shape
    angles = np.arange(k, dtype=np.float64)
    out = np.full((n, k), max_range, dtype=np.float64)
    hit = np.isfinite(virtual)
    for row in np.flatnonzero(hit.any(axis=1)):
        h = hit[row]
        out[row] = np.interp(angles, angles[h], virtual[row, h], period=k)
    return np.minimum(out, max_range)


# auto_wrap_output_keys=None: set_output cannot turn a LayeredGraph into a frame.
class MultiLayerGVGTransformer(
    TransformerMixin, BaseEstimator, auto_wrap_output_keys=None
):
    """Multi-layer inputs from hierarchical GVGs (Liao et al. 2016, Section III-A).

    Layer 1 holds the nodes of the input :class:`~sklearn_gvgplace.NodeTable`
    with their own 180-degree scans (completeness q = 0.5). Layer l+1 is built
    from layer l by the paper's Algorithm 1: a node with more than one neighbour
    is kept, an end-node is removed and becomes a child of its neighbour in the
    confidence tree; components that would vanish keep a representative. A kept
    node's data is fused from its own scan and those of all its layer-l
    neighbours: they are inserted by their poses into a local log-odds occupancy
    grid (Thrun et al., Probabilistic Robotics, ch. 9), from which a virtual
    360-degree scan is ray-cast at the node with the same exact traversal that
    simulates the scans. The beams that hit an occupied cell form r (what the
    next layer is built from); their share of the whole is the completeness q
    (eq. 1); r interpolated circularly over the missing angles gives the
    features r-hat. Each layer's adjacency carries the weights of eq. 7.

    The transformer learns nothing: ``fit`` only validates.

    Parameters
    ----------
    n_layers : int, default=3
        Number of layers L (the paper uses 3).
    n_virtual_beams : int, default=360
        Beams of the virtual scans of layers 2..L, 1 degree apart by default.
    grid_resolution : float, default=0.05
        Cell size in metres of the local occupancy grids.
    max_range : float, default=30.0
        Maximum range of the sensor in metres; layer-1 beams without return get
        this value as a feature, and virtual rays go this far.
    alpha, beta : float, default=2/3 and 1/3
        Weights of eq. 7 (the paper's values).
    min_distance : float, default=0.05
        Floor of the node distance d_ij in eq. 7, in metres.
    min_feature_distance : float, default=1e-2
        Floor of the squared input distance in eq. 7 (inputs scaled by
        ``max_range``).
    p_hit, p_miss : float, default=0.7 and 0.4
        Inverse sensor model of the local grids.
    fusion_radius : float, array-like of shape (n_layers - 1,), "growing" \
            or None, default=None
        The layers' receptive field. With None (the paper), a node of layer
        l+1 fuses the scans of its layer-l neighbours. With a radius in
        metres, it also fuses every layer-l node within that distance along
        the layer's graph, so that a layer sees further than its neighbours on
        a densely sampled GVG (the real maps' nodes are 0.5-1 m apart); since
        layer l+1 fuses layer l's already fused scans, the reach of layer l is
        about the sum of the radii below it. One value per coarsening step, or
        one for all. ``"growing"``: the step that builds layer l+1 fuses
        within l metres (1 m for layer 2, 2 m for layer 3, ...; layer 3
        reaches about 3 m), for any ``n_layers``; the default of
        :func:`~sklearn_gvgplace.make_gvg_pipeline`.
    map_scale : float, default=None
        Scale-robust inputs. With None (the paper), every layer's ranges are
        in metres as measured. With a length s in metres, each map's ranges
        (every layer's, after the fusion, which stays in metres) are
        multiplied by s / m, where m is the median over the map's nodes of
        their own scan's median return: every map then reads as a building
        whose typical range is s, so a building with wider corridors and
        larger rooms than the training buildings is seen at their scale.
        Sizes within a map keep their ratios. Returns beyond ``max_range``
        after the scaling become beams without a return; the graph weights
        of eq. 7 are computed in metres, before it. The factor depends on
        the map alone, so a map is scaled the same in training and when it
        is labelled later.
    room_door_width : float, default=None
        The rooms of every map, for ``ConfidenceTreeFuser(room_vote=...)``.
        With None (the paper), none are computed. With a width in metres,
        each map's occupancy grid is split into rooms at the passages
        narrower than it (:func:`~sklearn_gvgplace.gvg.segment_rooms`) and
        the output's ``rooms`` gives each layer-1 node its room. The nodes
        of a map without a grid are in no room. The output's
        ``door_rooms`` gives, for the nodes in a narrow passage, the rooms
        that meet there (for ``ConfidenceTreeFuser(doorway_class=...)``).
    room_max_area : float, default=20.0
        ``max_room_area`` of :func:`~sklearn_gvgplace.gvg.segment_rooms`, in
        square metres.
    room_topology : bool, default=False
        With True, the output's ``room_topology`` gives where each room lies
        among the rooms it touches (:func:`~sklearn_gvgplace.gvg.room_topology`:
        how many it touches, its betweenness and the betweenness' rank within
        the map), for ``ConfidenceTreeFuser(room_topology=...)``. Unused when
        ``room_door_width`` is None.
    room_topology_min_area : float, default=0.0
        ``min_area`` of :func:`~sklearn_gvgplace.gvg.room_topology`, in square
        metres: regions smaller than this (the slivers furniture cuts off a
        room) count, for the topology only, as part of the neighbour they
        share the longest boundary with. 0 keeps every region.
    doorway_reach : float, default=0.5
        ``reach`` of :func:`~sklearn_gvgplace.gvg.node_doorways`: the radius
        in metres around a node in which the rooms meeting at it are
        looked for.
    doorway_max_clearance : float, default=0.7
        ``max_clearance`` of :func:`~sklearn_gvgplace.gvg.node_doorways`: a
        node is in a narrow passage when an obstacle is closer than this,
        in metres.
    n_jobs : int, default=None
        Maps are independent: they run in parallel threads (the numba kernels
        release the GIL). ``None`` means 1, -1 all cores.

    Attributes
    ----------
    n_layers_ : int
        The number of layers of the last fit, for introspection.

    See Also
    --------
    ConfidenceTreeFuser : classifies every layer and fuses the predictions.

    Examples
    --------
    >>> from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> X = NodeTable.from_graphs([make_office_building(scale=0.4, random_state=0)])
    >>> layered = MultiLayerGVGTransformer(n_layers=3).fit_transform(X)
    >>> layered.n_layers, len(layered) == len(X)
    (3, True)
    >>> layered.features(1).shape[1]
    360
    """

    _parameter_constraints = {
        "n_layers": [Interval(Integral, 1, None, closed="left")],
        "n_virtual_beams": [Interval(Integral, 4, None, closed="left")],
        "grid_resolution": [Interval(Real, 0, None, closed="neither")],
        "max_range": [Interval(Real, 0, None, closed="neither")],
        "alpha": [Interval(Real, 0, None, closed="left")],
        "beta": [Interval(Real, 0, None, closed="left")],
        "min_distance": [Interval(Real, 0, None, closed="neither")],
        "min_feature_distance": [Interval(Real, 0, None, closed="neither")],
        "p_hit": [Interval(Real, 0.5, 1, closed="neither")],
        "p_miss": [Interval(Real, 0, 0.5, closed="neither")],
        "fusion_radius": [
            Interval(Real, 0, None, closed="neither"),
            "array-like",
            StrOptions({"growing"}),
            None,
        ],
        "map_scale": [Interval(Real, 0, None, closed="neither"), None],
        "room_door_width": [Interval(Real, 0, None, closed="neither"), None],
        "room_max_area": [Interval(Real, 0, None, closed="neither")],
        "room_topology": ["boolean"],
        "room_topology_min_area": [Interval(Real, 0, None, closed="left")],
        "doorway_reach": [Interval(Real, 0, None, closed="neither")],
        "doorway_max_clearance": [Interval(Real, 0, None, closed="neither")],
        "n_jobs": [Integral, None],
    }

    def __init__(
        self,
        *,
        n_layers=3,
        n_virtual_beams=360,
        grid_resolution=0.05,
        max_range=DEFAULT_MAX_RANGE,
        alpha=2 / 3,
        beta=1 / 3,
        min_distance=0.05,
        min_feature_distance=1e-2,
        p_hit=P_HIT,
        p_miss=P_MISS,
        fusion_radius=None,
        map_scale=None,
        room_door_width=None,
        room_max_area=20.0,
        room_topology=False,
        room_topology_min_area=0.0,
        doorway_reach=0.5,
        doorway_max_clearance=0.7,
        n_jobs=None,
    ):
        self.n_layers = n_layers
        self.n_virtual_beams = n_virtual_beams
        self.grid_resolution = grid_resolution
        self.max_range = max_range
        self.alpha = alpha
        self.beta = beta
        self.min_distance = min_distance
        self.min_feature_distance = min_feature_distance
        self.p_hit = p_hit
        self.p_miss = p_miss
        self.fusion_radius = fusion_radius
        self.map_scale = map_scale
        self.room_door_width = room_door_width
        self.room_max_area = room_max_area
        self.room_topology = room_topology
        self.room_topology_min_area = room_topology_min_area
        self.doorway_reach = doorway_reach
        self.doorway_max_clearance = doorway_max_clearance
        self.n_jobs = n_jobs

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        tags.input_tags.two_d_array = False
        tags.input_tags.allow_nan = False
        tags.target_tags.required = False
        tags.transformer_tags.preserves_dtype = []
        return tags

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Validate the parameters and ``X``; nothing is learnt.

        Parameters
        ----------
        X : NodeTable
            The layer-1 nodes.
        y : None
            Ignored.

        Returns
        -------
        self : object
        """
        self._check_table(X)
        self._fusion_radii()
        self.n_layers_ = self.n_layers
        return self

    def transform(self, X):
        """Build the layers.

        Parameters
        ----------
        X : NodeTable
            The layer-1 nodes, with their 180-degree scans.

        Returns
        -------
        layered : LayeredGraph
            Features, adjacency, completeness, node index and parents per layer.
        """
        check_is_fitted(self)
        self._check_table(X)
        n_jobs = 1 if self.n_jobs is None else self.n_jobs
        graphs = X.graphs
        # The topology of every layer first (cheap): it gives each map's
        # rows in the joined layers, so the arrays of a map, as it comes, are
        # copied into place and freed, and the maps' arrays are never all
        # held at once (nor left as holes in the heap between the joined ones).
        hierarchies = [self._hierarchy_of_map(g) for g in graphs]
        sizes = np.array(
            [
                [g.n_nodes] + [kept.size for kept, _, _ in h]
                for g, h in zip(graphs, hierarchies)
            ],
            dtype=np.int64,
        ).reshape(len(graphs), self.n_layers)
        starts = np.vstack(
            [np.zeros((1, self.n_layers), np.int64), np.cumsum(sizes, axis=0)]
        )
        # Layer-0 rows follow the table's row order (a permutation of the
        # concatenated maps); higher layers keep the maps' concatenation order.
        row_pos = X._row_pos
        row_of_pos = np.empty_like(row_pos)
        row_of_pos[row_pos] = np.arange(row_pos.size)
        n_beams = [graphs[0].scans.shape[1]] + [self.n_virtual_beams] * (
            self.n_layers - 1
        )
        joined = []
        for level in range(self.n_layers):
            n = int(starts[-1, level])
            joined.append(
                {
                    "features": np.empty((n, n_beams[level]), np.float32),
                    "ranges": np.empty((n, n_beams[level]), np.float32),
                    "angles": np.empty((n, n_beams[level]), np.float32)
                    if level == 0
                    else None,
                    "completeness": np.empty(n),
                    "positions": np.empty((n, 2)),
                    "node_index": np.empty(n, np.int64),
                    "parent": np.empty(n, np.int64)
                    if level < self.n_layers - 1
                    else None,
                    "edges": [],
                    "weights": [],
                }
            )
        per_map = parallel_starmap(
            self._layers_of_map,
            zip(graphs, hierarchies),
            n_jobs=n_jobs,
            prefer="threads",
            return_as="generator",
        )
        for m, levels in enumerate(per_map):
            for level, part in enumerate(levels):
                out = joined[level]
                lo = starts[m, level]
                local = np.arange(lo, lo + sizes[m, level])
                # Where the map's nodes go: their rows at layer 0, the
                # concatenation order above.
                dest = row_of_pos[local] if level == 0 else local
                for key in (
                    "features",
                    "ranges",
                    "angles",
                    "completeness",
                    "positions",
                ):
                    block = part.pop(key)
                    if out[key] is not None:
                        out[key][dest] = block
                out["node_index"][dest] = row_of_pos[part["node_index"] + starts[m, 0]]
                if out["parent"] is not None:
                    out["parent"][dest] = part["parent"] + starts[m, level + 1]
                edges = part["edges"].reshape(-1, 2) + lo
                out["edges"].append(row_of_pos[edges] if level == 0 else edges)
                out["weights"].append(part["weights"])
            del levels
        layers = []
        for out in joined:
            n = out["features"].shape[0]
            edges = np.concatenate(out["edges"]).reshape(-1, 2)
            angles = out["angles"]
            if angles is None:
                # Every node above layer 1 has the same beam angles: one row
                # as a view costs nothing, not 4 bytes a beam and node.
                angles = np.broadcast_to(
                    self._virtual_angles().astype(np.float32), out["ranges"].shape
                )
            layers.append(
                Layer(
                    features=out["features"],
                    adjacency=symmetric_csr(
                        n, edges[:, 0], edges[:, 1], np.concatenate(out["weights"])
                    ),
                    completeness=out["completeness"],
                    node_index=out["node_index"],
                    parent=out["parent"],
                    positions=out["positions"],
                    edges=edges,
                    ranges=out["ranges"],
                    angles=angles,
                )
            )
        if self.room_door_width is None:
            return LayeredGraph(layers, X.map_ids)
        # Rooms and doorways are computed together when either is first read.
        regions = functools.cache(functools.partial(self._regions, X, n_jobs))
        return LayeredGraph(
            layers,
            X.map_ids,
            rooms=lambda: regions()[0],
            door_rooms=lambda: regions()[1],
            room_shapes=lambda: regions()[2],
            room_topology=(lambda: regions()[3]) if self.room_topology else None,
        )

    def _map_regions(self, graph):
        """The rooms of a map's nodes, the rooms meeting at them and the
        shapes of the map's rooms."""
        # The segmentation's clearance map serves the shapes too.
        rooms, clearance = _segment_rooms(
            graph.grid,
            door_width=self.room_door_width,
            max_room_area=self.room_max_area,
        )
        doors = node_doorways(
            graph,
            rooms,
            reach=self.doorway_reach,
            max_clearance=self.doorway_max_clearance,
            max_rooms=_DOOR_ROOMS,
        )
        shapes = _room_shapes(rooms, clearance, graph.grid.resolution)
        topology = (
            _room_topology(
                rooms,
                resolution=graph.grid.resolution,
                min_area=self.room_topology_min_area,
            )
            if self.room_topology
            else None
        )
        return node_rooms(graph, rooms), doors, shapes, topology

    def _regions(self, X, n_jobs):
        """Each row's room and the rooms meeting at it, numbered across the
        maps (-1: none), and the shapes of the rooms in that numbering."""
        with_grid = [g for g in X.graphs if g.grid is not None]
        per_map = iter(
            parallel_starmap(
                self._map_regions,
                [(g,) for g in with_grid],
                n_jobs=n_jobs,
                prefer="threads",
            )
        )
        rooms, doors, shapes, topologies, offset = [], [], [], [], 0
        for g in X.graphs:
            if g.grid is None:
                # A map without a grid has no rooms (its rows keep their own
                # probabilities in the room vote) and no doorways.
                room = np.zeros(g.n_nodes, dtype=np.int64)
                door = np.zeros((g.n_nodes, _DOOR_ROOMS), dtype=np.int64)
                shape = np.zeros((0, len(ROOM_SHAPE_FEATURES)))
                topology = np.zeros((0, len(ROOM_TOPOLOGY_FEATURES)))
            else:
                room, door, shape, topology = next(per_map)
            # Room 0 of a map (no room) becomes -1; room k, number k - 1
            # after the previous maps' rooms.
            rooms.append(np.where(room > 0, room - 1 + offset, -1))
            doors.append(np.where(door > 0, door - 1 + offset, -1))
            shapes.append(shape)
            topologies.append(topology)
            offset += shape.shape[0]
        # Rows follow the table's order: entry row_pos[r] of the maps' nodes.
        return (
            np.concatenate(rooms)[X._row_pos],
            np.concatenate(doors)[X._row_pos],
            np.concatenate(shapes),
            np.concatenate(topologies) if self.room_topology else None,
        )

    def _check_table(self, X):
        if not isinstance(X, NodeTable):
            raise ValueError(
                "MultiLayerGVGTransformer expects a NodeTable (the layer-1 GVG nodes "
                f"with their scans and edges), got {type(X).__name__}. Build one with "
                "NodeTable.from_graphs(graphs)."
            )
        if len(X) == 0:
            raise ValueError("MultiLayerGVGTransformer got an empty NodeTable.")
        for g in X.graphs:
            if g.scans is None:
                raise ValueError(f"map {g.name!r} has no scans.")

    def _fusion_radii(self):
        """The radius of each coarsening step (None: the neighbours only)."""
        n_steps = self.n_layers - 1
        if self.fusion_radius is None:
            return [None] * n_steps
        if isinstance(self.fusion_radius, str):  # "growing", validated
            return [float(step) for step in range(1, n_steps + 1)]
        radii = np.asarray(self.fusion_radius, dtype=np.float64)
        if radii.ndim == 0:
            radii = np.full(n_steps, float(radii))
        if radii.shape != (n_steps,) or not np.all(np.isfinite(radii) & (radii > 0)):
            raise ValueError(
                "fusion_radius must be a positive number or one positive finite "
                f"radius per coarsening step ({n_steps} with n_layers="
                f"{self.n_layers}), got {self.fusion_radius!r}."
            )
        return [float(r) for r in radii]

    def _virtual_angles(self):
        """Angles of the virtual beams, evenly over 360 degrees from 0."""
        return 2 * np.pi * np.arange(self.n_virtual_beams) / self.n_virtual_beams

    def _hierarchy_of_map(self, graph):
        """``coarsen_graph``'s (kept, parent, next_edges) of each step."""
        steps = []
        n, edges = graph.n_nodes, graph.edges
        for _ in range(1, self.n_layers):
            kept, parent, edges = coarsen_graph(n, edges)
            steps.append((kept, parent, edges))
            n = kept.size
        return steps

    def _layers_of_map(self, graph, hierarchy):
        """Per-layer arrays of one map (indices local to the map), on the
        layers' topology ``hierarchy`` (from ``_hierarchy_of_map``)."""
        max_range = float(self.max_range)
        factor = self._map_scale_factor(graph)
        ranges = np.where(graph.scans <= max_range, graph.scans, np.inf)
        angles = graph.headings[:, None] + graph.beam_angles[None, :]
        level = {
            "positions": graph.positions,
            "node_index": np.arange(graph.n_nodes),
            "edges": graph.edges,
            "features": np.minimum(graph.scans, max_range),
            "completeness": np.full(graph.n_nodes, 0.5),
            "ranges": ranges,
            "angles": angles,
        }
        levels = [level]
        radii = self._fusion_radii()
        for depth in range(1, self.n_layers):
            below = levels[-1]
            n = below["positions"].shape[0]
            kept, parent, next_edges = hierarchy[depth - 1]
            below["parent"] = parent
            indptr, indices = neighbor_lists(
                n, below["edges"], positions=below["positions"], radius=radii[depth - 1]
            )
            virtual = fuse_virtual_scans(
                below["positions"],
                below["ranges"],
                below["angles"],
                kept,
                indptr,
                indices,
                # A real sensor's missing return means free space; a virtual
                # scan's missing beam means nothing was seen there.
                free_on_no_return=depth == 1,
                resolution=self.grid_resolution,
                max_range=max_range,
                n_virtual_beams=self.n_virtual_beams,
                p_hit=self.p_hit,
                p_miss=self.p_miss,
            )
            hits = np.isfinite(virtual)
            levels.append(
                {
                    "positions": below["positions"][kept],
                    "node_index": below["node_index"][kept],
                    "edges": next_edges,
                    "features": _interpolate_circular(virtual, max_range),
                    "completeness": hits.sum(axis=1) / self.n_virtual_beams,
                    "ranges": virtual,
                    # The virtual beams' angles, the same for every node.
                    "angles": self._virtual_angles(),
                }
            )
            self._store_level(below, factor, first=depth == 1)
        self._store_level(levels[-1], factor, first=self.n_layers == 1)
        return levels

    def _map_scale_factor(self, graph):
        """The factor ``map_scale`` multiplies a map's ranges by.

        Parameters
        ----------
        graph : PlaceGraph
            One map, with its scans.

        Returns
        -------
        factor : float
            ``map_scale / m``, m the median over the map's nodes of their
            scan's median return (a range at most ``max_range``); 1.0 with
            ``map_scale=None`` or when no beam of the map has a return.
        """
        if self.map_scale is None:
            return 1.0
        medians = _median_returns(graph.scans, self.max_range)
        medians = medians[np.isfinite(medians)]
        if medians.size == 0:
            return 1.0
        typical = float(np.median(medians))
        # A map whose every return is at 0 m has no scale to read.
        return float(self.map_scale) / typical if typical > 0 else 1.0

    def _store_level(self, level, factor, *, first):
        """Once the next layer is fused from it: eq. 7's weights from the
        float64 features, the map's scale factor on the ranges, then float32
        arrays (half the memory per node)."""
        level["weights"] = _edge_weights(
            level["edges"],
            level["positions"],
            level["features"],
            alpha=self.alpha,
            beta=self.beta,
            feature_scale=self.max_range,
            min_distance=self.min_distance,
            min_feature_distance=self.min_feature_distance,
        )
        if factor != 1.0:
            max_range = float(self.max_range)
            scaled = level["ranges"] * factor
            returns = scaled <= max_range
            level["ranges"] = np.where(returns, scaled, np.inf)
            if first:
                # A layer-1 beam without a return reads max_range, as unscaled.
                level["features"] = np.where(returns, scaled, max_range)
            else:
                # Above layer 1 the missing beams are interpolated from the
                # returns: scaled with them.
                level["features"] = np.minimum(level["features"] * factor, max_range)
        for key in ("features", "ranges", "angles"):
            level[key] = level[key].astype(np.float32)
