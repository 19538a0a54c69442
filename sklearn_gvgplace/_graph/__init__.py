"""The data model: occupancy grids, place graphs and the scikit-learn row container."""

from ._place_graph import (
    PAPER_CLASS_NAMES,
    NodeTable,
    OccupancyGrid,
    PlaceGraph,
    default_beam_angles,
)

__all__ = [
    "PAPER_CLASS_NAMES",
    "NodeTable",
    "OccupancyGrid",
    "PlaceGraph",
    "default_beam_angles",
]
