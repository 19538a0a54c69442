"""Test-session set-up shared by the test suite and the doctests."""

import os

import matplotlib

# Figures are written to files, never shown.
matplotlib.use("Agg")
os.environ.setdefault("TQDM_DISABLE", "1")

# Running the package as a script is not a module to import for doctests.
collect_ignore = ["sklearn_gvgplace/__main__.py"]
