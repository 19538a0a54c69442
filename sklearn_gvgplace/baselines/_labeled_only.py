"""A meta-estimator that trains its classifier on the labelled rows only."""

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, _fit_context, clone
from sklearn.utils import _safe_indexing, get_tags
from sklearn.utils._param_validation import HasMethods
from sklearn.utils.metaestimators import available_if
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from ..utils import labeled_mask

__all__ = ["LabeledOnlyClassifier"]


def _validate_labeled_rows(estimator, X, y):
    """``validate_data`` for a wrapper of a base estimator, and y's labelled rows.

    X is left to the base estimator (any dtype, NaN allowed, sparse); y must
    hold at least one labelled row, and its labelled rows must be classes
    (checked on those only: -1 may sit among string labels).
    """
    X, y = validate_data(
        estimator,
        X,
        y,
        accept_sparse=["csr", "csc"],
        dtype=None,
        ensure_all_finite=False,
    )
    rows = np.flatnonzero(labeled_mask(y))
    if rows.size == 0:
        raise ValueError("y has no labelled rows: every label is -1 (unlabelled).")
    check_classification_targets(y[rows])
    return X, y, rows


def _estimator_has(attr):
    def check(self):
        est = getattr(self, "estimator_", self.estimator)
        getattr(est, attr)  # raises AttributeError when missing
        return True

    return check


class LabeledOnlyClassifier(ClassifierMixin, BaseEstimator):
    """Fit a classifier on the labelled rows only (``y != -1``).

    Lets a purely supervised classifier sit where the package expects a
    semi-supervised one: in the package's pipelines the rows of the
    unlabelled maps reach ``fit`` with ``y == -1``. Those rows are dropped
    before ``clone(estimator).fit``; prediction is the fitted estimator's.
    This is how the SVM-only and AdaBoost baselines run in the same
    pipeline and cross-validation code as the paper's method.

    Parameters
    ----------
    estimator : classifier
        The supervised classifier to clone and fit.

    Attributes
    ----------
    estimator_ : estimator
        The clone of ``estimator`` fitted on the labelled rows.
    classes_ : ndarray of shape (n_classes,)
        The labels of the labelled rows (never ``-1``).
    n_features_in_ : int
        Number of features seen in :meth:`fit`.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of the features seen in :meth:`fit`, when ``X`` has string
        column names.

    See Also
    --------
    GraphCRFClassifier : The same, plus a CRF over a graph of the rows.
    sklearn.semi_supervised.SelfTrainingClassifier : Uses the unlabelled
        rows through self-training instead of ignoring them.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.ensemble import AdaBoostClassifier
    >>> from sklearn_gvgplace.baselines import LabeledOnlyClassifier
    >>> X = np.array([[0.0], [0.1], [1.0], [1.1], [5.0], [6.0]])
    >>> y = np.array([0, 0, 1, 1, -1, -1])          # two unlabelled rows
    >>> clf = LabeledOnlyClassifier(AdaBoostClassifier(random_state=0))
    >>> clf.fit(X, y).classes_
    array([0, 1])
    >>> clf.predict([[0.05], [1.05]])
    array([0, 1])
    """

    _parameter_constraints: dict = {"estimator": [HasMethods(["fit", "predict"])]}

    def __init__(self, estimator):
        self.estimator = estimator

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y):
        """Fit a clone of the estimator on the rows with ``y != -1``.

        Parameters
        ----------
        X : array-like or sparse matrix of shape (n_samples, n_features)
            Training rows, labelled and unlabelled.
        y : array-like of shape (n_samples,)
            Labels, ``-1`` for unlabelled rows.

        Returns
        -------
        self : LabeledOnlyClassifier
            The fitted estimator.
        """
        X, y, rows = _validate_labeled_rows(self, X, y)
        self.estimator_ = clone(self.estimator).fit(_safe_indexing(X, rows), y[rows])
        self.classes_ = self.estimator_.classes_
        return self

    def _check_X(self, X):
        check_is_fitted(self)
        return validate_data(
            self,
            X,
            reset=False,
            accept_sparse=["csr", "csc"],
            dtype=None,
            ensure_all_finite=False,
        )

    def predict(self, X):
        """Predict with the fitted estimator.

        Parameters
        ----------
        X : array-like or sparse matrix of shape (n_samples, n_features)
            Rows to label.

        Returns
        -------
        y_pred : ndarray of shape (n_samples,)
            Predicted labels.
        """
        X = self._check_X(X)
        return self.estimator_.predict(X)

    @available_if(_estimator_has("predict_proba"))
    def predict_proba(self, X):
        """Class probabilities from the fitted estimator.

        Parameters
        ----------
        X : array-like or sparse matrix of shape (n_samples, n_features)
            Rows to label.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Probabilities, columns in the order of ``classes_``.
        """
        X = self._check_X(X)
        return self.estimator_.predict_proba(X)

    @available_if(_estimator_has("predict_log_proba"))
    def predict_log_proba(self, X):
        """Log class probabilities from the fitted estimator.

        Parameters
        ----------
        X : array-like or sparse matrix of shape (n_samples, n_features)
            Rows to label.

        Returns
        -------
        log_proba : ndarray of shape (n_samples, n_classes)
            Log-probabilities, columns in the order of ``classes_``.
        """
        X = self._check_X(X)
        return self.estimator_.predict_log_proba(X)

    @available_if(_estimator_has("decision_function"))
    def decision_function(self, X):
        """Decision function of the fitted estimator.

        Parameters
        ----------
        X : array-like or sparse matrix of shape (n_samples, n_features)
            Rows to score.

        Returns
        -------
        scores : ndarray of shape (n_samples,) or (n_samples, n_classes)
            The estimator's decision values.
        """
        X = self._check_X(X)
        return self.estimator_.decision_function(X)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        base = get_tags(self.estimator)
        tags.input_tags.sparse = base.input_tags.sparse
        tags.input_tags.allow_nan = base.input_tags.allow_nan
        tags.input_tags.positive_only = base.input_tags.positive_only
        return tags
