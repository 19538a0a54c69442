"""Baselines of the paper: hand-engineered laser features, SVM / AdaBoost, SPCoGVG.

- :class:`LaserScanFeatures`: single-scan features after Mozos et al. (2005)
  and SPCoGVG (Shi et al. 2013).
- :class:`GraphCRFClassifier`: a Potts CRF on the graph over any
  probabilistic classifier (the CRF of SPCoGVG).
- :class:`LabeledOnlyClassifier`: fits a supervised classifier on the rows
  with ``y != -1`` so it can sit in the semi-supervised pipelines.
- :func:`make_spcogvg_pipeline`, :func:`make_svm_pipeline`,
  :func:`make_adaboost_pipeline`: the baselines as one-layer pipelines of
  ``MultiLayerGVGTransformer`` and ``ConfidenceTreeFuser``, comparable with the
  paper's method by the same cross-validation code.
"""

from ..utils._deprecation import renamed_names_getattr
from ._crf import GraphCRFClassifier
from ._features import LaserScanFeatures
from ._labeled_only import LabeledOnlyClassifier
from ._pipelines import make_adaboost_pipeline, make_spcogvg_pipeline, make_svm_pipeline

__all__ = [
    "GraphCRFClassifier",
    "LabeledOnlyClassifier",
    "LaserScanFeatures",
    "make_adaboost_pipeline",
    "make_spcogvg_pipeline",
    "make_svm_pipeline",
]

# Renamed in 0.2.0 (one, American, spelling of the API); the old names
# still resolve, with a FutureWarning, until 0.4.0.
__getattr__ = renamed_names_getattr(
    __name__,
    {
        "LabelledOnlyClassifier": "LabeledOnlyClassifier",
    },
    since="0.2.0",
    removed="0.4.0",
)
