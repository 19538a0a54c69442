"""Classifiers trained on different draws of synthetic buildings, averaged."""

from numbers import Integral

import numpy as np
from sklearn.base import (
    BaseEstimator,
    ClassifierMixin,
    MetaEstimatorMixin,
    _fit_context,
    clone,
)
from sklearn.utils import check_random_state, get_tags
from sklearn.utils._param_validation import HasMethods, Interval, StrOptions
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, column_or_1d

from .._graph import NodeTable
from ..utils import labeled_mask
from ..utils._labels import _align_proba_columns
from ..utils._parallel import parallel_starmap

__all__ = ["SyntheticDrawEnsemble"]


def _table_graphs(X, y):
    """The maps of ``X`` with ``y`` as their labels, and where each row of X
    lands when they are stacked again (``NodeTable.from_graphs`` order)."""
    labels = np.empty(len(X), dtype=np.int64)
    labels[X._row_pos] = y
    graphs = []
    start = 0
    for g in X.to_graphs():
        graphs.append(g.with_labels(labels[start : start + g.n_nodes]))
        start += g.n_nodes
    return graphs, X._row_pos


def _reseeded(estimator, seed):
    """A clone of ``estimator`` with every ``random_state`` parameter, at any
    depth, set to ``seed``."""
    member = clone(estimator)
    keys = [
        key
        for key in member.get_params(deep=True)
        if key == "random_state" or key.endswith("__random_state")
    ]
    member.set_params(**dict.fromkeys(keys, seed))
    return member


def _fit_draw(estimator, seed, n_buildings, label_space, building_params, X, y, w):
    """Fit ``estimator`` on draw ``seed``'s buildings followed by X's maps."""
    from ..experiments import make_synthetic_training_set, to_label_space
    from ..experiments._generalization import fit_weighted

    buildings = make_synthetic_training_set(
        n_buildings, random_state=seed, **building_params
    )
    buildings = [to_label_space(g, label_space) for g in buildings]
    graphs, row_pos = _table_graphs(X, y)
    table = NodeTable.from_graphs(buildings + graphs)
    weights = None
    if w is not None:
        n_built = sum(g.n_nodes for g in buildings)
        weights = np.ones(len(table))
        weights[n_built + row_pos] = w
    fitted = fit_weighted(estimator, table, table.labels, weights)
    return fitted, [g.name for g in buildings]


def _stateless_head(members):
    """How many leading pipeline steps every member shares, unfitted: steps
    that learn nothing (``requires_fit`` False) and have the same class and
    parameters, so that one ``transform`` serves every member."""
    if not all(hasattr(m, "steps") for m in members):
        return 0
    n_shared = 0
    for i in range(min(len(m.steps) for m in members) - 1):
        steps = [m.steps[i][1] for m in members]
        first = steps[0]
        if get_tags(first).requires_fit or not hasattr(first, "transform"):
            break
        params = repr(first.get_params(deep=True))
        if any(
            type(s) is not type(first) or repr(s.get_params(deep=True)) != params
            for s in steps[1:]
        ):
            break
        n_shared = i + 1
    return n_shared


