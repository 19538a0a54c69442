"""Graph-regularised stacked autoencoders (Liao et al. 2016, Section IV)."""

from ._graph_loss import graph_regularization
from ._sae import GraphRegularizedSAEClassifier

__all__ = ["GraphRegularizedSAEClassifier", "graph_regularization"]
