"""Baselines of the paper: hand-engineered laser features, SVM / AdaBoost, SPCoGVG.

- :class:`LaserScanFeatures`: single-scan features after Mozos et al. (2005)
  and SPCoGVG (Shi et al. 2013).
- :class:`GraphCRFClassifier`: a Potts CRF on the graph over any
  probabilistic classifier (the CRF of SPCoGVG).
- :class:`LabelledOnlyClassifier`: fits a supervised classifier on the rows
  with ``y != -1`` so it can sit in the semi-supervised pipelines.
- :func:`make_spcogvg_pipeline`, :func:`make_svm_pipeline`,
  :func:`make_adaboost_pipeline`: the baselines as one-layer pipelines of
  ``MultiLayerGVGTransformer`` and ``ConfidenceTreeFuser``, comparable with the
  paper's method by the same cross-validation code.
"""

from ._crf import GraphCRFClassifier
from ._features import LaserScanFeatures
from ._labelled import LabelledOnlyClassifier
from ._pipelines import make_adaboost_pipeline, make_spcogvg_pipeline, make_svm_pipeline

__all__ = [
    "GraphCRFClassifier",
    "LabelledOnlyClassifier",
    "LaserScanFeatures",
    "make_adaboost_pipeline",
    "make_spcogvg_pipeline",
    "make_svm_pipeline",
]
