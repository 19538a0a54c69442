"""Why layer 3 gains little over layer 1: its labels are spread down to nodes
in other places. Measured on stored protocol runs, without refit.

A layer-3 network labels the layer-3 nodes from scans fused over several
metres; every layer-1 node then takes the label of its layer-3 ancestor
(:meth:`~sklearn_gvgplace.multilayer.LayeredGraph.spread_down`). Where the
ancestor lies in another place (across a door, the corridor beside an
office), even a perfect layer-3 network gives that node a wrong label. This
script splits each test map's labelled nodes by that and prints, per
protocol and for layers 2 and 3 against layer 1:

* the layer's *spread ceiling*: the accuracy of a perfect network at the
  layer's own nodes, spread down (the share of nodes whose ancestor has
  their label);
* the layer's and layer 1's accuracy on the nodes whose ancestor has their
  label ("same place") and on the others ("across"), and how many of the
  layer's errors are across;
* the mean distance from a node to its ancestor, in metres.

Then, per test map, how much the layers differ at all: each layer's nodes
as a share of layer 1's, the mean completeness of each layer, and how far
layer 3's input moves from layer 2's (mean absolute difference of the
virtual ranges a layer-1 node gets from its two ancestors, as a share of
the mean range). ``--fusion-radius`` rebuilds the layers with another
receptive field (``MultiLayerGVGTransformer(fusion_radius=)``), to read a
run made with one.

The maps' layers are rebuilt with the default pipeline's transformer (they
depend on the map only); the predictions are the run's ``default L1`` /
``L2`` / ``L3`` rows, each layer's networks before the fusion.

Run: ``python benchmarks/layer_spread_runs.py RUN.json [RUN.json ...]``
(runs of ``bench_generalization.py --estimators default``; several runs are
printed one after the other, then their mean).
"""

import argparse
import json
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA

from sklearn_gvgplace import NodeTable, make_gvg_pipeline
from sklearn_gvgplace.experiments import load_real_maps

LAYERS = (1, 2)  # layer indices (0 is layer 1) compared against layer 1


def layer_splits(layered, graph):
    """Per compared layer: (ancestor has the node's label, distance to the
    ancestor in m) for the labelled nodes of one map."""
    y = np.asarray(graph.labels)
    known = y >= 0
    positions = np.asarray(graph.positions, dtype=np.float64)
    splits = {}
    for layer in LAYERS:
        ancestor = layered.layers[layer].node_index[layered.ancestors(layer)]
        same = y[ancestor] == y
        distance = np.linalg.norm(positions[ancestor] - positions, axis=1)
        splits[layer] = (same[known], distance[known])
    return known, splits


def share(mask, of=None):
    of = np.ones_like(mask) if of is None else of
    return float(mask[of].mean()) if of.any() else float("nan")


def map_rows(run, maps, layered):
    """One dict per (protocol, test map) with the split accuracies."""
    rows, cache = [], {}
    for protocol in run["protocols"]:
        for row in protocol["rows"]:
            if row["estimator"] != "default L1":
                continue
            name = row["map"]
            if name not in cache:
                cache[name] = layer_splits(layered[name], maps[name])
            known, splits = cache[name]
            y = np.asarray(maps[name].labels)[known]
            key = f"{protocol['name']}|{row['fold']}|default L%d|{name}"
            pred = {
                k: np.asarray(run["predictions"][key % k])[known] for k in (1, 2, 3)
            }
            right = {k: pred[k] == y for k in pred}
            out = {"protocol": protocol["name"], "map": name, "n": int(y.size)}
            out["L1"] = share(right[1])
            for layer in LAYERS:
                k = layer + 1
                same, distance = splits[layer]
                wrong = ~right[k]
                out[f"L{k}"] = share(right[k])
                out[f"L{k} ceiling"] = share(same)
                out[f"L{k} same"] = share(right[k], same)
                out[f"L1 same{k}"] = share(right[1], same)
                out[f"L{k} across"] = share(right[k], ~same)
                out[f"L1 across{k}"] = share(right[1], ~same)
                out[f"L{k} errors across"] = share(~same, wrong)
                out[f"L{k} distance"] = float(distance.mean())
            rows.append(out)
    return rows


