"""Semantic place classification on generalized Voronoi graphs (Liao et al. 2016).

The method of Liao, Kodagoda, Wang, Shi and Liu, "Place classification with a
graph regularized deep neural network model", as scikit-learn estimators.
"""

from ._graph import PAPER_CLASS_NAMES, NodeTable, OccupancyGrid, PlaceGraph

__version__ = "0.1.0"

__all__ = [
    "PAPER_CLASS_NAMES",
    "NodeTable",
    "OccupancyGrid",
    "PlaceGraph",
    "__version__",
]
