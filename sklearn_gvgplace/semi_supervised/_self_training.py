"""Class-balanced self-training: the unlabelled maps' confident nodes as labels."""

from numbers import Integral, Real

import numpy as np
from sklearn.base import (
    BaseEstimator,
    ClassifierMixin,
    MetaEstimatorMixin,
    _fit_context,
    clone,
)
from sklearn.utils._param_validation import HasMethods, Interval
from sklearn.utils.validation import check_is_fitted

from ..utils._labels import _align_proba_columns, _check_semi_supervised_target
from ..utils._meta import _ProbaWrapperMixin

__all__ = ["ClassBalancedSelfTrainingClassifier", "select_pseudo_labels"]


def select_pseudo_labels(proba, classes, candidates, fraction):
    """Pseudo-labels of the most confident ``fraction`` of each predicted class.

    Parameters
    ----------
    proba : ndarray of shape (n_samples, n_classes)
        Class probabilities, columns in the order of ``classes``.
    classes : ndarray of shape (n_classes,)
    candidates : ndarray of bool of shape (n_samples,)
        Rows that may receive a pseudo-label (the unlabelled ones).
    fraction : float in (0, 1]
        Share of the candidates predicted as each class that is kept: those
        of highest probability, at least one per predicted class.

    Returns
    -------
    rows : ndarray of int
        The selected rows, in increasing order.
    labels : ndarray
        Their pseudo-labels (the most probable class).
    """
    proba = np.asarray(proba, dtype=np.float64)
    pred = proba.argmax(axis=1)
    confidence = proba.max(axis=1)
    chosen = []
    for k in range(len(classes)):
        rows = np.flatnonzero(candidates & (pred == k))
        if rows.size == 0:
            continue
        n_keep = max(1, int(np.floor(fraction * rows.size)))
        # Stable sort: equal confidences keep their row order (reproducible).
        order = np.argsort(-confidence[rows], kind="stable")
        chosen.append(rows[order[:n_keep]])
    rows = np.sort(np.concatenate(chosen)) if chosen else np.empty(0, dtype=np.intp)
    return rows, np.asarray(classes)[pred[rows]]


