"""Test-session set-up shared by the test suite and the doctests."""

import os

import matplotlib

# Figures are written to files, never shown.
matplotlib.use("Agg")
os.environ.setdefault("TQDM_DISABLE", "1")

# Small test problems train fastest on one thread, and torch's thread pool
# spins badly on a shared 2-core machine.
try:
    import torch

    torch.set_num_threads(1)
except ImportError:  # pragma: no cover - torch is a dependency
    pass

# Running the package as a script is not a module to import for doctests.
collect_ignore = [
    "sklearn_gvgplace/__main__.py",
    "sklearn_gvgplace/pretrained/__main__.py",
]
