"""The scikit-learn row container: the nodes of many maps, graph included."""

import numpy as np

from ..utils import DEFAULT_MAX_RANGE, symmetric_csr
from ._checks import _normalise_index
from ._place_graph import PlaceGraph

__all__ = ["NodeTable"]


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
        return max((g.max_range for g in self.graphs), default=DEFAULT_MAX_RANGE)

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
        e = self.edges
        d = np.linalg.norm(self.positions[e[:, 0]] - self.positions[e[:, 1]], axis=1)
        return symmetric_csr(len(self), e[:, 0], e[:, 1], d)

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
