"""How small a region must be to count, for the rooms' topology, as part of
its neighbour: ``MultiLayerGVGTransformer(room_topology_min_area=...)``.

A cheap look before end-to-end runs, room by room as in
``room_topology_proxy.py``: the room-shape classifier of the room vote and
the corridor voice of the topology (``log(q / prior)`` of each, summed, the
argmax taken as the room's class) trained on the rooms of synthetic draws
0-2, with the topology computed after merging the regions smaller than each
candidate area. The choice is made on synthetic buildings only: tested on
the rooms of draws 5 and 6, which no candidate trained on. The real maps
(13, the ipa ones in the paper's classes) are printed after, to see
whether the choice carries over, not to make it. No network takes part.

    python benchmarks/room_topology_min_area.py --areas 0 2 4 6 8
    python benchmarks/room_topology_min_area.py --areas 4 --voice-weights 0 0.5 1 2

(the second: how much the corridor voice should weigh against the shapes,
on the same rooms).

Prints, per candidate, node accuracy of the rooms' classes, how often
"corridor or not" is right, and (real maps) the mean over maps, the worst
map and the recall of class 2.
"""

import argparse
import time

import numpy as np
from _run_files import DEFAULT_DATA
from room_topology_proxy import CORRIDOR, room_table, with_corridor_voice

from sklearn_gvgplace.experiments import load_real_maps, make_synthetic_training_set
from sklearn_gvgplace.fusion._room_shape import (
    fit_room_shape_classifier,
    room_shape_log_likelihood,
)


def room_classes(train, test, voice_weight=1.0):
    """The class of every test room from the shapes and the corridor voice
    fitted on the training rooms."""
    s_shape, s_topo, s_room, s_label = train[:4]
    t_shape, t_topo = test[:2]
    labelled = (s_room >= 0) & (s_label >= 0)
    classes = np.unique(s_label[labelled])
    codes = np.searchsorted(classes, s_label[labelled])
    shapes, prior, _ = fit_room_shape_classifier(
        s_shape, s_room[labelled], codes, classes.size, weight="nodes"
    )
    score = room_shape_log_likelihood(
        shapes, prior, t_shape, np.arange(t_shape.shape[0]), classes.size
    )
    score = with_corridor_voice(
        score,
        classes,
        s_topo,
        s_room[labelled],
        s_label[labelled],
        t_topo,
        weight=voice_weight,
    )
    return classes[score.argmax(axis=1)]


def node_scores(room_class, test):
    _, _, rooms, labels, maps = test
    scored = (rooms >= 0) & (labels >= 0)
    predicted, truth = room_class[rooms[scored]], labels[scored]
    per_map = [
        np.mean(predicted[maps[scored] == k] == truth[maps[scored] == k]) * 100
        for k in np.unique(maps[scored])
    ]
    majority = [
        np.bincount(truth[maps[scored] == k]).max() / np.sum(maps[scored] == k) * 100
        for k in np.unique(maps[scored])
    ]
    return {
        "majority": np.bincount(truth).max() / truth.size * 100,
        "corridor majority": max(np.mean(truth == CORRIDOR), np.mean(truth != CORRIDOR))
        * 100,
        "map majority": np.mean(majority),
        "accuracy": np.mean(predicted == truth) * 100,
        "corridor or not": np.mean((predicted == CORRIDOR) == (truth == CORRIDOR))
        * 100,
        "maps": per_map,
        "class 2": np.mean(predicted[truth == 2] == 2) * 100
        if np.any(truth == 2)
        else np.nan,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", default=DEFAULT_DATA)
    parser.add_argument("--areas", type=float, nargs="+", default=[0, 2, 4, 6, 8])
    parser.add_argument(
        "--voice-weights",
        type=float,
        nargs="+",
        default=[1.0],
        help="the corridor voice's weight against the shapes' (the pipeline's "
        "room_topology / room_shape: 0.5 / 0.5 = 1)",
    )
    parser.add_argument("--train-draws", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--test-draws", type=int, nargs="+", default=[5, 6])
    args = parser.parse_args()
    start = time.perf_counter()
    train_graphs = {
        d: make_synthetic_training_set(random_state=d) for d in args.train_draws
    }
    test_graphs = [
        g for d in args.test_draws for g in make_synthetic_training_set(random_state=d)
    ]
    real = list(load_real_maps(args.data_dir, ipa_classes="paper").values())
    print(
        f"train draws {args.train_draws}, synthetic test draws {args.test_draws} "
        f"({len(test_graphs)} buildings), {len(real)} real maps "
        f"({time.perf_counter() - start:.0f} s)",
        flush=True,
    )
    majority_printed = False
    for area in args.areas:
        synthetic_test, real_test = (
            room_table(test_graphs, area),
            room_table(real, area),
        )
        trains = [room_table(graphs, area) for graphs in train_graphs.values()]
        for weight in args.voice_weights:
            synthetic = [
                node_scores(room_classes(t, synthetic_test, weight), synthetic_test)
                for t in trains
            ]
            on_real = [
                node_scores(room_classes(t, real_test, weight), real_test)
                for t in trains
            ]
            if not majority_printed:
                print(
                    "majority-class rate: synthetic test "
                    f"{synthetic[0]['majority']:5.1f} (corridor or not "
                    f"{synthetic[0]['corridor majority']:5.1f}) | real maps, mean "
                    f"over maps {on_real[0]['map majority']:5.1f} (corridor or "
                    f"not, all nodes {on_real[0]['corridor majority']:5.1f})",
                    flush=True,
                )
                majority_printed = True
            print(summary(area, weight, synthetic, on_real, start), flush=True)


def summary(area, weight, synthetic, on_real, start):
    """One candidate's line: synthetic test rooms, then the real maps."""
    mean = {
        key: np.mean([s[key] for s in synthetic])
        for key in ("accuracy", "corridor or not")
    }
    map_means = [np.mean(s["maps"]) for s in on_real]
    worst = min(min(s["maps"]) for s in on_real)
    corridor = np.mean([s["corridor or not"] for s in on_real])
    class_2 = np.mean([s["class 2"] for s in on_real])
    return (
        f"min_area {area:4.1f} m2, voice x{weight:3.1f} | synthetic test: "
        f"accuracy {mean['accuracy']:5.1f}, corridor or not "
        f"{mean['corridor or not']:5.1f} | real maps: mean "
        f"{np.mean(map_means):5.1f} (worst map {worst:4.1f}), corridor or "
        f"not {corridor:5.1f}, class-2 recall {class_2:4.1f} "
        f"({time.perf_counter() - start:.0f} s)"
    )


if __name__ == "__main__":
    main()
