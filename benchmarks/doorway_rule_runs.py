"""Score a doorway rule on top of the room vote, on a stored protocol run.

The shipped pipeline never predicts a doorway (ipa's class 4). With the
rooms of :func:`~sklearn_gvgplace.gvg.segment_rooms`, a doorway is where two
rooms meet through a narrow passage. This script votes each test map's
stored probabilities in its rooms (:func:`~sklearn_gvgplace.fusion.room_vote`,
as the default pipeline does), labels each room by the argmax of its
nodes' mean voted probabilities, and then calls a node a doorway when its
clearance (distance to the nearest obstacle, in the grid) is below
``--max-clearance`` and the cells within ``--reach`` of it belong to two or
more rooms of different labels. Maps whose label space has no doorway class
are left alone. It prints the protocol means with the doorway recall, and
the ipa maps one by one, without refitting anything: a measurement of the
idea, not a part of the package.

Run: ``python benchmarks/doorway_rule_runs.py RUN.json[:EST]
[--reach 0.5] [--max-clearance 0.7] [--doorway-class 4]``
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA, class_recall, load_run, rescore_run, summary_line

from sklearn_gvgplace.experiments import load_real_maps
from sklearn_gvgplace.fusion import room_vote
from sklearn_gvgplace.gvg import segment_rooms
from sklearn_gvgplace.gvg._extract import _clearance_map


def node_cells(graph, shape):
    rows, cols = graph.grid.world_to_cell(graph.positions)
    return np.clip(rows, 0, shape[0] - 1), np.clip(cols, 0, shape[1] - 1)


def with_doorways(
    codes, proba, node_room, rooms, cells, clearance, *, reach, max_clearance, door
):
    """``codes`` with the doorway rule applied: ``door`` for a node whose
    clearance is below ``max_clearance`` and within ``reach`` cells of which
    lie two rooms whose labels differ."""
    rows, cols = cells
    # Each room's label: the argmax of its nodes' mean voted probabilities.
    room_label = {
        room: int(np.argmax(proba[node_room == room].mean(axis=0)))
        for room in np.unique(node_room[node_room > 0])
    }
    out = codes.copy()
    for i in np.flatnonzero(clearance[rows, cols] < max_clearance):
        window = rooms[
            max(rows[i] - reach, 0) : rows[i] + reach + 1,
            max(cols[i] - reach, 0) : cols[i] + reach + 1,
        ]
        near = {room_label.get(int(r)) for r in np.unique(window[window > 0])}
        near.discard(None)
        if len(near) >= 2:
            out[i] = door
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--reach", type=float, default=0.5)
    parser.add_argument("--max-clearance", type=float, default=0.7)
    parser.add_argument("--doorway-class", type=int, default=4)
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    path, run, estimator = load_run(args.run)
    per_map = {}
    for name, g in maps.items():
        rooms = segment_rooms(g.grid)
        free = ~g.grid.obstacle_mask(unknown="occupied")
        cells = node_cells(g, rooms.shape)
        per_map[name] = (rooms, cells, _clearance_map(free, g.grid.resolution))

    def relabel(_, row, stored, doorways):
        rooms, cells, clearance = per_map[row["map"]]
        node_room = rooms[cells]
        classes = np.asarray(stored["classes"])
        proba = room_vote(stored["proba"], node_room - 1, weight=0.5, evidence=2.0)
        codes = proba.argmax(axis=1)
        if doorways and args.doorway_class in classes:
            resolution = maps[row["map"]].grid.resolution
            codes = with_doorways(
                codes,
                proba,
                node_room,
                rooms,
                cells,
                clearance,
                reach=int(np.ceil(args.reach / resolution)),
                max_clearance=args.max_clearance,
                door=int(np.flatnonzero(classes == args.doorway_class)[0]),
            )
        return classes[codes]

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
        print(f"{name}: doorway recall {recall:.1f} | " + summary_line(scored, name))
        for protocol in scored["protocols"]:
            if protocol["name"] != "ipa-lobo":
                continue
            for row in protocol["rows"]:
                print(f"  {row['map']:<16} {100 * row['accuracy']:.1f}")


if __name__ == "__main__":
    main()
