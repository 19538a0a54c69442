"""How a stored run labels each annotated room of a COLD map, before and after
the room vote.

COLD's ``labels.json`` names every room it outlines (``2-CF-1`` is
Saarbruecken seq2's conference room, ``2-TR-1`` its terminal room,
``2-RL-1`` its robotics lab); the loader keeps the name of each node's
room in ``node_attrs["room"]``. For each test map of a stored
``bench_generalization.py`` run (and each protocol that tests it), this
prints per annotated room its labelled nodes, the share right before the
room vote (the mean of the stored layers, as ``before_vote_confusions.py``
reads them) and after it (the run's labels), and how many nodes the run
called each class. No refit.

    python benchmarks/labelled_room_recall.py RUN.json[:EST] ... \\
        [--maps Saarbrucken/seq2] [--protocols cold-fr-sa synthetic-real]
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA, load_run
from before_vote_confusions import labels_before_and_after

from sklearn_gvgplace.experiments import load_real_maps


def room_rows(graph, before, after):
    """``(room, n, % right before, % right after, {class: n called})`` per
    annotated room with labelled nodes."""
    labels = np.asarray(graph.labels)
    rooms = np.asarray(graph.node_attrs["room"]).astype(str)
    rows = []
    for room in np.unique(rooms[labels >= 0]):
        nodes = (rooms == room) & (labels >= 0)
        called = dict(zip(*np.unique(after[nodes], return_counts=True)))
        rows.append(
            (
                room,
                int(nodes.sum()),
                100 * float(np.mean(before[nodes] == labels[nodes])),
                100 * float(np.mean(after[nodes] == labels[nodes])),
                {int(c): int(n) for c, n in called.items()},
            )
        )
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--maps", nargs="+", default=["Saarbrucken/seq2"])
    parser.add_argument("--protocols", nargs="+", default=None)
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--seed", type=int, default=0, help="the runs' --seed")
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir, random_state=args.seed)
    unknown = [m for m in args.maps if m not in maps]
    if unknown:
        raise SystemExit(f"no such real map: {', '.join(unknown)}")
    for spec in args.runs:
        path, run, estimator = load_run(spec)
        stored = run["probabilities"]
        for protocol in run["protocols"]:
            if args.protocols and protocol["name"] not in args.protocols:
                continue
            for row in protocol["rows"]:
                if row["estimator"] != estimator or row["map"] not in args.maps:
                    continue
                graph = maps[row["map"]]
                if "room" not in graph.node_attrs:
                    raise SystemExit(f"{row['map']}: its nodes name no room")
                before, after = labels_before_and_after(
                    path, stored, protocol["name"], row, estimator, graph.n_nodes
                )
                print(f"\n{Path(path).name} {protocol['name']} {row['map']}")
                print("| room | nodes | right before the vote % | after % | called |")
                print("|:---|---:|---:|---:|:---|")
                for room, n, b, a, called in room_rows(graph, before, after):
                    calls = ", ".join(f"{c}: {k}" for c, k in sorted(called.items()))
                    print(f"| {room} | {n} | {b:.0f} | {a:.0f} | {calls} |")


if __name__ == "__main__":
    main()
