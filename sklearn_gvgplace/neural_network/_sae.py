"""Graph-regularised stacked autoencoders (Liao et al. 2016, Section IV)."""

import contextlib
from numbers import Integral, Real

import numpy as np
import torch
from sklearn.base import (
    BaseEstimator,
    ClassifierMixin,
    ClassNamePrefixFeaturesOutMixin,
    TransformerMixin,
    _fit_context,
)
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import (
    _check_sample_weight,
    check_is_fitted,
    validate_data,
)
from torch.utils.data import DataLoader

from ..utils import check_graph, check_ranges, unlabeled_mask
from ..utils._sensor import DEFAULT_MAX_RANGE
from ._graph_loss import _GraphEdges
from ._modules import (
    LBFGS_HISTORY_SIZE,
    LBFGS_ITER_PER_EPOCH,
    FineTuneLoss,
    NeighborhoodBatchIterator,
    OneBatchIterator,
    ReconstructionLoss,
    RowDataset,
    SAEModule,
    SAENet,
    TiedAutoencoder,
    glorot_init_,
)

__all__ = ["GraphRegularizedSAEClassifier"]

_DEFAULT_LEARNING_RATE = {"lbfgs": 1.0, "adam": 1e-2}


@contextlib.contextmanager
def _torch_threads(n_threads):
    """Set torch's (process-global) intra-op thread count, then restore it."""
    if n_threads is None:
        yield
        return
    previous = torch.get_num_threads()
    torch.set_num_threads(int(n_threads))
    try:
        yield
    finally:
        torch.set_num_threads(previous)


def _same_weights(a, b):
    """Whether two modules hold the same tensors, name for name."""
    sa, sb = a.state_dict(), b.state_dict()
    return sa.keys() == sb.keys() and all(
        sa[k].shape == sb[k].shape
        and sa[k].dtype == sb[k].dtype
        and torch.equal(sa[k], sb[k])
        for k in sa
    )


def _fixed_layer(R, max_range, sort=True):
    """The fixed, non-trainable first layer of the network (Figure 6).

    Parameters
    ----------
    R : ndarray of shape (n, m)
        Ranges in metres, already clipped to ``[0, max_range]``.
    max_range : float
        Sensor range used for the scaling.
    sort : bool, default=True
        Sort the ranges and the differences (rotation invariance).

    Returns
    -------
    F : ndarray of shape (n, 2 m), float64, values in [0, 1]
        ``[sort(R) / max_range, (sort(D) + max_range) / (2 max_range)]`` with
        the circular consecutive differences ``D[:, k] = R[:, (k + 1) mod m] -
        R[:, k]``. Circular differences keep the layer at the input's
        dimension and make both multisets, hence ``F``, invariant to circular
        shifts of the beams.
    """
    n, m = R.shape
    # One output array filled in place: no (n, m) temporaries.
    F = np.empty((n, 2 * m), dtype=np.float64)
    r, d = F[:, :m], F[:, m:]
    np.divide(R, max_range, out=r)
    np.subtract(R[:, 1:], R[:, :-1], out=d[:, : m - 1])
    np.subtract(R[:, 0], R[:, -1], out=d[:, m - 1])
    if sort:
        r.sort(axis=1)
        d.sort(axis=1)
    d += max_range
    d /= 2.0 * max_range
    return F


# Rows per forward pass at prediction. A row of 360 beams takes ~24 KB of
# temporaries (fixed layer, hand features): 4096 rows ~100 MB, whatever the
# number of rows, and still large enough that the matrix products dominate.
_PREDICT_CHUNK = 4096


