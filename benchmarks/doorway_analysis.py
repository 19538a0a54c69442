"""Doorways: how the ipa label maps draw them, and what stored runs make of them.

Prints, for the ipa label maps of ../shared/data: the depth and width of their
doorway regions (connected components of value 179 of at least 20 px; depth =
the shorter side) and the share of each map's nodes that are doorways, and the
clearance-minimum rule (a node whose clearance is at most every 2-hop
neighbour's and below 0.6 m) against the doorway labels; the share of
doorway nodes in the default synthetic training buildings with the wall gaps
and with a 1 m doorway zone (``--synthetic``). Then, for each
``bench_generalization.py`` run given, per protocol: the expected calibration
error of the fused probabilities and the mean doorway probability on doorway
nodes and on the others.

Run: ``python benchmarks/doorway_analysis.py [--synthetic] [RUN.json[:EST] ...]``
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA, load_run, probability_key
from PIL import Image
from scipy import ndimage

from sklearn_gvgplace.experiments import load_real_maps, make_synthetic_training_set
from sklearn_gvgplace.metrics import expected_calibration_error

DOORWAY, MIN_AREA, RESOLUTION = 179, 20, 0.05


def label_map_doorways(ipa_dir):
    for path in sorted(Path(ipa_dir).glob("training_*.png")):
        image = np.asarray(Image.open(path))
        image = image[..., 0] if image.ndim == 3 else image
        parts, n = ndimage.label(image == DOORWAY)
        boxes = ndimage.find_objects(parts)
        area = ndimage.sum(image == DOORWAY, parts, range(1, n + 1))
        sides = np.array(
            [[b[0].stop - b[0].start, b[1].stop - b[1].start] for b in boxes]
        )
        sides = sides[area >= MIN_AREA] * RESOLUTION
        print(
            f"{path.name}: {len(sides)} doorway regions, depth median "
            f"{np.median(sides.min(axis=1)):.2f} m, width median "
            f"{np.median(sides.max(axis=1)):.2f} m"
        )


def clearance_minima(graph, max_clearance=0.6):
    """Nodes whose clearance is at most every 2-hop neighbour's, below a bound."""
    clearance = np.min(np.where(np.isfinite(graph.scans), graph.scans, np.inf), axis=1)
    neighbours = [set() for _ in range(graph.n_nodes)]
    for a, b in graph.edges:
        neighbours[a].add(b)
        neighbours[b].add(a)
    out = np.zeros(graph.n_nodes, dtype=bool)
    for i in range(graph.n_nodes):
        hood = set(neighbours[i]).union(*(neighbours[j] for j in neighbours[i]))
        hood.discard(i)
        if hood and clearance[i] < max_clearance:
            out[i] = clearance[i] <= min(clearance[j] for j in hood)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="*")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--synthetic", action="store_true")
    args = parser.parse_args(argv)
    label_map_doorways(args.data_dir / "ipa")
    if args.synthetic:
        for depth in (None, 1.0):
            graphs = make_synthetic_training_set(doorway_depth=depth)
            door = np.concatenate(
                [g.node_attrs["category"] == "doorway" for g in graphs]
            )
            print(
                f"synthetic training buildings, doorway_depth={depth}: "
                f"{100 * door.mean():.1f} % of {door.size} nodes are doorways"
            )
    maps = load_real_maps(args.data_dir)
    for name, g in maps.items():
        door = np.asarray(g.labels) == 4
        if not door.any():
            continue
        found = clearance_minima(g)
        print(
            f"{name}: {door.sum()} of {g.n_nodes} nodes doorways "
            f"({100 * door.mean():.1f} %); clearance minima {found.sum()}, "
            f"of them doorways {(found & door).sum()}"
        )
    for spec in args.runs:
        path, run, est = load_run(spec)
        for protocol in run["protocols"]:
            ys, probas = [], []
            for row in protocol["rows"]:
                if row["estimator"] != est:
                    continue
                stored = run["probabilities"][
                    probability_key(protocol["name"], row, est)
                ]
                stored_proba = np.asarray(stored["proba"])
                proba = np.zeros((len(stored_proba), 4))
                proba[:, np.asarray(stored["classes"]) - 1] = stored_proba
                ys.append(np.asarray(maps[row["map"]].labels))
                probas.append(proba)
            y, proba = np.concatenate(ys), np.concatenate(probas)
            ece = expected_calibration_error(y, proba, labels=[1, 2, 3, 4])
            line = f"{path} {protocol['name']}: calibration error {100 * ece:.1f} %"
            door = y == 4
            if door.any():
                line += (
                    f"; doorway probability {proba[door, 3].mean():.2f} on doorway "
                    f"nodes, {proba[~door & (y > 0), 3].mean():.2f} on the others"
                )
            print(line)


if __name__ == "__main__":
    main()
