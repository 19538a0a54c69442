"""The paper's experiment: leave-many-out, semi-supervised, per layer and fused."""

import time

import numpy as np

from .._graph import NodeTable
from ..fusion import ConfidenceTreeFuser
from ..metrics import labeled_accuracy_score
from ..model_selection import transductive_cross_validate
from ..multilayer import LayeredGraph, MultiLayerGVGTransformer
from ..utils import labeled_mask

__all__ = ["default_baselines", "run_paper_protocol"]


def default_baselines(random_state=0):
    """The paper's comparisons as layer-1 estimators: SPCoGVG, SVM, AdaBoost.

    Returns
    -------
    baselines : dict of str to estimator
        Base estimators for a one-layer :class:`ConfidenceTreeFuser`.
    """
    from ..baselines import (
        make_adaboost_pipeline,
        make_spcogvg_pipeline,
        make_svm_pipeline,
    )

    return {
        name: factory(random_state=random_state).named_steps["fuse"].estimator
        for name, factory in (
            ("SPCoGVG", make_spcogvg_pipeline),
            ("SVM", make_svm_pipeline),
            ("AdaBoost", make_adaboost_pipeline),
        )
    }


def _map_set(entry, names):
    entry = [entry] if isinstance(entry, str | int | np.integer) else list(entry)
    ids = []
    for t in entry:
        if isinstance(t, str):
            if t not in names:
                raise ValueError(f"train map {t!r} is not one of the maps {names}.")
            ids.append(names.index(t))
        elif 0 <= int(t) < len(names):
            ids.append(int(t))
        else:
            raise ValueError(f"train map {t} is not one of the {len(names)} maps.")
    return ids


def _progress(total, enabled, desc):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, leave=False)


def _layers(lam, n_layers):
    """Predictions of a multi-layer fuser: each layer's own, then the fused one."""

    def predict(fuser, layered):
        out = {
            f"L{level + 1} lambda={lam:g}": fuser.predict_layer(layered, level)
            for level in range(n_layers)
        }
        out[f"fused lambda={lam:g}"] = fuser.predict(layered)
        return out

    return predict


def _fused(name):
    """Prediction of a one-layer fuser (a baseline), under its name."""

    def predict(fuser, layered):
        return {name: fuser.predict(layered)}

    return predict


def _scorer_per_map(predict, map_ids, n_maps):
    """A scorer giving the labelled accuracy of each prediction on each map.

    Its keys are ``"<map index>|<prediction key>"``; a map whose rows are all
    unlabelled in ``y`` (a training map) scores NaN.
    """

    def score(fuser, layered, y):
        out = {}
        for key, pred in predict(fuser, layered).items():
            for m in range(n_maps):
                rows = map_ids == m
                out[f"{m}|{key}"] = labeled_accuracy_score(y[rows], pred[rows])
        return out

    return score


