"""Tables in the paper's layout, and the experiment's figures."""

import re

import numpy as np

__all__ = ["format_tables", "save_figures"]


def _pct(value):
    return "n/a" if value is None or np.isnan(value) else f"{100 * value:.2f}"


def _table(title, header, rows):
    lines = [f"**{title}**", "", "| " + " | ".join(header) + " |"]
    lines.append("|" + "|".join([":---"] + ["---:"] * (len(header) - 1)) + "|")
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def format_tables(results):
    """Markdown tables of :func:`run_paper_protocol` results, as in the paper.

    Per training map: per-layer accuracy (%) without and with graph
    regularisation, then the fused results beside the baselines; a row per test
    map and an average row.

    Parameters
    ----------
    results : dict
        Output of :func:`run_paper_protocol`.

    Returns
    -------
    text : str
    """
    out = []
    for run in results["runs"]:
        keys = list(run["average"])
        lambdas = [k.split("=", 1)[1] for k in keys if k.startswith("fused lambda=")]
        layers = sorted(
            {k.split()[0] for k in keys if k.startswith("L") and " lambda=" in k},
            key=lambda s: int(s[1:]),
        )
        baselines = [k for k in keys if " lambda=" not in k]
        table_rows = run["rows"] + [{"map": "Average", **run["average"]}]
        for lam in lambdas:
            kind = "without" if float(lam) == 0 else "with"
            header = ["Map"] + [f"{layer}(%)" for layer in layers]
            rows = [
                [r["map"]] + [_pct(r[f"{layer} lambda={lam}"]) for layer in layers]
                for r in table_rows
            ]
            out.append(
                _table(
                    f"Multi-layer results trained on {run['train_map']} {kind} graph "
                    f"regularization (lambda = {lam})",
                    header,
                    rows,
                )
            )
        header = (
            ["Map"]
            + [f"Fusion lambda={lam} (%)" for lam in lambdas]
            + [f"{b} (%)" for b in baselines]
        )
        rows = [
            [r["map"]]
            + [_pct(r[f"fused lambda={lam}"]) for lam in lambdas]
            + [_pct(r[b]) for b in baselines]
            for r in table_rows
        ]
        out.append(
            _table(
                f"Fusion results trained on {run['train_map']} and the baselines",
                header,
                rows,
            )
        )
    return "\n".join(out)


def save_figures(results, graphs, out_dir, *, write, lam=None):
    """Write the experiment's figures; return their file names.

    ``write(path, figure)`` saves one figure (atomically, in the CLI). Figures:
    the layers of the first map's GVG (the paper's Figure 3), one node's fused
    scan (Figure 4), the fused labels of every test map with errors marked
    (Figure 7) and the confusion matrices of the fused results.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from sklearn.metrics import ConfusionMatrixDisplay

    from ..metrics import labeled_confusion_matrix
    from ..plotting import plot_fused_scan, plot_layers, plot_place_graph

    layered = results["layered"]
    names = []

    axes = plot_layers(layered, map_id=0, grid=graphs[0].grid)
    fig = axes[0].figure
    fig.suptitle(f"Hierarchical GVG of {graphs[0].name} (paper Figure 3)")
    names.append(write(out_dir / "fig3_layers.png", fig))
    plt.close(fig)

    if layered.n_layers > 1:
        layer = layered.layers[1]
        on_map0 = np.flatnonzero(layered.map_ids[layer.node_index] == 0)
        pick = on_map0[np.argsort(layer.completeness[on_map0])[on_map0.size // 2]]
        fig = plt.figure(figsize=(5, 5))
        ax = fig.add_subplot(projection="polar")
        plot_fused_scan(layered, 1, int(pick), ax=ax)
        names.append(write(out_dir / "fig4_fused_scan.png", fig))
        plt.close(fig)

    map_ids = np.asarray(results["map_ids"])
    y_true = np.asarray(results["labels"])
    for run in results["runs"]:
        lams = [k for k in run["predictions"] if k.startswith("fused lambda=")]
        key = lams[-1] if lam is None else f"fused lambda={lam:g}"
        pred = np.asarray(run["predictions"][key])
        test_maps = [r["map"] for r in run["rows"]]
        n = len(test_maps)
        cols = min(n, 3)
        rows = int(np.ceil(n / cols))
        fig, axes = plt.subplots(
            rows, cols, figsize=(6 * cols, 4.5 * rows), squeeze=False
        )
        for ax, name in zip(axes.ravel(), test_maps):
            m = results["maps"].index(name)
            g = graphs[m]
            p = pred[map_ids == m]
            errors = (g.labels != -1) & (p != g.labels)
            acc = next(r[key] for r in run["rows"] if r["map"] == name)
            plot_place_graph(
                g,
                ax,
                labels=p,
                errors=errors,
                node_size=4,
                title=f"{name}: {100 * acc:.1f}%",
                legend=ax is axes[0, 0],
            )
        for ax in axes.ravel()[n:]:
            ax.set_visible(False)
        fig.suptitle(
            f"Fused labels, trained on {run['train_map']} ({key}); "
            "crosses mark errors (paper Figure 7)"
        )
        fig.tight_layout()
        safe = re.sub(r"[^A-Za-z0-9]+", "_", run["train_map"]).strip("_")
        names.append(write(out_dir / f"fig7_fused_labels_train_{safe}.png", fig))
        plt.close(fig)

        train = [results["maps"].index(name) for name in run["train_maps"]]
        test = ~np.isin(map_ids, train)
        classes = np.unique(y_true[y_true != -1])
        cm = labeled_confusion_matrix(y_true[test], pred[test], labels=classes)
        fig, ax = plt.subplots(figsize=(4.5, 4))
        ConfusionMatrixDisplay(cm, display_labels=classes).plot(ax=ax, colorbar=False)
        ax.set_title(f"Fused, trained on {run['train_map']}")
        fig.tight_layout()
        names.append(write(out_dir / f"confusion_train_{safe}.png", fig))
        plt.close(fig)
    return names
