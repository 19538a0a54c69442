"""MultiLayerGVGTransformer: the paper's multi-layer inputs (Section III-A)."""

from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np
from scipy import sparse
from sklearn.base import BaseEstimator, TransformerMixin, _fit_context
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted

from .._graph import NodeTable
from ..utils import symmetric_csr
from ..utils._parallel import parallel_starmap
from ..utils._sensor import DEFAULT_MAX_RANGE, P_HIT, P_MISS
from ._hierarchy import coarsen_graph, neighbor_lists
from ._virtual_scan import fuse_virtual_scans

__all__ = ["Layer", "LayeredGraph", "MultiLayerGVGTransformer", "graph_weights"]


@dataclass(eq=False)
class Layer:
    """One layer of a :class:`LayeredGraph` (all arrays indexed by layer node).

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
    ranges, angles : ndarray of shape (n_nodes, n_beams), float32
        The scans r the next layer is built from (``inf`` = no return) and
        their absolute beam angles (above layer 1, one row shared by every
        node, as a broadcast view). The transform computes in float64 and
        stores them in float32, so the layers take half the memory.
    """

    features: np.ndarray
    adjacency: sparse.csr_matrix
    completeness: np.ndarray
    node_index: np.ndarray
    parent: np.ndarray | None
    positions: np.ndarray
    edges: np.ndarray
    ranges: np.ndarray
    angles: np.ndarray

    @property
    def n_nodes(self):
        return self.features.shape[0]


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

    def __init__(self, layers, map_ids):
        self.layers = list(layers)
        self.map_ids = np.asarray(map_ids)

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
    fusion_radius : float or array-like of shape (n_layers - 1,), default=None
        The layers' receptive field. With None (the paper), a node of layer
        l+1 fuses the scans of its layer-l neighbours. With a radius in
        metres, it also fuses every layer-l node within that distance along
        the layer's graph, so that a layer sees further than its neighbours on
        a densely sampled GVG (the real maps' nodes are 0.5-1 m apart); since
        layer l+1 fuses layer l's already fused scans, the reach of layer l is
        about the sum of the radii below it. One value per coarsening step, or
        one for all.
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
            None,
        ],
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
        offsets = np.concatenate([[0], np.cumsum([g.n_nodes for g in X.graphs])])
        per_map = parallel_starmap(
            self._layers_of_map,
            [(g,) for g in X.graphs],
            n_jobs=n_jobs,
            prefer="threads",
        )
        # Layer-0 rows follow the table's row order (a permutation of the
        # concatenated maps); higher layers keep the maps' concatenation order.
        row_pos = X._row_pos
        row_of_pos = np.empty_like(row_pos)
        row_of_pos[row_pos] = np.arange(row_pos.size)
        layers = []
        for level in range(self.n_layers):
            parts = [m[level] for m in per_map]
            sizes = np.array([p["positions"].shape[0] for p in parts])
            starts = np.concatenate([[0], np.cumsum(sizes)])
            node_index = row_of_pos[
                np.concatenate([p["node_index"] + o for p, o in zip(parts, offsets)])
            ]
            edges = np.concatenate(
                [p["edges"] + s for p, s in zip(parts, starts[:-1])]
            ).reshape(-1, 2)
            parent = None
            if level < self.n_layers - 1:
                next_starts = np.concatenate(
                    [
                        [0],
                        np.cumsum(
                            [m[level + 1]["positions"].shape[0] for m in per_map]
                        ),
                    ]
                )
                parent = np.concatenate(
                    [p["parent"] + s for p, s in zip(parts, next_starts[:-1])]
                )
            # One field at a time, each map's array freed once copied: on one
            # big map the per-map arrays and the joined ones are never all
            # held at once.
            fields = {}
            for key in (
                "features",
                "completeness",
                "positions",
                "ranges",
                "angles",
                "weights",
            ):
                blocks = [p.pop(key) for p in parts]
                if key == "angles" and level > 0:
                    # Every node above layer 1 has the same beam angles: one
                    # row as a view costs nothing, not 4 bytes a beam and node.
                    blocks = np.broadcast_to(
                        self._virtual_angles().astype(np.float32),
                        fields["ranges"].shape,
                    )
                else:
                    blocks = np.concatenate(blocks)
                fields[key] = blocks
            weights = fields.pop("weights")
            order = slice(None)
            if level == 0:
                # Put layer 0 in row order; the next layer's parents follow.
                order = row_pos
                node_index = node_index[order]
                edges = row_of_pos[edges]
                if parent is not None:
                    parent = parent[order]
            for key in fields:
                fields[key] = fields[key][order]
            n = fields["features"].shape[0]
            layers.append(
                Layer(
                    features=fields["features"],
                    adjacency=symmetric_csr(n, edges[:, 0], edges[:, 1], weights),
                    completeness=fields["completeness"],
                    node_index=node_index.astype(np.int64),
                    parent=parent,
                    positions=fields["positions"],
                    edges=edges,
                    ranges=fields["ranges"],
                    angles=fields["angles"],
                )
            )
        return LayeredGraph(layers, X.map_ids)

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

    def _layers_of_map(self, graph):
        """Per-layer arrays of one map (indices local to the map)."""
        max_range = float(self.max_range)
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
            kept, parent, next_edges = coarsen_graph(n, below["edges"])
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
            self._store_level(below)
        self._store_level(levels[-1])
        return levels

    def _store_level(self, level):
        """Once the next layer is fused from it: eq. 7's weights from the
        float64 features, then float32 arrays (half the memory per node)."""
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
        for key in ("features", "ranges", "angles"):
            level[key] = level[key].astype(np.float32)
