"""Multi-layer inputs from hierarchical GVGs (Liao et al. 2016, Section III-A)."""

from ..utils._deprecation import renamed_names_getattr
from ._hierarchy import coarsen_graph, neighbor_lists
from ._transformer import Layer, LayeredGraph, MultiLayerGVGTransformer, graph_weights
from ._virtual_scan import fuse_virtual_scans

__all__ = [
    "Layer",
    "LayeredGraph",
    "MultiLayerGVGTransformer",
    "coarsen_graph",
    "fuse_virtual_scans",
    "graph_weights",
    "neighbor_lists",
]

# Renamed in 0.2.0 (one, American, spelling of the API); the old names
# still resolve, with a FutureWarning, until 0.4.0.
__getattr__ = renamed_names_getattr(
    __name__,
    {
        "neighbour_lists": "neighbor_lists",
    },
    since="0.2.0",
    removed="0.4.0",
)
