"""Generalized Voronoi graph (GVG) extraction and room segmentation of
occupancy grids."""

from ._extract import extract_gvg
from ._rooms import (
    ROOM_SHAPE_FEATURES,
    ROOM_TOPOLOGY_FEATURES,
    node_doorways,
    node_rooms,
    room_shapes,
    room_topology,
    segment_rooms,
)

__all__ = [
    "ROOM_SHAPE_FEATURES",
    "ROOM_TOPOLOGY_FEATURES",
    "extract_gvg",
    "node_doorways",
    "node_rooms",
    "room_shapes",
    "room_topology",
    "segment_rooms",
]
