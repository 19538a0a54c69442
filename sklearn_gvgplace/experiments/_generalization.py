"""Cross-building protocols: is a place label right on a building never seen?

Every protocol trains on some maps and scores others that took no part in its
labelled training data. Each test map is scored beside its trivial baselines
(the majority-class rate and the stratified-random rate), so that a number
never stands without the answer "every node is a room".
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from sklearn import config_context
from sklearn.base import clone
from sklearn.metrics import confusion_matrix

from .._graph import NodeTable
from ..metrics._labeled import _labeled_rows
from ..utils import UNLABELED, labeled_mask
from ..utils._parallel import parallel_starmap
from ._real_maps import IPA_FILES, LABEL_SPACES, to_label_space

__all__ = [
    "PROTOCOL_NAMES",
    "Fold",
    "Protocol",
    "make_protocols",
    "protocol_estimators",
    "run_protocols",
    "score_map",
]

#: The protocols of :func:`make_protocols`, in the order they are run.
PROTOCOL_NAMES = (
    "cold-fr-sa",
    "cold-sa-fr",
    "cold-loso",
    "ipa-lobo",
    "synthetic-real",
)


@dataclass
class Fold:
    """One train/test split of a protocol.

    Attributes
    ----------
    train : list of str
        Real maps labelled in training.
    test : list of str
        Maps scored; unlabelled in training when the run is transductive.
    label_space : {"paper", "mozos"}
        Classes of the fold (the synthetic buildings are relabelled to it).
    unlabelled : list of str
        Further real maps that take part in training without labels.
    """

    train: list
    test: list
    label_space: str
    unlabelled: list = field(default_factory=list)


@dataclass
class Protocol:
    """A named list of folds, with a sentence that says what it measures."""

    name: str
    description: str
    folds: list


def make_protocols(names, *, protocols=None, real_labels=True):
    """The cross-building protocols that the available maps allow.

    - ``cold-fr-sa``: trained on the Freiburg sequences, tested on the
      Saarbruecken ones (Freiburg has no class-2 node: the ceiling is stated
      per map);
    - ``cold-sa-fr``: the reverse;
    - ``cold-loso``: both buildings, one sequence held out at a time;
    - ``ipa-lobo``: one ipa building held out at a time, trained on the
      others' empty label maps, tested on its empty and furnished versions;
    - ``synthetic-real``: no real label at all, every real map tested.

    Parameters
    ----------
    names : iterable of str
        Names of the maps (the keys of :func:`load_real_maps`).
    protocols : sequence of str, default=None
        A subset of :data:`PROTOCOL_NAMES`; None means all.
    real_labels : bool, default=True
        False: the real training maps of every fold take part in training
        without their labels (moved to :attr:`Fold.unlabelled`), so that only
        the synthetic buildings are labelled: the recipe of the shipped model
        (:mod:`sklearn_gvgplace.pretrained`).

    Returns
    -------
    protocols : list of Protocol
        Protocols whose maps are missing are left out.

    Examples
    --------
    >>> from sklearn_gvgplace.experiments import make_protocols
    >>> maps = ["Freiburg/seq1", "Saarbrucken/seq1", "Fr52", "Fr101"]
    >>> [p.name for p in make_protocols(maps)]
    ['cold-fr-sa', 'cold-sa-fr', 'cold-loso', 'ipa-lobo', 'synthetic-real']
    >>> make_protocols(maps, protocols=["ipa-lobo"])[0].folds[0].test
    ['Fr52']
    >>> ipa = make_protocols(maps, protocols=["ipa-lobo"], real_labels=False)[0]
    >>> ipa.folds[0].train, ipa.folds[0].unlabelled
    ([], ['Fr101'])
    """
    names = list(names)
    wanted = PROTOCOL_NAMES if protocols is None else tuple(protocols)
    unknown = [p for p in wanted if p not in PROTOCOL_NAMES]
    if unknown:
        raise ValueError(
            f"make_protocols: unknown protocol {unknown[0]!r}; the protocols are "
            f"{list(PROTOCOL_NAMES)}."
        )
    fr = [n for n in names if n.startswith("Freiburg/")]
    sa = [n for n in names if n.startswith("Saarbrucken/")]
    cold = fr + sa
    buildings = [n for n in IPA_FILES if n in names]
    out = []
    crossings = (
        ("cold-fr-sa", "COLD: trained on Freiburg, tested on Saarbruecken", fr, sa),
        ("cold-sa-fr", "COLD: trained on Saarbruecken, tested on Freiburg", sa, fr),
    )
    for name, description, train, test in crossings:
        if name in wanted and fr and sa:
            out.append(Protocol(name, description, [Fold(train, test, "paper")]))
    if "cold-loso" in wanted and len(cold) > 1:
        out.append(
            Protocol(
                "cold-loso",
                "COLD: both buildings, one sequence held out at a time",
                [Fold([n for n in cold if n != t], [t], "paper") for t in cold],
            )
        )
    if "ipa-lobo" in wanted and len(buildings) > 1:
        folds = []
        for held in buildings:
            test = [held] + [f"{held}-furnished"] * (f"{held}-furnished" in names)
            folds.append(Fold([b for b in buildings if b != held], test, "mozos"))
        out.append(
            Protocol(
                "ipa-lobo",
                "ipa: one building held out, tested empty and furnished",
                folds,
            )
        )
    if "synthetic-real" in wanted:
        folds = []
        if cold:
            folds.append(Fold([], cold, "paper"))
        ipa = [n for n in names if n.split("-")[0] in IPA_FILES]
        if ipa:
            folds.append(Fold([], ipa, "mozos"))
        if folds:
            out.append(
                Protocol(
                    "synthetic-real",
                    "synthetic buildings only, no real label, every real map tested",
                    folds,
                )
            )
    if not real_labels:
        for protocol in out:
            protocol.folds = [
                Fold([], f.test, f.label_space, [*f.unlabelled, *f.train])
                for f in protocol.folds
            ]
    return out


def score_map(y_true, y_pred, *, train_labels=None, classes=None):
    """Scores of one test map, beside its trivial baselines.

    Parameters
    ----------
    y_true : array-like of shape (n,)
        True labels; -1 (unlabelled) rows are left out.
    y_pred : array-like of shape (n,)
        Predictions.
    train_labels : array-like, default=None
        Labels seen in training (-1 ignored): the stratified-random rate draws
        from their frequencies, and ``ceiling`` is the share of test rows
        whose class occurs among them. None: the test map's own frequencies.
    classes : sequence, default=None
        Row/column order of the confusion matrix; None: the classes of
        ``y_true`` and ``y_pred``.

    Returns
    -------
    scores : dict
        ``n`` (labelled rows), ``accuracy``, ``balanced_accuracy`` (mean
        recall over the classes of the test map), ``recall`` (per class),
        ``confusion`` (rows true, columns predicted, in ``classes`` order),
        ``classes``, ``majority`` (share of the test map's most frequent class:
        the score of "every node is that class"), ``stratified`` (expected
        accuracy of guessing with the training frequencies) and ``ceiling``.

    Examples
    --------
    >>> from sklearn_gvgplace.experiments import score_map
    >>> s = score_map([1, 1, 1, 3, -1], [1, 1, 3, 3, 1], train_labels=[1, 3])
    >>> s["accuracy"], s["majority"], s["balanced_accuracy"]
    (0.75, 0.75, 0.8333333333333333)
    >>> s["stratified"]
    0.5
    """
    t, p, _ = _labeled_rows(y_true, y_pred)
    if t.size == 0:
        raise ValueError("score_map: the test map has no labelled row.")
    present, counts = np.unique(t, return_counts=True)
    freq_test = dict(zip(present.tolist(), (counts / t.size).tolist()))
    if train_labels is None:
        freq_train = freq_test
    else:
        tr = np.asarray(train_labels)
        tr = tr[labeled_mask(tr)]
        values, n = np.unique(tr, return_counts=True)
        freq_train = dict(zip(values.tolist(), (n / max(tr.size, 1)).tolist()))
    if classes is None:
        classes = np.union1d(present, np.unique(p))
    classes = list(np.asarray(classes).tolist())
    recall = {c: float(np.mean(p[t == c] == c)) for c in present.tolist()}
    return {
        "n": int(t.size),
        "accuracy": float(np.mean(t == p)),
        "balanced_accuracy": float(np.mean(list(recall.values()))),
        "recall": recall,
        "classes": classes,
        "confusion": confusion_matrix(t, p, labels=classes).tolist(),
        "majority": float(counts.max() / t.size),
        "stratified": float(
            sum(freq_test[c] * freq_train.get(c, 0.0) for c in freq_test)
        ),
        "ceiling": float(np.mean(np.isin(t, list(freq_train)))),
    }


def _training_graphs(fold, maps, synthetic, transductive):
    """The maps a fold trains on: labelled, synthetic, then unlabelled ones."""
    graphs = [maps[n] for n in fold.train]
    graphs += [to_label_space(g, fold.label_space) for g in synthetic]
    unlabelled = list(fold.unlabelled) + (list(fold.test) if transductive else [])
    position = {}
    for n in unlabelled:
        g = maps[n]
        position[n] = len(graphs)
        graphs.append(g.with_labels(np.full(g.n_nodes, UNLABELED)))
    return graphs, position


def _predictions(model, X):
    """``{"": (labels, proba)}``, plus ``{" L<l>": (labels, proba)}`` per layer.

    ``proba`` is ``(classes, probabilities)`` (None without
    ``predict_proba``); a pipeline ending in a multi-layer
    :class:`~sklearn_gvgplace.ConfidenceTreeFuser` also gives each layer's own
    labels and probabilities, spread down to the layer-1 nodes (the paper's
    per-layer tables).
    """
    from ..semi_supervised import ClassBalancedSelfTrainingClassifier

    if isinstance(model, ClassBalancedSelfTrainingClassifier):
        # Its predictions are those of its last round's model, layers too.
        model = model.estimator_
    last = model[-1] if hasattr(model, "steps") else None
    if hasattr(last, "predict_layer") and len(getattr(last, "estimators_", ())) > 1:
        # The layers are built once and serve the fused and per-layer labels.
        layered = model[:-1].transform(X)
        proba = np.asarray(last.predict_proba(layered))
        out = {"": (last.classes_[proba.argmax(axis=1)], (last.classes_, proba))}
        for level in range(len(last.estimators_)):
            layer_proba = np.asarray(last.predict_layer_proba(layered, level))
            out[f" L{level + 1}"] = (
                last.classes_[layer_proba.argmax(axis=1)],
                (last.classes_, layer_proba),
            )
    elif hasattr(model, "predict_proba"):
        proba = np.asarray(model.predict_proba(X))
        classes = np.asarray(model.classes_)
        out = {"": (classes[proba.argmax(axis=1)], (classes, proba))}
    else:
        out = {"": (np.asarray(model.predict(X)), None)}
    return out


def _fold_table(fold, maps, synthetic, transductive):
    """A fold's training table, the rows of each test map in it (transductive)
    or the test maps themselves (inductive)."""
    graphs, position = _training_graphs(fold, maps, synthetic, transductive)
    X = NodeTable.from_graphs(graphs)
    if transductive:
        tests = {n: X.map_ids == position[n] for n in fold.test}
    else:
        tests = {n: maps[n] for n in fold.test}
    return X, tests


def check_map_weight(weight, name="real_map_weight"):
    """``weight`` as a float; a clear error unless it is a finite number >= 0."""
    if isinstance(weight, bool) or not isinstance(weight, (int, float, np.number)):
        raise TypeError(f"{name} must be a number, got {type(weight).__name__}")
    weight = float(weight)
    if not np.isfinite(weight) or weight < 0:
        raise ValueError(f"{name} must be finite and >= 0, got {weight!r}")
    return weight


def map_sample_weight(X, weighted_maps, weight):
    """Per-row weights of a node table: ``weight`` on the rows of the maps
    ``weighted_maps`` (indices of ``X.map_ids``), 1 elsewhere; None for 1."""
    if weight == 1:
        return None
    return np.where(np.isin(X.map_ids, list(weighted_maps)), float(weight), 1.0)


def fit_weighted(estimator, X, y, sample_weight=None):
    """``estimator.fit(X, y)``, with ``sample_weight`` routed (scikit-learn's
    metadata routing) to the steps that request it when it is not None."""
    if sample_weight is None:
        return estimator.fit(X, y)
    with config_context(enable_metadata_routing=True):
        return estimator.fit(X, y, sample_weight=sample_weight)


def _real_map_weights(fold, X, real_map_weight):
    """``real_map_weight`` on the labelled real maps (the first
    ``len(fold.train)`` maps of the table)."""
    return map_sample_weight(X, range(len(fold.train)), real_map_weight)


def _label_space_params(estimator):
    """The ``label_space`` parameters of an estimator that draws its own
    synthetic buildings (:class:`~sklearn_gvgplace.ensemble.SyntheticDrawEnsemble`,
    also inside a wrapper); empty for the others."""
    return [
        key
        for key in estimator.get_params(deep=True)
        if key.rsplit("__", 1)[-1] == "label_space"
    ]


def _protocol_jobs(
    protocol, estimators, maps, synthetic, transductive, real_map_weight=1.0
):
    """One task per fold and estimator; a fold's table is built once, when
    its first task is dispatched. An estimator that draws its own buildings
    gets the table without the run's buildings, and the fold's label space."""
    for fold in protocol.folds:
        tables = {}
        for estimator in estimators.values():
            own = _label_space_params(estimator)
            key = bool(own)
            if key not in tables:
                X, tests = _fold_table(
                    fold, maps, () if own else synthetic, transductive
                )
                tables[key] = X, tests, _real_map_weights(fold, X, real_map_weight)
            if own:
                estimator = clone(estimator).set_params(
                    **dict.fromkeys(own, fold.label_space)
                )
            yield (estimator, *tables[key])


def _fit_predict(estimator, X, tests, sample_weight=None):
    """Fit a clone on a fold; its fit time, training labels, predictions and
    fitted temperature (None unless the model is calibrated).

    ``tests`` maps each test map to its rows of ``X`` (transductive) or to
    the map itself; the predictions are ``_predictions`` per test map.
    ``sample_weight`` (per row of ``X``) reaches, through metadata routing,
    the steps that request it.
    """
    start = time.perf_counter()
    model = fit_weighted(clone(estimator), X, X.labels, sample_weight)
    fit_time = time.perf_counter() - start
    temperature = getattr(model, "temperature_", None)
    found = {}
    every = None
    for name, rows_or_graph in tests.items():
        if isinstance(rows_or_graph, np.ndarray):
            if every is None:
                every = _predictions(model, X)
            found[name] = {
                key: (
                    p[rows_or_graph],
                    None if c is None else (c[0], c[1][rows_or_graph]),
                )
                for key, (p, c) in every.items()
            }
        else:
            found[name] = _predictions(model, NodeTable.from_graphs([rows_or_graph]))
    return fit_time, X.labels, found, temperature


def run_protocols(
    estimators,
    protocols,
    maps,
    *,
    synthetic=(),
    transductive=True,
    progress=False,
    n_jobs=None,
    real_map_weight=1.0,
):
    """Fit and score estimators on cross-building protocols.

    For each fold, each estimator (a clone) is fitted on one
    :class:`~sklearn_gvgplace.NodeTable` of the fold's labelled real maps,
    the synthetic buildings (relabelled to the fold's label space) and, when
    ``transductive``, the test maps with every label set to -1 (the paper's
    semi-supervised setting: the map to label takes part in training). Each
    test map is then predicted and scored with :func:`score_map`.

    Parameters
    ----------
    estimators : dict of str to estimator
        Unfitted estimators whose ``fit(X, y)`` takes a NodeTable and y with
        -1 for unlabelled rows (for instance :func:`make_gvg_pipeline
        <sklearn_gvgplace.make_gvg_pipeline>` or the baselines' pipelines).
    protocols : list of Protocol
        From :func:`make_protocols`.
    maps : dict of str to PlaceGraph
        From :func:`load_real_maps`.
    synthetic : sequence of PlaceGraph, default=()
        Synthetic buildings (paper classes) added, labelled, to every fold's
        training data. The ``synthetic-real`` protocol needs at least one,
        unless every estimator draws its own buildings: an estimator with a
        ``label_space`` parameter (a
        :class:`~sklearn_gvgplace.ensemble.SyntheticDrawEnsemble`, also
        inside a wrapper) is fitted without them, its ``label_space`` set to
        the fold's.
    transductive : bool, default=True
        Put the test maps, unlabelled, into training.
    progress : bool, default=False
        Print one line per fit to stderr.
    n_jobs : int, default=None
        Fits (one per fold and estimator) in parallel, through joblib (so on
        a Dask or Ray cluster under ``joblib.parallel_config``). None means 1.
        The results do not depend on it.
    real_map_weight : float, default=1.0
        Weight of the labelled real maps' nodes against the synthetic
        buildings' (weight 1) in the estimators' label loss, given as
        ``sample_weight`` through metadata routing (the estimators must
        request it, as the package's networks do); 1 passes no weights.
        An ablation of how much the other real buildings' labels should
        count.

    Returns
    -------
    results : dict
        ``protocols``: a list with, per protocol, ``name``, ``description``
        and ``rows`` (one per estimator and test map: ``protocol``,
        ``estimator``, ``map``, ``fold``, ``train``, the :func:`score_map`
        scores, ``fit_time`` and, for a calibrated estimator, its
        ``temperature``); ``predictions``: per (protocol, fold,
        estimator, map), keyed ``"protocol|fold|estimator|map"``, the
        predicted labels; for estimators with ``predict_proba``, under the
        same keys, ``confidences`` (the probability of each predicted label)
        and ``probabilities`` (``classes`` and the rows of ``proba``).
    """
    import sys

    synthetic = list(synthetic)
    real_map_weight = check_map_weight(real_map_weight)
    out = {"protocols": [], "predictions": {}, "transductive": bool(transductive)}
    draw_own = all(_label_space_params(est) for est in estimators.values())
    for protocol in protocols:
        for k, fold in enumerate(protocol.folds):
            if not fold.train and not synthetic and not draw_own:
                raise ValueError(
                    f"run_protocols: protocol {protocol.name!r} fold {k} has no "
                    "labelled map; pass synthetic buildings."
                )
    # One pool for every protocol's fits, so that a protocol of one fold
    # does not leave the other workers idle; results come back in order.
    jobs = (
        job
        for protocol in protocols
        for job in _protocol_jobs(
            protocol, estimators, maps, synthetic, transductive, real_map_weight
        )
    )
    fits = parallel_starmap(_fit_predict, jobs, n_jobs=n_jobs, return_as="generator")
    for protocol in protocols:
        rows = []
        for (k, fold), name in (
            (kf, name) for kf in enumerate(protocol.folds) for name in estimators
        ):
            fit_time, y, found_per_map, temperature = next(fits)
            fitted = {} if temperature is None else {"temperature": temperature}
            for test_name in fold.test:
                graph = maps[test_name]
                classes = sorted(
                    set(LABEL_SPACES[fold.label_space])
                    | set(np.unique(graph.labels).tolist()) - {UNLABELED}
                )
                for suffix, (pred, proba) in found_per_map[test_name].items():
                    label = f"{name}{suffix}"
                    scores = score_map(
                        graph.labels, pred, train_labels=y, classes=classes
                    )
                    rows.append(
                        {
                            "protocol": protocol.name,
                            "estimator": label,
                            "map": test_name,
                            "fold": k,
                            "train": list(fold.train),
                            **scores,
                            "fit_time": fit_time,
                            **fitted,
                        }
                    )
                    key = f"{protocol.name}|{k}|{label}|{test_name}"
                    out["predictions"][key] = pred.tolist()
                    if proba is not None:
                        proba_classes, proba = proba
                        out.setdefault("confidences", {})[key] = proba.max(
                            axis=1
                        ).tolist()
                        out.setdefault("probabilities", {})[key] = {
                            "classes": np.asarray(proba_classes).tolist(),
                            "proba": np.round(proba, 6).tolist(),
                        }
            if progress:
                accs = [
                    r["accuracy"]
                    for r in rows
                    if r["fold"] == k and r["estimator"] == name
                ]
                print(
                    f"[{protocol.name} fold {k}] {name}: fit {fit_time:.1f} s, "
                    f"last acc {100 * accs[-1]:.1f}%",
                    file=sys.stderr,
                    flush=True,
                )
        out["protocols"].append(
            {"name": protocol.name, "description": protocol.description, "rows": rows}
        )
    return out


def _make_self_training(random_state=0, n_seeds=1):
    from .._pipeline import make_gvg_pipeline
    from ..semi_supervised import ClassBalancedSelfTrainingClassifier

    return ClassBalancedSelfTrainingClassifier(
        make_gvg_pipeline(random_state=random_state, n_seeds=n_seeds)
    )


def _make_draw_ensemble(random_state=0, n_seeds=1, n_draws=3):
    from .._pipeline import make_gvg_pipeline
    from ..ensemble import SyntheticDrawEnsemble

    return SyntheticDrawEnsemble(
        make_gvg_pipeline(n_seeds=n_seeds), n_draws=n_draws, random_state=random_state
    )


def protocol_estimators(
    names=None,
    *,
    random_state=0,
    params=None,
    calibrate_cv=None,
    n_seeds=1,
    n_draws=3,
):
    """The estimators the protocols compare, by name.

    Parameters
    ----------
    names : sequence of str, default=None
        Among ``"default"`` (:func:`~sklearn_gvgplace.make_gvg_pipeline`),
        ``"paper"`` (:func:`~sklearn_gvgplace.make_paper_pipeline`),
        ``"ensemble"`` (``make_gvg_pipeline(fusion="confidence_tree")``: the
        default's two networks per layer, fused by the paper's Algorithm 2),
        ``"self-training"`` (the default inside a
        :class:`~sklearn_gvgplace.semi_supervised.ClassBalancedSelfTrainingClassifier`:
        one round, half of each class's unlabelled nodes pseudo-labelled; its
        parameters are ``estimator__<param>``), ``"draws"`` (the default in
        a :class:`~sklearn_gvgplace.ensemble.SyntheticDrawEnsemble` of
        ``n_draws`` draws of buildings: it draws its own, member ``k`` at
        seed ``random_state + k``; its parameters are
        ``estimator__<param>``), ``"SPCoGVG"``, ``"SVM"``,
        ``"AdaBoost"``. None: ``"default"``, ``"SPCoGVG"`` and ``"SVM"``.
    random_state : int, default=0
    params : dict, default=None
        ``set_params`` arguments applied to every estimator that has them
        (e.g. ``{"fuse__estimator__hand__class_weight": "balanced"}``); one
        that no estimator has is an error.
    calibrate_cv : int, default=None
        Wrap every estimator in
        :class:`~sklearn_gvgplace.calibration.MapCalibratedClassifierCV`
        with this many folds of training maps (its probabilities are then
        calibrated on maps held out of each fold's training); None: no
        calibration.
    n_seeds : int, default=1
        ``n_seeds`` of :func:`~sklearn_gvgplace.make_gvg_pipeline` for the
        estimators built on it (``"default"``, ``"ensemble"``,
        ``"self-training"``): networks of each kind from that many seeds.
        The others (the paper's pipeline, the baselines) are not changed.
    n_draws : int, default=3
        Draws of buildings of ``"draws"``.

    Returns
    -------
    estimators : dict of str to Pipeline
    """
    from .._pipeline import make_gvg_pipeline, make_paper_pipeline
    from ..baselines import (
        make_adaboost_pipeline,
        make_spcogvg_pipeline,
        make_svm_pipeline,
    )

    factories = {
        "default": partial(make_gvg_pipeline, n_seeds=n_seeds),
        "paper": make_paper_pipeline,
        "ensemble": partial(
            make_gvg_pipeline, ensemble=True, fusion="confidence_tree", n_seeds=n_seeds
        ),
        "self-training": partial(_make_self_training, n_seeds=n_seeds),
        "draws": partial(_make_draw_ensemble, n_seeds=n_seeds, n_draws=n_draws),
        "SPCoGVG": make_spcogvg_pipeline,
        "SVM": make_svm_pipeline,
        "AdaBoost": make_adaboost_pipeline,
    }
    names = ["default", "SPCoGVG", "SVM"] if names is None else list(names)
    unknown = [n for n in names if n not in factories]
    if unknown:
        raise ValueError(
            f"protocol_estimators: unknown estimator {unknown[0]!r}; choose among "
            f"{list(factories)}."
        )
    out = {}
    used = set()
    for n in names:
        est = factories[n](random_state=random_state)
        valid = est.get_params()
        mine = {k: v for k, v in (params or {}).items() if k in valid}
        used |= set(mine)
        est.set_params(**mine)
        if calibrate_cv is not None:
            from ..calibration import MapCalibratedClassifierCV

            est = MapCalibratedClassifierCV(est, cv=calibrate_cv)
        out[n] = est
    unknown = sorted(set(params or {}) - used)
    if unknown:
        # A misspelt or renamed parameter would otherwise be dropped silently.
        raise ValueError(
            f"protocol_estimators: no estimator among {names} has the "
            f"parameter(s) {unknown}."
        )
    return out
