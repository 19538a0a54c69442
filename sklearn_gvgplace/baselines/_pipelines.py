"""Ready pipelines of the paper's baselines: SPCoGVG, SVM-only and AdaBoost."""

from sklearn.calibration import CalibratedClassifierCV
from sklearn.ensemble import AdaBoostClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from ..fusion import ConfidenceTreeFuser
from ..multilayer import MultiLayerGVGTransformer
from ..utils._sensor import DEFAULT_MAX_RANGE
from ._crf import GraphCRFClassifier
from ._features import LaserScanFeatures
from ._labeled_only import LabeledOnlyClassifier

__all__ = ["make_adaboost_pipeline", "make_spcogvg_pipeline", "make_svm_pipeline"]


def _wrap(estimator, *, max_range, alpha, beta, n_jobs):
    """The package's composition with one layer: layer-1 scans and adjacency."""
    return Pipeline(
        [
            (
                "gvg",
                MultiLayerGVGTransformer(
                    n_layers=1,
                    max_range=max_range,
                    alpha=alpha,
                    beta=beta,
                    n_jobs=n_jobs,
                ),
            ),
            ("fuse", ConfidenceTreeFuser(estimator)),
        ]
    )


def _calibrated_svm(max_range, C, gamma, random_state):
    # SVC(probability=True) is deprecated in scikit-learn 1.9; a calibrated
    # SVC refitted on all rows (ensemble=False) gives the probabilities.
    svc = SVC(C=C, gamma=gamma, random_state=random_state)
    return Pipeline(
        [
            ("features", LaserScanFeatures(max_range=max_range)),
            ("scale", StandardScaler()),
            ("svm", CalibratedClassifierCV(svc, ensemble=False)),
        ]
    )


# Duplicate on purpose: the three factories repeat the docstring entries of the
# parameters they share, so each public function documents itself (numpydoc).
def make_spcogvg_pipeline(
    *,
    pairwise_weight="auto",
    C=1.0,
    gamma="scale",
    max_range=DEFAULT_MAX_RANGE,
    alpha=2 / 3,
    beta=1 / 3,
    random_state=None,
    n_jobs=None,
):
    """SPCoGVG (Shi et al. 2013): an SVM on laser features plus a CRF on the GVG.

    ``Pipeline([("gvg", MultiLayerGVGTransformer(n_layers=1)), ("fuse",
    ConfidenceTreeFuser(GraphCRFClassifier(features -> scaling ->
    CalibratedClassifierCV(SVC(), ensemble=False))))])``: the layer-1 nodes
    with their 180-degree scans and the adjacency of eq. 7, the
    hand-engineered :class:`LaserScanFeatures`, a calibrated RBF SVM trained
    on the labelled rows, and the Potts CRF on the graph. It takes the same
    input (a :class:`~sklearn_gvgplace.NodeTable`, ``y == -1`` for the
    unlabelled maps) and the same cross-validation code as the paper's
    method.

    The fuser labels each node by the argmax of its layer's
    ``predict_proba``; for the CRF that is the argmax of the exact (on trees)
    or loopy-BP marginals, i.e. maximum posterior marginal decoding, the
    decoding with the highest expected per-node accuracy, rather than the
    MAP labelling of :meth:`GraphCRFClassifier.predict`.

    Parameters
    ----------
    pairwise_weight : "auto" or float, default="auto"
        Potts weight of the CRF; ``"auto"`` learns it by pseudo-likelihood.
    C : float, default=1.0
        SVM regularisation.
    gamma : "scale", "auto" or float, default="scale"
        RBF kernel width of the SVM.
    max_range : float, default=30.0
        Sensor range in metres (features and transformer).
    alpha, beta : float, default=2/3 and 1/3
        Edge weights of eq. 7, the CRF's s_ij.
    random_state : int, RandomState instance or None, default=None
        Passed to the SVC, for an interface common to the baselines: the
        calibrated SVM (unshuffled 5-fold calibration) is deterministic.
    n_jobs : int, default=None
        Parallel maps in the transformer.

    Returns
    -------
    pipeline : sklearn.pipeline.Pipeline
        Steps ``"gvg"`` and ``"fuse"``; the CRF is ``fuse__estimator``, the
        SVM ``fuse__estimator__estimator__svm``.

    See Also
    --------
    make_svm_pipeline : The same without the CRF.
    make_adaboost_pipeline : AdaBoost on the same features.

    Examples
    --------
    >>> from sklearn_gvgplace import NodeTable
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> from sklearn_gvgplace.baselines import make_spcogvg_pipeline
    >>> X = NodeTable.from_graphs([make_office_building(scale=0.4, random_state=0)])
    >>> y = X.labels.copy()
    >>> y[::2] = -1                      # half the nodes unlabelled
    >>> pipe = make_spcogvg_pipeline().fit(X, y)
    >>> pipe.predict(X).shape == (len(X),)
    True
    >>> bool(pipe.named_steps["fuse"].estimators_[0].pairwise_weight_ > 0)
    True
    """
    crf = GraphCRFClassifier(
        _calibrated_svm(max_range, C, gamma, random_state),
        pairwise_weight=pairwise_weight,
    )
    return _wrap(crf, max_range=max_range, alpha=alpha, beta=beta, n_jobs=n_jobs)


