"""ConfidenceTreeFuser: one classifier per layer, fused on confidence trees."""

import warnings
from numbers import Integral, Real

import numpy as np
from scipy import sparse
from sklearn.base import (
    BaseEstimator,
    ClassifierMixin,
    MetaEstimatorMixin,
    _fit_context,
    clone,
)
from sklearn.utils import get_tags
from sklearn.utils._param_validation import HasMethods, Interval, StrOptions
from sklearn.utils.metadata_routing import (
    MetadataRouter,
    MethodMapping,
    _routing_enabled,
    process_routing,
)
from sklearn.utils.validation import (
    check_consistent_length,
    check_is_fitted,
    column_or_1d,
    validate_data,
)

from ..metrics import labeled_accuracy_score
from ..multilayer import Layer, LayeredGraph
from ..utils import UNLABELED, labeled_mask, unlabeled_mask
from ..utils._routing import call_with_graph, requests_graph
from ._confidence_tree import fuse_confidence_trees
from ._doorway_rule import doorway_rule
from ._room_shape import fit_room_shape_classifier, room_shape_log_likelihood
from ._room_vote import room_vote

__all__ = ["ConfidenceTreeFuser"]


class ConfidenceTreeFuser(MetaEstimatorMixin, ClassifierMixin, BaseEstimator):
    """Classify every layer of a GVG hierarchy and fuse on confidence trees.

    The decision of Liao et al. 2016 (Section III-B). ``fit`` trains one clone
    of ``estimator`` per layer of a :class:`~sklearn_gvgplace.multilayer.LayeredGraph`
    on that layer's features and labels. The layer's adjacency reaches the
    estimator as ``graph=`` through scikit-learn's metadata routing: when the
    estimator, or a step of a pipeline given as ``estimator``, requests
    ``graph`` for ``fit`` (the package's graph estimators do by default; see
    ``set_fit_request``). A step that takes ``graph`` without requesting it
    gets a :class:`~sklearn_gvgplace.utils.GraphNotRequestedWarning`.
    ``predict`` computes every node's confidence c = p * q (eq. 2) from its
    layer's ``predict_proba`` (given ``graph=`` too when requested for
    ``predict_proba``) and the completeness q, then runs Algorithm 2 bottom-up
    and returns the labels of the layer-1 nodes.

    Given a plain 2-D array instead of a ``LayeredGraph``, the fuser sees one
    layer without a graph and reduces to the base estimator; so does a
    one-layer ``LayeredGraph``. Baselines therefore run through the same
    pipeline.

    Rows with ``y == -1`` are unlabelled: they are passed to every layer's
    estimator as they are (a semi-supervised estimator uses them; wrap a
    supervised one in :class:`~sklearn_gvgplace.baselines.LabeledOnlyClassifier`)
    and are left out of :meth:`score`.

    Parameters
    ----------
    estimator : classifier
        Base estimator with ``fit`` and ``predict_proba``.
    use_completeness : bool, default=True
        Confidence c = p * q as in eq. 2; if False, c = p (an ablation).
    fusion : {"confidence_tree", "mean"}, default="confidence_tree"
        How the layers' outputs become one label per layer-1 node.
        ``"confidence_tree"`` is the paper's Algorithm 2: each node takes the
        label of the layer whose (optimised) confidence wins.
        ``"mean"`` averages, per layer-1 node, the class probabilities of the
        node and of its ancestors in every layer, weighted by their
        completeness q (equal weights when ``use_completeness=False``): a
        soft vote of the layers. Fusion happens at prediction only; it can be
        changed with ``set_params`` on a fitted fuser.
    room_vote : float in [0, 1], default=0.0
        After the fusion, each layer-1 node's probabilities are mixed with
        those its room pools from all its nodes: ``(1 - room_vote) * p +
        room_vote * room`` (:func:`~sklearn_gvgplace.fusion.room_vote`), and
        the label is the argmax of the mix. The nodes of one room are one
        place, so they vote. The rooms come from the input
        (``MultiLayerGVGTransformer(room_door_width=...)``); a node in no
        room keeps its own probabilities. 0 (the paper) switches it off.
        Like ``fusion``, it acts at prediction only.
    room_evidence : float, default=2.0
        ``evidence`` of :func:`~sklearn_gvgplace.fusion.room_vote`: how many
        independent looks a room's nodes amount to when their probabilities
        are pooled (the room's are ``softmax(k * mean of log p)``, ``k =
        min(room_evidence, nodes in the room)``).
    room_shape : float, default=0.0
        Weight of what the rooms' shapes say in the room vote. With a
        positive weight, ``fit`` trains a classifier of the rooms' shapes
        (:func:`~sklearn_gvgplace.gvg.room_shapes`: area, width, elongation,
        ...; a logistic regression on the standardised features) on the
        rooms of the labelled rows, each room labelled by the majority of
        its labelled rows, and the vote adds ``room_shape * log(q / pi)`` to
        each room's pooled log-probabilities: ``q`` the classifier's
        probabilities for the room, ``pi`` the classes' shares among the
        training rooms (so that the rooms' class frequencies, which the
        nodes' probabilities already carry, are not counted twice). 1 counts
        the shape as one more look at the room. It acts through the vote
        (``room_vote > 0``); 0 (the paper) neither fits nor uses it.
    room_shape_weight : {"nodes", "rooms"}, default="nodes"
        What each training room counts for when the classifier of the
        rooms' shapes is fitted, and in its prior ``pi``: its number of
        labelled rows (``"nodes"``), or one (``"rooms"``). A furnished map's
        segmentation also makes slivers of a few nodes between the
        furniture; counted by their nodes they no longer outweigh the whole
        rooms, whose nodes the vote labels. Used by ``room_topology``'s
        classifier too; unused when both are 0.
    room_topology : float, default=0.0
        Weight of what the rooms' places among the rooms say in the room
        vote, of corridors only. With a positive weight, ``fit`` trains a
        second classifier of the rooms, corridor or not, on where they lie
        among the rooms they touch (the input's ``room_topology``,
        :func:`~sklearn_gvgplace.gvg.room_topology`: a corridor touches many
        rooms and lies on the way between them), and the vote adds
        ``room_topology * log(q / pi)`` to each room's pooled
        log-probability of ``corridor_class`` and ``room_topology *
        log((1 - q) / (1 - pi))`` to every other class's, so that it moves
        a room toward or away from the corridors without deciding between
        the other classes. Needs ``MultiLayerGVGTransformer(room_topology=True)``
        and acts through the vote (``room_vote > 0``); 0 neither fits nor
        uses it.
    corridor_class : int or str, default=3
        The label of corridors, for ``room_topology`` (3 in the paper's
        classes and in room / corridor / doorway). A model whose classes do
        not include it gets no corridor voice (a warning at fit).
    doorway_class : int or str, default=None
        The label of doorways, for the doorway rule
        (:func:`~sklearn_gvgplace.fusion.doorway_rule`): after the fusion
        and the room vote, each room is labelled by its nodes' mean
        probabilities, and a node in a narrow passage where rooms of
        different labels meet becomes a doorway. The passages come from the
        input (``MultiLayerGVGTransformer(room_door_width=...)``). The rule
        acts only when ``doorway_class`` is one of ``classes_``: a model of
        a label space without doorways is left as it is. None (the paper)
        switches it off. It acts at prediction only.
    doorway_confidence : float in (0.5, 1], default=0.6
        ``confidence`` of :func:`~sklearn_gvgplace.fusion.doorway_rule`:
        the doorway probability a doorway node gets at least.

    Attributes
    ----------
    estimators_ : list of estimators
        The fitted clone of each layer, bottom first.
    classes_ : ndarray
        Labels seen in the labelled rows (``y != -1``) of layer 1.
    room_shape_classifier_ : Pipeline or None
        The classifier of the rooms' shapes (``room_shape > 0`` only): its
        classes are indices into ``classes_``. None, with a warning at fit,
        when the labelled rows lie in rooms of fewer than two classes (for
        instance in maps without a grid): the vote then goes on without
        the shapes.
    room_shape_prior_ : ndarray of shape (n_classes,) or None
        Share of each class among its training rooms, counted as
        ``room_shape_weight`` says (``room_shape > 0`` only).
    room_topology_classifier_ : Pipeline or None
        The classifier of the rooms' topology (``room_topology > 0`` only):
        class 1 is ``corridor_class``, 0 every other. None, with a warning
        at fit, when the training rooms are all corridors or none is (or
        ``corridor_class`` is not among ``classes_``).
    room_topology_prior_ : ndarray of shape (2,) or None
        Share of the training rooms that are not corridors and that are,
        counted as ``room_shape_weight`` says (``room_topology > 0`` only).
    n_layers_ : int
        Number of layers of the training data.
    n_features_in_ : int
        Number of features, when fitted on a 2-D array.

    Examples
    --------
    >>> from sklearn.pipeline import Pipeline
    >>> from sklearn_gvgplace import (ConfidenceTreeFuser, MultiLayerGVGTransformer,
    ...                               NodeTable)
    >>> from sklearn_gvgplace.baselines import LabeledOnlyClassifier
    >>> from sklearn.linear_model import LogisticRegression
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> X = NodeTable.from_graphs([make_office_building(scale=0.4, random_state=0)])
    >>> pipe = Pipeline([
    ...     ("gvg", MultiLayerGVGTransformer(n_layers=2)),
    ...     ("fuse", ConfidenceTreeFuser(LabeledOnlyClassifier(
    ...         LogisticRegression(max_iter=500)))),
    ... ]).fit(X, X.labels)
    >>> pipe.predict(X).shape == (len(X),)
    True
    """

    _parameter_constraints = {
        "estimator": [HasMethods(["fit", "predict_proba"])],
        "use_completeness": ["boolean"],
        "fusion": [StrOptions({"confidence_tree", "mean"})],
        "room_vote": [Interval(Real, 0, 1, closed="both")],
        "room_evidence": [Interval(Real, 0, None, closed="left")],
        "room_shape": [Interval(Real, 0, None, closed="left")],
        "room_shape_weight": [StrOptions({"nodes", "rooms"})],
        "room_topology": [Interval(Real, 0, None, closed="left")],
        "corridor_class": [Integral, str],
        "doorway_class": [Integral, str, None],
        "doorway_confidence": [Interval(Real, 0.5, 1, closed="right")],
    }

    def __init__(
        self,
        estimator,
        *,
        use_completeness=True,
        fusion="confidence_tree",
        room_vote=0.0,
        room_evidence=2.0,
        room_shape=0.0,
        room_shape_weight="nodes",
        room_topology=0.0,
        corridor_class=3,
        doorway_class=None,
        doorway_confidence=0.6,
    ):
        self.estimator = estimator
        self.use_completeness = use_completeness
        self.fusion = fusion
        self.room_vote = room_vote
        self.room_evidence = room_evidence
        self.doorway_class = doorway_class
        self.doorway_confidence = doorway_confidence
        self.room_shape = room_shape
        self.room_shape_weight = room_shape_weight
        self.room_topology = room_topology
        self.corridor_class = corridor_class

    # ------------------------------------------------------------------ input
    def _layers(self, X, *, reset, y=None):
        """The layers of ``X``: a LayeredGraph, or a 2-D array as one layer."""
        if isinstance(X, LayeredGraph):
            if not reset:
                self._check_n_layers(X)
            if y is not None:
                y = column_or_1d(y, warn=True)
                check_consistent_length(X, y)
            return X, y
        if y is None:
            X = validate_data(self, X, reset=reset)
        else:
            X, y = validate_data(self, X, y, reset=reset)
        n = X.shape[0]
        layer = Layer(
            features=X,
            adjacency=None,
            completeness=np.ones(n),
            node_index=np.arange(n),
            parent=None,
            positions=np.zeros((n, 2)),
            edges=np.empty((0, 2), dtype=np.int64),
            ranges=X,
            angles=X,
        )
        return LayeredGraph([layer], np.zeros(n, dtype=np.int64)), y

    def _check_n_layers(self, layered):
        if layered.n_layers != self.n_layers_:
            raise ValueError(
                f"The fuser was fitted on {self.n_layers_} layers; X has "
                f"{layered.n_layers}. Use the same MultiLayerGVGTransformer settings."
            )

    # -------------------------------------------------------------------- fit
    @_fit_context(prefer_skip_nested_validation=False)
    def fit(self, X, y, **fit_params):
        """Fit one clone of the estimator per layer.

        Parameters
        ----------
        X : LayeredGraph or array-like of shape (n_samples, n_features)
            Output of :class:`MultiLayerGVGTransformer`, or plain features.
        y : array-like of shape (n_samples,)
            Labels of the layer-1 rows; -1 marks unlabelled rows.
        **fit_params : dict
            Passed to every layer's ``fit``. Arrays with one value per layer-1
            row (such as ``sample_weight``) are given to each layer through its
            nodes' layer-1 rows. With metadata routing enabled, only the
            requested parameters are routed.

        Returns
        -------
        self : object
        """
        if _routing_enabled():
            routed = process_routing(self, "fit", **fit_params).estimator.fit
        else:
            routed = fit_params
        if y is None:
            raise ValueError(
                f"{type(self).__name__} requires y to be passed, but the target y is "
                "None."
            )
        layered, y = self._layers(X, reset=True, y=y)
        labelled = labeled_mask(y)
        if not labelled.any():
            raise ValueError(
                "y holds no labelled row (every value is -1): at least one map must "
                "be labelled."
            )
        self.classes_ = np.unique(y[labelled])
        self.n_layers_ = layered.n_layers
        self.estimators_ = []
        has_graph = any(layer.adjacency is not None for layer in layered.layers)
        fit_graph = has_graph and requests_graph(
            self.estimator, "fit", owner=type(self).__name__
        )
        for level, layer in enumerate(layered.layers):
            est = clone(self.estimator)
            kwargs = {
                key: self._layer_param(value, layer, len(layered))
                for key, value in routed.items()
            }
            if fit_graph and layer.adjacency is not None:
                kwargs["graph"] = layer.adjacency
            y_layer = layered.layer_labels(y, level)
            if not labeled_mask(y_layer).any():
                raise ValueError(
                    f"layer {level} has no labelled node: the labelled maps vanish "
                    "when coarsened; use fewer layers."
                )
            call_with_graph(est, "fit", layer.features, y_layer, **kwargs)
            learnt = getattr(est, "classes_", None)
            if (
                learnt is not None
                and unlabeled_mask(np.asarray(learnt)).any()
                and unlabeled_mask(y_layer).any()
            ):
                warnings.warn(
                    f"The estimator of layer {level} learnt the unlabelled marker "
                    f"{UNLABELED!r} as a class (its classes_ are "
                    f"{np.asarray(learnt).tolist()}): it is not semi-supervised. "
                    "Wrap it in sklearn_gvgplace.baselines.LabeledOnlyClassifier "
                    "to train it on the labelled rows only; its probabilities of "
                    f"{UNLABELED!r} are dropped here.",
                    UserWarning,
                    stacklevel=2,
                )
            self.estimators_.append(est)
        if self.room_shape > 0:
            self._fit_room_shapes(layered, y, labelled)
        if self.room_topology > 0:
            self._fit_room_topology(layered, y, labelled)
        return self

    def _fit_room_topology(self, layered, y, labelled):
        """The corridor-or-not classifier of the rooms' topology."""
        rooms, topology = layered.rooms, layered.room_topology
        if rooms is None or topology is None:
            raise ValueError(
                f"room_topology={self.room_topology} needs the rooms of the maps and "
                "their topology: give the fuser the output of "
                "MultiLayerGVGTransformer(room_door_width=..., room_topology=True), "
                "or set room_topology=0."
            )
        self.room_topology_classifier_ = self.room_topology_prior_ = None
        if self.corridor_class not in set(self.classes_.tolist()):
            warnings.warn(
                f"room_topology={self.room_topology}: corridor_class="
                f"{self.corridor_class!r} is not among the classes "
                f"{self.classes_.tolist()}; the room vote will not use the rooms' "
                "topology.",
                UserWarning,
                stacklevel=3,
            )
            return
        (
            self.room_topology_classifier_,
            self.room_topology_prior_,
            _,
        ) = fit_room_shape_classifier(
            topology,
            rooms[labelled],
            (y[labelled] == self.corridor_class).astype(np.int64),
            2,
            weight=self.room_shape_weight,
        )
        if self.room_topology_classifier_ is None:
            warnings.warn(
                f"room_topology={self.room_topology}: the labelled rows lie in rooms "
                "that are all corridors or none; the room vote will not use the "
                "rooms' topology.",
                UserWarning,
                stacklevel=3,
            )

    def _fit_room_shapes(self, layered, y, labelled):
        """The classifier of the rooms' shapes, on the rooms of labelled rows."""
        rooms = layered.rooms
        if rooms is None or layered.room_shapes is None:
            raise ValueError(
                f"room_shape={self.room_shape} needs the rooms of the maps: give the "
                "fuser the output of MultiLayerGVGTransformer(room_door_width=...) "
                "(for example 0.9), or set room_shape=0."
            )
        (
            self.room_shape_classifier_,
            self.room_shape_prior_,
            n_room_classes,
        ) = fit_room_shape_classifier(
            layered.room_shapes,
            rooms[labelled],
            np.searchsorted(self.classes_, y[labelled]),
            self.classes_.size,
            weight=self.room_shape_weight,
        )
        if self.room_shape_classifier_ is None:
            # Maps without grids, or one class of room: the vote goes on
            # without the shapes rather than failing the whole fit.
            warnings.warn(
                f"room_shape={self.room_shape}: the labelled rows lie in rooms of "
                f"{n_room_classes} class(es), and a classifier of the rooms' shapes "
                "needs two or more; the room vote will not use the shapes.",
                UserWarning,
                stacklevel=3,
            )

    def _room_shape_evidence(self, layered, rooms):
        """``room_shape * log(q / pi)`` of every row's room (0 in no room, and
        for classes no training room had)."""
        if not hasattr(self, "room_shape_classifier_"):
            raise ValueError(
                f"room_shape={self.room_shape}, but this fuser was fitted with "
                "room_shape=0, so it has no classifier of the rooms' shapes: refit "
                "it with room_shape > 0."
            )
        if self.room_shape_classifier_ is None:
            return np.zeros((rooms.size, self.classes_.size))
        shapes = layered.room_shapes
        if shapes is None or (rooms.size and rooms.max() >= shapes.shape[0]):
            raise ValueError(
                f"room_shape={self.room_shape} needs the shape of every room of the "
                "input (LayeredGraph.room_shapes, one row per room number); got "
                + (
                    "none"
                    if shapes is None
                    else f"{shapes.shape[0]} rows for room numbers up to {rooms.max()}"
                )
                + ". Give the fuser the output of "
                "MultiLayerGVGTransformer(room_door_width=...), or set room_shape=0."
            )
        return self.room_shape * room_shape_log_likelihood(
            self.room_shape_classifier_,
            self.room_shape_prior_,
            shapes,
            rooms,
            self.classes_.size,
        )

    def _room_topology_evidence(self, layered, rooms):
        """``room_topology * log(q / pi)`` on the corridor column of every
        row's room and ``room_topology * log((1 - q) / (1 - pi))`` on the
        others (0 in no room)."""
        if not hasattr(self, "room_topology_classifier_"):
            raise ValueError(
                f"room_topology={self.room_topology}, but this fuser was fitted "
                "with room_topology=0, so it has no classifier of the rooms' "
                "topology: refit it with room_topology > 0."
            )
        out = np.zeros((rooms.size, self.classes_.size))
        if self.room_topology_classifier_ is None:
            return out
        topology = layered.room_topology
        if topology is None or (rooms.size and rooms.max() >= topology.shape[0]):
            raise ValueError(
                f"room_topology={self.room_topology} needs the topology of every "
                "room of the input (LayeredGraph.room_topology, one row per room "
                "number); give the fuser the output of "
                "MultiLayerGVGTransformer(room_door_width=..., room_topology=True), "
                "or set room_topology=0."
            )
        binary = room_shape_log_likelihood(
            self.room_topology_classifier_,
            self.room_topology_prior_,
            topology,
            rooms,
            2,
        )
        corridor = self.classes_ == self.corridor_class
        out[:, ~corridor] = binary[:, [0]]
        out[:, corridor] = binary[:, [1]]
        return self.room_topology * out

    def _room_evidence_of(self, layered, rooms):
        """What the rooms' shapes and topology add to the vote, or None."""
        evidence = None
        if self.room_shape > 0:
            evidence = self._room_shape_evidence(layered, rooms)
        if self.room_topology > 0:
            topology = self._room_topology_evidence(layered, rooms)
            evidence = topology if evidence is None else evidence + topology
        return evidence

    @staticmethod
    def _layer_param(value, layer, n_rows):
        if sparse.issparse(value) or not hasattr(value, "__len__"):
            return value
        arr = np.asarray(value) if not isinstance(value, str) else None
        if arr is not None and arr.ndim >= 1 and arr.shape[0] == n_rows:
            return arr[layer.node_index]
        return value

    # ---------------------------------------------------------------- predict
    def _layer_outputs(self, layered, levels=None):
        """Per layer (all, or those of ``levels``): probabilities over
        ``classes_``, labels and confidences."""
        outputs = []
        has_graph = any(layer.adjacency is not None for layer in layered.layers)
        proba_graph = has_graph and requests_graph(
            self.estimators_[0], "predict_proba", owner=type(self).__name__
        )
        if levels is None:
            levels = range(len(self.estimators_))
        for level in levels:
            est, layer = self.estimators_[level], layered.layers[level]
            kwargs = {}
            if proba_graph and layer.adjacency is not None:
                kwargs["graph"] = layer.adjacency
            proba = np.asarray(
                call_with_graph(est, "predict_proba", layer.features, **kwargs)
            )
            # Align the columns with the fuser's classes (a layer may lack one).
            full = np.zeros((proba.shape[0], self.classes_.size))
            cols = np.searchsorted(self.classes_, est.classes_)
            known = (cols < self.classes_.size) & (
                self.classes_[np.minimum(cols, self.classes_.size - 1)] == est.classes_
            )
            full[:, cols[known]] = proba[:, known]
            best = np.argmax(full, axis=1)
            p = full[np.arange(full.shape[0]), best]
            q = layer.completeness if self.use_completeness else 1.0
            outputs.append((full, best, p * q))
        return outputs

    def _fuse(self, X):
        """The layers, their outputs, the fused probabilities of the layer-1
        rows and the fused codes (indices into ``classes_``), after the room
        vote and the doorway rule."""
        check_is_fitted(self)
        layered, _ = self._layers(X, reset=False)
        rooms = self._rooms_of(layered)
        doorway = self._doorway_column()
        door_rooms = None
        if doorway is not None:
            door_rooms = self._door_rooms_of(layered)
        outputs = self._layer_outputs(layered)
        layered, outputs, proba, codes = self._fuse_layers(layered, outputs)
        if rooms is not None:
            proba = room_vote(
                proba,
                rooms,
                weight=self.room_vote,
                evidence=self.room_evidence,
                room_log_likelihood=self._room_evidence_of(layered, rooms),
            )
        if door_rooms is not None:
            proba = doorway_rule(
                proba,
                layered.rooms,
                door_rooms,
                doorway=doorway,
                confidence=self.doorway_confidence,
            )
        if rooms is not None or door_rooms is not None:
            codes = proba.argmax(axis=1)
        return layered, outputs, proba, codes

    def _doorway_column(self):
        """Column of ``doorway_class`` in ``classes_``, or None when the rule
        is off or the model has no doorways."""
        if self.doorway_class is None:
            return None
        hits = [i for i, c in enumerate(self.classes_) if c == self.doorway_class]
        return hits[0] if hits else None

    def _door_rooms_of(self, layered):
        """The rooms meeting at each row, for the doorway rule."""
        if layered.rooms is None or layered.door_rooms is None:
            raise ValueError(
                f"doorway_class={self.doorway_class!r} needs the rooms of the maps "
                "and their doorways: give the fuser the output of "
                "MultiLayerGVGTransformer(room_door_width=...) (for example 0.9), "
                "or set doorway_class=None."
            )
        return layered.door_rooms

    def _rooms_of(self, layered):
        """The rows' rooms when ``room_vote`` asks for them, else None."""
        if self.room_vote == 0:
            return None
        if layered.rooms is None:
            raise ValueError(
                f"room_vote={self.room_vote} needs the rooms of the maps: give the "
                "fuser the output of MultiLayerGVGTransformer(room_door_width=...) "
                "(for example 0.9), or set room_vote=0."
            )
        return layered.rooms

    def _fuse_layers(self, layered, outputs):
        """Algorithm 2 or the mean: ``_fuse`` before the room vote."""
        if self.fusion == "mean":
            proba = self._mean_fusion(layered, outputs)
            return layered, outputs, proba, proba.argmax(axis=1)
        codes, source = fuse_confidence_trees(
            layered.parents(),
            [best for _, best, _ in outputs],
            [conf for _, _, conf in outputs],
            return_layer=True,
        )
        # The probabilities of the layer whose label each row took.
        proba = np.empty((len(layered), self.classes_.size))
        for level, (full, _, _) in enumerate(outputs):
            rows = source == level
            proba[rows] = full[layered.ancestors(level)[rows]]
        return layered, outputs, proba, codes

    def _mean_fusion(self, layered, outputs):
        """Completeness-weighted mean of every layer's probabilities, per
        layer-1 row (the row itself and its ancestors)."""
        total = np.zeros((len(layered), self.classes_.size))
        weight = np.zeros(len(layered))
        for level, ((full, _, _), layer) in enumerate(zip(outputs, layered.layers)):
            rows = layered.ancestors(level)
            q = layer.completeness[rows] if self.use_completeness else 1.0
            q = np.broadcast_to(np.asarray(q, dtype=np.float64), rows.shape)
            total += q[:, None] * full[rows]
            weight += q
        # A row that no layer saw (q = 0 everywhere) takes the plain mean.
        blind = weight <= 0
        if np.any(blind):
            total[blind] = sum(
                full[layered.ancestors(level)[blind]]
                for level, (full, _, _) in enumerate(outputs)
            )
            weight[blind] = len(outputs)
        return total / weight[:, None]

    def predict(self, X):
        """Fused labels of the layer-1 rows.

        Parameters
        ----------
        X : LayeredGraph or array-like of shape (n_samples, n_features)

        Returns
        -------
        y : ndarray of shape (n_samples,)
        """
        _, _, _, codes = self._fuse(X)
        return self.classes_[codes]

    def predict_proba(self, X):
        """Fused class probabilities of the layer-1 rows.

        With ``fusion="confidence_tree"``, the probabilities of the layer
        whose label each row took in Algorithm 2 (its ancestor's, or its
        own); with ``fusion="mean"``, the weighted mean over the layers.
        Either way ``predict`` is the argmax of ``predict_proba``.

        Parameters
        ----------
        X : LayeredGraph or array-like of shape (n_samples, n_features)

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
        """
        _, _, proba, _ = self._fuse(X)
        return proba

    def predict_layer(self, X, layer):
        """Layer ``layer``'s own predictions spread down to the layer-1 rows.

        The paper's per-layer tables: every layer-1 node takes the label of its
        ancestor in ``layer`` (0 = bottom).

        Parameters
        ----------
        X : LayeredGraph
        layer : int

        Returns
        -------
        y : ndarray of shape (n_samples,)
        """
        proba = self.predict_layer_proba(X, layer)
        return self.classes_[proba.argmax(axis=1)]

    def predict_layer_proba(self, X, layer):
        """Layer ``layer``'s own class probabilities spread down to the
        layer-1 rows.

        Parameters
        ----------
        X : LayeredGraph
        layer : int
            0 = bottom.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Columns in the order of ``classes_`` (zero for a class the
            layer's estimator never saw).
        """
        check_is_fitted(self)
        layered, _ = self._layers(X, reset=False)
        if not (isinstance(layer, Integral) and 0 <= layer < self.n_layers_):
            raise ValueError(
                f"layer must be an integer in [0, {self.n_layers_}), got {layer!r}."
            )
        # Only this layer's estimator predicts.
        ((full, _, _),) = self._layer_outputs(layered, levels=[layer])
        return layered.spread_down(full, layer)

    def layer_confidences(self, X):
        """Labels and confidences c = p * q of every node of every layer.

        Parameters
        ----------
        X : LayeredGraph

        Returns
        -------
        layers : list of (labels, confidences) tuples
            One pair of arrays per layer, indexed by the layer's nodes.
        """
        check_is_fitted(self)
        layered, _ = self._layers(X, reset=False)
        return [
            (self.classes_[best], conf)
            for _, best, conf in self._layer_outputs(layered)
        ]

    def score(self, X, y, sample_weight=None):
        """Accuracy on the labelled rows (``y != -1``) only.

        Parameters
        ----------
        X : LayeredGraph or array-like of shape (n_samples, n_features)
        y : array-like of shape (n_samples,)
        sample_weight : array-like of shape (n_samples,), default=None

        Returns
        -------
        score : float
        """
        return labeled_accuracy_score(y, self.predict(X), sample_weight=sample_weight)

    # ------------------------------------------------------- metadata routing
    def get_metadata_routing(self):
        """Metadata routing of this object (see scikit-learn's user guide).

        Returns
        -------
        routing : MetadataRouter
        """
        return (
            MetadataRouter(owner=self)
            .add_self_request(self)
            .add(
                estimator=self.estimator,
                method_mapping=MethodMapping()
                .add(caller="fit", callee="fit")
                .add(caller="predict", callee="predict_proba")
                .add(caller="predict_proba", callee="predict_proba"),
            )
        )

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        base = get_tags(self.estimator)
        tags.input_tags.allow_nan = base.input_tags.allow_nan
        tags.input_tags.sparse = False
        tags.input_tags.positive_only = base.input_tags.positive_only
        tags.classifier_tags.multi_class = base.classifier_tags.multi_class
        tags.non_deterministic = base.non_deterministic
        return tags
