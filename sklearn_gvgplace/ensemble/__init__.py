"""Ensembles over the training data: members trained on different buildings."""

from ._draws import SyntheticDrawEnsemble

__all__ = ["SyntheticDrawEnsemble"]