class GraphRegularizedSAEClassifier(
    ClassNamePrefixFeaturesOutMixin, ClassifierMixin, TransformerMixin, BaseEstimator
):
    """Graph-regularised stacked autoencoders, a semi-supervised classifier.

    The per-layer learner of Liao et al. (2016), Section IV and Figure 6.
    Rows are laser scans (ranges in metres); ``y == -1`` marks unlabelled
    rows, which take part in pretraining and in the graph term.

    The network:

    1. **Fixed layer** (not trained). Ranges are clipped to
       ``[0, max_range]`` (``inf`` or any value beyond ``max_range`` is a
       beam without a return and reads as ``max_range``). The circular
       consecutive differences ``d_k = r_{(k+1) mod m} - r_k`` (m values, the
       input's dimension) and the ranges are each sorted (rotation
       invariance; with circular differences, predictions are exactly
       invariant to circular shifts of the beams) and concatenated, scaled
       to [0, 1] for the sigmoid units: ``r / max_range`` and
       ``(d + max_range) / (2 max_range)``. Input dimension ``2 m``. (For a
       180-degree scan the wrap-around entry ``r_0 - r_{m-1}`` joins the two
       ends of the field of view: one of the m differences.) With
       ``hand_features=True`` the 36 hand-engineered features of
       :class:`~sklearn_gvgplace.baselines.LaserScanFeatures` (area,
       perimeter, gaps, moments, ...; the SVM baselines' input) follow,
       each mapped to [0, 1] by its quantiles over the training rows
       (labelled and unlabelled), which tames their heavy tails.
    2. **Stacked tied-weight sigmoid autoencoders** (eq. 3) of sizes
       ``hidden_layer_sizes``, pretrained greedily, layer by layer, on all
       rows by minimising ``J_pre = 1/n sum_i ||h_i - h_hat_i||^2`` (eq. 4,
       averaged over rows), then the decoders are discarded.
    3. **Softmax** on the last hidden layer ``h`` (eq. 5).
    4. **Fine-tuning** of all trainable parameters on
       ``J_fine = J_label + lambda / n * sum_ij s_ij ||h_i - h_j||^2``
       (eq. 6): mean cross-entropy over the labelled rows plus the graph
       term on ``h``, computed over the stored entries of the sparse graph
       in O(n + E) (see :func:`graph_regularization`; a non-symmetric graph
       is summed as given, which is the double sum of eq. 6). Its gradient
       is one sparse Laplacian product, so fits stay bitwise reproducible
       with several torch threads.

    Every loss also carries ``weight_decay / 2 * sum ||W||^2`` over the
    weight matrices. The network is trained in float32 through a private
    :class:`skorch.NeuralNet` (composition: this class is the scikit-learn
    estimator, skorch runs the training loop) with skorch's validation split
    disabled and, at full batch, a one-batch iterator instead of skorch's
    DataLoader. After fitting, the network is stored and evaluated in
    float64 so that predictions do not depend on how rows are batched.

    Parameters
    ----------
    hidden_layer_sizes : tuple of int, default=(100, 24)
        Sizes of the stacked autoencoders' hidden layers (the paper's).
        ``transform`` returns the last one.
    lambda_graph : float, default=1.0
        Weight ``lambda`` of the graph term (the paper's value). 0 switches
        it off; so does ``graph=None`` in :meth:`fit`.
    max_range : float, default=30.0
        Sensor range in metres (the paper's laser): ranges are clipped to it
        and scaled by it.
    sort_beams : bool, default=True
        Sort the ranges and their differences in the fixed layer, as the
        paper does, for rotation invariance. False keeps the beam order, for
        inputs whose order carries the information (with only a few
        features, sorting can merge distinct inputs: (a, b) and (b, a) give
        the same fixed-layer output).
    hand_features : bool, default=False
        Append the hand-engineered scan features (see the fixed layer) to
        the network's input: learned and hand-engineered features together.
        False is the paper's network. The features assume one degree per
        beam (180 beams: a half scan, 360: a full one).
    pretrain_epochs : int, default=10
        Epochs of pretraining per autoencoder (0 skips pretraining).
    finetune_epochs : int, default=20
        Epochs of fine-tuning.
    optimizer : {"lbfgs", "adam"}, default="lbfgs"
        ``"lbfgs"``: full-batch L-BFGS with a strong-Wolfe line search
        (``torch.optim.LBFGS``); one epoch is one L-BFGS step of up to 20
        iterations, and ``batch_size`` is ignored (as in
        :class:`~sklearn.neural_network.MLPClassifier`). ``"adam"``: one
        epoch is one pass over the data in batches of ``batch_size``.
    learning_rate : float or None, default=None
        Step size; None means 1.0 for L-BFGS (its initial step, refined by
        the line search) and 0.01 for Adam.
    weight_decay : float, default=1e-5
        L2 penalty ``weight_decay / 2 * sum ||W||^2`` on the weights (not the
        biases), added to every loss.
    batch_size : int or None, default=None
        None = full batch (exact graph term). With Adam, mini-batches of this
        many rows (see ``batch_sampling``); the graph term of a batch uses
        the graph entries with both ends in the batch, reweighted so that it
        estimates the full term, as the batch's mean cross-entropy estimates
        the full mean: a batch's loss weighs the two terms as the full-batch
        loss does, whatever the number of rows.
    batch_sampling : {"neighborhood", "random"}, default="neighborhood"
        How Adam's fine-tuning mini-batches are drawn when a graph is given:
        ``"neighborhood"`` cuts a breadth-first visit of the graph (random
        roots, components in random order) into patches of 32 neighbouring
        rows and packs the patches, shuffled, into batches, so that each
        batch holds most of its rows' edges, comes from all over the
        training buildings, and every row is seen once an epoch;
        ``"random"`` shuffles the rows, so that a batch of b out of n rows
        holds a fraction of about (b / n)^2 of the edges and the graph term
        is mostly zero, now and then ``(n / b)^2`` times one edge.
        Pretraining (no graph) and full batches are not affected.
    random_state : int, RandomState instance or None, default=None
        Seeds the weight initialisation and the mini-batch shuffling. A fixed
        value gives identical predictions on CPU, across processes, for the
        same ``torch_num_threads``.
    device : str or torch.device, default="cpu"
        Torch device used for training and prediction.
    torch_num_threads : int or None, default=1
        Torch's process-global intra-op thread count during fit, predict and
        transform, restored afterwards. The sums inside torch's kernels
        depend on the thread count, and a fit's last bits, then its local
        optimum, with them: with a fixed count a seeded fit gives the same
        network in a serial run, in a joblib worker (which runs one thread)
        and on any number of cores. None leaves torch's setting alone
        (all cores unless ``OMP_NUM_THREADS`` says otherwise): possibly
        faster on a big machine for one large fit, but the result then
        depends on the machine and on ``n_jobs``.
    verbose : int, default=0
        Verbosity of the skorch training loops (an epoch table per stage).
    class_weight : dict, "balanced", "balanced_sqrt" or None, default=None
        Weights of the classes in the cross-entropy of ``J_label``: None
        gives every labelled row weight 1 (the paper); ``"balanced"``
        weighs class c by ``n_labelled / (n_classes * n_c)``, as
        scikit-learn's ``class_weight="balanced"``, so a class with few
        labelled rows (meeting rooms, doorways) is not drowned by the
        others; ``"balanced_sqrt"`` by the square root of that, half-way
        between the two on a log scale (a class 100 times rarer than
        another weighs 10 times more, not 100); a dict maps labels to
        weights (missing labels weigh 1).

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
        Labels seen in ``y[y != -1]``.
    n_features_in_ : int
        Number of beams per scan seen in fit.
    feature_names_in_ : ndarray of shape (`n_features_in_`,)
        Names of features seen during fit, when X has string column names.
    transduction_ : ndarray of shape (n_samples,)
        Labels of the training rows: the given label where ``y`` is labelled,
        the prediction where it is -1 (as in
        :class:`~sklearn.semi_supervised.SelfTrainingClassifier`).
    history_ : dict of lists
        Losses per epoch: ``"pretrain_loss"`` (one list per autoencoder),
        ``"finetune_loss"`` (total, including the L2 penalty),
        ``"finetune_label_loss"`` and ``"finetune_graph_loss"``. With L-BFGS
        an epoch's value is the loss at the start of its L-BFGS step.
    hand_features_ : sklearn.pipeline.Pipeline or None
        With ``hand_features=True``, the fitted
        ``LaserScanFeatures -> QuantileTransformer`` that makes the extra
        inputs; None otherwise.
    net_ : skorch.NeuralNet
        The private skorch net that fine-tuned the network; ``net_.module_``
        is the torch module (float64 after fit). An implementation detail,
        exposed for inspection.

    See Also
    --------
    graph_regularization : The graph term on its own.
    sklearn.neural_network.MLPClassifier : A supervised network without the
        fixed layer, the pretraining and the graph term.

    Notes
    -----
    Unlabelled rows are marked by ``-1``: in numeric ``y``, the number -1; in
    an object ``y`` of string labels, the integer -1 (the convention of
    :class:`~sklearn.semi_supervised.SelfTrainingClassifier`) or the string
    ``"-1"``; in a string ``y`` (dtype ``U``, which SelfTrainingClassifier
    rejects) the string ``"-1"``, i.e. what ``np.asarray(["room", -1])``
    holds. -1 therefore can never be a class.

    ``score`` is scikit-learn's accuracy over all rows given: pass labelled
    rows only (or use a scorer that ignores -1).

    References
    ----------
    Y. Liao, S. Kodagoda, Y. Wang, L. Shi, Y. Liu, "Place classification with
    a graph regularized deep neural network model", 2016.

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> from sklearn_gvgplace.neural_network import GraphRegularizedSAEClassifier
    >>> rng = np.random.RandomState(0)
    >>> X = np.vstack([rng.uniform(1, 3, (20, 16)), rng.uniform(6, 9, (20, 16))])
    >>> y = np.repeat([0, 1], 20)
    >>> y[::2] = -1                          # half of the rows unlabelled
    >>> chain = sp.diags_array([np.ones(39), np.ones(39)], offsets=[1, -1])
    >>> clf = GraphRegularizedSAEClassifier(
    ...     hidden_layer_sizes=(16, 4), pretrain_epochs=2, finetune_epochs=5,
    ...     max_range=10.0, random_state=0,
    ... ).fit(X, y, graph=chain)
    >>> clf.classes_
    array([0, 1])
    >>> clf.transduction_[:4]
    array([0, 0, 0, 0])
    >>> clf.transform(X).shape
    (40, 4)
    """

    # The graph is what this estimator is for: meta-estimators (the fuser, a
    # Pipeline under metadata routing) hand it over unless told otherwise;
    # so too sample_weight, which make_gvg_pipeline's users give per node.
    __metadata_request__fit = {"graph": True, "sample_weight": True}

    _parameter_constraints: dict = {
        "hidden_layer_sizes": ["array-like"],
        "lambda_graph": [Interval(Real, 0, None, closed="left")],
        "max_range": [Interval(Real, 0, None, closed="neither")],
        "sort_beams": ["boolean"],
        "hand_features": ["boolean"],
        "pretrain_epochs": [Interval(Integral, 0, None, closed="left")],
        "finetune_epochs": [Interval(Integral, 1, None, closed="left")],
        "optimizer": [StrOptions({"lbfgs", "adam"})],
        "learning_rate": [Interval(Real, 0, None, closed="neither"), None],
        "weight_decay": [Interval(Real, 0, None, closed="left")],
        "batch_size": [Interval(Integral, 1, None, closed="left"), None],
        "batch_sampling": [StrOptions({"neighborhood", "random"})],
        "random_state": ["random_state"],
        "device": [str, torch.device],
        "torch_num_threads": [Interval(Integral, 1, None, closed="left"), None],
        "verbose": ["verbose"],
        "class_weight": [dict, StrOptions({"balanced", "balanced_sqrt"}), None],
    }

    def __init__(
        self,
        *,
        hidden_layer_sizes=(100, 24),
        lambda_graph=1.0,
        max_range=DEFAULT_MAX_RANGE,
        sort_beams=True,
        hand_features=False,
        pretrain_epochs=10,
        finetune_epochs=20,
        optimizer="lbfgs",
        learning_rate=None,
        weight_decay=1e-5,
        batch_size=None,
        batch_sampling="neighborhood",
        random_state=None,
        device="cpu",
        torch_num_threads=1,
        verbose=0,
        class_weight=None,
    ):
        self.hidden_layer_sizes = hidden_layer_sizes
        self.lambda_graph = lambda_graph
        self.max_range = max_range
        self.sort_beams = sort_beams
        self.hand_features = hand_features
        self.pretrain_epochs = pretrain_epochs
        self.finetune_epochs = finetune_epochs
        self.optimizer = optimizer
        self.learning_rate = learning_rate
        self.weight_decay = weight_decay
        self.batch_size = batch_size
        self.batch_sampling = batch_sampling
        self.random_state = random_state
        self.device = device
        self.torch_num_threads = torch_num_threads
        self.verbose = verbose
        self.class_weight = class_weight

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        # Laser ranges: negative values are rejected.
        tags.input_tags.positive_only = True
        tags.transformer_tags.preserves_dtype = ["float64"]
        # Sorted beams merge mirror images such as (a, b) and (b, a): on the
        # generic 2-feature data of scikit-learn's checks this caps accuracy.
        tags.classifier_tags.poor_score = bool(self.sort_beams)
        return tags

    # ------------------------------------------------------------------ fit
    def _hidden_sizes(self):
        sizes = np.asarray(self.hidden_layer_sizes).ravel()
        if (
            sizes.size == 0
            or sizes.dtype.kind not in "iuf"
            or np.any(sizes != np.round(sizes))
            or np.any(sizes < 1)
        ):
            raise ValueError(
                "hidden_layer_sizes must be a non-empty sequence of positive "
                f"integers; got {self.hidden_layer_sizes!r}."
            )
        return [int(s) for s in sizes]

    def _make_net(
        self, module, criterion, epochs, n_samples, generator, graph=None, **kwargs
    ):
        """A private skorch net over ``module`` (shared, not copied).

        ``graph`` (a _GraphEdges) lets mini-batches follow the graph.
        """
        lr = self.learning_rate
        if lr is None:
            lr = _DEFAULT_LEARNING_RATE[self.optimizer]
        if self.optimizer == "lbfgs":
            optim = dict(
                optimizer=torch.optim.LBFGS,
                optimizer__max_iter=LBFGS_ITER_PER_EPOCH,
                optimizer__history_size=LBFGS_HISTORY_SIZE,
                optimizer__line_search_fn="strong_wolfe",
            )
            full_batch = True
        else:
            optim = dict(optimizer=torch.optim.Adam)
            full_batch = self.batch_size is None or self.batch_size >= n_samples
        if full_batch:
            batching = dict(batch_size=-1, iterator_train=OneBatchIterator)
        elif graph is not None and self.batch_sampling == "neighborhood":
            batching = dict(
                batch_size=int(self.batch_size),
                iterator_train=NeighborhoodBatchIterator,
                iterator_train__graph=graph,
                iterator_train__generator=generator,
            )
        else:
            batching = dict(
                batch_size=int(self.batch_size),
                iterator_train=DataLoader,
                iterator_train__shuffle=True,
                iterator_train__generator=generator,
            )
        return SAENet(
            module=module,
            criterion=criterion,
            lr=lr,
            max_epochs=epochs,
            train_split=None,
            iterator_valid=OneBatchIterator,
            device=self.device,
            verbose=self.verbose,
            l2=self.weight_decay,
            **optim,
            **batching,
            **kwargs,
        )

    def _class_weights(self, targets):
        """Cross-entropy weight of each class index, or None for all 1."""
        if self.class_weight is None:
            return None
        if isinstance(self.class_weight, str):  # "balanced" or "balanced_sqrt"
            from sklearn.utils.class_weight import compute_class_weight

            index = np.arange(len(self.classes_))
            weights = compute_class_weight("balanced", classes=index, y=targets)
            if self.class_weight == "balanced_sqrt":
                weights = np.sqrt(weights)
            return weights.tolist()
        return [float(self.class_weight.get(c, 1.0)) for c in self.classes_.tolist()]

    @staticmethod
    def _row_weights(sample_weight, X, labelled):
        """Validated ``sample_weight``, or None when it weighs every labelled
        row alike (then the fit is the unweighted one, bit for bit)."""
        if sample_weight is None:
            return None
        weights = _check_sample_weight(
            sample_weight, X, dtype=np.float64, ensure_non_negative=True
        )
        on_labelled = weights[labelled]
        if not (on_labelled > 0).any():
            raise ValueError(
                "sample_weight is 0 on every labelled row: no row would count in "
                "the label term."
            )
        if np.ptp(on_labelled) == 0:
            return None
        return weights

    def _clipped_chunks(self, X):
        """``(rows, ranges)`` of ``X``, ``_PREDICT_CHUNK`` rows at a time, as
        float64 clipped to ``max_range``: the fixed layer's input, whose
        float64 temporaries then stay those of one chunk."""
        for start in range(0, X.shape[0], _PREDICT_CHUNK):
            rows = slice(start, start + _PREDICT_CHUNK)
            yield rows, np.minimum(X[rows], self.max_range, dtype=np.float64)

    def _fit_hand_features(self, X, rng):
        """LaserScanFeatures then per-feature quantiles, fitted on all rows.

        The features are computed chunk by chunk (they are per scan), so only
        their 36 columns of all rows are held at once, not float64 ranges.
        """
        from sklearn.pipeline import Pipeline
        from sklearn.preprocessing import QuantileTransformer

        from ..baselines import LaserScanFeatures

        features = None
        values = []
        for _, chunk in self._clipped_chunks(X):
            if features is None:
                features = LaserScanFeatures(max_range=self.max_range).fit(chunk)
            values.append(features.transform(chunk))
        quantiles = QuantileTransformer(
            n_quantiles=min(1000, X.shape[0]),
            random_state=int(rng.randint(np.iinfo(np.int32).max)),
        ).fit(np.concatenate(values))
        return Pipeline([("features", features), ("quantiles", quantiles)])

    def _input_layer_float32(self, X):
        """The network's training input, float32, filled chunk by chunk.

        Equal to ``_input_layer`` of the clipped float64 ranges cast to
        float32, without holding the float64 ranges or fixed layer of all
        rows: 2 m + 36 float32 values per row at the peak.
        """
        F32 = None
        for rows, chunk in self._clipped_chunks(X):
            F = self._input_layer(chunk)
            if F32 is None:
                F32 = np.empty((X.shape[0], F.shape[1]), dtype=np.float32)
            F32[rows] = F
        return F32

    def _input_layer(self, R):
        """The network's input of clipped ranges: fixed layer [+ hand features]."""
        F = _fixed_layer(R, self.max_range, self.sort_beams)
        # Model files older than hand_features have no hand_features_.
        hand = getattr(self, "hand_features_", None)
        if hand is not None:
            F = np.hstack([F, hand.transform(R)])
        return F

    def _dataset(self, F, targets, dtype):
        X = torch.as_tensor(F, dtype=dtype, device=self.device)
        return RowDataset(X, targets)

    def __setstate__(self, state):
        super().__setstate__(state)
        # The fitted net's ``module`` parameter is its ``module_``, one object;
        # skorch pickles the two apart (``module_`` with the optimiser's
        # references, through torch), so a copy (deepcopy, a joblib worker's
        # result) would hold the weights twice, in memory and in a saved
        # model file. Joined again, a copy saves the same bytes as the fit.
        net = state.get("net_")
        module = getattr(net, "module", None)
        fitted = getattr(net, "module_", None)
        if (
            isinstance(module, torch.nn.Module)
            and isinstance(fitted, torch.nn.Module)
            and module is not fitted
            and type(module) is type(fitted)
            and _same_weights(module, fitted)
        ):
            vars(net)["module"] = fitted

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y, graph=None, sample_weight=None):
        """Pretrain on all rows, then fine-tune on the labelled ones and the graph.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_beams)
            Laser ranges in metres, any number of beams. ``inf`` or a value
            beyond ``max_range`` means no return; NaN and negative values
            are rejected.
        y : array-like of shape (n_samples,)
            Labels, -1 for unlabelled rows (see Notes of the class).
        graph : {sparse matrix, sparse array, array-like} of shape \
                (n_samples, n_samples), default=None
            Non-negative weights ``s_ij`` between rows (e.g. eq. 7 on the
            GVG's edges), aligned with X. None switches the graph term off.
        sample_weight : array-like of shape (n_samples,), default=None
            Non-negative weight of each labelled row in ``J_label``, the
            weighted mean of the cross-entropy (times ``class_weight``): a
            row of weight 2 counts as two. Unlabelled rows' weights are not
            used; pretraining and the graph term see every row once. Weights
            equal on every labelled row change nothing (None: all 1). To
            give a map, or the synthetic buildings, less say than the rest,
            weigh its rows down.

        Returns
        -------
        self : object
            Fitted estimator.
        """
        hidden = self._hidden_sizes()
        try:
            device = torch.device(self.device)
        except (RuntimeError, TypeError) as exc:
            raise ValueError(f"device={self.device!r} is not a torch device.") from exc
        # float32 ranges (the layers' features) stay float32: the float64
        # values the network's input is computed from come chunk by chunk.
        X, y = validate_data(
            self, X, y, dtype=[np.float64, np.float32], ensure_all_finite=False
        )
        X = check_ranges(X)
        n_samples = X.shape[0]

        unlabelled = unlabeled_mask(y)
        labelled = ~unlabelled
        if not labelled.any():
            raise ValueError(
                "y has no labelled row: every entry is -1 (unlabelled). At least "
                "one row needs a class label."
            )
        check_classification_targets(y[labelled])
        self.classes_, targets = np.unique(y[labelled], return_inverse=True)
        row_weight = self._row_weights(sample_weight, X, labelled)
        target_idx = np.full(n_samples, -1, dtype=np.int64)
        target_idx[labelled] = targets

        edges = None
        if graph is not None:
            coo = check_graph(graph, n_samples)
            if self.lambda_graph > 0 and coo.nnz > 0:
                edges = _GraphEdges(coo, dtype=torch.float32, device=device)

        rng = check_random_state(self.random_state)
        generator = torch.Generator().manual_seed(
            int(rng.randint(np.iinfo(np.int32).max))
        )
        self.hand_features_ = (
            self._fit_hand_features(X, rng) if self.hand_features else None
        )
        F = self._input_layer_float32(X)

        with _torch_threads(self.torch_num_threads):
            module = SAEModule(F.shape[1], hidden, len(self.classes_))
            for enc in module.encoders:
                # Glorot's bound times 4 for sigmoid units.
                glorot_init_(enc, rng, gain=4.0)
            glorot_init_(module.output, rng)

            history = {"pretrain_loss": []}
            # Training runs in float32; the first autoencoder and the
            # fine-tuning share this copy of the fixed-layer output.
            F32 = torch.as_tensor(F, device=device)
            del F
            H = F32
            for i, enc in enumerate(module.encoders):
                losses = []
                if self.pretrain_epochs > 0:
                    net = self._make_net(
                        TiedAutoencoder(enc),
                        ReconstructionLoss,
                        self.pretrain_epochs,
                        n_samples,
                        generator,
                    )
                    net.fit(RowDataset(H, H))
                    losses = [float(v) for v in net.history[:, "train_loss"]]
                history["pretrain_loss"].append(losses)
                if i + 1 < len(module.encoders):
                    with torch.no_grad():
                        H = torch.sigmoid(enc(H))

            net = self._make_net(
                module,
                FineTuneLoss,
                self.finetune_epochs,
                n_samples,
                generator,
                criterion__lambda_graph=float(self.lambda_graph),
                criterion__class_weight=self._class_weights(targets),
                graph=edges,
                record_parts=True,
            )
            net.initialize()
            net.criterion_.set_graph(edges)
            if row_weight is not None:
                net.criterion_.set_sample_weight(
                    torch.as_tensor(row_weight, dtype=torch.float32, device=device)
                )
            targets_t = torch.as_tensor(target_idx, device=device)
            net.partial_fit(RowDataset(F32, targets_t))
            del F32, H
            history["finetune_loss"] = [float(v) for v in net.history[:, "train_loss"]]
            for part in ("label", "graph"):
                history[f"finetune_{part}_loss"] = [
                    float(v) for v in net.history[:, f"train_{part}_loss"]
                ]

            # Keep no training data or optimiser state in the fitted net, and
            # evaluate in float64 (batch-independent predictions).
            net.criterion_.set_graph(None)
            net.criterion_.set_sample_weight(None)
            if "iterator_train__graph" in vars(net):
                # Not through set_params: skorch refuses iterator arguments.
                vars(net)["iterator_train__graph"] = None
            net.criterion_.last_parts = None
            net.optimizer_.state.clear()
            net.module_.double()
            net.module_.eval()
            self.net_ = net
            self.history_ = history
            proba = self._forward_chunks(X)[0]
        self.transduction_ = y.copy()
        self.transduction_[unlabelled] = self.classes_[proba[unlabelled].argmax(axis=1)]
        return self

    # -------------------------------------------------------------- predict
    def _forward(self, F):
        """Class probabilities and last hidden layer of fixed-layer outputs."""
        dummy = torch.zeros(F.shape[0], dtype=torch.int64)
        logits, h = self.net_.forward(self._dataset(F, dummy, torch.float64))
        proba = torch.softmax(logits, dim=1).numpy()
        return proba, h.numpy()

    def _forward_ranges(self, X):
        """``_forward`` of validated ranges, ``_PREDICT_CHUNK`` rows at a time.

        The fixed layer doubles the width of the input in float64, so memory
        beyond the input and output stays that of one chunk however many
        rows come (a campus map, a million nodes).
        """
        check_is_fitted(self)
        # float32 ranges (the layers' features) stay float32 until each chunk:
        # a float64 copy of the whole input would double its memory.
        X = validate_data(
            self,
            X,
            dtype=[np.float64, np.float32],
            ensure_all_finite=False,
            reset=False,
        )
        X = check_ranges(X, max_range=None)
        with _torch_threads(self.torch_num_threads):
            return self._forward_chunks(X)

    def _forward_chunks(self, X):
        """``_forward`` of checked ranges (any float dtype), chunk by chunk."""
        proba = np.empty((X.shape[0], len(self.classes_)))
        h = np.empty((X.shape[0], self._n_features_out))
        for rows, chunk in self._clipped_chunks(X):
            proba[rows], h[rows] = self._forward(self._input_layer(chunk))
        return proba, h

    # Duplicate on purpose: predict_proba and predict document the same
    # parameters each (numpydoc), as scikit-learn's estimators do.
    def predict_proba(self, X):
        """Class probabilities of the softmax layer.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_beams)
            Laser ranges in metres.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Columns in the order of ``classes_``.
        """
        return self._forward_ranges(X)[0]

    def predict(self, X):
        """Most probable class of each row.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_beams)
            Laser ranges in metres.

        Returns
        -------
        y_pred : ndarray of shape (n_samples,)
            Labels from ``classes_`` (never -1).
        """
        proba = self.predict_proba(X)
        return self.classes_[proba.argmax(axis=1)]

    def transform(self, X):
        """Learned features: the last hidden layer ``h`` (24-d by default).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_beams)
            Laser ranges in metres.

        Returns
        -------
        h : ndarray of shape (n_samples, hidden_layer_sizes[-1])
            Sigmoid activations in (0, 1), float64.
        """
        return self._forward_ranges(X)[1]

    @property
    def _n_features_out(self):
        return self.net_.module_.encoders[-1].out_features
