"""Generalized Voronoi graph (GVG) extraction from occupancy grids."""

from ._extract import extract_gvg

__all__ = ["extract_gvg"]
