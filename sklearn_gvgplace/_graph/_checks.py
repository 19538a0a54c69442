"""Validation shared by the place graphs and the node table: edges and indices."""

import numbers

import numpy as np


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
