"""Generalized Voronoi graph (GVG) extraction and room segmentation of
occupancy grids."""

from ._extract import extract_gvg
from ._rooms import node_doorways, node_rooms, segment_rooms

__all__ = ["extract_gvg", "node_doorways", "node_rooms", "segment_rooms"]
