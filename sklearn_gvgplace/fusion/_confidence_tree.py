"""Decision on confidence trees: the paper's Algorithm 2, vectorised over nodes."""

import numpy as np

__all__ = ["fuse_confidence_trees"]


def _validate(parents, labels, confidences):
    labels = [np.asarray(v) for v in labels]
    confidences = [np.asarray(v, dtype=np.float64) for v in confidences]
    if len(labels) == 0:
        raise ValueError("fuse_confidence_trees needs at least one layer.")
    if len(confidences) != len(labels):
        raise ValueError(
            f"labels has {len(labels)} layers but confidences has {len(confidences)}."
        )
    if len(parents) != len(labels) - 1:
        raise ValueError(
            f"parents must hold one array per layer but the top one: "
            f"{len(labels) - 1} for {len(labels)} layers, got {len(parents)}."
        )
    for level, (lab, conf) in enumerate(zip(labels, confidences)):
        if lab.ndim != 1 or conf.shape != lab.shape:
            raise ValueError(
                f"layer {level}: labels {lab.shape} and confidences {conf.shape} "
                "must be 1-D arrays of the same length."
            )
        if not np.all(np.isfinite(conf)):
            raise ValueError(f"layer {level}: confidences must be finite.")
    checked = []
    for level, par in enumerate(parents):
        par = np.asarray(par)
        if par.shape != labels[level].shape or not np.issubdtype(par.dtype, np.integer):
            raise ValueError(
                f"parents[{level}] must be an integer array with one entry per node "
                f"of layer {level} ({labels[level].size}), got {par.shape} "
                f"{par.dtype}."
            )
        n_up = labels[level + 1].size
        if par.size and (par.min() < 0 or par.max() >= n_up):
            raise ValueError(
                f"parents[{level}] names nodes outside layer {level + 1} "
                f"(which has {n_up} nodes)."
            )
        checked.append(par.astype(np.int64))
    return checked, labels, confidences


def fuse_confidence_trees(parents, labels, confidences, *, return_layer=False):
    """Fused labels of the bottom-layer nodes (Liao et al. 2016, Algorithm 2).

    Bottom-up, each node's optimised confidence is the larger of its own
    confidence and the mean optimised confidence of its children. Where its own
    wins (ties included, as in Algorithm 2's ``else`` branch), all its
    descendants take its label; a higher ancestor that wins overrides a lower
    one. A bottom node whose ancestors never win keeps its own label.

    Parameters
    ----------
    parents : list of L-1 array-like of int
        ``parents[l][i]`` is the index, in layer ``l + 1``, of the parent of node
        ``i`` of layer ``l`` (layers counted from 0 = bottom).
    labels : list of L array-like
        Predicted label of every node of each layer.
    confidences : list of L array-like of float
        Confidence of every node of each layer (the paper's c = p * q).
    return_layer : bool, default=False
        Also return, for every bottom node, the layer whose label it took.

    Returns
    -------
    fused : ndarray of shape (n_bottom,)
        The optimised labels of the bottom-layer nodes.
    layer : ndarray of shape (n_bottom,)
        Only when ``return_layer``: the layer each label comes from.

    Examples
    --------
    The decision example of the paper's Figure 5:

    >>> from sklearn_gvgplace.fusion import fuse_confidence_trees
    >>> parents = [[0, 1, 1, 1, 0, 2, 2, 2], [0, 0, 0]]
    >>> labels = [[0, 1, 1, 2, 2, 0, 1, 2], [1, 0, 2], [0]]
    >>> confidences = [[0.6, 0.5, 0.4, 0.4, 0.6, 0.3, 0.3, 0.3],
    ...                [0.8, 0.3, 0.9], [0.6]]
    >>> fuse_confidence_trees(parents, labels, confidences).tolist()
    [1, 1, 1, 2, 1, 2, 2, 2]
    """
    parents, labels, confidences = _validate(parents, labels, confidences)
    fused = labels[0].copy()
    source = np.zeros(fused.size, dtype=np.int64)
    optimised = confidences[0]
    ancestor = np.arange(fused.size)
    for level in range(1, len(labels)):
        par = parents[level - 1]
        n_up = labels[level].size
        total = np.bincount(par, weights=optimised, minlength=n_up)
        count = np.bincount(par, minlength=n_up)
        own = confidences[level]
        with np.errstate(invalid="ignore", divide="ignore"):
            children_mean = np.where(count > 0, total / np.maximum(count, 1), -np.inf)
        wins = ~(children_mean > own)
        optimised = np.where(wins, own, children_mean)
        ancestor = par[ancestor]
        take = wins[ancestor]
        fused = np.where(take, labels[level][ancestor], fused)
        source = np.where(take, level, source)
    if return_layer:
        return fused, source
    return fused
