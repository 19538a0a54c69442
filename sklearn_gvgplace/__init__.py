"""Semantic place classification on generalized Voronoi graphs (Liao et al. 2016).

The method of Liao, Kodagoda, Wang, Shi and Liu, "Place classification with a
graph regularized deep neural network model", as scikit-learn estimators:

- :class:`MultiLayerGVGTransformer` builds the multi-layer inputs of
  hierarchical GVGs (fused 360-degree virtual scans, completeness, adjacency);
- :class:`GraphRegularizedSAEClassifier` is the per-layer graph-regularized
  stacked-autoencoder classifier, trained semi-supervised (y = -1: unlabelled);
- :class:`ConfidenceTreeFuser` fuses the layers' predictions on confidence trees.
"""

__version__ = "0.1.0"

# The public names load on first use (PEP 562): ``import sklearn_gvgplace``
# costs nothing, and a script that only reads maps or builds GVGs never pays
# for torch, which only the network and the model files need.
_LAZY = {
    "PAPER_CLASS_NAMES": "_graph",
    "NodeTable": "_graph",
    "OccupancyGrid": "_graph",
    "PlaceGraph": "_graph",
    "make_gvg_pipeline": "_pipeline",
    "make_paper_pipeline": "_pipeline",
    "GraphCRFClassifier": "baselines",
    "LaserScanFeatures": "baselines",
    "MapCalibratedClassifierCV": "calibration",
    "SyntheticDrawEnsemble": "ensemble",
    "ConfidenceTreeFuser": "fusion",
    "fuse_confidence_trees": "fusion",
    "labeled_accuracy": "metrics",
    "labeled_accuracy_score": "metrics",
    "LeaveManyOut": "model_selection",
    "transductive_cross_validate": "model_selection",
    "LayeredGraph": "multilayer",
    "MultiLayerGVGTransformer": "multilayer",
    "GraphRegularizedSAEClassifier": "neural_network",
    "load_model": "persistence",
    "read_metadata": "persistence",
    "save_model": "persistence",
}


# Renamed in 0.2.0 (one, American, spelling of the API); the old names still
# resolve, with a FutureWarning, until 0.4.0.
_RENAMED = {
    "labelled_accuracy": "labeled_accuracy",
    "labelled_accuracy_score": "labeled_accuracy_score",
}
_RENAMED_RESOLVER = None


def __getattr__(name):
    import importlib

    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in _RENAMED:
        return _renamed_getattr()(name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _renamed_getattr():
    """The resolver of the renamed names, made once (it warns once a name)."""
    global _RENAMED_RESOLVER
    if _RENAMED_RESOLVER is None:
        from .utils._deprecation import renamed_names_getattr

        _RENAMED_RESOLVER = renamed_names_getattr(
            __name__, _RENAMED, since="0.2.0", removed="0.4.0", stacklevel=3
        )
    return _RENAMED_RESOLVER


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "PAPER_CLASS_NAMES",
    "ConfidenceTreeFuser",
    "GraphCRFClassifier",
    "GraphRegularizedSAEClassifier",
    "LaserScanFeatures",
    "LayeredGraph",
    "LeaveManyOut",
    "MapCalibratedClassifierCV",
    "MultiLayerGVGTransformer",
    "NodeTable",
    "OccupancyGrid",
    "PlaceGraph",
    "SyntheticDrawEnsemble",
    "__version__",
    "fuse_confidence_trees",
    "labeled_accuracy",
    "labeled_accuracy_score",
    "load_model",
    "make_gvg_pipeline",
    "make_paper_pipeline",
    "read_metadata",
    "save_model",
    "transductive_cross_validate",
]
