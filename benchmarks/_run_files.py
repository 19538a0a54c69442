"""Helpers of the scripts that re-score stored protocol runs without refitting
(``average_runs.py``, ``smooth_runs.py``, ``compare_fusion.py``,
``vote_protocol_runs.py``, ``draw_ensemble_runs.py``)."""

import json
from pathlib import Path

import numpy as np

from sklearn_gvgplace.experiments import score_map, summarize_protocols

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def load_run(spec, default="default"):
    """``RUN.json[+RUN.json...][:ESTIMATOR]`` -> (path, results, estimator); a
    clear error when the run has no such estimator.

    Several files joined by ``+`` (runs of the same recipe on other
    protocols) are read as one run: their protocols and stored probabilities
    together; a protocol in two of them is an error.
    """
    path, _, estimator = spec.partition(":")
    estimator = estimator or default
    run = {"protocols": [], "probabilities": {}}
    for part in path.split("+"):
        other = json.loads(Path(part).read_text())
        seen = {p["name"] for p in run["protocols"]}
        twice = seen & {p["name"] for p in other["protocols"]}
        if twice:
            raise SystemExit(f"{path}: protocol {sorted(twice)[0]!r} in two files")
        run["protocols"] += other["protocols"]
        run["probabilities"].update(other.get("probabilities", {}))
    found = {r["estimator"] for p in run["protocols"] for r in p["rows"]}
    if estimator not in found:
        raise SystemExit(f"{path}: no estimator {estimator!r}; it has {sorted(found)}")
    return path, run, estimator


def probability_key(protocol, row, estimator):
    """Key of a test map's stored probabilities in a run's ``probabilities``."""
    return f"{protocol}|{row['fold']}|{estimator}|{row['map']}"


def soft_vote(stored, key, n_nodes):
    """The mean of several runs' stored probabilities of one test map
    (``stored``: their ``{"classes", "proba"}`` entries under ``key``), and
    its classes; a clear error when the runs' classes or node counts differ
    from each other or from the map's ``n_nodes``."""
    classes = stored[0]["classes"]
    if any(s["classes"] != classes for s in stored):
        raise SystemExit(f"{key}: the runs' classes differ")
    proba = np.mean([np.asarray(s["proba"]) for s in stored], axis=0)
    if len(proba) != n_nodes:
        raise SystemExit(f"{key}: {len(proba)} stored nodes, the map has {n_nodes}")
    return proba, np.asarray(classes)


def rescored_row(row, scores, estimator):
    """A run's row with new scores; the trivial rates depend on the training
    labels only, so they stay the run's."""
    for trivial in ("majority", "stratified", "ceiling"):
        scores[trivial] = row[trivial]
    return {**row, **scores, "estimator": estimator}


def rescore_run(run, estimator, maps, relabel, name):
    """The run's rows of ``estimator``, re-scored under ``name`` with the
    labels ``relabel(protocol_name, row, stored)`` gives each test map
    (``stored``: its ``classes`` and ``proba``)."""
    protocols = []
    for protocol in run["protocols"]:
        rows = []
        for row in protocol["rows"]:
            if row["estimator"] != estimator:
                continue
            key = probability_key(protocol["name"], row, estimator)
            pred = relabel(protocol["name"], row, run["probabilities"][key])
            scores = score_map(maps[row["map"]].labels, pred, classes=row["classes"])
            rows.append(rescored_row(row, scores, name))
        protocols.append({"name": protocol["name"], "rows": rows})
    return {"protocols": protocols}


def summary_line(results, estimator):
    """Mean of the protocol means, and per protocol: mean % (worst %; maps
    above majority; majority %)."""
    cells, means = [], []
    for name, per in summarize_protocols(results).items():
        s = per.get(estimator)
        if not s:
            continue
        means.append(s["mean"])
        cells.append(
            f"{name} {100 * s['mean']:.1f} (worst {100 * s['worst']:.1f}; "
            f"{s['above_majority']}/{s['n_maps']}; majority "
            f"{100 * s['majority']:.1f})"
        )
    mean = 100 * float(np.mean(means)) if means else float("nan")
    return f"mean of protocols {mean:.1f} | " + " | ".join(cells)


def class_recall(run, label, estimator=None, protocol=None):
    """Recall of ``label`` over every test node of a run that has it (of one
    estimator's rows, or of every row; of one protocol's, or of all)."""
    hit = total = 0
    for p in run["protocols"]:
        if protocol is not None and p["name"] != protocol:
            continue
        for row in p["rows"]:
            if estimator is not None and row["estimator"] != estimator:
                continue
            classes = row["classes"]
            if label not in classes:
                continue
            i = classes.index(label)
            confusion = np.asarray(row["confusion"])
            hit += confusion[i, i]
            total += confusion[i].sum()
    return hit / total if total else float("nan")
