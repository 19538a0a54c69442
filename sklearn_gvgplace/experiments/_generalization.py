"""Cross-building protocols: is a place label right on a building never seen?

Every protocol trains on some maps and scores others that took no part in its
labelled training data. Each test map is scored beside its trivial baselines
(the majority-class rate and the stratified-random rate), so that a number
never stands without the answer "every node is a room".
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from sklearn.base import clone
from sklearn.metrics import confusion_matrix

from .._graph import NodeTable

__all__ = [
    "DEFAULT_N_SYNTHETIC",
    "DEFAULT_VARIETY",
    "LABEL_SPACES",
    "PROTOCOL_NAMES",
    "Fold",
    "Protocol",
    "calibration_summary",
    "format_protocol_tables",
    "load_real_maps",
    "make_synthetic_training_set",
    "make_protocols",
    "protocol_estimators",
    "run_protocols",
    "save_worst_map_figures",
    "score_map",
    "summarize_protocols",
    "to_label_space",
]

#: The label spaces of the real data: the paper's three classes (COLD) and
#: Mozos' room / corridor / doorway (the ipa floor maps).
LABEL_SPACES = {
    "paper": {1: "few people", 2: "group space", 3: "corridor"},
    "mozos": {1: "room", 3: "corridor", 4: "doorway"},
}

#: The ipa floor maps of ``shared/data/ipa``: building -> (label map,
#: furnished map on the same grid).
IPA_FILES = {
    "intel": ("training_intel.png", "lab_intel_furnitures.png"),
    "Fr52": ("training_Fr52.png", "Freiburg52_scan_furnitures.png"),
    "Fr101": ("training_Fr101.png", "Freiburg101_scan_furnitures.png"),
}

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


def to_label_space(graph, space):
    """Relabel a synthetic building (paper classes) to another label space.

    Parameters
    ----------
    graph : PlaceGraph
        A building of :func:`~sklearn_gvgplace.datasets.make_office_building`
        (labels 1, 2, 3 and the node attribute ``"category"``).
    space : {"paper", "mozos"}
        ``"paper"`` returns the graph as it is. ``"mozos"``: classes 1 and 2
        become 1 (room), 3 stays corridor, and nodes whose category is
        ``"doorway"`` become 4 (doorway).

    Returns
    -------
    graph : PlaceGraph

    Examples
    --------
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> from sklearn_gvgplace.experiments import to_label_space
    >>> g = make_office_building("corridor", scale=0.4, random_state=0)
    >>> sorted(to_label_space(g, "mozos").class_counts())
    [1, 3, 4]
    """
    if space not in LABEL_SPACES:
        raise ValueError(
            f"to_label_space: space must be one of {sorted(LABEL_SPACES)}, got "
            f"{space!r}."
        )
    if space == "paper":
        return graph
    labels = np.where(graph.labels == 2, 1, graph.labels)
    category = graph.node_attrs.get("category")
    if category is not None:
        labels = np.where(np.asarray(category) == "doorway", 4, labels)
    return graph._replace(labels=labels, class_names=dict(LABEL_SPACES["mozos"]))


def load_real_maps(data_dir, *, random_state=0, ipa_classes="mozos"):
    """The labelled real maps of ``shared/data`` as place graphs.

    Parameters
    ----------
    data_dir : str or path-like
        The folder with ``cold/`` and ``ipa/`` (see the data README).
    random_state : int, default=0
        Seeds the simulated scans' headings.
    ipa_classes : {"mozos", "paper"}, default="mozos"
        ``classes`` of :func:`~sklearn_gvgplace.datasets.load_labelled_grid`
        for the ipa maps: room / corridor / doorway, or the paper's classes.

    Returns
    -------
    maps : dict of str to PlaceGraph
        ``"Freiburg/seq1"`` ... ``"Saarbrucken/seq4"`` (COLD place graphs,
        paper classes), ``"Fr52"``, ``"Fr101"`` (the empty ipa label maps,
        room / corridor / doorway) and ``"Fr52-furnished"``,
        ``"Fr101-furnished"`` (the same buildings with furniture, labelled
        from the label maps). A subset is returned when files are missing;
        ``training_intel.png`` is used when present (as ``"intel"``).
    """
    from ..datasets import load_cold_sequences, load_labelled_grid

    data_dir = Path(data_dir)
    maps = {}
    cold = data_dir / "cold"
    if cold.is_dir():
        for g in load_cold_sequences(cold, random_state=random_state):
            maps[g.name] = g
    ipa = data_dir / "ipa"
    for name, (labels_png, furnished_png) in IPA_FILES.items():
        if not (ipa / labels_png).is_file():
            continue
        maps[name] = load_labelled_grid(
            ipa / labels_png,
            classes=ipa_classes,
            name=name,
            random_state=random_state,
        )
        if (ipa / furnished_png).is_file():
            maps[f"{name}-furnished"] = load_labelled_grid(
                ipa / labels_png,
                occupancy_png=ipa / furnished_png,
                classes=ipa_classes,
                name=f"{name}-furnished",
                random_state=random_state,
            )
    return maps


def make_protocols(names, *, protocols=None):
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
    y_true = np.asarray(y_true)
    y_pred = np.asarray(y_pred)
    if y_true.shape != y_pred.shape:
        raise ValueError(
            f"score_map: y_true has shape {y_true.shape}, y_pred {y_pred.shape}."
        )
    keep = y_true != -1
    t, p = y_true[keep], y_pred[keep]
    if t.size == 0:
        raise ValueError("score_map: the test map has no labelled row.")
    present, counts = np.unique(t, return_counts=True)
    freq_test = dict(zip(present.tolist(), (counts / t.size).tolist()))
    if train_labels is None:
        freq_train = freq_test
    else:
        tr = np.asarray(train_labels)
        tr = tr[tr != -1]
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
        graphs.append(g.with_labels(np.full(g.n_nodes, -1)))
    return graphs, position


def _predictions(model, X):
    """``{"": (labels, confidence)}``, plus ``{" L<l>": (labels, None)}`` per layer.

    The confidence is the probability of each label (None without
    ``predict_proba``); a pipeline ending in a multi-layer
    :class:`~sklearn_gvgplace.ConfidenceTreeFuser` also gives each layer's own
    labels, spread down to the layer-1 nodes (the paper's per-layer tables).
    """
    last = model[-1] if hasattr(model, "steps") else None
    if hasattr(last, "predict_layer") and len(getattr(last, "estimators_", ())) > 1:
        # The layers are built once and serve the fused and per-layer labels.
        layered = model[:-1].transform(X)
        proba = np.asarray(last.predict_proba(layered))
        out = {"": (last.classes_[proba.argmax(axis=1)], proba.max(axis=1))}
        for level in range(len(last.estimators_)):
            out[f" L{level + 1}"] = (
                np.asarray(last.predict_layer(layered, level)),
                None,
            )
    elif hasattr(model, "predict_proba"):
        proba = np.asarray(model.predict_proba(X))
        pred = np.asarray(model.classes_)[proba.argmax(axis=1)]
        out = {"": (pred, proba.max(axis=1))}
    else:
        out = {"": (np.asarray(model.predict(X)), None)}
    return out


def calibration_summary(results, estimator, maps, *, n_bins=10):
    """Reliability of an estimator's confidence over every test map.

    Parameters
    ----------
    results : dict
        From :func:`run_protocols` (with ``"confidences"``).
    estimator : str
        Its name in the results.
    maps : dict of str to PlaceGraph
        The test maps, for their labels.
    n_bins : int, default=10
        Equal-width confidence bins on [0, 1].

    Returns
    -------
    summary : dict
        ``ece`` (expected calibration error: the share-weighted mean gap
        between confidence and accuracy over the bins), and per bin
        ``confidence``, ``accuracy`` and ``count``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import PlaceGraph
    >>> from sklearn_gvgplace.experiments import calibration_summary
    >>> g = PlaceGraph(np.zeros((4, 2)), [], labels=[1, 1, 2, 2], name="m")
    >>> res = {"predictions": {"p|0|e|m": [1, 1, 2, 1]},
    ...        "confidences": {"p|0|e|m": [0.9, 0.9, 0.6, 0.6]}}
    >>> round(calibration_summary(res, "e", {"m": g})["ece"], 3)  # 0.5*0.1 + 0.5*0.1
    0.1
    """
    conf, correct = [], []
    for key, c in results.get("confidences", {}).items():
        _, _, est, name = key.split("|")
        if est != estimator:
            continue
        y = maps[name].labels
        p = np.asarray(results["predictions"][key])
        keep = y != -1
        conf.append(np.asarray(c)[keep])
        correct.append(p[keep] == y[keep])
    if not conf:
        raise ValueError(f"calibration_summary: no confidences of {estimator!r}.")
    conf, correct = np.concatenate(conf), np.concatenate(correct)
    edges = np.linspace(0, 1, n_bins + 1)
    which = np.clip(np.digitize(conf, edges[1:-1]), 0, n_bins - 1)
    bins, ece = [], 0.0
    for b in range(n_bins):
        m = which == b
        if not m.any():
            continue
        acc, mean_conf = float(correct[m].mean()), float(conf[m].mean())
        ece += m.mean() * abs(acc - mean_conf)
        bins.append({"confidence": mean_conf, "accuracy": acc, "count": int(m.sum())})
    return {"ece": float(ece), "bins": bins, "n": int(conf.size)}


def run_protocols(
    estimators,
    protocols,
    maps,
    *,
    synthetic=(),
    transductive=True,
    progress=False,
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
        training data. The ``synthetic-real`` protocol needs at least one.
    transductive : bool, default=True
        Put the test maps, unlabelled, into training.
    progress : bool, default=False
        Print one line per fit to stderr.

    Returns
    -------
    results : dict
        ``protocols``: a list with, per protocol, ``name``, ``description``
        and ``rows`` (one per estimator and test map: ``protocol``,
        ``estimator``, ``map``, ``fold``, ``train``, the :func:`score_map`
        scores, ``fit_time``); ``predictions``: per (protocol, fold,
        estimator, map) the predicted labels.
    """
    import sys

    synthetic = list(synthetic)
    out = {"protocols": [], "predictions": {}, "transductive": bool(transductive)}
    for protocol in protocols:
        rows = []
        for k, fold in enumerate(protocol.folds):
            if not fold.train and not synthetic:
                raise ValueError(
                    f"run_protocols: protocol {protocol.name!r} fold {k} has no "
                    "labelled map; pass synthetic buildings."
                )
            graphs, position = _training_graphs(fold, maps, synthetic, transductive)
            X = NodeTable.from_graphs(graphs)
            y = X.labels
            for name, estimator in estimators.items():
                start = time.perf_counter()
                model = clone(estimator).fit(X, y)
                fit_time = time.perf_counter() - start
                if transductive:
                    every = _predictions(model, X)
                for test_name in fold.test:
                    graph = maps[test_name]
                    if transductive:
                        rows_m = X.map_ids == position[test_name]
                        found = {
                            key: (p[rows_m], None if c is None else c[rows_m])
                            for key, (p, c) in every.items()
                        }
                    else:
                        found = _predictions(model, NodeTable.from_graphs([graph]))
                    classes = sorted(
                        set(LABEL_SPACES[fold.label_space])
                        | set(np.unique(graph.labels).tolist()) - {-1}
                    )
                    for suffix, (pred, conf) in found.items():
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
                            }
                        )
                        key = f"{protocol.name}|{k}|{label}|{test_name}"
                        out["predictions"][key] = pred.tolist()
                        if conf is not None:
                            out.setdefault("confidences", {})[key] = conf.tolist()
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


