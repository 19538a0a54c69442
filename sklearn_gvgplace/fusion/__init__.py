"""Decision on confidence trees (Liao et al. 2016, Section III-B)."""

from ._confidence_tree import fuse_confidence_trees
from ._fuser import ConfidenceTreeFuser

__all__ = ["ConfidenceTreeFuser", "fuse_confidence_trees"]
