"""Score the fusion rules of ConfidenceTreeFuser on a stored protocol run.

A run of ``bench_generalization.py`` stores, per test map, the class
probabilities of the fused output and of every layer (spread down to the
layer-1 nodes). The fusion happens at prediction only, so the rules can be
compared on the same fitted networks without refitting:

- ``confidence_tree``: the paper's Algorithm 2 (the run's own output; this
  script recomputes it from the layers and reports any node where it
  differs from the stored labels, a check that the replay is right);
- ``mean_completeness``: ``ConfidenceTreeFuser(fusion="mean")``, the
  completeness-weighted mean of the layers' probabilities;
- ``mean``: the same with equal weights (``use_completeness=False``);
- each layer alone.

The rules are the package's own: a ConfidenceTreeFuser whose layer
estimators replay the stored probabilities, switched with ``set_params``.
The hierarchy (parents, completeness) of each test map is rebuilt with the
transformer of ``make_gvg_pipeline()``; it depends on the map only.

``--json OUT`` writes the re-scored rows, labels and probabilities
(estimator = rule name) for ``pretrained_scores.py``,
``combine_generalization.py`` and ``plot_calibration.py``.

Run: ``python benchmarks/compare_fusion.py RUN.json[:EST] [--json OUT]``
"""

import argparse
import json
from pathlib import Path

import numpy as np
from _run_files import (
    DEFAULT_DATA,
    class_recall,
    load_run,
    rescored_row,
    summary_line,
)
from sklearn.base import BaseEstimator, ClassifierMixin

from sklearn_gvgplace import ConfidenceTreeFuser, NodeTable, make_gvg_pipeline
from sklearn_gvgplace.experiments import load_real_maps, score_map


class _StoredLayer(ClassifierMixin, BaseEstimator):
    """A 'fitted' layer estimator that replays a run's stored probabilities
    of one layer's nodes (whatever features it is given)."""

    def __init__(self, proba=None):
        self.proba = proba

    def predict_proba(self, X):
        if len(X) != len(self.proba):
            raise ValueError(f"{len(X)} rows, {len(self.proba)} stored")
        return self.proba


def stored_fuser(layered, classes, layer_proba):
    """A fitted ConfidenceTreeFuser whose layers replay the stored
    probabilities (spread down to the layer-1 rows in the run)."""
    fuser = ConfidenceTreeFuser(_StoredLayer())
    fuser.estimators_ = []
    for level, spread in enumerate(layer_proba):
        own = np.empty((layered.layers[level].completeness.size, spread.shape[1]))
        own[layered.ancestors(level)] = spread  # every node is its own ancestor
        layer = _StoredLayer(own)
        layer.classes_ = classes
        fuser.estimators_.append(layer)
    fuser.classes_, fuser.n_layers_ = classes, len(layer_proba)
    return fuser


RULES = {
    "confidence_tree": {"fusion": "confidence_tree", "use_completeness": True},
    "mean_completeness": {"fusion": "mean", "use_completeness": True},
    "mean": {"fusion": "mean", "use_completeness": False},
}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--json", type=Path, help="write the re-scored rows here")
    args = parser.parse_args(argv)
    path, run, estimator = load_run(args.run)
    maps = load_real_maps(args.data_dir)
    transformer = make_gvg_pipeline()[0]
    layered_of = {}
    rules = tuple(RULES)
    scored = {rule: [] for rule in rules}
    mismatches = 0
    predictions, probabilities = {}, {}
    n_layers = transformer.n_layers
    for protocol in run["protocols"]:
        rows = {rule: [] for rule in rules}
        for row in protocol["rows"]:
            if row["estimator"] != estimator:
                continue
            name = row["map"]
            if name not in layered_of:
                layered_of[name] = transformer.fit_transform(
                    NodeTable.from_graphs([maps[name]])
                )
            layered = layered_of[name]
            key = f"{protocol['name']}|{row['fold']}|{{}}|{name}"
            layer_proba = [
                np.asarray(
                    run["probabilities"][key.format(f"{estimator} L{k + 1}")]["proba"]
                )
                for k in range(n_layers)
            ]
            classes = np.asarray(run["probabilities"][key.format(estimator)]["classes"])
            stored = np.asarray(run["predictions"][key.format(estimator)])
            fuser = stored_fuser(layered, classes, layer_proba)
            for rule in rules:
                proba = fuser.set_params(**RULES[rule]).predict_proba(layered)
                pred = classes[proba.argmax(axis=1)]
                if rule == "confidence_tree":
                    mismatches += int(np.sum(pred != stored))
                scores = score_map(maps[name].labels, pred, classes=row["classes"])
                rows[rule].append(rescored_row(row, scores, rule))
                out_key = f"{protocol['name']}|{row['fold']}|{rule}|{name}"
                predictions[out_key] = pred.tolist()
                probabilities[out_key] = {
                    "classes": classes.tolist(),
                    "proba": np.round(proba, 6).tolist(),
                }
        for rule in rules:
            scored[rule].append({"name": protocol["name"], "rows": rows[rule]})
    print(
        f"{path} ({estimator}): recomputed confidence-tree labels differ from "
        f"the stored ones on {mismatches} nodes"
    )
    layers = {
        f"L{k + 1}": {
            "protocols": [
                {
                    "name": p["name"],
                    "rows": [
                        r
                        for r in p["rows"]
                        if r["estimator"] == f"{estimator} L{k + 1}"
                    ],
                }
                for p in run["protocols"]
            ]
        }
        for k in range(n_layers)
    }
    for label, results, est in [
        *((rule, {"protocols": scored[rule]}, rule) for rule in rules),
        *((k, v, f"{estimator} {k}") for k, v in layers.items()),
    ]:
        print(
            f"  {label:17s} class-2 recall {100 * class_recall(results, 2):.1f} | "
            f"doorway recall {100 * class_recall(results, 4):.1f} | "
            + summary_line(results, est)
        )
    if args.json is not None:
        merged = [
            {
                "name": p["name"],
                "description": p["description"],
                "rows": [r for rule in rules for r in scored[rule][i]["rows"]],
            }
            for i, p in enumerate(run["protocols"])
        ]
        args.json.write_text(
            json.dumps(
                {
                    "protocols": merged,
                    "predictions": predictions,
                    "probabilities": probabilities,
                    "transductive": run.get("transductive"),
                }
            )
        )
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
