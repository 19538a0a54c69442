"""The shipped model: how it is built, loaded and adapted to a user's map."""

from __future__ import annotations

import json
import time
from importlib import resources
from pathlib import Path

import numpy as np

#: File name of the shipped model inside the package.
PRETRAINED_FILE = "gvgplace-default.safetensors"
_REPORT_FILE = "gvgplace-default.report.json"
# Written by benchmarks/pretrained_scores.py from the protocol runs.
_SCORES_FILE = "gvgplace-default.scores.json"


def _shipped(name):
    return resources.files("sklearn_gvgplace.pretrained").joinpath("_data", name)


def pretrained_training_maps(data_dir, *, exclude=(), random_state=0):
    """The labelled real maps the shipped model is trained on, in paper classes.

    COLD's place graphs come with the paper's classes; the ipa floor maps (empty
    and furnished) are read with ``classes="paper"``: a room is a space for
    groups from 30 m^2 of connected room region, doorways are unlabelled.

    Parameters
    ----------
    data_dir : str or path-like
        The folder with ``cold/`` and ``ipa/``.
    exclude : iterable of str, default=()
        Map names, or building prefixes (``"Saarbrucken"``, ``"Fr52"``), to
        leave out: a protocol rebuilds the model without its test building.
    random_state : int, default=0

    Returns
    -------
    maps : list of PlaceGraph
    """
    from ..experiments import load_real_maps

    exclude = tuple(exclude)

    def excluded(name):
        return any(
            name == e or name.startswith(f"{e}/") or name.startswith(f"{e}-")
            for e in exclude
        )

    maps = load_real_maps(data_dir, random_state=random_state, ipa_classes="paper")
    return [g for name, g in maps.items() if not excluded(name)]


def pretrained_training_table(synthetic, real, *, real_label_weight=0.0):
    """The shipped recipe's training table: synthetic maps, then real ones.

    Parameters
    ----------
    synthetic : list of PlaceGraph
        Labelled synthetic buildings.
    real : list of PlaceGraph
        Labelled real maps.
    real_label_weight : float, default=0.0
        Weight of the real maps' labels against the synthetic ones' 1; 0
        unlabels the real maps (y = -1), 1 keeps them as they are.

    Returns
    -------
    graphs : list of PlaceGraph
        The maps trained on, in table order (real maps unlabelled for 0).
    X : NodeTable
        Their node table.
    sample_weight : ndarray of shape (n_nodes,) or None
        Per-node weights; None when every weight would be 1 or every real
        label is dropped.
    """
    from .._graph import NodeTable
    from ..experiments._generalization import check_map_weight, map_sample_weight
    from ..utils import UNLABELED

    weight = check_map_weight(real_label_weight, "real_label_weight")
    if weight == 0:
        real = [g.with_labels(np.full(g.n_nodes, UNLABELED)) for g in real]
    graphs = list(synthetic) + list(real)
    if not graphs:
        raise ValueError("no training map: no synthetic building and no real map")
    X = NodeTable.from_graphs(graphs)
    if weight == 0:
        return graphs, X, None
    real_maps = range(len(synthetic), len(graphs))
    return graphs, X, map_sample_weight(X, real_maps, weight)


