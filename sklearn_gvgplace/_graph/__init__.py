"""The data model: occupancy grids, place graphs and the scikit-learn row container.

A :class:`PlaceGraph` is one map: the nodes of its generalized Voronoi graph with
their poses, laser scans and labels, and optionally the occupancy grid they were
taken in. A :class:`NodeTable` stacks the nodes of many maps as scikit-learn rows;
indexing it returns the induced sub-graph, so the graph travels with the rows
through ``cross_validate`` and ``GridSearchCV``.
"""

from ._node_table import NodeTable
from ._occupancy_grid import OccupancyGrid
from ._place_graph import PAPER_CLASS_NAMES, PlaceGraph, default_beam_angles

__all__ = [
    "PAPER_CLASS_NAMES",
    "NodeTable",
    "OccupancyGrid",
    "PlaceGraph",
    "default_beam_angles",
]
