"""Adjacency matrices: validation, symmetric construction, induced sub-graphs."""

import numpy as np
import scipy.sparse as sp

__all__ = ["check_graph", "induced_edges", "symmetric_csr"]


def check_graph(graph, n_samples, *, symmetric=False, name="graph"):
    """Validate a weighted adjacency aligned with ``n_samples`` rows.

    Weights must be finite and non-negative; with ``symmetric=True`` the
    matrix must also equal its transpose (up to rounding), as an undirected
    graph's does. The diagonal (self loops, which neither the graph loss of
    eq. 6 nor a Potts energy sees) and explicit zeros are dropped.

    Parameters
    ----------
    graph : {sparse matrix, sparse array, array-like} of shape (n, n)
        Edge weights ``s_ij``.
    n_samples : int
        Rows of the data the graph must be aligned with.
    symmetric : bool, default=False
        Reject a matrix that is not symmetric.
    name : str, default="graph"
        Argument name for the error messages.

    Returns
    -------
    coo : scipy.sparse.coo_array of shape (n_samples, n_samples)
        float64 weights, duplicates summed, no diagonal, no zeros.

    Raises
    ------
    ValueError
        Naming the argument, and the entry at fault: wrong shape, a
        non-finite or negative weight, or (``symmetric=True``) an entry whose
        mirror differs.

    Examples
    --------
    >>> from sklearn_gvgplace.utils import check_graph
    >>> check_graph([[1.0, 2.0], [2.0, 0.0]], 2, symmetric=True).toarray()
    array([[0., 2.],
           [2., 0.]])
    """
    if sp.issparse(graph):
        coo = sp.coo_array(graph, dtype=np.float64)
    else:
        try:
            dense = np.asarray(graph, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"{name} must be a scipy sparse matrix or a 2-d array of "
                f"non-negative weights; got {type(graph).__name__}."
            ) from exc
        if dense.ndim != 2:
            raise ValueError(
                f"{name} must be 2-D (2-dimensional, of shape (n_samples, "
                f"n_samples)); got an array of shape {dense.shape}."
            )
        coo = sp.coo_array(dense)
    if coo.shape != (n_samples, n_samples):
        raise ValueError(
            f"{name} has shape {coo.shape} but X has {n_samples} rows: {name} must "
            f"be of shape ({n_samples}, {n_samples}), aligned with the rows of X."
        )
    coo.sum_duplicates()
    data = coo.data
    bad = ~np.isfinite(data)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{name} contains a non-finite weight {data[k]} at entry "
            f"({int(coo.row[k])}, {int(coo.col[k])}); weights must be finite."
        )
    neg = data < 0
    if neg.any():
        k = int(np.flatnonzero(neg)[0])
        raise ValueError(
            f"{name} contains a negative weight {data[k]:g} at entry "
            f"({int(coo.row[k])}, {int(coo.col[k])}); edge weights must be "
            "non-negative."
        )
    keep = (data != 0) & (coo.row != coo.col)
    coo = sp.coo_array((data[keep], (coo.row[keep], coo.col[keep])), shape=coo.shape)
    if symmetric:
        csr = sp.csr_array(coo)
        asym = abs(csr - csr.T)
        if asym.nnz and asym.max() > 1e-8 * max(1.0, csr.max() if csr.nnz else 0.0):
            a = sp.coo_array(asym)
            k = int(np.argmax(a.data))
            i, j = int(a.row[k]), int(a.col[k])
            raise ValueError(
                f"{name} is not symmetric: weight({i}, {j}) = {csr[i, j]!r} but "
                f"weight({j}, {i}) = {csr[j, i]!r}; an undirected graph's "
                "adjacency equals its transpose."
            )
    return coo


def symmetric_csr(n_nodes, u, v, weights=None):
    """The symmetric ``(n_nodes, n_nodes)`` CSR matrix of undirected edges.

    Each edge ``(u[k], v[k])`` is written at both ``(u, v)`` and ``(v, u)``
    with weight ``weights[k]`` (1 when None); repeated edges add up.

    Parameters
    ----------
    n_nodes : int
    u, v : array-like of int, shape (n_edges,)
        End nodes of each edge, each edge once.
    weights : array-like of shape (n_edges,), default=None

    Returns
    -------
    adjacency : scipy.sparse.csr_matrix of shape (n_nodes, n_nodes)

    Examples
    --------
    >>> from sklearn_gvgplace.utils import symmetric_csr
    >>> symmetric_csr(3, [0, 1], [1, 2], [2.0, 5.0]).toarray()
    array([[0., 2., 0.],
           [2., 0., 5.],
           [0., 5., 0.]])
    """
    u = np.asarray(u, dtype=np.int64).ravel()
    v = np.asarray(v, dtype=np.int64).ravel()
    w = np.ones(u.size) if weights is None else np.asarray(weights).ravel()
    return sp.csr_matrix(
        (np.concatenate([w, w]), (np.concatenate([u, v]), np.concatenate([v, u]))),
        shape=(n_nodes, n_nodes),
    )


def induced_edges(edges, index, n_nodes):
    """The edges among the nodes ``index``, renumbered to positions in ``index``.

    Parameters
    ----------
    edges : array-like of int, shape (n_edges, 2)
        Edges of a graph on ``n_nodes`` nodes.
    index : array-like of int, shape (n_kept,)
        Kept nodes, without repeats; node ``index[k]`` becomes node ``k``.
    n_nodes : int

    Returns
    -------
    sub_edges : ndarray of int64, shape (n_sub_edges, 2)
        The edges whose both ends are kept, in their original order.
    kept : ndarray of bool, shape (n_edges,)
        Which of ``edges`` those are.

    Examples
    --------
    >>> from sklearn_gvgplace.utils import induced_edges
    >>> sub, kept = induced_edges([[0, 1], [1, 2], [2, 3]], [3, 2, 1], 4)
    >>> sub.tolist(), kept.tolist()
    ([[2, 1], [1, 0]], [False, True, True])
    """
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    index = np.asarray(index, dtype=np.int64).ravel()
    new_id = np.full(n_nodes, -1, dtype=np.int64)
    new_id[index] = np.arange(index.size)
    renumbered = new_id[edges]
    kept = (renumbered >= 0).all(axis=1)
    return renumbered[kept], kept
