"""Hierarchical GVGs: one coarsening step of Algorithm 1 on the graph alone."""

import heapq

import numpy as np
from numba import njit
from scipy import sparse
from scipy.sparse.csgraph import connected_components

from ..utils import symmetric_csr

__all__ = ["coarsen_graph", "neighbor_lists"]


def neighbor_lists(n_nodes, edges, *, positions=None, radius=None):
    """CSR-style neighbour lists ``(indptr, indices)`` of an undirected graph.

    Parameters
    ----------
    n_nodes : int
        Number of nodes.
    edges : array-like of shape (n_edges, 2)
        Undirected edges, each once.
    positions : ndarray of shape (n_nodes, 2), default=None
        Node positions in metres; required with ``radius``.
    radius : float, default=None
        With None, node i's neighbours are the nodes it shares an edge with.
        With a radius in metres, they are also every node within that distance
        of i along the graph (the sum of the Euclidean lengths of the edges
        on the shortest path). A node is never its own neighbour.

    Returns
    -------
    indptr, indices : ndarray of int64
        Node i's neighbours are ``indices[indptr[i]:indptr[i + 1]]``, sorted.

    Examples
    --------
    A path of four nodes 1 m apart: within 2 m, node 0 reaches nodes 1 and 2.

    >>> import numpy as np
    >>> from sklearn_gvgplace.multilayer import neighbor_lists
    >>> edges = [[0, 1], [1, 2], [2, 3]]
    >>> positions = np.array([[0.0, 0], [1, 0], [2, 0], [3, 0]])
    >>> indptr, indices = neighbor_lists(4, edges, positions=positions, radius=2.0)
    >>> indices[indptr[0] : indptr[1]].tolist()
    [1, 2]
    """
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    adj = symmetric_csr(n_nodes, edges[:, 0], edges[:, 1])
    if radius is not None and n_nodes:
        positions = np.asarray(positions, dtype=np.float64)
        rows = np.repeat(np.arange(n_nodes), np.diff(adj.indptr))
        lengths = np.linalg.norm(positions[rows] - positions[adj.indices], axis=1)
        within = _within_geodesic_radius(
            adj.indptr.astype(np.int64),
            adj.indices.astype(np.int64),
            lengths,
            float(radius),
        )
        adj = (adj + within).tocsr()
    adj.sort_indices()
    return adj.indptr.astype(np.int64), adj.indices.astype(np.int64)


def _within_geodesic_radius(indptr, indices, lengths, radius):
    """Sparse 0/1 matrix of the pairs (i, j != i) within ``radius`` along the graph.

    scipy's ``dijkstra(limit=...)`` returns a dense (sources x nodes) matrix,
    quadratic on a big map; this bounded search touches only each node's
    neighbourhood.
    """
    n = indptr.size - 1
    counts, targets = _bounded_dijkstra(indptr, indices, lengths, radius)
    rows = np.repeat(np.arange(n), counts)
    return sparse.csr_matrix((np.ones(targets.size), (rows, targets)), shape=(n, n))


@njit(cache=True)
def _bounded_dijkstra(indptr, indices, lengths, radius):
    n = indptr.size - 1
    dist = np.full(n, np.inf)
    counts = np.zeros(n, dtype=np.int64)
    targets = np.empty(max(16, 4 * indices.size), dtype=np.int64)
    n_targets = 0
    touched = np.empty(n, dtype=np.int64)
    for source in range(n):
        n_touched = 1
        touched[0] = source
        dist[source] = 0.0
        heap = [(0.0, source)]
        while heap:
            d, i = heapq.heappop(heap)
            if d > dist[i]:
                continue  # a stale entry: i was reached by a shorter path
            if i != source:
                if n_targets == targets.size:
                    grown = np.empty(2 * targets.size, dtype=np.int64)
                    grown[:n_targets] = targets[:n_targets]
                    targets = grown
                targets[n_targets] = i
                n_targets += 1
                counts[source] += 1
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                nd = d + lengths[k]
                if nd <= radius and nd < dist[j]:
                    if dist[j] == np.inf:
                        touched[n_touched] = j
                        n_touched += 1
                    dist[j] = nd
                    heapq.heappush(heap, (nd, j))
        for t in range(n_touched):
            dist[touched[t]] = np.inf
    return counts, targets[:n_targets]


def coarsen_graph(n_nodes, edges):
    """One step of the paper's Algorithm 1 on the topology.

    A node with more than one neighbour is kept; an end-node (exactly one
    neighbour) is removed and becomes a child of that neighbour in the
    confidence tree; a kept node is its own child. Edges between kept nodes are
    kept. A connected component in which no node would be kept (an isolated
    node, a pair of end-nodes) keeps its lowest-index node as representative,
    so every node has exactly one parent.

    Parameters
    ----------
    n_nodes : int
        Number of nodes of the layer.
    edges : array-like of shape (n_edges, 2)
        Undirected edges of the layer, each once.

    Returns
    -------
    kept : ndarray of shape (n_kept,)
        Indices (in this layer) of the nodes of the next layer, increasing.
    parent : ndarray of shape (n_nodes,)
        Index in the next layer of each node's parent.
    next_edges : ndarray of shape (n_next_edges, 2)
        Edges of the next layer, in next-layer indices.

    Examples
    --------
    The paper's Figure 2: v1 joined to v2, v5 and v6; v2 to v3 and v4; v6 to v7
    and v8 (0-based here).

    >>> from sklearn_gvgplace.multilayer import coarsen_graph
    >>> edges = [[0, 1], [0, 4], [0, 5], [1, 2], [1, 3], [5, 6], [5, 7]]
    >>> kept, parent, next_edges = coarsen_graph(8, edges)
    >>> kept.tolist(), parent.tolist(), next_edges.tolist()
    ([0, 1, 5], [0, 1, 1, 1, 0, 2, 2, 2], [[0, 1], [0, 2]])
    """
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    degree = np.bincount(edges.ravel(), minlength=n_nodes)
    keep = degree > 1
    if n_nodes:
        adj = sparse.csr_matrix(
            (np.ones(edges.shape[0]), (edges[:, 0], edges[:, 1])),
            shape=(n_nodes, n_nodes),
        )
        n_comp, comp = connected_components(adj, directed=False)
        has_kept = np.zeros(n_comp, dtype=bool)
        has_kept[comp[keep]] = True
        # Lowest-index node of each component: its first occurrence.
        _, first = np.unique(comp, return_index=True)
        keep[first[~has_kept]] = True

    # Each removed node has exactly one neighbour (degree 0 nodes are always
    # representatives): that neighbour is its parent.
    parent_old = np.arange(n_nodes)
    removed = ~keep
    if removed.any():
        e_rm0 = removed[edges[:, 0]]
        e_rm1 = removed[edges[:, 1]]
        parent_old[edges[e_rm0, 0]] = edges[e_rm0, 1]
        parent_old[edges[e_rm1, 1]] = edges[e_rm1, 0]
    kept = np.flatnonzero(keep)
    new_index = np.cumsum(keep) - 1
    parent = new_index[parent_old]
    both = keep[edges[:, 0]] & keep[edges[:, 1]]
    next_edges = new_index[edges[both]].reshape(-1, 2)
    return kept, parent.astype(np.int64), next_edges.astype(np.int64)
