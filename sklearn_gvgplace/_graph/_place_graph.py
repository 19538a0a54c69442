"""The data model: occupancy grids, place graphs and the scikit-learn row container.

A :class:`PlaceGraph` is one map: the nodes of its generalized Voronoi graph with
their poses, laser scans and labels, and optionally the occupancy grid they were
taken in. A :class:`NodeTable` stacks the nodes of many maps as scikit-learn rows;
indexing it returns the induced sub-graph, so the graph travels with the rows
through ``cross_validate`` and ``GridSearchCV``.
"""

from __future__ import annotations

import numbers

import numpy as np
from scipy import sparse

__all__ = ["OccupancyGrid", "PlaceGraph", "NodeTable", "PAPER_CLASS_NAMES"]

#: The paper's three classes.
PAPER_CLASS_NAMES = {1: "room", 2: "group space", 3: "corridor"}

OCCUPIED_THRESHOLD = 50


def default_beam_angles(n_beams, fov=np.pi):
    """Beam angles relative to the heading: ``n_beams`` evenly spread over ``fov``.

    For 180 beams over pi this is ``deg2rad(arange(180) - 89.5)``: 1 degree apart,
    centred on the heading.
    """
    return (np.arange(n_beams) - (n_beams - 1) / 2.0) * (fov / n_beams)


