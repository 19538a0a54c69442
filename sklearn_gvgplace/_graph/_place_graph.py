"""One map: the places of a generalized Voronoi graph with their laser scans."""

from __future__ import annotations

import numpy as np

from ..utils import DEFAULT_MAX_RANGE, induced_edges, symmetric_csr
from ._checks import _as_edges, _first_bad_row, _normalise_index
from ._occupancy_grid import OccupancyGrid

__all__ = ["PAPER_CLASS_NAMES", "PlaceGraph", "default_beam_angles"]

#: The paper's three classes.
PAPER_CLASS_NAMES = {1: "room", 2: "group space", 3: "corridor"}


def default_beam_angles(n_beams, fov=np.pi):
    """Beam angles relative to the heading: ``n_beams`` evenly spread over ``fov``.

    For 180 beams over pi this is ``deg2rad(arange(180) - 89.5)``: 1 degree apart,
    centred on the heading.
    """
    return (np.arange(n_beams) - (n_beams - 1) / 2.0) * (fov / n_beams)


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
        max_range=DEFAULT_MAX_RANGE,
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
        i, j = self.edges.T
        return symmetric_csr(self.n_nodes, i, j, self.edge_lengths())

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
        if np.unique(index).size != index.size:
            raise ValueError(
                f"map {self.name!r}: a sub-graph cannot repeat nodes; got duplicate "
                "indices."
            )
        edges, _ = induced_edges(self.edges, index, self.n_nodes)
        return self._replace(
            positions=self.positions[index],
            edges=edges,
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
            max_range=G.graph.get("max_range", DEFAULT_MAX_RANGE),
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
