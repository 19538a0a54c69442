"""A pretrained place classifier that labels a new map without refitting.

``load_pretrained()`` returns the default pipeline fitted on labelled
synthetic buildings and, without their labels, on every real map the package
is tested on (the labels of other buildings cost accuracy on a new one); the
file ships inside the package, saved without pickle. ``python -m
sklearn_gvgplace.pretrained build --data-dir PATH`` rebuilds it: two builds by
the same version in the same environment are the same file bit for bit (the
shipped one was built by 0.1.0, whose virtual scans clamped differently; see
the changelog). Other package versions or another CPU change the last bits
of the inputs, and the fits amplify them into other networks.
"""

from ._model import (
    PRETRAINED_FILE,
    adapt_to_map,
    build_pretrained,
    load_pretrained,
    pretrained_report,
    pretrained_training_maps,
    pretrained_training_table,
)

__all__ = [
    "PRETRAINED_FILE",
    "adapt_to_map",
    "build_pretrained",
    "load_pretrained",
    "pretrained_report",
    "pretrained_training_maps",
    "pretrained_training_table",
]