class ClassBalancedSelfTrainingClassifier(
    _ProbaWrapperMixin, MetaEstimatorMixin, ClassifierMixin, BaseEstimator
):
    """Self-training with a class-balanced choice of pseudo-labels.

    A model trained on labelled buildings meets maps that look different
    (other scanners, furniture, architecture). Self-training adapts it with
    its own most confident answers on the unlabelled maps of the training
    data: ``estimator`` is fitted; for each class, the unlabelled rows it
    assigns to that class with the highest probability (a share
    ``fraction`` of them) get that class as a label; a fresh clone is fitted
    with them, and so on ``max_iter`` times. Choosing a share *per class*,
    not one confidence threshold, keeps the frequent class (rooms) from
    taking every pseudo-label (Zou et al., 2018). The unlabelled rows keep
    their place in every fit, so a semi-supervised ``estimator`` still sees
    them all (pretraining, the graph term) and a graph stays aligned.

    Unlike :class:`sklearn.semi_supervised.SelfTrainingClassifier`, which fits
    its estimator on the labelled rows only, every fit here gets all rows,
    with -1 on those still unlabelled. Training costs ``max_iter + 1`` fits.

    Parameters
    ----------
    estimator : estimator object
        A classifier with ``predict_proba`` whose ``fit`` accepts rows with
        ``y == -1`` (every classifier and pipeline of this package does;
        wrap others in :class:`~sklearn_gvgplace.baselines.LabeledOnlyClassifier`).
    fraction : float in (0, 1], default=0.5
        Share of the unlabelled rows predicted as each class that receive a
        pseudo-label in every round, the most probable first.
    max_iter : int, default=1
        Rounds of pseudo-labelling and refitting; 0 fits ``estimator`` once.
        Every round chooses anew among all the unlabelled rows, with the
        newest model.

    Attributes
    ----------
    estimator_ : estimator object
        The model of the last round.
    classes_ : ndarray of shape (n_classes,)
        The labelled classes.
    pseudo_labels_ : ndarray of shape (n_samples,)
        The labels of the last round's fit: ``y`` with the pseudo-labels in
        place of -1 where a row received one.
    n_pseudo_labeled_ : ndarray of int
        Rows pseudo-labelled in each round, one entry per round.
    n_iter_ : int
        Rounds done (``max_iter``, or fewer when no unlabelled row is left).
    n_features_in_ : int
        Only when ``estimator_`` defines it.

    See Also
    --------
    sklearn.semi_supervised.SelfTrainingClassifier : Self-training that fits
        its estimator on the labelled rows only.
    sklearn_gvgplace.calibration.MapCalibratedClassifierCV : Confidence
        calibrated on held-out maps.

    References
    ----------
    Y. Zou, Z. Yu, B. V. K. V. Kumar, J. Wang, "Unsupervised domain
    adaptation for semantic segmentation via class-balanced self-training",
    ECCV 2018.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.linear_model import LogisticRegression
    >>> from sklearn_gvgplace.baselines import LabeledOnlyClassifier
    >>> from sklearn_gvgplace.semi_supervised import (
    ...     ClassBalancedSelfTrainingClassifier,
    ... )
    >>> rng = np.random.RandomState(0)
    >>> X = rng.normal(size=(200, 2))
    >>> y = (X[:, 0] > 0).astype(int)
    >>> y[20:] = -1                                  # 180 unlabelled rows
    >>> clf = ClassBalancedSelfTrainingClassifier(
    ...     LabeledOnlyClassifier(LogisticRegression()), fraction=0.5
    ... ).fit(X, y)
    >>> clf.n_pseudo_labeled_
    array([89])
    >>> clf.predict(np.array([[-2.0, 0.0], [2.0, 0.0]]))
    array([0, 1])
    """

    _parameter_constraints: dict = {
        "estimator": [HasMethods(["fit", "predict_proba"])],
        "fraction": [Interval(Real, 0, 1, closed="right")],
        "max_iter": [Interval(Integral, 0, None, closed="left")],
    }

    def __init__(self, estimator, *, fraction=0.5, max_iter=1):
        self.estimator = estimator
        self.fraction = fraction
        self.max_iter = max_iter

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, **fit_params):
        """Fit, pseudo-label the unlabelled rows by class, refit.

        Parameters
        ----------
        X : NodeTable or array-like of shape (n_samples, n_features)
            What ``estimator`` takes.
        y : array-like of shape (n_samples,)
            Labels, -1 for unlabelled rows.
        **fit_params : dict
            Passed to every fit of ``estimator`` (e.g. ``graph=``).

        Returns
        -------
        self : object
        """
        y, labeled, self.classes_ = _check_semi_supervised_target(
            X, y, type(self).__name__
        )
        model = clone(self.estimator).fit(X, y, **fit_params)
        labels = y
        counts = []
        for _ in range(self.max_iter):
            if labeled.all():
                break
            proba = _align_proba_columns(
                np.asarray(model.predict_proba(X), dtype=np.float64),
                model.classes_,
                self.classes_,
            )
            rows, pseudo = select_pseudo_labels(
                proba, self.classes_, ~labeled, self.fraction
            )
            labels = y.copy()
            labels[rows] = pseudo
            counts.append(rows.size)
            model = clone(self.estimator).fit(X, labels, **fit_params)
        self.estimator_ = model
        self.pseudo_labels_ = labels
        self.n_pseudo_labeled_ = np.asarray(counts, dtype=np.intp)
        self.n_iter_ = len(counts)
        if hasattr(model, "n_features_in_"):
            self.n_features_in_ = model.n_features_in_
        return self

    def predict_proba(self, X):
        """Class probabilities of the last round's model.

        Parameters
        ----------
        X : NodeTable or array-like
            What the estimator takes.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Columns in the order of ``classes_``.
        """
        check_is_fitted(self)
        proba = np.asarray(self.estimator_.predict_proba(X), dtype=np.float64)
        return _align_proba_columns(proba, self.estimator_.classes_, self.classes_)