def make_svm_pipeline(
    *,
    C=1.0,
    gamma="scale",
    max_range=DEFAULT_MAX_RANGE,
    alpha=2 / 3,
    beta=1 / 3,
    random_state=None,
    n_jobs=None,
):
    """SVM-only baseline: SPCoGVG's calibrated SVM without the CRF.

    ``Pipeline([("gvg", MultiLayerGVGTransformer(n_layers=1)), ("fuse",
    ConfidenceTreeFuser(LabeledOnlyClassifier(features -> scaling ->
    CalibratedClassifierCV(SVC(), ensemble=False))))])``. The SVM sees only
    the labelled rows; the graph is not used.

    Parameters
    ----------
    C : float, default=1.0
        SVM regularisation.
    gamma : "scale", "auto" or float, default="scale"
        RBF kernel width of the SVM.
    max_range : float, default=30.0
        Sensor range in metres (features and transformer).
    alpha, beta : float, default=2/3 and 1/3
        Edge weights of eq. 7 (computed by the transformer, unused here).
    random_state : int, RandomState instance or None, default=None
        Passed to the SVC, for an interface common to the baselines: the
        calibrated SVM (unshuffled 5-fold calibration) is deterministic.
    n_jobs : int, default=None
        Parallel maps in the transformer.

    Returns
    -------
    pipeline : sklearn.pipeline.Pipeline
        Steps ``"gvg"`` and ``"fuse"``; the SVM is
        ``fuse__estimator__estimator__svm``.

    See Also
    --------
    make_spcogvg_pipeline : The same SVM with the CRF on the graph.

    Examples
    --------
    >>> from sklearn_gvgplace import NodeTable
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> from sklearn_gvgplace.baselines import make_svm_pipeline
    >>> X = NodeTable.from_graphs([make_office_building(scale=0.4, random_state=0)])
    >>> pipe = make_svm_pipeline(C=10.0).fit(X, X.labels)
    >>> sorted(pipe.classes_.tolist())
    [1, 2, 3]
    """
    svm = LabeledOnlyClassifier(_calibrated_svm(max_range, C, gamma, random_state))
    return _wrap(svm, max_range=max_range, alpha=alpha, beta=beta, n_jobs=n_jobs)


def make_adaboost_pipeline(
    *,
    n_estimators=200,
    learning_rate=1.0,
    max_range=DEFAULT_MAX_RANGE,
    alpha=2 / 3,
    beta=1 / 3,
    random_state=None,
    n_jobs=None,
):
    """AdaBoost baseline (Mozos et al. 2005) on the hand-engineered features.

    ``Pipeline([("gvg", MultiLayerGVGTransformer(n_layers=1)), ("fuse",
    ConfidenceTreeFuser(LabeledOnlyClassifier(features ->
    AdaBoostClassifier(n_estimators))))])``: boosted decision stumps (SAMME,
    multi-class) on :class:`LaserScanFeatures`, trained on the labelled rows.
    Mozos et al. boost stumps on the same kind of features; their multi-class
    scheme is a sequence of binary classifiers, here SAMME.

    Parameters
    ----------
    n_estimators : int, default=200
        Number of boosted decision stumps.
    learning_rate : float, default=1.0
        Shrinkage of each stump's weight.
    max_range : float, default=30.0
        Sensor range in metres (features and transformer).
    alpha, beta : float, default=2/3 and 1/3
        Edge weights of eq. 7 (computed by the transformer, unused here).
    random_state : int, RandomState instance or None, default=None
        Seed of AdaBoost.
    n_jobs : int, default=None
        Parallel maps in the transformer.

    Returns
    -------
    pipeline : sklearn.pipeline.Pipeline
        Steps ``"gvg"`` and ``"fuse"``; the booster is
        ``fuse__estimator__estimator__adaboost``.

    See Also
    --------
    make_svm_pipeline : An SVM on the same features.

    Examples
    --------
    >>> from sklearn_gvgplace import NodeTable
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> from sklearn_gvgplace.baselines import make_adaboost_pipeline
    >>> X = NodeTable.from_graphs([make_office_building(scale=0.4, random_state=0)])
    >>> pipe = make_adaboost_pipeline(n_estimators=50, random_state=0)
    >>> pipe.fit(X, X.labels).predict(X).shape == (len(X),)
    True
    """
    boost = LabeledOnlyClassifier(
        Pipeline(
            [
                ("features", LaserScanFeatures(max_range=max_range)),
                (
                    "adaboost",
                    AdaBoostClassifier(
                        n_estimators=n_estimators,
                        learning_rate=learning_rate,
                        random_state=random_state,
                    ),
                ),
            ]
        )
    )
    return _wrap(boost, max_range=max_range, alpha=alpha, beta=beta, n_jobs=n_jobs)
