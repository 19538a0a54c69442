"""Score the doorway rule on top of the room vote, on a stored protocol run.

The networks never predict a doorway (ipa's class 4). The default pipeline
(``make_gvg_pipeline(doorway_class=4)``) makes doorways of the nodes in a
narrow passage where rooms of different labels meet
(:func:`~sklearn_gvgplace.gvg.node_doorways`,
:func:`~sklearn_gvgplace.fusion.doorway_rule`). This script applies the room
vote and the rule to each test map's stored probabilities, as the pipeline
does, without refitting anything, and prints the protocol means with the
doorway recall and precision, and the ipa maps one by one. Maps whose label
space has no doorway class are left alone. The rule's thresholds were
chosen on synthetic buildings (``doorway_rule_synthetic.py``).

Run: ``python benchmarks/doorway_rule_runs.py RUN.json[:EST]
[--reach 0.5] [--max-clearance 0.7] [--confidence 0.6] [--doorway-class 4]``;
the ECE is the expected calibration error of the voted (and ruled)
probabilities over every test node of the run.
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import (
    DEFAULT_DATA,
    class_recall,
    load_run,
    probability_key,
    rescore_run,
    summary_line,
)

from sklearn_gvgplace.experiments import calibration_summary, load_real_maps
from sklearn_gvgplace.fusion import doorway_rule, room_vote
from sklearn_gvgplace.gvg import node_doorways, node_rooms, segment_rooms


def doorway_precision(scored, doorway):
    """Share of the nodes called doorways that are doorways, over all rows."""
    called = right = 0
    for protocol in scored["protocols"]:
        for row in protocol["rows"]:
            if doorway not in row["classes"]:
                continue
            k = row["classes"].index(doorway)
            confusion = np.asarray(row["confusion"])
            called += int(confusion[:, k].sum())
            right += int(confusion[k, k])
    return right / max(called, 1)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--reach", type=float, default=0.5)
    parser.add_argument("--max-clearance", type=float, default=0.7)
    parser.add_argument("--confidence", type=float, default=0.6)
    parser.add_argument("--doorway-class", type=int, default=4)
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    path, run, estimator = load_run(args.run)
    per_map = {}
    for name, g in maps.items():
        rooms = segment_rooms(g.grid)
        doors = node_doorways(
            g, rooms, reach=args.reach, max_clearance=args.max_clearance
        )
        per_map[name] = (node_rooms(g, rooms) - 1, doors - 1)

    reliability = {"predictions": {}, "confidences": {}}

    def relabel(protocol, row, stored, doorways):
        node_room, door_rooms = per_map[row["map"]]
        classes = np.asarray(stored["classes"])
        proba = room_vote(stored["proba"], node_room, weight=0.5, evidence=2.0)
        if doorways and args.doorway_class in classes:
            proba = doorway_rule(
                proba,
                node_room,
                door_rooms,
                doorway=int(np.flatnonzero(classes == args.doorway_class)[0]),
                confidence=args.confidence,
            )
        labels = classes[proba.argmax(axis=1)]
        key = probability_key(protocol, row, str(doorways))
        reliability["predictions"][key] = labels
        reliability["confidences"][key] = proba.max(axis=1)
        return labels

    print(f"{path} ({estimator}): " + summary_line(run, estimator))
    for doorways in (False, True):
        name = "vote + doorway rule" if doorways else "vote"
        scored = rescore_run(
            run,
            estimator,
            maps,
            lambda p, r, s, d=doorways: relabel(p, r, s, d),
            name,
        )
        recall = 100 * class_recall(scored, args.doorway_class)
        precision = 100 * doorway_precision(scored, args.doorway_class)
        ece = 100 * calibration_summary(reliability, str(doorways), maps)["ece"]
        print(
            f"{name}: doorway recall {recall:.1f}, precision {precision:.1f}, "
            f"ECE {ece:.1f} | " + summary_line(scored, name)
        )
        for protocol in scored["protocols"]:
            if protocol["name"] != "ipa-lobo":
                continue
            for row in protocol["rows"]:
                print(f"  {row['map']:<16} {100 * row['accuracy']:.1f}")


if __name__ == "__main__":
    main()