def run_paper_protocol(
    graphs,
    *,
    train_maps=(0, 1),
    n_layers=3,
    lambdas=(0.0, 1.0),
    classifier_params=None,
    baselines=None,
    random_state=0,
    n_jobs=None,
    progress=False,
):
    """Run the paper's leave-many-out protocol on a set of maps.

    For each training map in turn, that map is labelled and every other map
    takes part in training unlabelled (y = -1); every other map is then scored.
    The method is run once per value of ``lambda_graph`` in ``lambdas``, and
    each layer's own prediction (spread down to layer 1) is scored as well as
    the fused one. Baselines run through a one-layer fuser on the same rows.

    The layers do not depend on the labels, so they are built once and shared
    by every fit (the same result as refitting the whole Pipeline, faster).

    Parameters
    ----------
    graphs : list of PlaceGraph
        The maps, with scans and labels.
    train_maps : sequence, default=(0, 1)
        One run per entry: a training map by index or name, or a list of them
        (trained on together).
    n_layers : int, default=3
    lambdas : sequence of float, default=(0.0, 1.0)
        Graph-regularisation weights to compare (the paper: 0 and 1).
    classifier_params : dict, default=None
        Parameters of :class:`GraphRegularizedSAEClassifier`.
    baselines : dict of str to estimator, default=None
        Layer-1 base estimators; :func:`default_baselines` when None, none
        when an empty dict.
    random_state : int, default=0
    n_jobs : int, default=None
        Parallel maps in the transformer.
    progress : bool, default=False
        Show a progress bar.

    Returns
    -------
    results : dict
        ``maps`` (names), ``runs`` (one per training map: per test map the
        accuracies ``L1``.. per lambda, ``fused`` per lambda, and one per
        baseline; and the predictions), ``timings`` and ``layer_sizes``.
    """
    graphs = list(graphs)
    names = [g.name for g in graphs]
    train_sets = [_map_set(entry, names) for entry in train_maps]
    classifier_params = dict(classifier_params or {})
    if baselines is None:
        baselines = default_baselines(random_state)

    X = NodeTable.from_graphs(graphs)
    y_true = X.labels
    map_ids = X.map_ids
    timings = {}
    start = time.perf_counter()
    layered = MultiLayerGVGTransformer(n_layers=n_layers, n_jobs=n_jobs).fit_transform(
        X
    )
    timings["transform"] = time.perf_counter() - start
    bottom = LayeredGraph(layered.layers[:1], layered.map_ids)

    # One split per run: its training maps' rows, and every other row.
    splits = []
    for train in train_sets:
        labelled = np.isin(map_ids, train)
        splits.append((np.flatnonzero(labelled), np.flatnonzero(~labelled)))
    from ..neural_network import GraphRegularizedSAEClassifier  # imports torch

    # Per method: the fuser, the layers it sees, its fit-time key, its predictions.
    methods = [
        (
            ConfidenceTreeFuser(
                GraphRegularizedSAEClassifier(
                    lambda_graph=lam, random_state=random_state, **classifier_params
                )
            ),
            layered,
            f"lambda={lam:g}",
            _layers(lam, n_layers),
        )
        for lam in lambdas
    ]
    methods += [
        (ConfidenceTreeFuser(base), bottom, name, _fused(name))
        for name, base in baselines.items()
    ]

    bar = _progress(len(splits) * len(methods), progress, "paper protocol")
    fit_times = [{} for _ in splits]
    predictions = [{} for _ in splits]
    scores = [{} for _ in splits]
    for fuser, X_fit, key, predict in methods:
        cv = transductive_cross_validate(
            fuser,
            X_fit,
            y_true,
            cv=splits,
            scoring=_scorer_per_map(predict, map_ids, len(graphs)),
            score_on="all",
            return_estimator=True,
            error_score="raise",
        )
        for k, fitted in enumerate(cv["estimator"]):
            fit_times[k][key] = float(cv["fit_time"][k])
            predictions[k].update(predict(fitted, X_fit))
            scores[k].update({name: values[k] for name, values in cv.items()})
        if bar is not None:
            bar.update(len(splits))
    if bar is not None:
        bar.close()

    runs = []
    for k, train in enumerate(train_sets):
        rows = []
        for m in range(len(graphs)):
            if m in train:
                continue
            n_labelled = int(labeled_mask(y_true[map_ids == m]).sum())
            row = {"map": names[m], "n_labelled": n_labelled}
            for key in predictions[k]:
                row[key] = float(scores[k][f"test_{m}|{key}"])
            rows.append(row)
        average = {
            key: float(np.nanmean([r[key] for r in rows])) for key in predictions[k]
        }
        runs.append(
            {
                "train_map": " + ".join(names[t] for t in train),
                "train_maps": [names[t] for t in train],
                "rows": rows,
                "average": average,
                "fit_times": fit_times[k],
                "predictions": {key: v.tolist() for key, v in predictions[k].items()},
            }
        )
    return {
        "maps": names,
        "labels": y_true.tolist(),
        "map_ids": map_ids.tolist(),
        "runs": runs,
        "timings": timings,
        "layer_sizes": [layer.n_nodes for layer in layered.layers],
        "layered": layered,
    }
