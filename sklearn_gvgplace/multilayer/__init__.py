"""Multi-layer inputs from hierarchical GVGs (Liao et al. 2016, Section III-A)."""

from ._hierarchy import coarsen_graph, neighbour_lists
from ._transformer import Layer, LayeredGraph, MultiLayerGVGTransformer, graph_weights
from ._virtual_scan import fuse_virtual_scans

__all__ = [
    "Layer",
    "LayeredGraph",
    "MultiLayerGVGTransformer",
    "coarsen_graph",
    "fuse_virtual_scans",
    "graph_weights",
    "neighbour_lists",
]
