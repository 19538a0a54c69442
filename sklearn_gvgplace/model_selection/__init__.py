"""The paper's evaluation protocol: leave-many-out and transductive CV."""

from ._split import LeaveManyOut
from ._transductive import transductive_cross_validate

__all__ = ["LeaveManyOut", "transductive_cross_validate"]
