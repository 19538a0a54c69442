"""Semantic place classification on generalized Voronoi graphs (Liao et al. 2016).

The method of Liao, Kodagoda, Wang, Shi and Liu, "Place classification with a
graph regularized deep neural network model", as scikit-learn estimators:

- :class:`MultiLayerGVGTransformer` builds the multi-layer inputs of
  hierarchical GVGs (fused 360-degree virtual scans, completeness, adjacency);
- :class:`GraphRegularizedSAEClassifier` is the per-layer graph-regularized
  stacked-autoencoder classifier, trained semi-supervised (y = -1: unlabelled);
- :class:`ConfidenceTreeFuser` fuses the layers' predictions on confidence trees.
"""

from ._graph import PAPER_CLASS_NAMES, NodeTable, OccupancyGrid, PlaceGraph
from ._pipeline import make_gvg_pipeline, make_paper_pipeline
from .baselines import GraphCRFClassifier, LaserScanFeatures
from .fusion import ConfidenceTreeFuser, fuse_confidence_trees
from .metrics import labelled_accuracy, labelled_accuracy_score
from .model_selection import LeaveManyOut, transductive_cross_validate
from .multilayer import LayeredGraph, MultiLayerGVGTransformer
from .neural_network import GraphRegularizedSAEClassifier
from .persistence import load_model, read_metadata, save_model

__version__ = "0.1.0"

__all__ = [
    "PAPER_CLASS_NAMES",
    "ConfidenceTreeFuser",
    "GraphCRFClassifier",
    "GraphRegularizedSAEClassifier",
    "LaserScanFeatures",
    "LayeredGraph",
    "LeaveManyOut",
    "MultiLayerGVGTransformer",
    "NodeTable",
    "OccupancyGrid",
    "PlaceGraph",
    "__version__",
    "fuse_confidence_trees",
    "labelled_accuracy",
    "labelled_accuracy_score",
    "load_model",
    "make_gvg_pipeline",
    "make_paper_pipeline",
    "read_metadata",
    "save_model",
    "transductive_cross_validate",
]
