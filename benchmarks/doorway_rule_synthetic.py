"""Choose the doorway rule's two thresholds on synthetic buildings.

:func:`~sklearn_gvgplace.gvg.node_doorways` makes a node a doorway candidate
when an obstacle is closer than ``max_clearance`` and rooms meet within
``reach`` of it; :func:`~sklearn_gvgplace.fusion.doorway_rule` makes it a
doorway when those rooms have different labels. This script scores the
rule on synthetic buildings that took no part in any training (seeds of
their own, the recipe's variety and furniture, doorways drawn about 1 m
deep as the ipa label maps draw them), with each room labelled by the true
labels of its nodes: it measures the geometry of the rule, not a
classifier. It prints the doorway precision, recall and F1 of every pair of
thresholds; no real map takes part.

Run: ``python benchmarks/doorway_rule_synthetic.py [--n-buildings 12]
[--random-state 100] [--doorway-depth 1.0] [--n-jobs 2]``
"""

import argparse
import itertools

import numpy as np

from sklearn_gvgplace.experiments import make_synthetic_training_set, to_label_space
from sklearn_gvgplace.fusion import doorway_rule
from sklearn_gvgplace.gvg import node_doorways, node_rooms, segment_rooms

ROOM, CORRIDOR, DOORWAY = 1, 3, 4


def true_room_proba(labels):
    """One-hot room / corridor per node; a true doorway leans on neither,
    so that the doorways do not label the rooms they lie in."""
    proba = np.zeros((labels.size, 3))
    proba[labels == ROOM, 0] = 1
    proba[labels == CORRIDOR, 1] = 1
    proba[labels == DOORWAY, :2] = 0.5
    return proba


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-buildings", type=int, default=12)
    parser.add_argument("--random-state", type=int, default=100)
    parser.add_argument("--doorway-depth", type=float, default=1.0)
    parser.add_argument("--reach", type=float, nargs="+", default=[0.3, 0.5, 0.7, 1.0])
    parser.add_argument(
        "--max-clearance", type=float, nargs="+", default=[0.5, 0.6, 0.7, 0.8, 1.0]
    )
    parser.add_argument("--n-jobs", type=int, default=None)
    args = parser.parse_args(argv)
    graphs = [
        to_label_space(g, "mozos")
        for g in make_synthetic_training_set(
            args.n_buildings,
            random_state=args.random_state,
            doorway_depth=args.doorway_depth,
            n_jobs=args.n_jobs,
        )
    ]
    maps = []
    for g in graphs:
        rooms = segment_rooms(g.grid)
        labels = np.asarray(g.labels)
        maps.append((g, rooms, node_rooms(g, rooms) - 1, labels))
    n_doors = sum(int((m[3] == DOORWAY).sum()) for m in maps)
    n_nodes = sum(m[3].size for m in maps)
    print(
        f"{len(maps)} buildings, {n_nodes} nodes, {n_doors} doorways "
        f"({100 * n_doors / n_nodes:.1f} %), doorway depth {args.doorway_depth} m"
    )
    print(f"{'reach':>6} {'clearance':>9} {'precision':>9} {'recall':>6} {'F1':>5}")
    for reach, clearance in itertools.product(args.reach, args.max_clearance):
        hit = flagged = 0
        for g, rooms, room, labels in maps:
            door_rooms = node_doorways(g, rooms, reach=reach, max_clearance=clearance)
            proba = doorway_rule(
                true_room_proba(labels), room, door_rooms - 1, doorway=2
            )
            doors = proba.argmax(axis=1) == 2
            flagged += int(doors.sum())
            hit += int((doors & (labels == DOORWAY)).sum())
        precision = hit / max(flagged, 1)
        recall = hit / max(n_doors, 1)
        f1 = 2 * precision * recall / max(precision + recall, 1e-12)
        print(
            f"{reach:>6.1f} {clearance:>9.1f} {100 * precision:>9.1f} "
            f"{100 * recall:>6.1f} {100 * f1:>5.1f}"
        )


if __name__ == "__main__":
    main()
