"""Score the room vote over a protocol run's fused probabilities, map by map.

A run of ``bench_generalization.py`` stores every test node's class
probabilities. This script splits each test map into rooms
(:func:`~sklearn_gvgplace.gvg.segment_rooms`), mixes each node's
probabilities with those its room pools
(:func:`~sklearn_gvgplace.fusion.room_vote`, what
``ConfidenceTreeFuser(room_vote=w, room_evidence=k)`` does after the fusion)
and scores the argmax as the protocols score a model, beside the run's own
scores and the majority-class rate, with the expected calibration error of
the voted probabilities, for every door width, largest room area, weight and
evidence asked (``--plain-mean``: also the plain mean of the room's
probabilities, the ablation). It answers, without refitting, whether one
label per room helps on buildings never seen in training.

Run: ``python benchmarks/room_vote_runs.py RUN.json[:EST] [RUN2.json[:EST] ...]
[--door-widths 0.9] [--max-room-areas 20] [--weights 0.3 0.5 0.7]
[--evidence 2] [--plain-mean] [--json OUT.json]``
"""

import argparse
import itertools
import json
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
from sklearn_gvgplace.fusion import room_vote
from sklearn_gvgplace.gvg import node_rooms


def plain_mean_vote(proba, rooms, weight):
    """The ablation: each row mixed with the plain mean of its room's rows."""
    proba = np.asarray(proba, dtype=np.float64)
    voted = proba.copy()
    for room in np.unique(rooms[rooms >= 0]):
        rows = rooms == room
        voted[rows] = (1 - weight) * proba[rows] + weight * proba[rows].mean(axis=0)
    return voted


def vote_run(run, estimator, maps, rooms, weight, evidence, name):
    """The run's rows of ``estimator`` re-scored after the room vote, under
    ``name``, and the expected calibration error of the voted probabilities."""
    # The voted labels and confidences, as calibration_summary reads them.
    reliability = {"predictions": {}, "confidences": {}}

    def relabel(protocol, row, stored):
        # Nodes outside every room (0) keep their own probabilities.
        room = rooms[row["map"]] - 1
        if evidence is None:
            mixed = plain_mean_vote(stored["proba"], room, weight)
        else:
            mixed = room_vote(stored["proba"], room, weight=weight, evidence=evidence)
        labels = np.asarray(stored["classes"])[mixed.argmax(axis=1)]
        key = probability_key(protocol, row, name)
        reliability["predictions"][key] = labels
        reliability["confidences"][key] = mixed.max(axis=1)
        return labels

    voted = rescore_run(run, estimator, maps, relabel, name)
    return voted, calibration_summary(reliability, name, maps)["ece"]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--door-widths", type=float, nargs="+", default=[0.9])
    parser.add_argument("--max-room-areas", type=float, nargs="+", default=[20.0])
    parser.add_argument("--weights", type=float, nargs="+", default=[0.3, 0.5, 0.7])
    parser.add_argument("--evidence", type=float, nargs="+", default=[2.0])
    parser.add_argument(
        "--plain-mean",
        action="store_true",
        help="also the plain mean of the room's probabilities (the ablation)",
    )
    parser.add_argument(
        "--json",
        type=Path,
        help="write the re-scored rows (one run, one setting) under the run's "
        "estimator name, as bench_generalization.py writes them",
    )
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    settings = [args.door_widths, args.max_room_areas, args.weights, args.evidence]
    if args.json and (
        len(args.runs) > 1 or args.plain_mean or any(len(v) > 1 for v in settings)
    ):
        parser.error("--json takes one run and one value of each setting")
    maps = load_real_maps(args.data_dir)
    runs = [load_run(spec) for spec in args.runs]
    for path, run, estimator in runs:
        print(f"{path} ({estimator}): " + summary_line(run, estimator))

    for door, area in itertools.product(args.door_widths, args.max_room_areas):
        rooms = {
            name: node_rooms(g, door_width=door, max_room_area=area)
            for name, g in maps.items()
        }
        print(f"door_width={door:g} m, max_room_area={area:g} m^2")
        pools = [*args.evidence, *([None] if args.plain_mean else [])]
        for weight, evidence, (path, run, estimator) in itertools.product(
            args.weights, pools, runs
        ):
            pool = "mean" if evidence is None else f"k={evidence:g}"
            name = f"w={weight:g} {pool}"
            voted, ece = vote_run(run, estimator, maps, rooms, weight, evidence, name)
            print(
                f"  {name:<11} {Path(path).name}: class-2 recall "
                f"{100 * class_recall(voted, 2):.1f} | ECE {100 * ece:.1f}% | "
                + summary_line(voted, name)
            )
    if args.json:
        for protocol in voted["protocols"]:
            for row in protocol["rows"]:
                row["estimator"] = estimator
        args.json.write_text(json.dumps(voted, indent=1) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
