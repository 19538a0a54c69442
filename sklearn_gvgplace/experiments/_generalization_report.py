"""Summaries, tables and figures of the cross-building protocols' results."""

from pathlib import Path

import numpy as np

from ..metrics import reliability_bins
from ..utils import labeled_mask

__all__ = [
    "calibration_summary",
    "format_protocol_tables",
    "save_worst_map_figures",
    "summarize_protocols",
]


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
        keep = labeled_mask(y)
        conf.append(np.asarray(c)[keep])
        correct.append(p[keep] == y[keep])
    if not conf:
        raise ValueError(f"calibration_summary: no confidences of {estimator!r}.")
    return reliability_bins(
        np.concatenate(correct), np.concatenate(conf), n_bins=n_bins
    )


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
    estimator's recall per class; then the first estimator's confusion matrix
    of every test map.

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
        # From the confusion matrices (rows: true classes), which survive a
        # round trip through results.json, where the recall's keys turn to str.
        hits, totals = {}, {}
        for r in rows:
            for k, c in enumerate(r["classes"]):
                key = (r["estimator"], c)
                hits[key] = hits.get(key, 0) + r["confusion"][k][k]
                totals[key] = totals.get(key, 0) + sum(r["confusion"][k])
        classes = sorted({c for (_, c), n in totals.items() if n})
        lines.append(
            "| Estimator | " + " | ".join(f"class {c}" for c in classes) + " |"
        )
        lines.append("|:---|" + "---:|" * len(classes))
        for e in ests:
            cells = [
                _pct(hits[e, c] / totals[e, c] if totals.get((e, c)) else np.nan)
                for c in classes
            ]
            lines.append(f"| {e} | " + " | ".join(cells) + " |")
        lines += _confusion_lines([r for r in rows if r["estimator"] == ests[0]])
        out.append("\n".join(lines) + "\n")
    return "\n".join(out)


def _confusion_lines(rows):
    """One estimator's confusion matrix of every test map, as one table."""
    classes = sorted({c for r in rows for c in r["classes"]})
    lines = [
        "",
        f"Confusion matrix of {rows[0]['estimator']} per test map (nodes; rows: "
        "the true class, columns: the predicted one):",
        "",
        "| Test map | true class | "
        + " | ".join(f"predicted {c}" for c in classes)
        + " |",
        "|:---|---:|" + "---:|" * len(classes),
    ]
    for r in rows:
        for i, true in enumerate(r["classes"]):
            counts = dict(zip(r["classes"], r["confusion"][i]))
            if sum(counts.values()) == 0:
                continue  # a class the map lacks, which was predicted on it
            cells = [str(counts.get(c, 0)) for c in classes]
            lines.append(f"| {r['map']} | {true} | " + " | ".join(cells) + " |")
    return lines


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
        errors = labeled_mask(graph.labels) & (pred != graph.labels)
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
