"""How wide the corridors are, on the real maps and in the synthetic training set.

Prints, for every real map of ../shared/data and every synthetic building of
the default training recipe, the quartiles of its nodes' clearance (distance
in metres to the nearest obstacle or unknown cell, as ``segment_rooms`` sees
the grid) per class. With ``--run RUN.json[:EST]`` it also prints, for each
test map of that stored protocol run, how its corridor nodes were labelled
(the run's confusion matrices).

    python benchmarks/corridor_clearance.py [--run RUN.json[:EST]]
        [--corridor-width-range LOW HIGH]
"""

import argparse

import numpy as np
from _run_files import DEFAULT_DATA, load_run

from sklearn_gvgplace.experiments import (
    load_real_maps,
    make_synthetic_training_set,
    to_label_space,
)
from sklearn_gvgplace.gvg._rooms import _clearance

CORRIDOR = 3  # the corridor class of both label spaces


def node_clearance(graph):
    """Clearance in metres at each node of a map."""
    _, clearance = _clearance(graph.grid)
    rows, cols = graph.grid.world_to_cell(np.asarray(graph.positions))
    # The clearance map carries one ring of padding.
    return clearance[np.asarray(rows) + 1, np.asarray(cols) + 1]


def quartiles(graph):
    clearance, labels = node_clearance(graph), np.asarray(graph.labels)
    return {
        int(c): np.percentile(clearance[labels == c], [25, 50, 75]).round(2).tolist()
        for c in np.unique(labels[labels >= 0])
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", default=None, help="RUN.json[:ESTIMATOR]")
    parser.add_argument(
        "--corridor-width-range",
        type=float,
        nargs=2,
        default=None,
        metavar=("LOW", "HIGH"),
        help="the synthetic buildings' corridor_width_range (default: the recipe's)",
    )
    parser.add_argument("--data-dir", default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    kwargs = {}
    if args.corridor_width_range is not None:
        kwargs["corridor_width_range"] = tuple(args.corridor_width_range)
    print("clearance of the nodes, m (quartiles per class)")
    synthetic = make_synthetic_training_set(**kwargs)
    for g in synthetic:
        print(f"  {g.name}: {quartiles(to_label_space(g, 'mozos'))}")
    for name, g in load_real_maps(args.data_dir).items():
        print(f"  {name}: {quartiles(g)}")
    if args.run is None:
        return
    path, run, estimator = load_run(args.run)
    print(f"corridor nodes of each test map in {path} ({estimator}): labelled as")
    for protocol in run["protocols"]:
        for row in protocol["rows"]:
            classes = list(row["classes"])
            if row["estimator"] != estimator or CORRIDOR not in classes:
                continue
            counts = row["confusion"][classes.index(CORRIDOR)]
            if sum(counts):
                labelled = dict(zip(classes, counts))
                print(f"  {protocol['name']} {row['map']}: {labelled}")


if __name__ == "__main__":
    main()
