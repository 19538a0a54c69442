"""Confidence calibrated on maps held out of training."""

from numbers import Integral

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import log_softmax
from sklearn.base import (
    BaseEstimator,
    ClassifierMixin,
    MetaEstimatorMixin,
    _fit_context,
    clone,
)
from sklearn.model_selection import GroupKFold, StratifiedKFold, check_cv
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import HasMethods, StrOptions
from sklearn.utils.validation import check_is_fitted

from ..model_selection._transductive import _hide_labels
from ..utils._labels import _align_proba_columns, _check_semi_supervised_target
from ..utils._meta import _ProbaWrapperMixin

__all__ = ["MapCalibratedClassifierCV", "fit_temperature"]

# Probabilities are floored before the logarithm: a class a fold's model
# never saw has probability 0, which must not give -inf logits.
_PROBA_FLOOR = 1e-12
# Temperatures searched, in log space: from 20x sharper to 20x flatter.
_LOG_T_BOUNDS = (-np.log(20.0), np.log(20.0))


def _log_proba(proba):
    return np.log(np.clip(proba, _PROBA_FLOOR, 1.0))


def _scaled_proba(proba, temperature):
    """``softmax(log(proba) / T)`` row by row."""
    return np.exp(log_softmax(_log_proba(proba) / temperature, axis=1))


def fit_temperature(proba, y_index):
    """The temperature that minimises the log loss of held-out probabilities.

    Temperature scaling (Guo et al., 2017) divides the logits by one
    positive number ``T``: ``T > 1`` flattens over-confident probabilities,
    ``T < 1`` sharpens under-confident ones, and the most probable class of
    every row stays the same, so accuracy does not change. Here the logits
    are the logarithms of the given probabilities.

    Parameters
    ----------
    proba : array-like of shape (n_samples, n_classes)
        Held-out class probabilities (rows sum to 1).
    y_index : array-like of shape (n_samples,)
        Index of each row's true class in the columns of ``proba``.

    Returns
    -------
    temperature : float
        In [1/20, 20] (the search range).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace.calibration import fit_temperature
    >>> proba = np.array([[0.99, 0.01]] * 8 + [[0.01, 0.99]] * 2)
    >>> y = np.array([0] * 6 + [1] * 2 + [1] * 2)  # 8 of 10 right at 0.99
    >>> fit_temperature(proba, y) > 1     # over-confident: flattened
    True
    """
    proba = np.asarray(proba, dtype=np.float64)
    y_index = np.asarray(y_index, dtype=np.int64)
    if proba.ndim != 2 or proba.shape[0] != y_index.shape[0] or proba.shape[0] == 0:
        raise ValueError(
            "fit_temperature: proba must be a non-empty (n_samples, n_classes) "
            f"array aligned with y_index; got shapes {proba.shape} and "
            f"{y_index.shape}."
        )
    if np.any(y_index < 0) or np.any(y_index >= proba.shape[1]):
        raise ValueError(
            f"fit_temperature: y_index must lie in [0, {proba.shape[1] - 1}]."
        )
    if not np.isfinite(proba).all():
        raise ValueError("fit_temperature: proba holds NaN or infinite values.")
    logits = _log_proba(proba)
    rows = np.arange(len(y_index))

    def log_loss(log_t):
        return -log_softmax(logits / np.exp(log_t), axis=1)[rows, y_index].mean()

    found = minimize_scalar(log_loss, bounds=_LOG_T_BOUNDS, method="bounded")
    return float(np.exp(found.x))


