"""Figures of maps, graphs, scans and layers (matplotlib, imported lazily)."""

import numpy as np

from ..utils import induced_edges

__all__ = [
    "plot_fused_scan",
    "plot_layers",
    "plot_place_graph",
    "plot_scan",
]

# One colour per class code (0 and -1: unlabelled), colour-blind friendly.
_CLASS_COLOURS = {
    -1: "#9e9e9e",
    1: "#0072b2",
    2: "#e69f00",
    3: "#009e73",
    4: "#cc79a7",
    5: "#56b4e9",
    6: "#d55e00",
}


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "Plotting needs matplotlib: pip install 'sklearn-gvgplace[plot]'."
        ) from exc
    return plt


def _axes(ax, **subplot_kw):
    if ax is None:
        _, ax = _pyplot().subplots(subplot_kw=subplot_kw)
    return ax


def _colour(label):
    return _CLASS_COLOURS.get(int(label), "#444444")


def _draw_grid(ax, grid):
    if grid is None:
        return
    xmin, xmax, ymin, ymax = grid.extent
    image = np.where(grid.occupied, 0.0, np.where(grid.unknown, 0.75, 1.0))
    ax.imshow(
        image,
        cmap="gray",
        vmin=0,
        vmax=1,
        origin="upper",
        extent=(xmin, xmax, ymin, ymax),
        interpolation="nearest",
    )


def _draw_edges(ax, positions, edges, **kw):
    from matplotlib.collections import LineCollection

    if len(edges):
        segments = positions[np.asarray(edges)]
        ax.add_collection(LineCollection(segments, **kw))


def plot_place_graph(
    graph,
    ax=None,
    *,
    labels=None,
    errors=None,
    show_grid=True,
    node_size=10,
    title=None,
    legend=True,
):
    """Draw a map with its GVG, nodes coloured by class.

    Parameters
    ----------
    graph : PlaceGraph
        The map.
    ax : matplotlib Axes, default=None
        Where to draw; a new figure when None.
    labels : array-like of shape (n_nodes,), default=None
        Labels to colour by (e.g. predictions); the graph's labels by default.
    errors : array-like of bool of shape (n_nodes,), default=None
        Nodes to mark as misclassified (a black cross).
    show_grid : bool, default=True
        Draw the occupancy grid underneath.
    node_size : float, default=10
        Marker size of the nodes.
    title : str, default=None
        Axes title; the map's name by default.
    legend : bool, default=True
        Add a legend of the classes.

    Returns
    -------
    ax : matplotlib Axes

    Examples
    --------
    >>> from sklearn_gvgplace import PlaceGraph
    >>> from sklearn_gvgplace.plotting import plot_place_graph
    >>> ax = plot_place_graph(PlaceGraph([[0, 0], [1, 0]], [[0, 1]], labels=[3, 1]))
    """
    ax = _axes(ax)
    if show_grid:
        _draw_grid(ax, graph.grid)
    labels = graph.labels if labels is None else np.asarray(labels)
    _draw_edges(ax, graph.positions, graph.edges, colors="#555555", linewidths=0.6)
    for code in np.unique(labels):
        mask = labels == code
        name = graph.class_names.get(int(code), "unlabelled" if code == -1 else code)
        ax.scatter(
            *graph.positions[mask].T,
            s=node_size,
            c=_colour(code),
            label=f"{code}: {name}" if code != -1 else "unlabelled",
            zorder=3,
        )
    if errors is not None:
        errors = np.asarray(errors, dtype=bool)
        if errors.any():
            ax.scatter(
                *graph.positions[errors].T,
                s=node_size * 2.5,
                marker="x",
                c="black",
                linewidths=0.8,
                label=f"error ({errors.sum()})",
                zorder=4,
            )
    ax.set_aspect("equal")
    ax.set_title(graph.name if title is None else title)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if legend:
        ax.legend(loc="best", fontsize="small", markerscale=1.5)
    ax.autoscale_view()
    return ax


def plot_scan(graph, node, ax=None, *, show_grid=True, max_range=None):
    """Draw one node's laser scan in the world frame, over the map.

    Parameters
    ----------
    graph : PlaceGraph
        A map with scans.
    node : int
        Index of the node.
    ax : matplotlib Axes, default=None
    show_grid : bool, default=True
    max_range : float, default=None
        Beams without return are drawn (dashed) to this range; the graph's
        ``max_range`` by default.

    Returns
    -------
    ax : matplotlib Axes

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import PlaceGraph
    >>> from sklearn_gvgplace.plotting import plot_scan
    >>> g = PlaceGraph([[0, 0]], [], scans=np.full((1, 180), 2.0))
    >>> ax = plot_scan(g, 0)
    """
    if graph.scans is None:
        raise ValueError(f"map {graph.name!r} has no scans to plot.")
    if not 0 <= node < graph.n_nodes:
        raise ValueError(f"node {node} is not in map {graph.name!r}.")
    ax = _axes(ax)
    if show_grid:
        _draw_grid(ax, graph.grid)
    max_range = graph.max_range if max_range is None else max_range
    p = graph.positions[node]
    angles = graph.headings[node] + graph.beam_angles
    r = graph.scans[node]
    hit = r <= graph.max_range
    ends = p + np.minimum(r, max_range)[:, None] * np.c_[np.cos(angles), np.sin(angles)]
    _draw_edges(
        ax,
        np.vstack([np.repeat(p[None], hit.sum(), 0), ends[hit]]),
        np.c_[np.arange(hit.sum()), hit.sum() + np.arange(hit.sum())],
        colors="#f4a582",
        linewidths=0.4,
    )
    ax.scatter(*ends[hit].T, s=3, c="#b2182b", label="returns", zorder=3)
    if (~hit).any():
        ax.scatter(*ends[~hit].T, s=3, c="#999999", marker=".", label="no return")
    ax.scatter(*p, s=40, c="black", marker="*", label=f"node {node}", zorder=4)
    ax.set_aspect("equal")
    ax.set_title(f"{graph.name}: scan of node {node}")
    ax.legend(loc="best", fontsize="small")
    return ax


