"""Spaces for groups against offices, room by room, on the COLD maps.

Class 2 (spaces for groups) is the class the protocols get wrong most. This
script asks whether anything the pipeline reads tells Saarbruecken's labs
(class 2) from Freiburg's offices (class 1): it splits every COLD test map
of a stored protocol run into rooms as the default pipeline does
(:func:`~sklearn_gvgplace.gvg.segment_rooms`, doors of 0.9 m), and prints
for each room of at least ``--min-nodes`` labelled nodes its nodes' majority
class, its shape (area, width, elongation, largest clearance:
:func:`~sklearn_gvgplace.gvg.room_shapes`), the mean scan range of its
nodes (``room_shape_runs.room_scan_range``) and the run's mean class
probabilities over its nodes; then, per building and class, the range of
each. Give it a run made with ``--params '{"fuse__room_vote": 0,
"fuse__doorway_class": null}'`` to read the networks' own output, before the
room vote.

A map tested by two protocols (COLD, and synthetic -> real) is listed
under each.

Run: ``python benchmarks/class2_rooms.py RUN.json[:EST] [--min-nodes 5]
[--protocols cold-fr-sa cold-sa-fr]``
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA, load_run, probability_key
from room_shape_runs import regions

from sklearn_gvgplace.experiments import load_real_maps
from sklearn_gvgplace.gvg import ROOM_SHAPE_FEATURES

COLUMNS = {name: i for i, name in enumerate(ROOM_SHAPE_FEATURES)}


def room_rows(run, estimator, maps, min_nodes, protocols=None):
    """One dict per room of the COLD test maps of ``run`` (of ``protocols``
    only, unless None)."""
    rows, segmented = [], {}
    for protocol in run["protocols"]:
        if protocols is not None and protocol["name"] not in protocols:
            continue
        for row in protocol["rows"]:
            if row["estimator"] != estimator or "/" not in row["map"]:
                continue
            stored = run["probabilities"][
                probability_key(protocol["name"], row, estimator)
            ]
            classes = np.asarray(stored["classes"])
            proba = np.asarray(stored["proba"], dtype=np.float64)
            graph = maps[row["map"]]
            # A map tested by two protocols is segmented once.
            if row["map"] not in segmented:
                segmented[row["map"]] = regions([graph], with_scan=True)
            rooms, _, shapes = segmented[row["map"]]
            labels = np.asarray(graph.labels)
            for room in np.unique(rooms[rooms >= 0]):
                nodes = (rooms == room) & (labels >= 0)
                if nodes.sum() < min_nodes:
                    continue
                shape = shapes[room]
                rows.append(
                    {
                        "protocol": protocol["name"],
                        "map": row["map"],
                        "building": row["map"].split("/")[0],
                        "nodes": int(nodes.sum()),
                        "label": int(np.bincount(labels[nodes]).argmax()),
                        "area": float(np.exp(shape[COLUMNS["log_area"]])),
                        "width": float(np.exp(shape[COLUMNS["log_width"]])),
                        "elongation": float(np.exp(shape[COLUMNS["log_elongation"]])),
                        "clearance": float(shape[COLUMNS["max_clearance"]]),
                        # regions(with_scan=True) appends the log mean range.
                        "scan": float(np.exp(shape[len(ROOM_SHAPE_FEATURES)])),
                        "proba": dict(zip(classes.tolist(), proba[nodes].mean(axis=0))),
                    }
                )
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--min-nodes", type=int, default=5)
    parser.add_argument("--protocols", nargs="+", default=None)
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    path, run, estimator = load_run(args.run)
    maps = load_real_maps(args.data_dir)
    rows = room_rows(run, estimator, maps, args.min_nodes, args.protocols)
    if not rows:
        raise SystemExit(f"{path}: no COLD test map with stored probabilities")
    print(f"{path} ({estimator}): rooms of >= {args.min_nodes} labelled nodes")
    print(
        f"{'protocol':14s} {'map':18s} {'nodes':>5s} {'class':>5s} "
        f"{'area m2':>8s} {'width':>6s} {'elong':>6s} {'clear':>6s} {'scan':>5s}"
        "   p(1)  p(2)  p(3)"
    )
    for r in sorted(
        rows, key=lambda r: (r["protocol"], r["label"], r["building"], r["area"])
    ):
        p = " ".join(f"{r['proba'].get(c, 0.0):5.2f}" for c in (1, 2, 3))
        print(
            f"{r['protocol']:14s} {r['map']:18s} {r['nodes']:5d} {r['label']:5d} "
            f"{r['area']:8.1f} {r['width']:6.2f} {r['elongation']:6.2f} "
            f"{r['clearance']:6.2f} {r['scan']:5.2f}   {p}"
        )
    print(
        "\nper protocol, building and class: rooms, nodes, area m2, p(2), "
        "mean scan range m (median over the rooms)"
    )
    for key in sorted({(r["protocol"], r["building"], r["label"]) for r in rows}):
        sel = [r for r in rows if (r["protocol"], r["building"], r["label"]) == key]
        area = [r["area"] for r in sel]
        p2 = [r["proba"].get(2, 0.0) for r in sel]
        scan = [r["scan"] for r in sel]
        print(
            f"  {key[0]:14s} {key[1]:12s} class {key[2]}: {len(sel):2d} rooms, "
            f"{sum(r['nodes'] for r in sel):4d} nodes, area {min(area):5.1f}-"
            f"{max(area):5.1f}, p(2) {min(p2):.2f}-{max(p2):.2f}, scan "
            f"{min(scan):.2f}-{max(scan):.2f} ({np.median(scan):.2f})"
        )


if __name__ == "__main__":
    main()
