"""The paper's whole method as one scikit-learn Pipeline."""

from numbers import Integral

from sklearn.pipeline import Pipeline

from .fusion import ConfidenceTreeFuser, SemiSupervisedVotingClassifier
from .multilayer import MultiLayerGVGTransformer
from .utils._sensor import DEFAULT_MAX_RANGE

__all__ = ["make_gvg_pipeline", "make_paper_pipeline"]


def make_gvg_pipeline(
    n_layers=3,
    lambda_graph=1.0,
    *,
    alpha=2 / 3,
    beta=1 / 3,
    max_range=DEFAULT_MAX_RANGE,
    fusion_radius="growing",
    ensemble=True,
    fusion="mean",
    use_completeness=None,
    room_vote=0.5,
    room_door_width=0.9,
    room_shape=0.5,
    room_shape_weight="nodes",
    room_topology=0.5,
    room_topology_min_area=4.0,
    doorway_class=4,
    n_seeds=1,
    random_state=None,
    n_jobs=None,
    **classifier_params,
):
    """The method of Liao et al. 2016 as a two-step Pipeline: the default.

    ``Pipeline([("gvg", MultiLayerGVGTransformer(...)), ("fuse",
    ConfidenceTreeFuser(SemiSupervisedVotingClassifier([("ranges",
    GraphRegularizedSAEClassifier(...)), ("hand",
    GraphRegularizedSAEClassifier(hand_features=True, ...))])))])``: the
    paper's multi-layer inputs, graph-regularised networks and confidence
    trees, with each layer classified by the mean probabilities of two
    networks: the paper's, on the sorted ranges, and one that also sees the
    36 hand-engineered scan features. Grid searches address ``gvg__n_layers``,
    ``fuse__estimator__ranges__lambda_graph`` and
    ``fuse__estimator__hand__lambda_graph``; ``ensemble=False`` gives one
    network per layer (``fuse__estimator__lambda_graph``). The layers'
    outputs are fused by their mean (``fusion="mean"``, a soft vote of the
    layers); ``fusion="confidence_tree"`` is the paper's Algorithm 2.

    The defaults are what did best on the cross-building protocols of
    :mod:`sklearn_gvgplace.experiments` (``docs/results.md``): the two
    networks fail on different buildings (the paper's on large rooms and
    labs, the other on corridors), and their mean is ahead of either on the
    mean over the protocols and on the worst maps; the mean of the layers
    beats Algorithm 2's choice of one layer per node on the same networks.
    After the fusion the nodes of each room vote (``room_vote``): the
    rooms are the map's occupancy grid split at its doors, and the vote adds
    about three points on the mean of the protocols; what a room's shape
    (``room_shape``) and its place among the rooms it touches
    (``room_topology``, whether it is a corridor) say are two more voices
    in it. Then a node where
    rooms of different labels meet, in a narrow passage, becomes a doorway
    (``doorway_class``), a class the networks hardly ever predict.
    :func:`make_paper_pipeline`
    keeps the paper's exact configuration (one network). What lifts the
    labels on unseen buildings most is the training data: add synthetic
    buildings of realistic variety to the labelled maps
    (:func:`~sklearn_gvgplace.experiments.make_synthetic_training_set`, as
    the pretrained model of :func:`~sklearn_gvgplace.pretrained.load_pretrained`
    does). A class-balanced loss (``class_weight="balanced"``) was measured
    worse on COLD and is not the default. Training costs twice the time of
    one network.

    Parameters
    ----------
    n_layers : int, default=3
        Layers of the GVG hierarchy.
    lambda_graph : float, default=1.0
        Weight of the graph regularisation (eq. 6); 0 switches it off.
    alpha, beta : float, default=2/3 and 1/3
        Adjacency weights of eq. 7.
    max_range : float, default=30.0
        Maximum sensor range in metres, for the transformer and the classifier.
    fusion_radius : float, array-like, "growing" or None, default="growing"
        The layers' receptive field (``fusion_radius`` of the transformer):
        the step that builds layer l+1 fuses the scans of every layer-l node
        within l metres along the graph, so that layer 2 sees about 1 m
        around a node and layer 3 about 3 m. None is the paper's (the
        neighbours only). Measured on the protocols with two seeds of the
        networks, the growing field gains 0.7 points on the mean and lifts
        the labs' recall (``docs/results.md``).
    ensemble : bool, default=True
        Classify each layer by the mean probabilities of two networks, one
        on the sorted ranges (the paper's) and one that also sees the
        hand-engineered scan features (``hand_features=True``), through a
        :class:`~sklearn_gvgplace.fusion.SemiSupervisedVotingClassifier`
        whose members are named ``ranges`` and ``hand``;
        ``lambda_graph``, ``max_range``, ``random_state`` and
        ``classifier_params`` apply to both. False: one network, the
        paper's, as in version 0.1.0.
    fusion : {"mean", "confidence_tree"}, default="mean"
        ``fusion`` of the :class:`ConfidenceTreeFuser`: the mean of the
        layers' probabilities at every layer-1 node, or the paper's
        Algorithm 2 (the layer whose confidence wins gives the label).
    use_completeness : bool, default=None
        ``use_completeness`` of the fuser: weigh each layer by its scans'
        completeness q (the confidence c = p * q of eq. 2 in Algorithm 2, the
        weights of the mean). None: True with ``"confidence_tree"`` (the
        paper's), False with ``"mean"`` (equal weights, which did better on
        the protocols).
    room_vote : float, default=0.5
        ``room_vote`` of the fuser: after the fusion, each node's
        probabilities are mixed half and half with those its room pools
        from all its nodes (:func:`~sklearn_gvgplace.fusion.room_vote`), so
        the nodes of one room mostly agree. The rooms are each map's
        occupancy grid split at its doors
        (:func:`~sklearn_gvgplace.gvg.segment_rooms`); maps without a grid
        are left as they are. 0 switches it off.
    room_door_width : float, default=0.9
        Passages narrower than this (metres) separate rooms
        (``room_door_width`` of the transformer; unused when ``room_vote=0``
        and ``doorway_class=None``).
    room_shape : float, default=0.5
        ``room_shape`` of the fuser: ``fit`` also trains a classifier of the
        rooms' shapes (area, width, elongation, ...) on the labelled maps'
        rooms, and the vote counts what a room's shape says as half a look
        at it (1: one look, the recipe of before). 0 switches it off (it
        acts through the vote).
    room_shape_weight : {"nodes", "rooms"}, default="nodes"
        ``room_shape_weight`` of the fuser: each training room counts for
        its labelled nodes when the classifier of the rooms' shapes is
        fitted (``"rooms"``: one each, the recipe of before, which let the
        slivers between furniture outweigh the whole rooms).
    room_topology : float, default=0.5
        ``room_topology`` of the fuser: a classifier of where each room lies
        among the rooms it touches (:func:`~sklearn_gvgplace.gvg.room_topology`)
        says, with this weight, whether the room is a corridor; the
        transformer computes the topology when it is positive. Measured on
        the protocols in ``docs/results.md``, both on one machine: 0.5
        gives 90.3 % (pockets kept) against 88.7 without it over three
        draws of the synthetic buildings (77 against 72 of 78 maps above
        their majority rates), 0.9 points less on the shipped draw; 1.0 did
        worse. 0 switches it off (the recipe of before).
    room_topology_min_area : float, default=4.0
        ``room_topology_min_area`` of the transformer, in square metres: for
        the topology only, regions smaller than this (pockets that furniture
        cuts off a room) count as part of the neighbour they share the
        longest boundary with, so that the middle of a cluttered lab does
        not touch as many regions as a corridor. Chosen on synthetic
        buildings only (4 m2 best of 0, 2, 4, 6 and 8); on the protocols,
        one machine, three draws: 90.7 % against 90.3 with 0 (every draw
        as good or better), and the labs of Saarbruecken seq2 52 % right
        against 47 %. 0 keeps every region (the recipe of before).
    doorway_class : int, str or None, default=4
        ``doorway_class`` of the fuser: when the training labels have this
        class, a node in a narrow passage where rooms of different labels
        meet is labelled a doorway
        (:func:`~sklearn_gvgplace.fusion.doorway_rule`). 4 is the doorway
        of the room / corridor / doorway label space
        (:data:`~sklearn_gvgplace.experiments.LABEL_SPACES`); models of the
        paper's three classes are not affected. Set None when class 4 of
        your labels is not a doorway.
    n_seeds : int, default=1
        Networks of each kind, trained from different seeds; each layer is
        classified by the mean probabilities of all of them. With ``k > 1``
        the members are ``ranges``, ``hand``, ``ranges_1``, ``hand_1``, ...,
        ``ranges_<k-1>``, ``hand_<k-1>`` (``ensemble=False``: ``ranges``,
        ``ranges_1``, ... in a
        :class:`~sklearn_gvgplace.fusion.SemiSupervisedVotingClassifier`), and
        an int ``random_state`` seeds copy ``i`` with ``random_state + i``, so
        that ``n_seeds=2, random_state=0`` averages the networks of
        ``random_state=0`` and ``random_state=1``. Training costs ``k`` times
        as much. On the cross-building protocols two seeds were not better
        than one (``docs/results.md``): in one of two runs they tied, in the
        other a network that misread one building's corridors pulled the
        mean of four down with it.
    random_state : int, RandomState instance or None, default=None
        Seed of the classifiers (an instance or None is handed to every
        network as it is).
    n_jobs : int, default=None
        Parallel maps in the transformer.
    **classifier_params : dict
        Other parameters of :class:`GraphRegularizedSAEClassifier`
        (``hidden_layer_sizes``, epochs, optimiser, ...).

    Returns
    -------
    pipeline : sklearn.pipeline.Pipeline

    Examples
    --------
    >>> from sklearn_gvgplace import make_gvg_pipeline
    >>> pipe = make_gvg_pipeline(n_layers=2, lambda_graph=0.5)
    >>> pipe.get_params()["fuse__estimator__hand__lambda_graph"]
    0.5
    >>> single = make_gvg_pipeline(ensemble=False)
    >>> single.get_params()["fuse__estimator__hand_features"]
    False
    >>> pipe.get_params()["fuse__fusion"], pipe.get_params()["fuse__use_completeness"]
    ('mean', False)
    """
    from .neural_network import GraphRegularizedSAEClassifier  # imports torch

    if isinstance(n_seeds, bool) or not isinstance(n_seeds, Integral) or n_seeds < 1:
        raise ValueError(
            f"make_gvg_pipeline: n_seeds must be an int >= 1, got {n_seeds!r}."
        )

    def network(copy, **extra):
        seed = random_state
        if isinstance(random_state, Integral) and not isinstance(random_state, bool):
            seed = random_state + copy
        return GraphRegularizedSAEClassifier(
            lambda_graph=lambda_graph,
            max_range=max_range,
            random_state=seed,
            **{**classifier_params, **extra},
        )

    def member_name(kind, copy):
        return kind if copy == 0 else f"{kind}_{copy}"

    if ensemble:
        if "hand_features" in classifier_params:
            raise ValueError(
                "make_gvg_pipeline: ensemble=True sets hand_features for each "
                "network (ranges: False, hand: True); do not pass it."
            )
        kinds = {"ranges": {}, "hand": {"hand_features": True}}
    else:
        kinds = {"ranges": {}}
    members = [
        (member_name(kind, copy), network(copy, **extra))
        for copy in range(n_seeds)
        for kind, extra in kinds.items()
    ]
    if len(members) == 1:
        classifier = members[0][1]
    else:
        classifier = SemiSupervisedVotingClassifier(members)
    return Pipeline(
        [
            (
                "gvg",
                MultiLayerGVGTransformer(
                    n_layers=n_layers,
                    alpha=alpha,
                    beta=beta,
                    max_range=max_range,
                    fusion_radius=fusion_radius,
                    room_door_width=(
                        room_door_width
                        if room_vote > 0 or doorway_class is not None
                        else None
                    ),
                    room_topology=bool(room_topology > 0 and room_vote > 0),
                    room_topology_min_area=room_topology_min_area,
                    n_jobs=n_jobs,
                ),
            ),
            (
                "fuse",
                ConfidenceTreeFuser(
                    classifier,
                    fusion=fusion,
                    room_vote=room_vote,
                    room_shape=room_shape if room_vote > 0 else 0.0,
                    room_shape_weight=room_shape_weight,
                    room_topology=room_topology if room_vote > 0 else 0.0,
                    doorway_class=doorway_class,
                    use_completeness=(
                        fusion == "confidence_tree"
                        if use_completeness is None
                        else use_completeness
                    ),
                ),
            ),
        ]
    )