class MapCalibratedClassifierCV(
    _ProbaWrapperMixin, MetaEstimatorMixin, ClassifierMixin, BaseEstimator
):
    """Probabilities calibrated on maps held out of training.

    A place classifier's confidence is only useful to a robot if "0.9"
    means right 9 times in 10 on a building it has not seen. Scores on the
    training maps say nothing about that; this meta-estimator measures it on
    held-out maps and corrects it:

    1. The maps with labelled rows are split into ``cv`` folds by map
       (``groups``: the :class:`~sklearn_gvgplace.NodeTable`'s ``map_ids``).
    2. For each fold, a clone of ``estimator`` is fitted with that fold's
       labels hidden (set to -1): its maps stay in training unlabelled, as a
       map to label does in the paper's semi-supervised setting, so every
       row, graph and map keeps its place. Its probabilities on the hidden
       rows are out-of-map predictions.
    3. One temperature is fitted to all of them (:func:`fit_temperature`).
    4. ``estimator`` is refitted on all the data; ``predict_proba`` returns
       its probabilities at that temperature. ``predict`` is unchanged (the
       temperature keeps the most probable class).

    Training costs ``cv + 1`` fits.

    Parameters
    ----------
    estimator : estimator object
        A classifier with ``predict_proba`` whose ``fit`` accepts rows with
        ``y == -1`` (every classifier and pipeline of this package does;
        wrap others in :class:`~sklearn_gvgplace.baselines.LabeledOnlyClassifier`).
    cv : int, cross-validation generator or iterable, default=3
        Splits of the labelled rows. An int means :class:`GroupKFold` over
        the maps when ``groups`` are known (a NodeTable, or ``groups``
        given to ``fit``), otherwise :class:`StratifiedKFold` over rows. A
        splitter is called with the labelled rows' ``groups``.
    method : {"temperature"}, default="temperature"
        The calibration map. Temperature scaling has one parameter, so a
        few held-out maps fit it without over-fitting, and it never changes
        a predicted label.
    random_state : int, RandomState instance or None, default=None
        Shuffles the rows of ``StratifiedKFold`` (unused with groups).

    Attributes
    ----------
    estimator_ : estimator object
        ``estimator`` fitted on all the data.
    classes_ : ndarray of shape (n_classes,)
        The labelled classes.
    temperature_ : float
        The fitted temperature (> 1: the estimator was over-confident).
    held_out_proba_ : ndarray of shape (n_labeled, n_classes)
        The out-of-map probabilities the temperature was fitted on, before
        calibration, in the order of the labelled rows.
    held_out_index_ : ndarray of shape (n_labeled,)
        The labelled rows, in that order (positions in ``X``).
    n_features_in_ : int
        Only when ``estimator_`` defines it.

    See Also
    --------
    sklearn.calibration.CalibratedClassifierCV : Calibration over row folds,
        for supervised estimators.
    sklearn_gvgplace.metrics.expected_calibration_error : The gap between
        confidence and accuracy.

    References
    ----------
    C. Guo, G. Pleiss, Y. Sun, K. Q. Weinberger, "On calibration of modern
    neural networks", ICML 2017.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.linear_model import LogisticRegression
    >>> from sklearn_gvgplace.baselines import LabeledOnlyClassifier
    >>> from sklearn_gvgplace.calibration import MapCalibratedClassifierCV
    >>> rng = np.random.RandomState(0)
    >>> X = rng.normal(size=(120, 2))
    >>> y = (X[:, 0] + rng.normal(scale=0.5, size=120) > 0).astype(int)
    >>> maps = np.repeat(np.arange(6), 20)          # six maps of 20 nodes
    >>> clf = MapCalibratedClassifierCV(
    ...     LabeledOnlyClassifier(LogisticRegression())
    ... ).fit(X, y, groups=maps)
    >>> clf.predict_proba(X[:2]).sum(axis=1)
    array([1., 1.])
    >>> bool(clf.temperature_ > 0)
    True
    """

    _parameter_constraints: dict = {
        "estimator": [HasMethods(["fit", "predict_proba"])],
        "cv": ["cv_object"],
        "method": [StrOptions({"temperature"})],
        "random_state": ["random_state"],
    }

    def __init__(self, estimator, *, cv=3, method="temperature", random_state=None):
        self.estimator = estimator
        self.cv = cv
        self.method = method
        self.random_state = random_state

    def _splitter(self, has_groups):
        if isinstance(self.cv, Integral):
            if has_groups:
                return GroupKFold(n_splits=self.cv)
            seed = check_random_state(self.random_state).randint(np.iinfo(np.int32).max)
            return StratifiedKFold(n_splits=self.cv, shuffle=True, random_state=seed)
        return check_cv(self.cv, classifier=True)

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, groups=None, **fit_params):
        """Fit the held-out folds, the temperature, then the estimator on all data.

        Parameters
        ----------
        X : NodeTable or array-like of shape (n_samples, n_features)
            What ``estimator`` takes. A NodeTable gives the groups (maps).
        y : array-like of shape (n_samples,)
            Labels, -1 for unlabelled rows.
        groups : array-like of shape (n_samples,), default=None
            Map of each row; None takes ``X.map_ids`` when X has them.
        **fit_params : dict
            Passed to every fit of ``estimator`` (e.g. ``graph=`` for a
            :class:`~sklearn_gvgplace.neural_network.GraphRegularizedSAEClassifier`
            on arrays: rows are never dropped, so a graph stays aligned).

        Returns
        -------
        self : object
        """
        y, labeled, self.classes_ = _check_semi_supervised_target(
            X, y, type(self).__name__
        )
        if groups is None:
            groups = getattr(X, "map_ids", None)
        if groups is not None:
            groups = np.asarray(groups)
            if groups.shape != y.shape:
                raise ValueError(
                    f"groups must have one entry per row ({y.shape[0]}); got "
                    f"shape {groups.shape}."
                )
        index = np.flatnonzero(labeled)
        y_lab = y[index]
        groups_lab = None if groups is None else groups[index]
        splitter = self._splitter(groups is not None)
        n_groups = None if groups_lab is None else np.unique(groups_lab).size
        if isinstance(splitter, GroupKFold) and n_groups < splitter.n_splits:
            raise ValueError(
                f"MapCalibratedClassifierCV: cv={self.cv} folds need at least "
                f"{splitter.n_splits} maps with labelled rows; there are "
                f"{n_groups}. Lower cv or label more maps."
            )

        held_out = np.full((index.size, self.classes_.size), np.nan)
        placeholder = np.zeros((index.size, 1))
        for _, test in splitter.split(placeholder, y_lab, groups_lab):
            hidden = index[test]
            model = clone(self.estimator).fit(X, _hide_labels(y, hidden), **fit_params)
            proba = np.asarray(model.predict_proba(X))[hidden]
            held_out[test] = _align_proba_columns(proba, model.classes_, self.classes_)
        missing = np.isnan(held_out).any(axis=1)
        if missing.any():
            raise ValueError(
                f"MapCalibratedClassifierCV: the splits of cv={self.cv!r} leave "
                f"{int(missing.sum())} labelled rows out of every test fold; "
                "each labelled row must be held out once."
            )
        y_index = np.searchsorted(self.classes_, y_lab)
        self.temperature_ = fit_temperature(held_out, y_index)
        self.held_out_proba_ = held_out
        self.held_out_index_ = index
        self.estimator_ = clone(self.estimator).fit(X, y, **fit_params)
        if hasattr(self.estimator_, "n_features_in_"):
            self.n_features_in_ = self.estimator_.n_features_in_
        return self

    def predict_proba(self, X):
        """The estimator's probabilities at the fitted temperature.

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
        proba = _align_proba_columns(proba, self.estimator_.classes_, self.classes_)
        return _scaled_proba(proba, self.temperature_)
