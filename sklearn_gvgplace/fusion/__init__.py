"""Decision on confidence trees (Liao et al. 2016, Section III-B), and voting."""

from ._confidence_tree import fuse_confidence_trees
from ._doorway_rule import doorway_rule
from ._fuser import ConfidenceTreeFuser
from ._room_vote import room_vote
from ._voting import SemiSupervisedVotingClassifier

__all__ = [
    "ConfidenceTreeFuser",
    "SemiSupervisedVotingClassifier",
    "doorway_rule",
    "fuse_confidence_trees",
    "room_vote",
]
