"""Pairwise Potts CRF over a graph on top of any probabilistic classifier."""

from numbers import Integral, Real

import numpy as np
from scipy.optimize import minimize_scalar
from sklearn.base import BaseEstimator, ClassifierMixin, _fit_context, clone
from sklearn.model_selection import check_cv, cross_val_predict
from sklearn.utils import _safe_indexing, get_tags
from sklearn.utils._param_validation import HasMethods, Interval, StrOptions
from sklearn.utils.validation import check_is_fitted, validate_data

from ..utils import check_graph, induced_edges, symmetric_csr
from ._labeled_only import _validate_labeled_rows
from ._potts import _potts_inference

__all__ = ["GraphCRFClassifier"]

# Probabilities are floored here before the log, so that a class the base
# estimator rules out costs a large but finite energy.
_PROBA_FLOOR = 1e-12


def _undirected_edges(graph, n_samples):
    """The edges ``(u, v, s)`` of a symmetric adjacency, each once with ``u < v``.

    Sorted by ``u`` then ``v``; the diagonal (self loops, which never change a
    Potts energy) and zero weights are dropped.
    """
    coo = check_graph(graph, n_samples, symmetric=True)
    upper = coo.row < coo.col
    u, v, s = coo.row[upper], coo.col[upper], coo.data[upper]
    order = np.lexsort((v, u))
    return u[order].astype(np.int64), v[order].astype(np.int64), s[order]


def _neg_pseudo_log_likelihood(w, theta, y, C):
    """-sum_i log P(y_i | y_N(i)) for Potts weight ``w``.

    ``C[i, k]`` = sum over labelled neighbours j of s_ij [k != y_j].
    """
    z = theta - w * C
    mx = z.max(axis=1)
    lse = mx + np.log(np.exp(z - mx[:, None]).sum(axis=1))
    return -(z[np.arange(len(y)), y] - lse).sum()


# ---------------------------------------------------------------------------
# the estimator
# ---------------------------------------------------------------------------


