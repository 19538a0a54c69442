"""Hierarchical GVGs: one coarsening step of Algorithm 1 on the graph alone."""

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import connected_components

from ..utils import symmetric_csr

__all__ = ["coarsen_graph", "neighbor_lists"]


def neighbor_lists(n_nodes, edges):
    """CSR-style neighbour lists ``(indptr, indices)`` of an undirected graph."""
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    adj = symmetric_csr(n_nodes, edges[:, 0], edges[:, 1])
    adj.sort_indices()
    return adj.indptr.astype(np.int64), adj.indices.astype(np.int64)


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
