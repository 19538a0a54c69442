"""What the rooms' topology adds to the classifier of the rooms' shapes alone.

A cheap look before an end-to-end run: the room-shape classifier of
``ConfidenceTreeFuser(room_shape=...)`` (a standardised logistic regression,
each room counted by its labelled nodes) trained on the rooms of one draw of
the synthetic buildings, and every real map's nodes labelled by their room's
most likely class, with the rooms' shapes alone
(:func:`~sklearn_gvgplace.gvg.room_shapes`) and with their topology
(:func:`~sklearn_gvgplace.gvg.room_topology`) after them; then, as the
room vote weighs them (the argmax of ``log(q / prior)``), the shapes alone
and the shapes with the corridor voice of the topology
(``ConfidenceTreeFuser(room_topology=1)``). No network takes
part, so the figures say what the rooms' features can tell, not what the
pipeline gets. Every real map in the paper's classes (the ipa maps
converted by the 30 m2 rule); nodes in no room are left out; the majority
rate is that of the nodes scored.

    python benchmarks/room_topology_proxy.py --draws 0 1 2 3 4

``--by-class`` prints instead how the rooms of each class lie among the
others (how many they touch, how many touch one only: dead ends, and their
betweenness), on COLD, on ipa and on each draw (rooms by their nodes' labels);
with ``--maps NAME ...``, on those real maps one by one, room by room.
"""

import argparse
import time

import numpy as np
from _run_files import DEFAULT_DATA

from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
from sklearn_gvgplace.experiments import load_real_maps, make_synthetic_training_set
from sklearn_gvgplace.fusion._room_shape import (
    fit_room_shape_classifier,
    room_shape_log_likelihood,
)

# The corridors' label in the paper's classes.
CORRIDOR = 3


def room_table(graphs, min_area=0.0):
    """Shapes and topology of every room of ``graphs``, numbered across them,
    and each node's room (-1: none), label and map: the rooms the pipeline's
    transformer makes (door width 0.9 m, rooms of at most 20 m2; for the
    topology, regions under ``min_area`` m2 merged into a neighbour)."""
    table = NodeTable.from_graphs(graphs)
    gvg = MultiLayerGVGTransformer(
        room_door_width=0.9, room_topology=True, room_topology_min_area=min_area
    )
    rooms, _, shapes, topology = gvg._regions(table, n_jobs=1)
    return shapes, topology, rooms, np.asarray(table.labels), table.map_ids


def with_corridor_voice(
    score, classes, train_features, rooms, labels, features, weight=1.0
):
    """``score`` (log-ratios of the test rooms' classes) with the corridor
    voice added as the room vote adds it: the log-ratio of a corridor-or-not
    classifier of ``train_features`` (rooms of the labelled rows ``rooms``,
    ``labels``) on the corridor column, its complement on every other,
    ``weight`` times the shapes' (``room_topology / room_shape`` of the
    fuser)."""
    voice, prior, _ = fit_room_shape_classifier(
        train_features,
        rooms,
        (labels == CORRIDOR).astype(np.int64),
        2,
        weight="nodes",
    )
    said = room_shape_log_likelihood(
        voice, prior, features, np.arange(features.shape[0]), 2
    )
    corridor = classes == CORRIDOR
    score = score.copy()
    score[:, corridor] += weight * said[:, [1]]
    score[:, ~corridor] += weight * said[:, [0]]
    return score