def build_pretrained(
    out,
    data_dir,
    *,
    n_synthetic=None,
    variety="default",
    n_draws=None,
    exclude=(),
    real_label_weight=0.0,
    random_state=0,
    n_jobs=None,
    progress=False,
    **synthetic_params,
):
    """Train the default pipeline on synthetic buildings and the real maps; save it.

    The recipe of the shipped model: :func:`~sklearn_gvgplace.make_gvg_pipeline`
    with its defaults, fitted on the labelled synthetic buildings of
    :func:`~sklearn_gvgplace.experiments.make_synthetic_training_set` and every
    real map of ``data_dir`` (:func:`pretrained_training_maps`), unlabelled
    unless ``real_label_weight`` says otherwise, with
    one torch thread so that two builds in the same environment give the
    same file bit for bit (another environment gives other networks: the
    fits amplify differences in the last bits of their inputs).

    Parameters
    ----------
    out : str or path-like
        The model file to write (with a ``.report.json`` beside it).
    data_dir : str or path-like
        The folder with ``cold/`` and ``ipa/``.
    n_synthetic : int, default=None
        Synthetic buildings; None: the recipe's.
    variety : str, default="default"
        Their variety; ``"default"``: the recipe's.
    n_draws : int, default=None
        None: one pipeline, on one draw of buildings (the shipped model).
        An int: a :class:`~sklearn_gvgplace.ensemble.SyntheticDrawEnsemble`
        of that many draws, each member the recipe at seed
        ``random_state + k`` (member 0 is the single pipeline's fit).
    exclude : iterable of str, default=()
        Real maps or buildings left out (see :func:`pretrained_training_maps`).
    real_label_weight : float, default=0.0
        Weight of the real maps' labels in the networks' label term, against
        1 for the synthetic nodes' (``sample_weight``). 0, the shipped
        recipe, puts the real maps into training unlabelled: their scans
        take part in the autoencoders' pretraining and in the graph term,
        their labels do not. On buildings held out of training, the labels
        of the other real buildings cost accuracy (``docs/results.md``,
        ablation "The other buildings' labels"); 1 is the earlier recipe,
        with the real labels.
    random_state : int, default=0
    n_jobs : int, default=None
        The ensemble's members fitted in parallel (``n_draws``); the files
        do not depend on it.
    progress : bool, default=False
    **synthetic_params : dict
        Further arguments of ``make_buildings`` (``scale``, ...), for small
        test builds; the shipped model uses none.

    Returns
    -------
    model : Pipeline or SyntheticDrawEnsemble
        The fitted model.
    report : dict
        What it was trained on, its parameters and the fit time.
    """
    from .. import __version__, make_gvg_pipeline
    from ..ensemble import SyntheticDrawEnsemble
    from ..experiments import (
        TRAINING_CORRIDOR_WIDTH_RANGE,
        TRAINING_FURNITURE_RANGE,
        TRAINING_STRATIFY,
        TRAINING_STYLES,
        make_synthetic_training_set,
    )
    from ..experiments._generalization import fit_weighted
    from ..persistence import save_model

    start = time.perf_counter()
    real = pretrained_training_maps(
        data_dir, exclude=exclude, random_state=random_state
    )
    if n_draws is None:
        draws = [
            make_synthetic_training_set(
                n_synthetic,
                variety=variety,
                random_state=random_state,
                **synthetic_params,
            )
        ]
        graphs, X, sample_weight = pretrained_training_table(
            draws[0], real, real_label_weight=real_label_weight
        )
        # The networks train on one torch thread (their default), so the
        # weights do not depend on the machine's core count.
        model = make_gvg_pipeline(random_state=random_state)
        if progress:
            print(f"fitting on {len(graphs)} maps, {len(X)} nodes ...", flush=True)
        fit_weighted(model, X, X.labels, sample_weight)
        member = model
    else:
        # The real maps' table; each member puts its own buildings before it.
        graphs, X, sample_weight = pretrained_training_table(
            [], real, real_label_weight=real_label_weight
        )
        model = SyntheticDrawEnsemble(
            n_draws=n_draws,
            n_buildings=n_synthetic,
            building_params={"variety": variety, **synthetic_params},
            random_state=random_state,
            n_jobs=n_jobs,
        )
        if progress:
            print(
                f"fitting {n_draws} members on their buildings and {len(graphs)} "
                f"real maps, {len(X)} nodes ...",
                flush=True,
            )
        fit_weighted(model, X, X.labels, sample_weight)
        draws = [
            make_synthetic_training_set(
                n_synthetic, variety=variety, random_state=seed, **synthetic_params
            )
            for seed in model.draw_seeds_
        ]
        member = model.estimators_[0]
    fit_time = time.perf_counter() - start
    _zero_durations(model)
    synthetic_maps = [
        {**_map_entry(g, "synthetic"), **({} if n_draws is None else {"draw": k})}
        for k, buildings in enumerate(draws)
        for g in buildings
    ]
    real_maps = [_map_entry(g, "real") for g in graphs[len(graphs) - len(real) :]]
    report = {
        "package_version": __version__,
        "recipe": (
            "make_gvg_pipeline() defaults"
            if n_draws is None
            else f"SyntheticDrawEnsemble(n_draws={n_draws}) of make_gvg_pipeline() "
            "defaults"
        ),
        "parameters": {
            k: repr(v)
            for k, v in member.get_params(deep=True).items()
            if "__" in k and not hasattr(v, "get_params")
        },
        "random_state": random_state,
        "n_draws": n_draws,
        "classes": {int(k): v for k, v in _class_names().items()},
        "training_maps": synthetic_maps + real_maps,
        "excluded": list(exclude),
        "real_label_weight": float(real_label_weight),
        "synthetic": {
            "n_buildings": len(draws[0]),
            "variety": variety,
            "furniture_range": repr(
                synthetic_params.get("furniture_range", TRAINING_FURNITURE_RANGE)
            ),
            "corridor_width_range": repr(
                synthetic_params.get(
                    "corridor_width_range", TRAINING_CORRIDOR_WIDTH_RANGE
                )
            ),
            "styles": repr(synthetic_params.get("styles", TRAINING_STYLES)),
            "stratify": repr(synthetic_params.get("stratify", TRAINING_STRATIFY)),
            **{k: repr(v) for k, v in synthetic_params.items()},
        },
        "n_nodes": sum(m["nodes"] for m in synthetic_maps + real_maps),
        "fit_time_s": round(fit_time, 1),
    }
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    summary = {
        "training_maps": [m["name"] for m in report["training_maps"]],
        "n_nodes": report["n_nodes"],
        "classes": report["classes"],
    }
    save_model(model, out, metadata=summary)
    out.with_name(out.name.replace(".safetensors", "") + ".report.json").write_text(
        json.dumps(report, indent=1) + "\n"
    )
    return model, report