class SyntheticDrawEnsemble(MetaEstimatorMixin, ClassifierMixin, BaseEstimator):
    """The mean of classifiers trained on different draws of synthetic buildings.

    A classifier trained on synthetic buildings depends on which buildings
    were drawn: over seven draws of the eight buildings of the training
    recipe, the same pipeline labelled the 13 real maps of
    ``../shared/data`` with 77.6 to 91.9 % accuracy (``docs/results.md``).
    This ensemble draws ``n_draws`` sets of buildings
    (:func:`~sklearn_gvgplace.experiments.make_synthetic_training_set`), fits
    one member on each set followed by the maps of ``X`` (with the labels of
    ``y``: -1 keeps a row unlabelled, as the recipe keeps the real maps), and
    predicts the mean of the members' probabilities (a soft vote).

    Member ``k`` is the recipe at seed ``random_state + k``: its buildings
    are drawn with that seed, and every ``random_state`` parameter of its
    estimator is set to it. With ``estimator=None`` and ``n_draws=1`` it is
    the single pipeline of the shipped model's recipe.

    Parameters
    ----------
    estimator : estimator, default=None
        The member to clone, with ``fit(X, y)`` on a
        :class:`~sklearn_gvgplace.NodeTable` and ``predict_proba``; None:
        :func:`~sklearn_gvgplace.make_gvg_pipeline` with its defaults.
    n_draws : int, default=3
        Draws of buildings, one member each.
    n_buildings : int, default=None
        Buildings per draw; None: the recipe's
        (:data:`~sklearn_gvgplace.experiments.DEFAULT_N_SYNTHETIC`).
    label_space : {"paper", "mozos"}, default="paper"
        Classes the buildings are labelled in
        (:func:`~sklearn_gvgplace.experiments.to_label_space`): the paper's
        1 / 2 / 3, or ``"mozos"``'s room / corridor / doorway. The labels of
        ``y`` must be in the same space.
    building_params : dict, default=None
        Further arguments of ``make_synthetic_training_set`` (``variety``,
        ``styles``, ``scale``, ``n_jobs``, ...); None: the recipe's.
    random_state : int, RandomState instance or None, default=None
        Seed of draw 0 (draw ``k`` uses ``random_state + k``); an instance
        or None draws that first seed from it.
    n_jobs : int, default=None
        Members fitted in parallel, through joblib. None means 1.

    Attributes
    ----------
    estimators_ : list of estimators
        The fitted members, one per draw.
    draw_seeds_ : list of int
        The seed of each member's draw.
    buildings_ : list of list of str
        The names of each member's synthetic buildings.
    classes_ : ndarray of shape (n_classes,)
        Every class a member was trained on.

    See Also
    --------
    sklearn_gvgplace.fusion.SemiSupervisedVotingClassifier : Members trained
        on the same rows.

    Notes
    -----
    When the members are pipelines whose first steps learn nothing and are
    the same (the default's :class:`~sklearn_gvgplace.MultiLayerGVGTransformer`),
    ``predict_proba`` builds the layers once for every member.

    Averaging removes the risk of one bad draw, not the gap to the best
    one: on the four cross-building protocols of
    :mod:`sklearn_gvgplace.experiments`, five draws voted 87.4 %, the mean
    of the five members alone (83.1 to 90.4 %), because the draws err on
    the same nodes (``docs/results.md``, "Averaging the draws, end to end").

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import NodeTable, make_gvg_pipeline
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> from sklearn_gvgplace.ensemble import SyntheticDrawEnsemble
    >>> g = make_office_building("corridor", scale=0.4, random_state=5)
    >>> X = NodeTable.from_graphs([g])
    >>> small = make_gvg_pipeline(
    ...     n_layers=2, hidden_layer_sizes=(16,), pretrain_epochs=2,
    ...     finetune_epochs=5)
    >>> ensemble = SyntheticDrawEnsemble(
    ...     small, n_draws=2, n_buildings=2,
    ...     building_params={"scale": 0.4, "variety": "styles"}, random_state=0)
    >>> ensemble = ensemble.fit(X, np.full(len(X), -1))   # the map unlabelled
    >>> ensemble.draw_seeds_, ensemble.predict(X).shape == (len(X),)
    ([0, 1], True)
    """

    _parameter_constraints: dict = {
        "estimator": [HasMethods(["fit", "predict_proba"]), None],
        "n_draws": [Interval(Integral, 1, None, closed="left")],
        "n_buildings": [Interval(Integral, 0, None, closed="left"), None],
        "label_space": [StrOptions({"paper", "mozos"})],
        "building_params": [dict, None],
        "random_state": ["random_state"],
        "n_jobs": [None, Integral],
    }

    def __init__(
        self,
        estimator=None,
        *,
        n_draws=3,
        n_buildings=None,
        label_space="paper",
        building_params=None,
        random_state=None,
        n_jobs=None,
    ):
        self.estimator = estimator
        self.n_draws = n_draws
        self.n_buildings = n_buildings
        self.label_space = label_space
        self.building_params = building_params
        self.random_state = random_state
        self.n_jobs = n_jobs

    def _draw_seeds(self):
        if isinstance(self.random_state, Integral):
            first = int(self.random_state)
        else:
            first = int(check_random_state(self.random_state).randint(2**31))
        return [first + k for k in range(self.n_draws)]

    def _member(self, seed):
        if self.estimator is None:
            from .._pipeline import make_gvg_pipeline

            return make_gvg_pipeline(random_state=seed)
        return _reseeded(self.estimator, seed)

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, sample_weight=None):
        """Fit one member per draw of buildings, each with the maps of X.

        Parameters
        ----------
        X : NodeTable
            The user's maps, taking part in every member's training.
        y : array-like of shape (n_rows,)
            Their labels, -1 for unlabelled rows (every row may be -1: the
            buildings carry the labels).
        sample_weight : array-like of shape (n_rows,), default=None
            Weights of X's rows in the members' label loss (the buildings'
            rows weigh 1), routed to the steps that request them.

        Returns
        -------
        self : object
        """
        X, y, sample_weight = self._check_fit_data(X, y, sample_weight)
        seeds = self._draw_seeds()
        params = dict(self.building_params or {})
        jobs = (
            (
                self._member(seed),
                seed,
                self.n_buildings,
                self.label_space,
                params,
                X,
                y,
                sample_weight,
            )
            for seed in seeds
        )
        fitted = parallel_starmap(_fit_draw, jobs, n_jobs=self.n_jobs)
        self.estimators_ = [member for member, _ in fitted]
        self.buildings_ = [names for _, names in fitted]
        self.draw_seeds_ = seeds
        self.classes_ = np.unique(
            np.concatenate([np.asarray(m.classes_) for m in self.estimators_])
        )
        return self

    def _check_fit_data(self, X, y, sample_weight):
        name = type(self).__name__
        if not isinstance(X, NodeTable):
            raise TypeError(
                f"{name}.fit takes a NodeTable (the maps are stacked with the "
                f"synthetic buildings), got {type(X).__name__}."
            )
        if y is None:
            raise ValueError(f"{name} requires y (-1 for unlabelled rows).")
        y = column_or_1d(y)
        if y.shape[0] != len(X):
            raise ValueError(f"y has {y.shape[0]} labels but X has {len(X)} rows.")
        labeled = labeled_mask(y)
        if labeled.any():
            check_classification_targets(y[labeled])
        if sample_weight is not None:
            sample_weight = column_or_1d(np.asarray(sample_weight, dtype=float))
            if sample_weight.shape[0] != len(X):
                raise ValueError(
                    f"sample_weight has {sample_weight.shape[0]} entries but X "
                    f"has {len(X)} rows."
                )
            if not np.all(np.isfinite(sample_weight)) or (sample_weight < 0).any():
                raise ValueError("sample_weight must be finite and >= 0.")
        return X, y, sample_weight

    def predict_proba(self, X):
        """The mean of the members' probabilities.

        Parameters
        ----------
        X : NodeTable

        Returns
        -------
        proba : ndarray of shape (n_rows, n_classes)
            Columns in the order of ``classes_``.
        """
        check_is_fitted(self)
        members = self.estimators_
        n_shared = _stateless_head(members)
        if n_shared:
            X = members[0][:n_shared].transform(X)
            members = [m[n_shared:] for m in members]
        total = 0.0
        for member in members:
            proba = np.asarray(member.predict_proba(X))
            total = total + _align_proba_columns(proba, member.classes_, self.classes_)
        return total / len(members)

    def predict(self, X):
        """The class of the highest mean probability.

        Parameters
        ----------
        X : NodeTable

        Returns
        -------
        y_pred : ndarray of shape (n_rows,)
        """
        proba = self.predict_proba(X)
        return self.classes_[proba.argmax(axis=1)]

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        tags.input_tags.allow_nan = False
        return tags