def by_class(args):
    """How many rooms the rooms of each class touch, and their betweenness'
    rank, per group of maps."""
    real = load_real_maps(args.data_dir, ipa_classes="paper")
    if args.maps:
        groups = {name: [real[name]] for name in args.maps}
    else:
        groups = {
            "COLD": [g for name, g in real.items() if "/" in name],
            "ipa": [g for name, g in real.items() if "/" not in name],
        }
        for draw in args.draws:
            groups[f"synthetic draw {draw}"] = make_synthetic_training_set(
                random_state=draw, dead_ends=args.dead_ends
            )
    for name, graphs in groups.items():
        _, topology, rooms, labels, _ = room_table(graphs)
        cells = []
        for label in np.unique(labels[labels >= 0]):
            ids = np.unique(rooms[(rooms >= 0) & (labels == label)])
            touched = np.expm1(topology[ids, 0])
            cells.append(
                f"class {label}: {ids.size} rooms touch {np.median(touched):.0f} "
                f"(median; mean {touched.mean():.1f}; "
                f"{np.sum(np.round(touched) == 1)} touch one), betweenness rank "
                f"{topology[ids, 2].mean():.2f}"
            )
            if args.maps:
                cells[-1] += (
                    " [touch / rank per room: "
                    + ", ".join(
                        f"{k:.0f}/{r:.2f}" for k, r in zip(touched, topology[ids, 2])
                    )
                    + "]"
                )
        print(f"{name:18s} " + " | ".join(cells), flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", default=DEFAULT_DATA)
    parser.add_argument("--draws", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument(
        "--dead-ends",
        type=float,
        default=0.0,
        metavar="MEAN",
        help="make_buildings(dead_ends=): narrow dead-end corridors per "
        "synthetic building, on average (default 0, the recipe's)",
    )
    parser.add_argument(
        "--by-class",
        action="store_true",
        help="the topology of each class's rooms instead of the classifier",
    )
    parser.add_argument(
        "--maps",
        nargs="+",
        default=None,
        help="with --by-class: these real maps, one by one, every room listed",
    )
    args = parser.parse_args()
    if args.by_class:
        by_class(args)
        return

    start = time.perf_counter()
    real = load_real_maps(args.data_dir, ipa_classes="paper")
    names = list(real)
    r_shape, r_topo, r_room, r_label, r_map = room_table(list(real.values()))
    scored = (r_room >= 0) & (r_label >= 0)
    majority = [
        np.bincount(r_label[scored & (r_map == k)]).max()
        / np.sum(scored & (r_map == k))
        * 100
        for k in range(len(names))
    ]
    print(
        f"{len(names)} real maps, {r_shape.shape[0]} rooms "
        f"({time.perf_counter() - start:.1f} s)"
    )
    print("maps: " + ", ".join(names))
    print(
        f"{'majority rate':24s} mean {np.mean(majority):5.1f} | "
        + " ".join(f"{a:4.0f}" for a in majority)
    )
    results = {
        "shapes": [],
        "shapes + topology": [],
        "shapes, ratio": [],
        "shapes + corridor voice, ratio": [],
        "shapes + shape-topology voice": [],
    }
    all_rooms = np.arange(r_shape.shape[0])
    for draw in args.draws:
        synthetic = make_synthetic_training_set(
            random_state=draw, dead_ends=args.dead_ends
        )
        s_shape, s_topo, s_room, s_label, _ = room_table(synthetic)
        train = (s_room >= 0) & (s_label >= 0)
        classes = np.unique(s_label[train])
        codes = np.searchsorted(classes, s_label[train])
        room_classes = {}
        for joined in (False, True):
            X = np.hstack([s_shape, s_topo]) if joined else s_shape
            X_real = np.hstack([r_shape, r_topo]) if joined else r_shape
            classifier, _, _ = fit_room_shape_classifier(
                X, s_room[train], codes, classes.size, weight="nodes"
            )
            room_classes["shapes + topology" if joined else "shapes"] = classes[
                classifier.predict(X_real)
            ]
        # As the room vote weighs them: log(q / prior) of the shapes, plus
        # the corridor-or-not classifier of the topology on the corridor
        # column and its complement on every other.
        classifier, prior, _ = fit_room_shape_classifier(
            s_shape, s_room[train], codes, classes.size, weight="nodes"
        )
        ratio = room_shape_log_likelihood(
            classifier, prior, r_shape, all_rooms, classes.size
        )
        room_classes["shapes, ratio"] = classes[ratio.argmax(axis=1)]
        train_rooms, train_labels = s_room[train], s_label[train]
        voiced = with_corridor_voice(
            ratio, classes, s_topo, train_rooms, train_labels, r_topo
        )
        room_classes["shapes + corridor voice, ratio"] = classes[voiced.argmax(axis=1)]
        # The voice hearing the room's shape as well as its topology: a
        # cluttered lab's segments lie among many rooms like a corridor, but
        # are not long and narrow.
        voiced = with_corridor_voice(
            ratio,
            classes,
            np.hstack([s_shape, s_topo]),
            train_rooms,
            train_labels,
            np.hstack([r_shape, r_topo]),
        )
        room_classes["shapes + shape-topology voice"] = classes[voiced.argmax(axis=1)]
        for name, room_class in room_classes.items():
            accuracy = [
                np.mean(
                    room_class[r_room[scored & (r_map == k)]]
                    == r_label[scored & (r_map == k)]
                )
                * 100
                for k in range(len(names))
            ]
            results[name].append(np.mean(accuracy))
            above = sum(a > m for a, m in zip(accuracy, majority))
            node_class = room_class[r_room[scored]]
            recall = {
                label: np.mean(node_class[r_label[scored] == label] == label) * 100
                for label in (2, CORRIDOR)
            }
            print(
                f"draw {draw} {name:30s} mean {np.mean(accuracy):5.1f} "
                f"({above}/{len(names)} above majority; recall of class 2 "
                f"{recall[2]:3.0f}, of corridors {recall[CORRIDOR]:3.0f}) | "
                + " ".join(f"{a:4.0f}" for a in accuracy),
                flush=True,
            )
    print()
    for name, means in results.items():
        means = np.asarray(means)
        print(
            f"{name:30s}: mean over the draws {means.mean():5.1f} "
            f"(std {means.std():.1f}, worst {means.min():.1f}); "
            f"majority {np.mean(majority):.1f}"
        )


if __name__ == "__main__":
    main()
