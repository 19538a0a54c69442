"""Soft voting over semi-supervised classifiers: unlabelled rows and graphs kept."""

from numbers import Integral

import numpy as np
from sklearn import config_context
from sklearn.base import ClassifierMixin, MetaEstimatorMixin, _fit_context, clone
from sklearn.utils import Bunch, get_tags
from sklearn.utils.metadata_routing import (
    MetadataRouter,
    MethodMapping,
    _routing_enabled,
    process_routing,
)
from sklearn.utils.metaestimators import _BaseComposition
from sklearn.utils.validation import (
    check_is_fitted,
)

from ..utils._labels import _align_proba_columns, _check_semi_supervised_target
from ..utils._parallel import parallel_starmap
from ..utils._routing import call_with_graph

__all__ = ["SemiSupervisedVotingClassifier"]


def _fit_member(estimator, X, y, params):
    return call_with_graph(clone(estimator), "fit", X, y, **params)


class SemiSupervisedVotingClassifier(
    MetaEstimatorMixin, ClassifierMixin, _BaseComposition
):
    """The mean of several classifiers' probabilities, y = -1 left unlabelled.

    scikit-learn's :class:`~sklearn.ensemble.VotingClassifier` encodes the
    labels before fitting its members, so ``-1`` becomes a class; this one
    hands every member ``y`` as it is, so semi-supervised members (the
    package's network, a fuser, a pipeline of them) keep their unlabelled
    rows. Metadata such as a layer's ``graph`` goes to the members that
    request it, through scikit-learn's metadata routing (enabled for the
    call when a ``graph`` comes, as the package's other meta-estimators do).

    Members that are right on different buildings make a steadier classifier
    than either: the network on sorted ranges and the network with
    hand-engineered features fail on different maps (``docs/results.md``).

    Parameters
    ----------
    estimators : list of (str, estimator) tuples
        The members, each with ``fit`` and ``predict_proba``; cloned in
        ``fit``. Names address their parameters (``<name>__<param>``).
    weights : array-like of shape (n_estimators,), default=None
        Weights of the members' probabilities; None weighs them equally.
    n_jobs : int, default=None
        Members fitted in parallel, through joblib. None means 1.

    Attributes
    ----------
    estimators_ : list of estimators
        The fitted members, in the order of ``estimators``.
    named_estimators_ : Bunch
        The fitted members by name.
    classes_ : ndarray of shape (n_classes,)
        The labels of ``y[y != -1]``.
    n_features_in_ : int
        Only when the first member defines it (arrays as input).
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Only when the first member defines it.

    See Also
    --------
    sklearn.ensemble.VotingClassifier : For supervised members.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.linear_model import LogisticRegression
    >>> from sklearn.naive_bayes import GaussianNB
    >>> from sklearn_gvgplace.baselines import LabeledOnlyClassifier
    >>> from sklearn_gvgplace.fusion import SemiSupervisedVotingClassifier
    >>> X = np.array([[0.0], [0.2], [0.9], [1.0], [0.1], [0.95]])
    >>> y = np.array([0, 0, 1, 1, -1, -1])        # two rows unlabelled
    >>> vote = SemiSupervisedVotingClassifier([
    ...     ("lr", LabeledOnlyClassifier(LogisticRegression())),
    ...     ("nb", LabeledOnlyClassifier(GaussianNB())),
    ... ]).fit(X, y)
    >>> vote.predict(X).tolist()
    [0, 0, 1, 1, 0, 1]
    """

    _parameter_constraints: dict = {
        "estimators": [list],
        "weights": ["array-like", None],
        "n_jobs": [None, Integral],
    }

    def __init__(self, estimators, *, weights=None, n_jobs=None):
        self.estimators = estimators
        self.weights = weights
        self.n_jobs = n_jobs

    def get_params(self, deep=True):
        return self._get_params("estimators", deep=deep)

    def set_params(self, **params):
        self._set_params("estimators", **params)
        return self

    def _checked_members(self):
        if not self.estimators:
            raise ValueError(
                "estimators must be a non-empty list of (name, estimator)."
            )
        names, members = zip(*self.estimators)
        self._validate_names(names)
        for name, est in self.estimators:
            if not (hasattr(est, "fit") and hasattr(est, "predict_proba")):
                raise TypeError(
                    f"estimator {name!r} ({type(est).__name__}) needs fit and "
                    "predict_proba."
                )
        if self.weights is not None and len(self.weights) != len(members):
            raise ValueError(
                f"weights has {len(self.weights)} entries for {len(members)} "
                "estimators."
            )
        return names, members

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, **fit_params):
        """Fit every member on all rows, unlabelled ones included.

        Parameters
        ----------
        X : array-like, NodeTable or LayeredGraph
            What the members take.
        y : array-like of shape (n_samples,)
            Labels, -1 for unlabelled rows.
        **fit_params : dict
            Metadata (``graph=``, ``sample_weight=``) for the members that
            request it.

        Returns
        -------
        self : object
        """
        names, members = self._checked_members()
        y, _, self.classes_ = _check_semi_supervised_target(X, y, type(self).__name__)
        routed = self._route("fit", fit_params)
        jobs = ((est, X, y, routed[name].fit) for name, est in zip(names, members))
        self.estimators_ = parallel_starmap(_fit_member, jobs, n_jobs=self.n_jobs)
        first = self.estimators_[0]
        for attr in ("n_features_in_", "feature_names_in_"):
            if hasattr(first, attr):
                setattr(self, attr, getattr(first, attr))
        return self

    @property
    def named_estimators_(self):
        """The fitted members by name (a Bunch, made from ``estimators_``)."""
        check_is_fitted(self)
        return Bunch(
            **{name: est for (name, _), est in zip(self.estimators, self.estimators_)}
        )

    def _route(self, method, params):
        """Each member's metadata for ``method`` (routing on for the call)."""
        if not params and not _routing_enabled():
            empty = Bunch(fit={}, predict_proba={})
            return {name: empty for name, _ in self.estimators}
        if _routing_enabled():
            return process_routing(self, method, **params)
        with config_context(enable_metadata_routing=True):
            return process_routing(self, method, **params)

    def predict_proba(self, X, **predict_params):
        """The weighted mean of the members' probabilities.

        Parameters
        ----------
        X : array-like, NodeTable or LayeredGraph
        **predict_params : dict
            Metadata for the members' ``predict_proba`` (e.g. ``graph=``).

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Columns in the order of ``classes_``.
        """
        check_is_fitted(self)
        routed = self._route("predict_proba", predict_params)
        weights = (
            np.ones(len(self.estimators_)) if self.weights is None else self.weights
        )
        weights = np.asarray(weights, dtype=np.float64)
        total = None
        for (name, _), est, w in zip(self.estimators, self.estimators_, weights):
            proba = np.asarray(
                call_with_graph(est, "predict_proba", X, **routed[name].predict_proba)
            )
            # A member may have seen fewer classes (labels of one class only
            # in rows it dropped); its missing columns are 0.
            aligned = _align_proba_columns(proba, est.classes_, self.classes_)
            total = w * aligned if total is None else total + w * aligned
        return total / weights.sum()

    def predict(self, X, **predict_params):
        """The class of the highest mean probability.

        Parameters
        ----------
        X : array-like, NodeTable or LayeredGraph
        **predict_params : dict
            Metadata for the members' ``predict_proba``.

        Returns
        -------
        y_pred : ndarray of shape (n_samples,)
        """
        proba = self.predict_proba(X, **predict_params)
        return self.classes_[proba.argmax(axis=1)]

    def get_metadata_routing(self):
        """Metadata routing of this object (see scikit-learn's user guide).

        Returns
        -------
        routing : MetadataRouter
        """
        router = MetadataRouter(owner=self)
        for name, est in self.estimators:
            router.add(
                **{name: est},
                method_mapping=MethodMapping()
                .add(caller="fit", callee="fit")
                .add(caller="predict", callee="predict_proba")
                .add(caller="predict_proba", callee="predict_proba"),
            )
        return router

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        members = [get_tags(est) for _, est in self.estimators or []]
        if members:
            tags.input_tags.allow_nan = all(t.input_tags.allow_nan for t in members)
            tags.input_tags.positive_only = any(
                t.input_tags.positive_only for t in members
            )
            tags.input_tags.sparse = all(t.input_tags.sparse for t in members)
            tags.classifier_tags.poor_score = any(
                t.classifier_tags.poor_score for t in members
            )
        return tags