#: Synthetic buildings of the default training recipe.
DEFAULT_N_SYNTHETIC = 8

#: Variety of the default recipe's synthetic buildings (see
#: :func:`~sklearn_gvgplace.datasets.make_buildings`).
DEFAULT_VARIETY = "realistic"


def make_synthetic_training_set(
    n_buildings=None, *, variety="default", random_state=0, n_jobs=None, **kwargs
):
    """The synthetic buildings that the protocols add to training.

    Parameters
    ----------
    n_buildings : int or None, default=None
        Number of buildings; None means the default recipe's
        (:data:`DEFAULT_N_SYNTHETIC`). 0 gives an empty list.
    variety : str or None, default="default"
        ``variety`` of :func:`~sklearn_gvgplace.datasets.make_buildings`;
        ``"default"`` means the recipe's (:data:`DEFAULT_VARIETY`).
    random_state : int, default=0
    n_jobs : int, default=None
        Parallel buildings.
    **kwargs : dict
        Further arguments of ``make_buildings`` (``scale``, ...).

    Returns
    -------
    graphs : list of PlaceGraph
    """
    from ..datasets import make_buildings

    n = DEFAULT_N_SYNTHETIC if n_buildings is None else int(n_buildings)
    if n == 0:
        return []
    variety = DEFAULT_VARIETY if variety == "default" else variety
    return make_buildings(
        n, variety=variety, random_state=random_state, n_jobs=n_jobs, **kwargs
    )