def _layer_map_mask(layered, layer, map_id):
    node_index = layered.layers[layer].node_index
    return layered.map_ids[node_index] == map_id


def plot_layers(layered, map_id=None, *, axes=None, grid=None, node_size=8):
    """Draw the layers of one map's hierarchical GVG (the paper's Figure 3).

    End-nodes (removed in the next layer) are red, kept nodes black.

    Parameters
    ----------
    layered : LayeredGraph
        Output of :class:`~sklearn_gvgplace.MultiLayerGVGTransformer`.
    map_id : int, default=None
        Which map (a value of ``layered.map_ids``); the first one by default.
    axes : sequence of matplotlib Axes, default=None
        One per layer; a new figure when None.
    grid : OccupancyGrid, default=None
        Map to draw underneath.
    node_size : float, default=8

    Returns
    -------
    axes : ndarray of matplotlib Axes

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable, PlaceGraph
    >>> from sklearn_gvgplace.plotting import plot_layers
    >>> g = PlaceGraph([[0, 0], [1, 0], [2, 0]], [[0, 1], [1, 2]],
    ...                scans=np.full((3, 180), 2.0))
    >>> layered = MultiLayerGVGTransformer(n_layers=2).fit_transform(
    ...     NodeTable.from_graphs([g]))
    >>> axes = plot_layers(layered)
    """
    plt = _pyplot()
    if map_id is None:
        map_id = layered.map_ids[0]
    if axes is None:
        _, axes = plt.subplots(
            1, layered.n_layers, figsize=(4.5 * layered.n_layers, 4), squeeze=False
        )
        axes = axes[0]
    axes = np.atleast_1d(axes)
    for level, (ax, layer) in enumerate(zip(axes, layered.layers)):
        mask = _layer_map_mask(layered, level, map_id)
        local = np.flatnonzero(mask)
        edges, _ = induced_edges(layer.edges, local, layer.n_nodes)
        positions = layer.positions[local]
        _draw_grid(ax, grid)
        _draw_edges(ax, positions, edges, colors="#777777", linewidths=0.6)
        degree = np.bincount(edges.ravel(), minlength=local.size)
        end = degree == 1
        ax.scatter(*positions[~end].T, s=node_size, c="black", zorder=3)
        ax.scatter(*positions[end].T, s=node_size * 1.5, c="red", marker="*", zorder=3)
        ax.set_title(f"layer {level + 1}: {local.size} nodes, {end.sum()} end-nodes")
        ax.set_aspect("equal")
    return axes


def plot_fused_scan(layered, layer, node, ax=None):
    """One node's fused scan before and after interpolation (the paper's Figure 4).

    Parameters
    ----------
    layered : LayeredGraph
    layer : int
        A layer above the bottom one (0-based, so 1 is the paper's layer 2).
    node : int
        Index of the node within that layer.
    ax : matplotlib Axes, default=None
        A polar axes is created when None.

    Returns
    -------
    ax : matplotlib Axes

    Examples
    --------
    The fused scan of the middle one of three nodes that see walls 1 m away:

    >>> import numpy as np
    >>> from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable, PlaceGraph
    >>> from sklearn_gvgplace.plotting import plot_fused_scan
    >>> corridor = PlaceGraph([[0, 0], [1, 0], [2, 0]], [[0, 1], [1, 2]],
    ...                       scans=np.full((3, 180), 1.0))
    >>> ax = plot_fused_scan(
    ...     MultiLayerGVGTransformer(n_layers=2).fit_transform(
    ...         NodeTable.from_graphs([corridor])), 1, 0)
    """
    if not 1 <= layer < layered.n_layers:
        raise ValueError(
            f"layer must be in [1, {layered.n_layers}) (layer 0 holds raw scans)."
        )
    data = layered.layers[layer]
    if not 0 <= node < data.n_nodes:
        raise ValueError(f"node {node} is not in layer {layer} ({data.n_nodes} nodes).")
    ax = _axes(ax) if ax is not None else _axes(None, projection="polar")
    r = data.ranges[node]
    r_hat = data.features[node]
    theta = 2 * np.pi * np.arange(r.size) / r.size
    hit = np.isfinite(r)
    ax.plot(theta, r_hat, color="#cccccc", linewidth=0.8, zorder=1)
    ax.scatter(theta[hit], r[hit], s=4, c="#2166ac", label="r (ray-cast returns)")
    ax.scatter(theta[~hit], r_hat[~hit], s=4, c="magenta", label="interpolated (r-hat)")
    q = data.completeness[node]
    ax.set_title(f"layer {layer + 1}, node {node}: q = {hit.sum()}/{r.size} = {q:.3f}")
    ax.legend(loc="lower left", fontsize="small")
    return ax
