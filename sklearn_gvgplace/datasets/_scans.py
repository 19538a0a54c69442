"""The last step of every loader and of the generator: a place graph with scans."""

import numpy as np

from .._graph import PlaceGraph
from ..utils._sensor import DEFAULT_MAX_RANGE

__all__ = ["scanned_place_graph"]


def scanned_place_graph(
    positions,
    edges,
    *,
    n_beams=180,
    fov=np.pi,
    max_range=DEFAULT_MAX_RANGE,
    noise_std=0.0,
    heading="neighbor",
    unknown="occupied",
    random_state=None,
    **graph_params,
):
    """A :class:`~sklearn_gvgplace.PlaceGraph` with scans ray-cast at its nodes.

    ``graph_params`` (``labels``, ``class_names``, ``grid``, ``label_raster``,
    ``name``, ``node_attrs``) go to the graph, which keeps ``max_range``; the
    other arguments are those of
    :func:`~sklearn_gvgplace.raycast.simulate_scans`, cast on ``grid``.
    """
    from ..raycast import simulate_scans

    graph = PlaceGraph(positions, edges, max_range=max_range, **graph_params)
    return simulate_scans(
        graph,
        n_beams=n_beams,
        fov=fov,
        max_range=max_range,
        noise_std=noise_std,
        heading=heading,
        unknown=unknown,
        random_state=random_state,
    )