# The Attributes section repeats LabeledOnlyClassifier's entries on purpose:
# each public class documents itself (numpydoc).
class GraphCRFClassifier(ClassifierMixin, BaseEstimator):
    r"""A pairwise Potts CRF on a graph over any probabilistic classifier.

    The unary terms come from the base estimator's ``predict_proba``; the
    pairwise terms are a Potts model weighted by the graph (SPCoGVG, Shi et
    al. 2013, on the generalized Voronoi graph). For labels :math:`y` of the
    ``n`` rows the energy is

    .. math::

        E(y) = -\sum_i \log p_i(y_i)
               + w \sum_{(i, j) \in \mathcal{E}} s_{ij} [y_i \ne y_j],

    with :math:`p_i` the base estimator's probabilities (floored at 1e-12),
    :math:`s_{ij} \ge 0` the graph's edge weights, each undirected edge
    counted once, and :math:`P(y) \propto \exp(-E(y))`. :meth:`predict`
    returns the MAP labelling and :meth:`predict_proba` the marginals
    :math:`P(y_i = k)`. On every connected component that is a tree (a
    forest overall) both are exact, by dynamic programming processed one
    BFS depth at a time; other components use damped loopy max-product /
    sum-product belief propagation, which is approximate (see Notes). The
    argmax of the marginals need not equal the MAP labelling.

    Parameters
    ----------
    estimator : classifier with ``fit`` and ``predict_proba``
        The base classifier, cloned and fitted on the labelled rows
        (``y != -1``).
    pairwise_weight : "auto" or float, default="auto"
        The Potts weight :math:`w \ge 0`. ``"auto"`` learns it in ``fit``
        by maximising the pseudo-likelihood
        :math:`\sum_i \log P(y_i \mid y_{N(i)})` of the labelled rows
        on the subgraph of the labelled rows (see Notes). A float fixes it.
        ``0`` gives exactly the base estimator.
    max_pairwise_weight : float or None, default=None
        Upper bound of the search for ``"auto"``. ``None`` means
        ``10 / median(s_ij)`` over the edges of the training graph, a
        penalty of 10 nats on a typical edge, past which the labels of
        neighbours are practically tied.
    cv : int, cross-validation generator, iterable or None, default=5
        Splits of the labelled rows that give out-of-fold probabilities for
        learning ``w`` (probabilities of the rows the base estimator was
        trained on are over-confident and would learn too small a ``w``).
        An integer means unshuffled ``StratifiedKFold``, whose folds keep
        runs of consecutive rows (nodes of one map stay near each other) and
        is reduced to the size of the smallest class; ``None`` uses the
        fitted estimator's in-sample probabilities.
    max_iter : int, default=200
        Maximum number of loopy BP iterations per inference.
    damping : float, default=0.5
        Loopy BP damping in ``[0, 1)``: the new log-message is
        ``damping * old + (1 - damping) * update``.
    tol : float, default=1e-6
        Loopy BP stops when no log-message changes by more than ``tol``; a
        :class:`~sklearn.exceptions.ConvergenceWarning` is raised when
        ``max_iter`` is reached first.

    Attributes
    ----------
    estimator_ : estimator
        The fitted clone of ``estimator``.
    classes_ : ndarray of shape (n_classes,)
        The labels of the labelled rows.
    pairwise_weight_ : float
        The Potts weight used at prediction: the given float, the learnt
        value, or 0.0 when ``"auto"`` had no labelled edge to learn from
        (no graph in ``fit``, or no edge between two labelled rows).
    n_features_in_ : int
        Number of features seen in :meth:`fit`.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of the features seen in :meth:`fit`, when ``X`` has string
        column names.

    See Also
    --------
    LabeledOnlyClassifier : The base estimator alone, on the labelled rows.
    LaserScanFeatures : The hand-engineered features of SPCoGVG.

    Notes
    -----
    **Learning w.** With :math:`\theta_i` the out-of-fold log-probabilities
    of labelled row ``i`` and :math:`C_i(k) = \sum_{j} s_{ij} [k \ne y_j]`
    over its labelled neighbours,

    .. math::

        \log P(y_i \mid y_{N(i)}) = \theta_i(y_i) - w C_i(y_i)
            - \log \sum_k \exp(\theta_i(k) - w C_i(k)),

    which is concave in ``w`` (a linear term minus a log-sum-exp of affine
    functions), so the bounded 1-D search
    (:func:`scipy.optimize.minimize_scalar`) finds its maximum on
    ``[0, max_pairwise_weight]``.

    **The graph.** ``graph`` is an ``(n_samples, n_samples)`` array or scipy
    sparse matrix aligned with the rows of ``X``, symmetric, with finite
    non-negative weights; zero entries are no edge and the diagonal is
    ignored. ``fit`` and ``predict`` take the graph of the rows they are
    given (in the package pipeline ``ConfidenceTreeFuser`` passes each
    layer's adjacency).

    **Trees.** Each tree component is rooted at a centre of one of its
    diameters, so a path of ``L`` nodes takes about ``L / 2`` levels.

    **Graphs with loops.** A GVG is mostly trees (rooms) hanging off long
    corridor chains, on which plain (flooding) BP needs about one iteration
    per node of the longest chain. So in every component with a cycle the
    hanging trees are first summed exactly into the nodes they hang from,
    then every chain of degree-2 nodes between two junctions is contracted
    exactly into one edge with a K x K potential (a cycle through one
    junction, or a ring, into a unary term); damped BP, vectorised over the
    edges, runs on the junctions only, and the chains and trees are
    expanded exactly afterwards. The fixed points are those of flooding BP
    on the whole graph (cycles through one junction are even exact), though
    where loopy max-product has several the schedule may reach another one;
    a graph with a single cycle is solved exactly. The returned MAP labelling
    takes the argmax of the junctions' max-marginals and the exact
    conditional MAP of the chains and trees given those.

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> from sklearn.linear_model import LogisticRegression
    >>> from sklearn_gvgplace.baselines import GraphCRFClassifier
    >>> rng = np.random.RandomState(0)
    >>> y = np.repeat([0, 1], 30)                    # two rooms along a path
    >>> X = (y + rng.normal(scale=0.9, size=60))[:, None]
    >>> path = sp.diags([np.ones(59), np.ones(59)], [-1, 1])
    >>> crf = GraphCRFClassifier(LogisticRegression(), pairwise_weight=2.0)
    >>> crf = crf.fit(X, y, graph=path)
    >>> base = crf.estimator_.predict(X)
    >>> bool((crf.predict(X, graph=path) == y).mean() > (base == y).mean())
    True
    >>> crf.predict_proba(X, graph=path).shape
    (60, 2)
    """

    # The graph is what the CRF is for: meta-estimators (the fuser, a Pipeline
    # under metadata routing) hand it over unless told otherwise.
    __metadata_request__fit = {"graph": True}
    __metadata_request__predict = {"graph": True}
    __metadata_request__predict_proba = {"graph": True}

    _parameter_constraints: dict = {
        "estimator": [HasMethods(["fit", "predict_proba"])],
        "pairwise_weight": [
            StrOptions({"auto"}),
            Interval(Real, 0, None, closed="left"),
        ],
        "max_pairwise_weight": [Interval(Real, 0, None, closed="neither"), None],
        "cv": ["cv_object", None],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "damping": [Interval(Real, 0, 1, closed="left")],
        "tol": [Interval(Real, 0, None, closed="neither")],
    }

    def __init__(
        self,
        estimator,
        *,
        pairwise_weight="auto",
        max_pairwise_weight=None,
        cv=5,
        max_iter=200,
        damping=0.5,
        tol=1e-6,
    ):
        self.estimator = estimator
        self.pairwise_weight = pairwise_weight
        self.max_pairwise_weight = max_pairwise_weight
        self.cv = cv
        self.max_iter = max_iter
        self.damping = damping
        self.tol = tol

    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, graph=None):
        """Fit the base estimator on the labelled rows and learn the weight.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training rows, labelled and unlabelled; passed to the estimator.
        y : array-like of shape (n_samples,)
            Labels, ``-1`` for unlabelled rows.
        graph : array-like or sparse matrix of shape (n_samples, n_samples), \
                default=None
            Symmetric non-negative edge weights :math:`s_{ij}` between the
            rows (see Notes). Needed only to learn ``pairwise_weight``.

        Returns
        -------
        self : GraphCRFClassifier
            The fitted estimator.
        """
        X, y, labelled = _validate_labeled_rows(self, X, y)
        edges = None if graph is None else _undirected_edges(graph, X.shape[0])
        X_lab, y_lab = _safe_indexing(X, labelled), y[labelled]
        self.estimator_ = clone(self.estimator).fit(X_lab, y_lab)
        self.classes_ = self.estimator_.classes_

        if self.pairwise_weight != "auto":
            self.pairwise_weight_ = float(self.pairwise_weight)
        elif edges is None:
            self.pairwise_weight_ = 0.0
        else:
            self.pairwise_weight_ = self._learn_weight(
                X_lab, y_lab, labelled, edges, X.shape[0]
            )
        return self

    def _learn_weight(self, X_lab, y_lab, labelled, edges, n_samples):
        u, v, s = edges
        sub, both = induced_edges(np.column_stack([u, v]), labelled, n_samples)
        if not np.any(both):
            return 0.0
        lu, lv, ls = sub[:, 0], sub[:, 1], s[both]
        y_idx = np.searchsorted(self.classes_, y_lab)
        K = len(self.classes_)
        n_lab = labelled.size
        A = symmetric_csr(n_lab, lu, lv, ls)
        onehot = np.zeros((n_lab, K))
        onehot[np.arange(n_lab), y_idx] = 1.0
        C = np.asarray(A.sum(axis=1)).ravel()[:, None] - A @ onehot
        theta = np.log(np.clip(self._oof_proba(X_lab, y_lab), _PROBA_FLOOR, 1.0))

        upper = self.max_pairwise_weight
        if upper is None:
            upper = 10.0 / np.median(s)
        res = minimize_scalar(
            _neg_pseudo_log_likelihood,
            bounds=(0.0, float(upper)),
            args=(theta, y_idx, C),
            method="bounded",
            options={"xatol": 1e-4 * float(upper)},
        )
        return float(res.x)

    def _oof_proba(self, X_lab, y_lab):
        if self.cv is None:
            return self.estimator_.predict_proba(X_lab)
        cv = self.cv
        if isinstance(cv, Integral):
            smallest = np.unique(y_lab, return_counts=True)[1].min()
            cv = min(cv, smallest)
            if cv < 2:  # a class with one row: no out-of-fold estimate
                return self.estimator_.predict_proba(X_lab)
        cv = check_cv(cv, y_lab, classifier=True)
        return cross_val_predict(
            clone(self.estimator), X_lab, y_lab, cv=cv, method="predict_proba"
        )

    def _inference(self, X, graph, mode):
        check_is_fitted(self)
        X = validate_data(
            self,
            X,
            reset=False,
            accept_sparse=["csr", "csc"],
            dtype=None,
            ensure_all_finite=False,
        )
        edges = None if graph is None else _undirected_edges(graph, X.shape[0])
        if edges is None or self.pairwise_weight_ == 0.0 or edges[0].size == 0:
            return None, X
        proba = self.estimator_.predict_proba(X)
        theta = np.log(np.clip(proba, _PROBA_FLOOR, 1.0))
        u, v, s = edges
        res = _potts_inference(
            theta,
            u,
            v,
            self.pairwise_weight_ * s,
            mode,
            damping=self.damping,
            max_iter=self.max_iter,
            tol=self.tol,
        )
        return res, X

    # Duplicate on purpose: predict and predict_proba document the same
    # parameters each (numpydoc), as scikit-learn's estimators do.
    def predict(self, X, graph=None):
        """MAP labels of the rows under the CRF on ``graph``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            The rows to label.
        graph : array-like or sparse matrix of shape (n_samples, n_samples), \
                default=None
            Edge weights between these rows. ``None``: the base estimator's
            prediction.

        Returns
        -------
        y_pred : ndarray of shape (n_samples,)
            Labels from ``classes_``.
        """
        res, X = self._inference(X, graph, "max")
        if res is None:
            return self.estimator_.predict(X)
        return self.classes_[res]

    def predict_proba(self, X, graph=None):
        """Marginal probabilities of the rows under the CRF on ``graph``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            The rows to label.
        graph : array-like or sparse matrix of shape (n_samples, n_samples), \
                default=None
            Edge weights between these rows. ``None``: the base estimator's
            probabilities.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Marginals, columns in the order of ``classes_``; exact on tree
            components, loopy-BP estimates elsewhere.
        """
        res, X = self._inference(X, graph, "sum")
        if res is None:
            return self.estimator_.predict_proba(X)
        return res

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        base = get_tags(self.estimator)
        tags.input_tags.sparse = base.input_tags.sparse
        tags.input_tags.allow_nan = base.input_tags.allow_nan
        tags.input_tags.positive_only = base.input_tags.positive_only
        return tags