class OccupancyGrid:
    """An occupancy grid map in the ROS ``map_server`` convention.

    Parameters
    ----------
    data : array-like of shape (H, W)
        Cell values as in ``nav_msgs/OccupancyGrid``: -1 unknown, 0 free,
        100 occupied (values in between are occupancy probabilities in percent).
        Row 0 is the top of the map (the largest y), as in the map image.
    resolution : float
        Size of a cell in metres.
    origin : tuple of (x, y) or (x, y, yaw), default=(0, 0, 0)
        Pose of the lower-left corner of the map in the world frame. Only
        ``yaw = 0`` is supported by the ray caster.

    Attributes
    ----------
    occupied, free, unknown : ndarray of bool, shape (H, W)
        Cells with ``data >= 50``, ``0 <= data < 50`` and ``data < 0``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import OccupancyGrid
    >>> occ = np.zeros((4, 6), dtype=bool)
    >>> occ[0, :] = True
    >>> grid = OccupancyGrid.from_occupied(occ, resolution=0.5)
    >>> grid.shape, grid.extent
    ((4, 6), (0.0, 3.0, 0.0, 2.0))
    >>> grid.cell_to_world([3], [0])
    array([[0.25, 0.25]])
    """

    def __init__(self, data, resolution, origin=(0.0, 0.0, 0.0)):
        data = np.asarray(data)
        if data.ndim != 2 or data.size == 0:
            raise ValueError(
                f"OccupancyGrid: data must be a non-empty 2-D array, got shape "
                f"{data.shape}."
            )
        if data.dtype == bool:
            data = np.where(data, 100, 0)
        if not np.issubdtype(data.dtype, np.number):
            raise ValueError(f"OccupancyGrid: data must be numeric, got {data.dtype}.")
        if np.issubdtype(data.dtype, np.floating) and not np.all(np.isfinite(data)):
            raise ValueError("OccupancyGrid: data holds NaN or infinite values.")
        if data.min() < -1 or data.max() > 100:
            raise ValueError(
                "OccupancyGrid: cell values must lie in [-1, 100] (-1 unknown, "
                f"0 free, 100 occupied); got [{data.min()}, {data.max()}]."
            )
        self.data = data.astype(np.int8)
        if not (
            isinstance(resolution, numbers.Real)
            and np.isfinite(resolution)
            and resolution > 0
        ):
            raise ValueError(
                f"OccupancyGrid: resolution must be a positive number of metres, "
                f"got {resolution!r}."
            )
        self.resolution = float(resolution)
        origin = tuple(float(v) for v in origin)
        if len(origin) == 2:
            origin = (*origin, 0.0)
        if len(origin) != 3 or not np.all(np.isfinite(origin)):
            raise ValueError(
                f"OccupancyGrid: origin must be finite (x, y[, yaw]), got {origin!r}."
            )
        self.origin = origin

    @classmethod
    def from_occupied(cls, occupied, resolution, origin=(0.0, 0.0, 0.0)):
        """Grid from a boolean obstacle mask (True = occupied, False = free)."""
        occupied = np.asarray(occupied, dtype=bool)
        return cls(np.where(occupied, 100, 0).astype(np.int8), resolution, origin)

    @property
    def shape(self):
        return self.data.shape

    @property
    def occupied(self):
        return self.data >= OCCUPIED_THRESHOLD

    @property
    def free(self):
        return (self.data >= 0) & (self.data < OCCUPIED_THRESHOLD)

    @property
    def unknown(self):
        return self.data < 0

    @property
    def extent(self):
        """``(xmin, xmax, ymin, ymax)`` of the map in metres."""
        h, w = self.shape
        x0, y0 = self.origin[:2]
        return (x0, x0 + w * self.resolution, y0, y0 + h * self.resolution)

    def obstacle_mask(self, unknown="occupied"):
        """Cells that stop a ray or block the GVG.

        Parameters
        ----------
        unknown : {"occupied", "free"}, default="occupied"
            Whether unknown cells count as obstacles.
        """
        if unknown == "occupied":
            return self.occupied | self.unknown
        if unknown == "free":
            return self.occupied
        raise ValueError(f"unknown must be 'occupied' or 'free', got {unknown!r}.")

    def world_to_cell(self, xy):
        """Row and column indices of the cells holding world points ``xy`` (n, 2)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        h = self.shape[0]
        cols = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        rows = h - 1 - np.floor((xy[:, 1] - self.origin[1]) / self.resolution)
        return rows.astype(np.int64), cols

    def cell_to_world(self, rows, cols):
        """World coordinates (n, 2) of the centres of cells ``(rows, cols)``."""
        rows = np.asarray(rows, dtype=float)
        cols = np.asarray(cols, dtype=float)
        h = self.shape[0]
        x = self.origin[0] + (cols + 0.5) * self.resolution
        y = self.origin[1] + (h - rows - 0.5) * self.resolution
        return np.column_stack([x, y])

    def contains(self, xy):
        """Whether the world points ``xy`` (n, 2) lie inside the map."""
        rows, cols = self.world_to_cell(xy)
        h, w = self.shape
        return (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)

    def __repr__(self):
        return (
            f"OccupancyGrid(shape={self.shape}, resolution={self.resolution}, "
            f"origin={self.origin})"
        )

    def __eq__(self, other):
        return (
            isinstance(other, OccupancyGrid)
            and self.resolution == other.resolution
            and self.origin == other.origin
            and np.array_equal(self.data, other.data)
        )

    __hash__ = None


def _as_edges(edges, n_nodes, where):
    """Validated (E, 2) int64 edge array, each undirected edge once."""
    edges = np.asarray(edges if edges is not None else np.empty((0, 2)))
    if edges.size == 0:
        return np.empty((0, 2), dtype=np.int64)
    if edges.ndim != 2 or edges.shape[1] != 2:
        raise ValueError(f"{where}: edges must have shape (E, 2), got {edges.shape}.")
    if not np.issubdtype(edges.dtype, np.integer):
        if (
            not np.issubdtype(edges.dtype, np.number)
            or not np.all(np.isfinite(edges))
            or np.any(edges != np.round(edges))
        ):
            raise ValueError(f"{where}: edges must hold integer node indices.")
    edges = edges.astype(np.int64)
    bad = np.flatnonzero(np.any((edges < 0) | (edges >= n_nodes), axis=1))
    if bad.size:
        e = bad[0]
        raise ValueError(
            f"{where}: edge {e} = {tuple(edges[e])} names a node outside "
            f"[0, {n_nodes}) ({bad.size} such edges)."
        )
    loops = np.flatnonzero(edges[:, 0] == edges[:, 1])
    if loops.size:
        raise ValueError(
            f"{where}: edge {loops[0]} is a self-loop on node {edges[loops[0], 0]}."
        )
    canonical = np.sort(edges, axis=1)
    _, first, counts = np.unique(
        canonical, axis=0, return_index=True, return_counts=True
    )
    if np.any(counts > 1):
        dup = canonical[first[np.argmax(counts > 1)]]
        raise ValueError(
            f"{where}: edge ({dup[0]}, {dup[1]}) is given more than once "
            "(edges are undirected)."
        )
    return edges


def _first_bad_row(mask):
    rows = np.flatnonzero(mask.any(axis=1) if mask.ndim == 2 else mask)
    return rows[0], rows.size


class PlaceGraph:
    """One map: the places of a generalized Voronoi graph with their laser scans.

    Parameters
    ----------
    positions : array-like of shape (n_nodes, 2)
        Node positions in metres, world frame.
    edges : array-like of shape (n_edges, 2)
        Undirected edges as pairs of node indices, each pair once, no self-loops.
    headings : array-like of shape (n_nodes,), default=None
        Orientation of the laser at each node in radians (counter-clockwise from
        the x axis). Defaults to zeros.
    scans : array-like of shape (n_nodes, n_beams), default=None
        Ranges in metres. ``inf`` or any value beyond ``max_range`` means "no
        return", as in a ROS ``LaserScan``.
    beam_angles : array-like of shape (n_beams,), default=None
        Beam angles relative to the heading. Defaults to ``n_beams`` beams spread
        evenly over 180 degrees centred on the heading (1 degree apart for 180).
    labels : array-like of shape (n_nodes,), default=None
        Integer class of each node, -1 for unlabelled. Defaults to all -1.
    class_names : dict of int to str, default=None
        Names of the classes; defaults to the paper's three classes.
    max_range : float, default=30.0
        Maximum range of the sensor in metres (the paper's sensor: 30 m).
    grid : OccupancyGrid, default=None
        The map the graph lies in.
    label_raster : array-like of shape (H, W), default=None
        Class of each grid cell (0 = none), aligned with ``grid``.
    name : str, default="map"
        Name of the map, used in error messages and plots.
    node_attrs : dict of str to array-like of shape (n_nodes,), default=None
        Extra per-node data (raw category codes, original node ids, ...); they
        follow the nodes through indexing.

    Examples
    --------
    >>> from sklearn_gvgplace import PlaceGraph
    >>> g = PlaceGraph([[0, 0], [1, 0], [2, 0]], [[0, 1], [1, 2]],
    ...                labels=[3, 3, -1], name="corridor")
    >>> g.n_nodes, g.n_edges, g.degree().tolist()
    (3, 2, [1, 2, 1])
    >>> g.subgraph([1, 2]).edges.tolist()
    [[0, 1]]
    """

    def __init__(
        self,
        positions,
        edges,
        *,
        headings=None,
        scans=None,
        beam_angles=None,
        labels=None,
        class_names=None,
        max_range=30.0,
        grid=None,
        label_raster=None,
        name="map",
        node_attrs=None,
    ):
        self.name = str(name)
        where = f"map {self.name!r}"
        positions = np.asarray(positions, dtype=float)
        if positions.ndim != 2 or positions.shape[1] != 2:
            if positions.size == 0:
                positions = positions.reshape(0, 2)
            else:
                raise ValueError(
                    f"{where}: positions must have shape (n_nodes, 2), got "
                    f"{positions.shape}."
                )
        if not np.all(np.isfinite(positions)):
            node, count = _first_bad_row(~np.isfinite(positions))
            raise ValueError(
                f"{where}: node {node} has a non-finite position ({count} such nodes)."
            )
        self.positions = positions
        n = positions.shape[0]
        self.edges = _as_edges(edges, n, where)

        if not (np.isfinite(max_range) and max_range > 0):
            raise ValueError(f"{where}: max_range must be positive, got {max_range}.")
        self.max_range = float(max_range)

        self.headings = self._per_node(headings, 0.0, float, "headings")
        if not np.all(np.isfinite(self.headings)):
            node = np.flatnonzero(~np.isfinite(self.headings))[0]
            raise ValueError(f"{where}: node {node} has a non-finite heading.")

        labels = self._per_node(labels, -1, None, "labels")
        if labels.size and not np.issubdtype(labels.dtype, np.integer):
            if not np.issubdtype(labels.dtype, np.number) or (
                not np.all(np.isfinite(labels)) or np.any(labels != np.round(labels))
            ):
                raise ValueError(f"{where}: labels must be integers (-1 = unlabelled).")
        labels = labels.astype(np.int64)
        if np.any(labels < -1):
            node = np.flatnonzero(labels < -1)[0]
            raise ValueError(
                f"{where}: node {node} has label {labels[node]}; labels are class "
                "codes >= 0, or -1 for unlabelled."
            )
        self.labels = labels
        self.class_names = dict(
            PAPER_CLASS_NAMES if class_names is None else class_names
        )

        self.scans = None
        self.beam_angles = None
        if scans is not None:
            self._set_scans(scans, beam_angles)

        if grid is not None and not isinstance(grid, OccupancyGrid):
            raise ValueError(f"{where}: grid must be an OccupancyGrid, got {grid!r}.")
        self.grid = grid
        if label_raster is not None:
            label_raster = np.asarray(label_raster)
            if grid is not None and label_raster.shape != grid.shape:
                raise ValueError(
                    f"{where}: label_raster has shape {label_raster.shape}, the grid "
                    f"{grid.shape}."
                )
        self.label_raster = label_raster
        self.node_attrs = {}
        for key, value in (node_attrs or {}).items():
            value = np.asarray(value)
            if value.shape[:1] != (n,):
                raise ValueError(
                    f"{where}: node attribute {key!r} has {value.shape[:1]} values "
                    f"for {n} nodes."
                )
            self.node_attrs[key] = value

    def _per_node(self, values, fill, dtype, what):
        n = self.positions.shape[0]
        if values is None:
            return np.full(n, fill, dtype=dtype or np.int64)
        values = np.asarray(values, dtype=dtype)
        if values.shape != (n,):
            raise ValueError(
                f"map {self.name!r}: {what} has shape {values.shape}, expected ({n},) "
                "(one value per node)."
            )
        return values

    def _set_scans(self, scans, beam_angles):
        where = f"map {self.name!r}"
        n = self.n_nodes
        scans = np.asarray(scans, dtype=float)
        if scans.ndim != 2 or scans.shape[0] != n:
            raise ValueError(
                f"{where}: scans must have shape ({n}, n_beams), got {scans.shape}."
            )
        if np.isnan(scans).any():
            node, count = _first_bad_row(np.isnan(scans))
            raise ValueError(
                f"{where}: node {node} has NaN ranges ({count} such nodes); use inf "
                "for beams without a return."
            )
        if (scans < 0).any():
            node, count = _first_bad_row(scans < 0)
            raise ValueError(
                f"{where}: node {node} has negative ranges ({count} such nodes)."
            )
        if beam_angles is None:
            beam_angles = default_beam_angles(scans.shape[1])
        beam_angles = np.asarray(beam_angles, dtype=float)
        if beam_angles.shape != (scans.shape[1],):
            raise ValueError(
                f"{where}: beam_angles has shape {beam_angles.shape}, but the scans "
                f"have {scans.shape[1]} beams."
            )
        if not np.all(np.isfinite(beam_angles)):
            raise ValueError(f"{where}: beam_angles must be finite.")
        self.scans = scans
        self.beam_angles = beam_angles

    # ------------------------------------------------------------------ queries
    @property
    def n_nodes(self):
        return self.positions.shape[0]

    @property
    def n_edges(self):
        return self.edges.shape[0]

    @property
    def n_beams(self):
        return None if self.scans is None else self.scans.shape[1]

    def __len__(self):
        return self.n_nodes

    def edge_lengths(self):
        """Euclidean length of each edge in metres, shape (n_edges,)."""
        i, j = self.edges.T
        return np.linalg.norm(self.positions[i] - self.positions[j], axis=1)

    def adjacency(self):
        """Symmetric CSR matrix (n_nodes, n_nodes) of edge lengths."""
        n = self.n_nodes
        i, j = self.edges.T
        d = self.edge_lengths()
        return sparse.csr_matrix(
            (np.concatenate([d, d]), (np.concatenate([i, j]), np.concatenate([j, i]))),
            shape=(n, n),
        )

    def degree(self):
        """Number of neighbours of each node."""
        return np.bincount(self.edges.ravel(), minlength=self.n_nodes)

    def neighbors(self, i):
        """Indices of the neighbours of node ``i``."""
        e = self.edges
        return np.sort(np.concatenate([e[e[:, 0] == i, 1], e[e[:, 1] == i, 0]]))

    def no_return(self):
        """Boolean mask (n_nodes, n_beams) of beams without a return."""
        if self.scans is None:
            raise ValueError(f"map {self.name!r} has no scans.")
        return ~(self.scans <= self.max_range)

    # ------------------------------------------------------------ derived graphs
    def _replace(self, **changes):
        fields = dict(
            positions=self.positions,
            edges=self.edges,
            headings=self.headings,
            scans=self.scans,
            beam_angles=self.beam_angles,
            labels=self.labels,
            class_names=self.class_names,
            max_range=self.max_range,
            grid=self.grid,
            label_raster=self.label_raster,
            name=self.name,
            node_attrs=self.node_attrs,
        )
        fields.update(changes)
        return PlaceGraph(**fields)

    def with_scans(self, scans, beam_angles=None, headings=None, max_range=None):
        """A copy with new scans (and optionally beam angles, headings, max range)."""
        return self._replace(
            scans=scans,
            beam_angles=beam_angles,
            headings=self.headings if headings is None else headings,
            max_range=self.max_range if max_range is None else max_range,
        )

    def with_labels(self, labels):
        """A copy with new node labels."""
        return self._replace(labels=labels)

    def subgraph(self, index):
        """The sub-graph induced by the nodes ``index`` (in that order)."""
        index = _normalise_index(index, self.n_nodes)
        new_id = np.full(self.n_nodes, -1, dtype=np.int64)
        new_id[index] = np.arange(index.size)
        if np.unique(index).size != index.size:
            raise ValueError(
                f"map {self.name!r}: a sub-graph cannot repeat nodes; got duplicate "
                "indices."
            )
        e = new_id[self.edges]
        e = e[(e >= 0).all(axis=1)]
        return self._replace(
            positions=self.positions[index],
            edges=e,
            headings=self.headings[index],
            scans=None if self.scans is None else self.scans[index],
            labels=self.labels[index],
            node_attrs={k: v[index] for k, v in self.node_attrs.items()},
        )

    # ---------------------------------------------------------------- networkx
    def to_networkx(self):
        """An undirected :class:`networkx.Graph`.

        Nodes are ``0 .. n-1`` with attributes ``pos``, ``heading``, ``label``,
        ``scan`` (when present) and the node attributes; edges carry ``length``.
        Map-level data (beam angles, grid, ...) go to ``G.graph``.
        """
        import networkx as nx

        G = nx.Graph(
            name=self.name,
            beam_angles=self.beam_angles,
            class_names=dict(self.class_names),
            max_range=self.max_range,
            grid=self.grid,
            label_raster=self.label_raster,
        )
        for i in range(self.n_nodes):
            attrs = dict(
                pos=tuple(self.positions[i]),
                heading=float(self.headings[i]),
                label=int(self.labels[i]),
            )
            if self.scans is not None:
                attrs["scan"] = self.scans[i]
            for key, value in self.node_attrs.items():
                attrs[key] = value[i]
            G.add_node(i, **attrs)
        for (i, j), d in zip(self.edges.tolist(), self.edge_lengths()):
            G.add_edge(i, j, length=float(d))
        return G

    @classmethod
    def from_networkx(cls, G):
        """A PlaceGraph from a networkx graph with node attribute ``pos``.

        Nodes may have any hashable ids; they are numbered in ``G.nodes`` order
        and the original ids are kept in ``node_attrs["node_id"]`` unless they
        already are ``0 .. n-1``.
        """
        nodes = list(G.nodes)
        index = {v: k for k, v in enumerate(nodes)}
        name = G.graph.get("name", "map") or "map"
        missing = [v for v in nodes if "pos" not in G.nodes[v]]
        if missing:
            raise ValueError(
                f"map {name!r}: node {missing[0]!r} has no 'pos' attribute."
            )
        positions = np.array([G.nodes[v]["pos"] for v in nodes], dtype=float)
        positions = positions.reshape(len(nodes), 2)
        edges = np.array(
            [(index[u], index[v]) for u, v in G.edges], dtype=np.int64
        ).reshape(-1, 2)
        known = {"pos", "heading", "label", "scan"}
        has_scans = bool(nodes) and all("scan" in G.nodes[v] for v in nodes)
        attr_keys = set()
        for v in nodes:
            attr_keys.update(k for k in G.nodes[v] if k not in known)
        node_attrs = {
            k: np.array([G.nodes[v].get(k) for v in nodes]) for k in sorted(attr_keys)
        }
        if nodes != list(range(len(nodes))):
            node_attrs.setdefault("node_id", np.array(nodes, dtype=object))
        return cls(
            positions,
            edges,
            headings=[G.nodes[v].get("heading", 0.0) for v in nodes],
            scans=np.array([G.nodes[v]["scan"] for v in nodes]) if has_scans else None,
            beam_angles=G.graph.get("beam_angles"),
            labels=[G.nodes[v].get("label", -1) for v in nodes],
            class_names=G.graph.get("class_names"),
            max_range=G.graph.get("max_range", 30.0),
            grid=G.graph.get("grid"),
            label_raster=G.graph.get("label_raster"),
            name=name,
            node_attrs=node_attrs,
        )

    def __repr__(self):
        beams = "" if self.scans is None else f", n_beams={self.n_beams}"
        return (
            f"PlaceGraph(name={self.name!r}, n_nodes={self.n_nodes}, "
            f"n_edges={self.n_edges}{beams})"
        )

    def class_counts(self):
        """Number of nodes per label (``-1`` = unlabelled), as a dict."""
        values, counts = np.unique(self.labels, return_counts=True)
        return {int(v): int(c) for v, c in zip(values, counts)}


def _normalise_index(key, n):
    """Integer index array from an int array, list, slice or boolean mask."""
    if isinstance(key, tuple):
        # The ``X[idx, ...]`` form of sklearn.utils._safe_indexing.
        rest = key[1:]
        if any(k is not Ellipsis for k in rest):
            raise IndexError(
                "NodeTable supports only row indexing: X[rows] or X[rows, ...]."
            )
        key = key[0]
    if isinstance(key, slice):
        return np.arange(n)[key]
    if isinstance(key, numbers.Integral):
        raise IndexError(
            "Index a NodeTable with an array, a list, a slice or a mask (a single "
            "integer would drop the row axis); use X[[i]]."
        )
    key = np.asarray(key)
    if key.dtype == bool:
        if key.shape != (n,):
            raise IndexError(
                f"boolean index has shape {key.shape}, the table has {n} rows."
            )
        return np.flatnonzero(key)
    if key.size == 0:
        return np.empty(0, dtype=np.int64)
    if not np.issubdtype(key.dtype, np.integer):
        raise IndexError(f"row indices must be integers, got dtype {key.dtype}.")
    key = key.astype(np.int64).ravel()
    if np.any((key < -n) | (key >= n)):
        raise IndexError(f"row index out of range for a table of {n} rows.")
    return np.where(key < 0, key + n, key)


class NodeTable:
    """The nodes of one or many place graphs, as scikit-learn rows.

    Each row is a layer-1 GVG node. The table keeps, per row, its map, pose, scan,
    label and neighbours. Indexing with integer arrays, lists, slices, boolean
    masks (and the ``X[idx, ...]`` form used by scikit-learn's
    ``_safe_indexing``) returns the induced sub-graph: edges to rows left out are
    dropped, nothing else is lost. That lets a graph cross ``cross_validate``
    and ``GridSearchCV`` intact when the splits follow ``groups=map_ids``.
    Rows may come in any order; per-row arrays follow the row order.

    Build it with :meth:`from_graphs`.

    Attributes
    ----------
    graphs : list of PlaceGraph
        The maps, each holding only the nodes of this table.
    map_ids : ndarray of shape (n_rows,)
        Index of each row's map in the list given to :meth:`from_graphs`
        (use as ``groups=``).
    map_names : list of str
        Names of the maps, indexed by ``map_ids``.
    node_index : ndarray of shape (n_rows,)
        Index of each row's node in its original map.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import NodeTable, PlaceGraph
    >>> a = PlaceGraph([[0, 0], [1, 0], [2, 0]], [[0, 1], [1, 2]],
    ...                scans=np.ones((3, 180)), labels=[3, 3, 1], name="a")
    >>> b = PlaceGraph([[5, 5], [5, 6]], [[0, 1]],
    ...                scans=np.ones((2, 180)), name="b")
    >>> X = NodeTable.from_graphs([a, b])
    >>> X.shape, X.map_ids.tolist(), X.labels.tolist()
    ((5,), [0, 0, 0, 1, 1], [3, 3, 1, -1, -1])
    >>> sub = X[[0, 2, 3, 4]]
    >>> [g.n_edges for g in sub.graphs], sub.edges.tolist()
    ([0, 1], [[2, 3]])
    """

    def __init__(self, graphs, graph_map_ids, graph_node_index, map_names, row_pos):
        # graphs[k] holds the nodes of map graph_map_ids[k]; graph_node_index[k]
        # gives their indices in the original map. Row r of the table is entry
        # row_pos[r] of the concatenation of the graphs' nodes.
        self.graphs = list(graphs)
        self._graph_map_ids = np.asarray(graph_map_ids, dtype=np.int64)
        self._graph_node_index = [np.asarray(v, np.int64) for v in graph_node_index]
        self.map_names = list(map_names)
        self._row_pos = np.asarray(row_pos, dtype=np.int64)
        sizes = [g.n_nodes for g in self.graphs]
        self._offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self._graph_of_pos = np.repeat(np.arange(len(sizes)), sizes)

    @classmethod
    def from_graphs(cls, graphs):
        """Stack the nodes of ``graphs`` (a PlaceGraph or a list of them) as rows.

        All maps must carry scans with the same number of beams and beam angles.
        """
        if isinstance(graphs, PlaceGraph):
            graphs = [graphs]
        graphs = list(graphs)
        if not graphs:
            raise ValueError("NodeTable.from_graphs needs at least one PlaceGraph.")
        for k, g in enumerate(graphs):
            if not isinstance(g, PlaceGraph):
                raise ValueError(
                    f"NodeTable.from_graphs: item {k} is a {type(g).__name__}, not a "
                    "PlaceGraph."
                )
            if g.scans is None:
                raise ValueError(
                    f"map {g.name!r} has no scans: simulate them "
                    "(sklearn_gvgplace.raycast.simulate_scans) or read a log first."
                )
        ref = graphs[0]
        for g in graphs[1:]:
            if g.n_beams != ref.n_beams or not np.allclose(
                g.beam_angles, ref.beam_angles
            ):
                raise ValueError(
                    f"map {g.name!r} has {g.n_beams} beams at other angles than map "
                    f"{ref.name!r} ({ref.n_beams} beams): all maps of a NodeTable "
                    "need the same scan layout."
                )
        n_rows = sum(g.n_nodes for g in graphs)
        return cls(
            graphs,
            np.arange(len(graphs)),
            [np.arange(g.n_nodes) for g in graphs],
            [g.name for g in graphs],
            np.arange(n_rows),
        )

    # -------------------------------------------------------------- row access
    @property
    def shape(self):
        return (int(self._row_pos.size),)

    def __len__(self):
        return int(self._row_pos.size)

    @property
    def n_maps(self):
        return len(self.graphs)

    def _rows(self, attr, width=()):
        if not self.graphs:
            return np.empty((0, *width))
        stacked = np.concatenate([getattr(g, attr) for g in self.graphs], axis=0)
        return stacked[self._row_pos]

    @property
    def map_ids(self):
        """Map of each row, indexing ``map_names`` (use as ``groups=``)."""
        return self._graph_map_ids[self._graph_of_pos[self._row_pos]]

    @property
    def node_index(self):
        """Index of each row's node in its original map."""
        if not self.graphs:
            return np.empty(0, dtype=np.int64)
        return np.concatenate(self._graph_node_index)[self._row_pos]

    @property
    def labels(self):
        """Label of each row, -1 for unlabelled."""
        return self._rows("labels").astype(np.int64)

    @property
    def positions(self):
        return self._rows("positions", (2,))

    @property
    def headings(self):
        return self._rows("headings")

    @property
    def scans(self):
        n_beams = self.graphs[0].n_beams if self.graphs else 0
        return self._rows("scans", (n_beams,))

    @property
    def beam_angles(self):
        return self.graphs[0].beam_angles if self.graphs else None

    @property
    def max_range(self):
        return max((g.max_range for g in self.graphs), default=30.0)

    @property
    def edges(self):
        """Edges as pairs of row indices, shape (n_edges, 2)."""
        if not self.graphs:
            return np.empty((0, 2), dtype=np.int64)
        row_of_pos = np.empty_like(self._row_pos)
        row_of_pos[self._row_pos] = np.arange(self._row_pos.size)
        parts = [g.edges + off for g, off in zip(self.graphs, self._offsets[:-1])]
        return row_of_pos[np.concatenate(parts, axis=0)]

    def adjacency(self):
        """Symmetric CSR matrix (n_rows, n_rows) of edge lengths, in row order."""
        n = len(self)
        e = self.edges
        d = np.linalg.norm(self.positions[e[:, 0]] - self.positions[e[:, 1]], axis=1)
        return sparse.csr_matrix(
            (np.concatenate([d, d]), (np.concatenate(e.T[::-1]), np.concatenate(e.T))),
            shape=(n, n),
        )

    def __getitem__(self, key):
        index = _normalise_index(key, len(self))
        if np.unique(index).size != index.size:
            raise IndexError(
                "NodeTable rows are graph nodes and cannot be repeated (bootstrap "
                "resampling does not apply to graphs)."
            )
        pos = self._row_pos[index]
        which = self._graph_of_pos[pos]
        # Maps in the order their rows first appear; nodes of a map in row order.
        maps_in_order = which[np.sort(np.unique(which, return_index=True)[1])]
        rank_of_map = np.empty(max(len(self.graphs), 1), dtype=np.int64)
        rank_of_map[maps_in_order] = np.arange(maps_in_order.size)
        order = np.argsort(rank_of_map[which], kind="stable")
        graphs, node_index, sizes = [], [], []
        for m in maps_in_order.tolist():
            local = pos[which == m] - self._offsets[m]
            graphs.append(self.graphs[m].subgraph(local))
            node_index.append(self._graph_node_index[m][local])
            sizes.append(local.size)
        new_pos = np.empty(index.size, dtype=np.int64)
        new_pos[order] = np.arange(index.size)
        return NodeTable(
            graphs,
            self._graph_map_ids[maps_in_order],
            node_index,
            self.map_names,
            new_pos,
        )

    def to_graphs(self):
        """The maps of this table as PlaceGraphs (the induced sub-graphs)."""
        return [g.subgraph(np.arange(g.n_nodes)) for g in self.graphs]

    def to_frame(self):
        """A :class:`pandas.DataFrame` with one row per node (pandas required)."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("NodeTable.to_frame needs pandas installed.") from exc
        pos = self.positions
        degree = np.bincount(self.edges.ravel(), minlength=len(self))
        return pd.DataFrame(
            {
                "map": [self.map_names[m] for m in self.map_ids],
                "map_id": self.map_ids,
                "node": self.node_index,
                "x": pos[:, 0],
                "y": pos[:, 1],
                "heading": self.headings,
                "label": self.labels,
                "degree": degree,
                "scan": list(self.scans),
            }
        )

    def __repr__(self):
        return (
            f"NodeTable(n_rows={len(self)}, n_maps={self.n_maps}, "
            f"n_edges={sum(g.n_edges for g in self.graphs)})"
        )