def _map_entry(graph, kind):
    return {
        "name": graph.name,
        "kind": kind,
        "nodes": int(graph.n_nodes),
        "labels": {int(k): int(v) for k, v in graph.class_counts().items()},
    }


def _zero_durations(model):
    """Set the epoch durations of every skorch history to 0.

    They are wall-clock times: left in, two builds of the same model would
    differ in those bytes only. Everything else a fit stores is a function of
    the data, the parameters and the seed.
    """
    stack = [model]
    seen = set()
    while stack:
        obj = stack.pop()
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        history = getattr(getattr(obj, "net_", None), "history", None)
        if history is not None:
            for epoch in history:
                if "dur" in epoch:
                    epoch["dur"] = 0.0
        if hasattr(obj, "steps"):
            stack += [step for _, step in obj.steps]
        stack += list(getattr(obj, "estimators_", []) or [])
        for attr in ("estimator_", "estimator"):
            sub = getattr(obj, attr, None)
            if hasattr(sub, "get_params"):
                stack.append(sub)


def _class_names():
    from .._graph import PAPER_CLASS_NAMES

    return dict(PAPER_CLASS_NAMES)


def load_pretrained(path=None):
    """The pretrained place classifier, ready to ``predict`` new maps.

    A :func:`~sklearn_gvgplace.make_gvg_pipeline` fitted on synthetic
    buildings and the labelled real maps the package was tested on (COLD
    Freiburg and Saarbruecken, the Intel lab, Freiburg 52 and 101, empty and
    furnished), saved without pickle (:func:`~sklearn_gvgplace.save_model`).
    It labels the paper's classes 1 (space for few people), 2 (space for
    groups) and 3 (corridor). See :func:`pretrained_report` for what it was
    trained on and how it scores.

    Parameters
    ----------
    path : str or path-like, default=None
        Another model file to load; None: the one shipped in the package.

    Returns
    -------
    model : Pipeline
        Fitted; ``model.predict(NodeTable.from_graphs([graph]))`` labels the
        nodes of a new map without refitting.

    Examples
    --------
    >>> from sklearn_gvgplace import NodeTable
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> from sklearn_gvgplace.pretrained import load_pretrained
    >>> model = load_pretrained()
    >>> g = make_office_building("corridor", scale=0.4, random_state=5)
    >>> labels = model.predict(NodeTable.from_graphs([g]))
    >>> labels.shape == (g.n_nodes,), set(labels.tolist()) <= {1, 2, 3}
    (True, True)
    """
    from ..persistence import load_model

    if path is None:
        shipped = _shipped(PRETRAINED_FILE)
        if not shipped.is_file():
            raise FileNotFoundError(
                "The pretrained model file is missing from this installation "
                f"({shipped}); rebuild it with `python -m sklearn_gvgplace."
                "pretrained build --data-dir PATH`."
            )
        with resources.as_file(shipped) as file:
            return load_model(file)
    return load_model(path)