def make_paper_pipeline(
    n_layers=3, lambda_graph=1.0, *, random_state=None, n_jobs=None, **classifier_params
):
    """The paper's exact configuration (Liao et al. 2016) as a Pipeline.

    Sorted 180-beam ranges and their differences into a 720-100-24 stacked
    autoencoder per layer, graph regularisation with ``lambda = 1``,
    eq. 7's adjacency with ``alpha = 2/3, beta = 1/3``, a 30 m sensor and the
    GVG's own node spacing: the configuration of version 0.1.0's
    :func:`make_gvg_pipeline`, kept under this name for comparisons.

    Parameters
    ----------
    n_layers : int, default=3
    lambda_graph : float, default=1.0
    random_state : int, RandomState instance or None, default=None
    n_jobs : int, default=None
    **classifier_params : dict
        Other parameters of :class:`GraphRegularizedSAEClassifier` (fewer
        epochs for a quick run, torch threads, ...).

    Returns
    -------
    pipeline : sklearn.pipeline.Pipeline

    Examples
    --------
    >>> from sklearn_gvgplace import make_paper_pipeline
    >>> make_paper_pipeline().get_params()["fuse__estimator__hidden_layer_sizes"]
    (100, 24)
    """
    from .neural_network import GraphRegularizedSAEClassifier  # imports torch

    return Pipeline(
        [
            ("gvg", MultiLayerGVGTransformer(n_layers=n_layers, n_jobs=n_jobs)),
            (
                "fuse",
                ConfidenceTreeFuser(
                    GraphRegularizedSAEClassifier(
                        lambda_graph=lambda_graph,
                        random_state=random_state,
                        **classifier_params,
                    )
                ),
            ),
        ]
    )
