"""The last step of every loader and of the generator: a place graph with scans."""

from .._graph import PlaceGraph
from ..utils._sensor import DEFAULT_MAX_RANGE

__all__ = ["scanned_place_graph"]


def scanned_place_graph(
    positions,
    edges,
    *,
    labels,
    class_names,
    grid,
    name,
    node_attrs,
    label_raster=None,
    max_range=DEFAULT_MAX_RANGE,
    **scan_params,
):
    """A :class:`~sklearn_gvgplace.PlaceGraph` with scans ray-cast at its nodes.

    The graph keeps ``max_range``, the range of its scans;
    ``scan_params`` are the other arguments of
    :func:`~sklearn_gvgplace.raycast.simulate_scans` (``n_beams``,
    ``noise_std``, ``heading``, ...), cast on ``grid``.
    """
    from ..raycast import simulate_scans

    graph = PlaceGraph(
        positions,
        edges,
        labels=labels,
        class_names=class_names,
        max_range=max_range,
        grid=grid,
        label_raster=label_raster,
        name=name,
        node_attrs=node_attrs,
    )
    return simulate_scans(graph, max_range=max_range, **scan_params)