def pretrained_report():
    """What the shipped model was trained on, its parameters and its scores.

    Returns
    -------
    report : dict
        The training report written by :func:`build_pretrained` (training
        maps with their label counts, parameters, fit time) and, when
        measured, ``"protocols"``: the recipe's scores on the cross-building
        protocols of :mod:`sklearn_gvgplace.experiments` (each protocol
        rebuilds it without its test building, with the protocol's other
        real maps unlabelled as in the recipe), per run kind
        (``"inductive (no refit)"``: what this model does on a new map;
        ``"transductive"``, when measured: with the test maps unlabelled in
        training, as :func:`adapt_to_map`) and protocol: ``mean`` and
        ``worst`` map
        accuracy, ``balanced`` accuracy and the mean ``majority``-class
        rate.
    """
    report = json.loads(_shipped(_REPORT_FILE).read_text())
    scores = _shipped(_SCORES_FILE)
    if scores.is_file():
        report["protocols"] = json.loads(scores.read_text())
    return report


def adapt_to_map(
    model, graphs, *, n_synthetic=None, random_state=0, **synthetic_params
):
    """Refit a model transductively with the user's maps unlabelled in training.

    The paper's semi-supervised step: a clone of ``model`` is fitted on the
    synthetic training buildings (labelled) and ``graphs`` (every label -1),
    so the user's scans take part in the autoencoders' pretraining and in the
    graph term; the user's maps are then labelled by it. Minutes, not
    seconds: use :func:`load_pretrained`'s model directly for a quick answer.

    Parameters
    ----------
    model : Pipeline or SyntheticDrawEnsemble
        An estimator to clone (its parameters are kept, its fit is not). A
        :class:`~sklearn_gvgplace.ensemble.SyntheticDrawEnsemble` draws its
        own buildings, one set per member, and is fitted on ``graphs``
        alone.
    graphs : list of PlaceGraph
        The user's maps.
    n_synthetic : int, default=None
        Synthetic buildings; None: the recipe's.
    random_state : int, default=0
    **synthetic_params : dict
        Further arguments of ``make_buildings`` (``scale``, ...).

    Returns
    -------
    labels : list of ndarray
        Per map, the label of every node.
    adapted : estimator
        The refitted clone.
    """
    from sklearn.base import clone

    from .._graph import NodeTable
    from ..ensemble import SyntheticDrawEnsemble
    from ..experiments import make_synthetic_training_set

    user = [g.with_labels(np.full(g.n_nodes, -1)) for g in graphs]
    if isinstance(model, SyntheticDrawEnsemble):
        # It draws its own buildings, one set per member.
        adapted = clone(model).set_params(
            n_buildings=n_synthetic,
            building_params={**(model.building_params or {}), **synthetic_params},
            random_state=random_state,
        )
        X = NodeTable.from_graphs(user)
        adapted.fit(X, X.labels)
        pred = np.asarray(adapted.predict(X))
        return [pred[X.map_ids == i] for i in range(len(user))], adapted
    synthetic = make_synthetic_training_set(
        n_synthetic, random_state=random_state, **synthetic_params
    )
    X = NodeTable.from_graphs(synthetic + user)
    adapted = clone(model).fit(X, X.labels)
    pred = np.asarray(adapted.predict(X))
    labels = [pred[X.map_ids == len(synthetic) + i] for i in range(len(user))]
    return labels, adapted