def protocol_estimators(names=None, *, random_state=0, params=None):
    """The estimators the protocols compare, by name.

    Parameters
    ----------
    names : sequence of str, default=None
        Among ``"default"`` (:func:`~sklearn_gvgplace.make_gvg_pipeline`),
        ``"paper"`` (:func:`~sklearn_gvgplace.make_paper_pipeline`),
        ``"SPCoGVG"``, ``"SVM"``, ``"AdaBoost"``. None: ``"default"``,
        ``"SPCoGVG"`` and ``"SVM"`` (``"paper"`` has the default's settings
        today: name it to compare once they differ).
    random_state : int, default=0
    params : dict, default=None
        ``set_params`` arguments applied to every estimator that has them
        (e.g. ``{"fuse__estimator__class_weight": "balanced"}``).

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
        "default": make_gvg_pipeline,
        "paper": make_paper_pipeline,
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
    for n in names:
        est = factories[n](random_state=random_state)
        valid = est.get_params()
        est.set_params(**{k: v for k, v in (params or {}).items() if k in valid})
        out[n] = est
    return out


def _pct(value):
    return "n/a" if value is None or not np.isfinite(value) else f"{100 * value:.1f}"


def summarize_protocols(results):
    """Mean and worst map of each estimator per protocol.

    Returns
    -------
    summary : dict
        ``{protocol: {estimator: {"mean": .., "worst": .., "worst_map": ..,
        "balanced": .., "majority": .., "above_majority": n_maps_above,
        "n_maps": ..}}}``, accuracies as fractions.
    """
    summary = {}
    for protocol in results["protocols"]:
        per = {}
        for est in dict.fromkeys(r["estimator"] for r in protocol["rows"]):
            rows = [r for r in protocol["rows"] if r["estimator"] == est]
            acc = np.array([r["accuracy"] for r in rows])
            maj = np.array([r["majority"] for r in rows])
            worst = int(np.argmin(acc))
            per[est] = {
                "mean": float(acc.mean()),
                "worst": float(acc[worst]),
                "worst_map": rows[worst]["map"],
                "balanced": float(np.mean([r["balanced_accuracy"] for r in rows])),
                "majority": float(maj.mean()),
                "above_majority": int((acc > maj).sum()),
                "n_maps": len(rows),
            }
        summary[protocol["name"]] = per
    return summary


def format_protocol_tables(results):
    """Markdown tables of :func:`run_protocols` results.

    Per protocol: one row per test map with its labelled nodes, its
    majority-class and stratified-random rates, the share of its nodes whose
    class occurs in training (the ceiling), and each estimator's accuracy
    (balanced accuracy in brackets); then the mean and the worst map; then each
    estimator's recall per class.

    Returns
    -------
    text : str
    """
    out = []
    for protocol in results["protocols"]:
        rows = protocol["rows"]
        ests = list(dict.fromkeys(r["estimator"] for r in rows))
        keys = list(dict.fromkeys((r["fold"], r["map"]) for r in rows))
        by = {(r["fold"], r["map"], r["estimator"]): r for r in rows}
        head = ["Test map", "nodes", "majority", "stratified", "ceiling"] + [
            f"{e} (bal.)" for e in ests
        ]
        lines = [
            f"### {protocol['name']}: {protocol['description']}",
            "",
            "Accuracy % (balanced accuracy %) per test map.",
            "",
            "| " + " | ".join(head) + " |",
            "|:---|" + "---:|" * (len(head) - 1),
        ]
        for fold, name in keys:
            first = by[(fold, name, ests[0])]
            cells = [
                name,
                str(first["n"]),
                _pct(first["majority"]),
                _pct(first["stratified"]),
                _pct(first["ceiling"]),
            ]
            for e in ests:
                r = by[(fold, name, e)]
                cells.append(f"{_pct(r['accuracy'])} ({_pct(r['balanced_accuracy'])})")
            lines.append("| " + " | ".join(cells) + " |")
        summary = summarize_protocols({"protocols": [protocol]})[protocol["name"]]
        first = summary[ests[0]]
        lines.append(
            "| **mean** | | "
            + _pct(first["majority"])
            + " | | | "
            + " | ".join(
                f"**{_pct(summary[e]['mean'])}** ({_pct(summary[e]['balanced'])})"
                for e in ests
            )
            + " |"
        )
        lines.append(
            "| **worst map** | | | | | "
            + " | ".join(
                f"{_pct(summary[e]['worst'])} ({summary[e]['worst_map']})" for e in ests
            )
            + " |"
        )
        lines += ["", "Recall % per class, pooled over the test maps:", ""]
        classes = sorted({c for r in rows for c in r["recall"]})
        lines.append(
            "| Estimator | " + " | ".join(f"class {c}" for c in classes) + " |"
        )
        lines.append("|:---|" + "---:|" * len(classes))
        for e in ests:
            cells = []
            for c in classes:
                # Pooled recall: hits and true rows of class c over the maps.
                hit = total = 0
                for r in rows:
                    if r["estimator"] == e and c in r["recall"]:
                        k = r["classes"].index(c)
                        hit += r["confusion"][k][k]
                        total += sum(r["confusion"][k])
                cells.append(_pct(hit / total if total else np.nan))
            lines.append(f"| {e} | " + " | ".join(cells) + " |")
        out.append("\n".join(lines) + "\n")
    return "\n".join(out)


def save_worst_map_figures(
    results, maps, out, *, estimator=None, write=None, show_grid=True
):
    """One figure per protocol: an estimator's worst test map, errors circled.

    Parameters
    ----------
    results : dict
        From :func:`run_protocols`.
    maps : dict of str to PlaceGraph
        The test maps.
    out : str or path-like
        Folder of the PNG files ``worst-<protocol>.png``.
    estimator : str, default=None
        Whose predictions; None: the first estimator of each protocol.
    write : callable, default=None
        ``write(path, figure)`` to save a figure (None: ``savefig``).
    show_grid : bool, default=True
        Draw the occupancy grid under the graph (False: the graph alone).

    Returns
    -------
    names : list of str
        The files written.
    """
    import matplotlib.pyplot as plt

    from ..plotting import plot_place_graph

    out = Path(out)
    names = []
    for protocol in results["protocols"]:
        who = estimator or protocol["rows"][0]["estimator"]
        rows = [r for r in protocol["rows"] if r["estimator"] == who]
        if not rows:
            continue
        worst = min(rows, key=lambda r: r["accuracy"])
        key = f"{protocol['name']}|{worst['fold']}|{who}|{worst['map']}"
        pred = np.asarray(results["predictions"][key])
        graph = maps[worst["map"]]
        errors = (graph.labels != -1) & (pred != graph.labels)
        fig, axes = plt.subplots(1, 2, figsize=(15, 6))
        plot_place_graph(
            graph, axes[0], title=f"{worst['map']}: true places", show_grid=show_grid
        )
        plot_place_graph(
            graph,
            axes[1],
            labels=pred,
            errors=errors,
            show_grid=show_grid,
            title=f"{who}: {100 * worst['accuracy']:.1f}% "
            f"(majority {100 * worst['majority']:.1f}%), errors circled",
        )
        path = out / f"worst-{protocol['name']}.png"
        if write is None:
            fig.savefig(path, dpi=90, bbox_inches="tight")
        else:
            write(path, fig)
        plt.close(fig)
        names.append(path.name)
    return names
