"""Figures: maps with their GVG, scans, layers and fused scans.

matplotlib is imported only when a function is called (``pip install
'sklearn-gvgplace[plot]'``).
"""

from ._plots import plot_fused_scan, plot_layers, plot_place_graph, plot_scan

__all__ = ["plot_fused_scan", "plot_layers", "plot_place_graph", "plot_scan"]