COLUMNS = [
    ("L1", "L1"),
    ("L3", "L3"),
    ("L3 ceiling", "L3 ceiling"),
    ("L3 same", "L3 same place"),
    ("L1 same3", "L1 same place"),
    ("L3 across", "L3 across"),
    ("L1 across3", "L1 across"),
    ("L3 errors across", "L3 errors across"),
    ("L2", "L2"),
    ("L2 ceiling", "L2 ceiling"),
    ("L2 same", "L2 same place"),
    ("L1 same2", "L1 same place (L2)"),
]


def protocol_table(rows):
    """Per protocol the mean over its test maps (each map counts once, as in
    the protocol tables), and the mean of the protocols."""
    names = list(dict.fromkeys(r["protocol"] for r in rows))
    means = {}
    for name in names:
        mine = [r for r in rows if r["protocol"] == name]
        means[name] = {
            key: float(np.nanmean([r[key] for r in mine]))
            for key in mine[0]
            if key not in ("protocol", "map", "n")
        }
        means[name]["maps"] = len(mine)
    means["mean"] = {
        key: float(np.mean([means[n][key] for n in names])) for key in means[names[0]]
    }
    return means


def layer_differences(layered):
    """Per map: nodes of layers 2 and 3 as a share of layer 1's, each layer's
    mean completeness, and the change of the input from layer 2 to 3."""
    print(
        "\n| map | nodes L2 / L3 (% of L1) | mean completeness L1 / L2 / L3 "
        "| input change L2 -> L3 (% of the mean range) |"
    )
    print("|:---|---:|---:|---:|")
    for name, lg in layered.items():
        n1 = lg.layers[0].n_nodes
        nodes = " / ".join(f"{100 * lg.layers[k].n_nodes / n1:.0f}" for k in (1, 2))
        q = " / ".join(f"{lg.completeness(k).mean():.2f}" for k in range(3))
        f2, f3 = (lg.features(k)[lg.ancestors(k)] for k in (1, 2))
        change = np.abs(f3 - f2).mean() / np.abs(f2).mean()
        print(f"| {name} | {nodes} | {q} | {100 * change:.1f} |")


def print_table(title, means, distance):
    print(f"\n{title}")
    print("| protocol | " + " | ".join(label for _, label in COLUMNS) + " |")
    print("|:---|" + "---:|" * len(COLUMNS))
    for name, m in means.items():
        cells = [f"{100 * m[key]:.1f}" for key, _ in COLUMNS]
        print(f"| {name} | " + " | ".join(cells) + " |")
    print(
        "mean distance to the ancestor (m): "
        + ", ".join(f"L{k + 1} {distance[k]:.2f}" for k in LAYERS)
    )


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--fusion-radius", type=float, nargs="+", default=None)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    transformer = make_gvg_pipeline().steps[0][1]
    if args.fusion_radius:
        radius = args.fusion_radius
        transformer.set_params(fusion_radius=radius[0] if len(radius) == 1 else radius)
    layered = {
        name: transformer.fit_transform(NodeTable.from_graphs([g]))
        for name, g in maps.items()
    }
    tables = []
    for path in args.runs:
        run = json.loads(path.read_text())
        rows = map_rows(run, maps, layered)
        means = protocol_table(rows)
        distance = {
            layer: float(np.mean([r[f"L{layer + 1} distance"] for r in rows]))
            for layer in LAYERS
        }
        print_table(f"{path} (%; mean over each protocol's test maps)", means, distance)
        tables.append(means)
    if len(tables) > 1:
        mean = {
            name: {
                key: float(np.mean([t[name][key] for t in tables]))
                for key in tables[0][name]
            }
            for name in tables[0]
        }
        print_table(f"mean of the {len(tables)} runs", mean, distance)
    first = tables[0]["mean"] if len(tables) == 1 else mean["mean"]
    print(
        f"\nOn the mean of the protocols: L3 - L1 = "
        f"{100 * (first['L3'] - first['L1']):+.2f} points on all nodes, "
        f"{100 * (first['L3 same'] - first['L1 same3']):+.2f} on the nodes whose "
        f"layer-3 ancestor has their label, "
        f"{100 * (first['L3 across'] - first['L1 across3']):+.2f} on the others "
        f"({100 * (1 - first['L3 ceiling']):.1f} % of the nodes)."
    )
    layer_differences(layered)


if __name__ == "__main__":
    main()
