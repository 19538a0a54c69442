"""The rooms where one stored run labels a class's nodes right and another wrong.

For one test map of one protocol: the nodes of ``--label`` that run A gets
right and run B gets wrong, grouped by the room they lie in (the default
pipeline's rooms: doors of 0.9 m, rooms of at most 20 m2), with each room's
area, its class-``--label`` nodes and where it lies among the rooms
(:func:`~sklearn_gvgplace.gvg.room_topology`: regions touched, betweenness,
its rank in the map), with every region kept and with the pockets under
``--min-area`` m2 merged into their neighbour. Then every room of the map
that holds a labelled node.

Run: ``python benchmarks/lost_nodes_rooms.py A.json B.json --protocol
cold-fr-sa --map Saarbrucken/seq2 --label 2 [--min-area 4]``
"""

import argparse
import json

import numpy as np
from _run_files import DEFAULT_DATA

from sklearn_gvgplace.experiments import load_real_maps
from sklearn_gvgplace.gvg import node_rooms, room_topology, segment_rooms


def predictions(path, protocol, name, estimator):
    with open(path) as fh:
        stored = json.load(fh)["predictions"]
    key = next(
        (
            k
            for k in stored
            if k.split("|")[0] == protocol and k.split("|")[2:] == [estimator, name]
        ),
        None,
    )
    if key is None:
        raise SystemExit(
            f"{path}: no predictions of {estimator!r} on {name!r} "
            f"in protocol {protocol!r}"
        )
    return np.asarray(stored[key])


def describe(room, area, topology):
    touched, betweenness, rank = topology[room - 1]
    return (
        f"{area[room]:5.1f} m2, touches {np.expm1(touched):2.0f}, betweenness "
        f"{betweenness:.2f}, rank {rank:.2f}"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_a")
    parser.add_argument("run_b")
    parser.add_argument("--protocol", required=True)
    parser.add_argument("--map", required=True)
    parser.add_argument("--label", type=int, required=True)
    parser.add_argument("--estimator", default="default")
    parser.add_argument("--min-area", type=float, default=4.0)
    parser.add_argument("--data-dir", default=DEFAULT_DATA)
    args = parser.parse_args()

    graph = load_real_maps(args.data_dir, ipa_classes="paper")[args.map]
    labels = np.asarray(graph.labels)
    a, b = (
        predictions(path, args.protocol, args.map, args.estimator)
        for path in (args.run_a, args.run_b)
    )
    if not a.size == b.size == labels.size:
        raise SystemExit(
            f"the runs hold {a.size} and {b.size} predictions for {args.map}, "
            f"which has {labels.size} nodes"
        )
    rooms = segment_rooms(graph.grid, door_width=0.9)
    area = np.bincount(rooms.ravel()) * graph.grid.resolution**2
    kept = room_topology(rooms)
    merged = room_topology(
        rooms, resolution=graph.grid.resolution, min_area=args.min_area
    )
    node_room = node_rooms(graph, rooms)
    of_label = labels == args.label
    print(
        f"{args.map}, {args.protocol}: class {args.label} recall "
        f"{np.mean(a[of_label] == args.label) * 100:.1f} % (A) against "
        f"{np.mean(b[of_label] == args.label) * 100:.1f} % (B)"
    )
    lost = of_label & (a == args.label) & (b != args.label)
    for room in np.unique(node_room[lost]).tolist():
        here = lost & (node_room == room)
        if room <= 0:
            print(f"  {here.sum()} nodes in no room")
            continue
        in_room = np.sum(of_label & (node_room == room))
        print(
            f"  room {room}: {here.sum()} of its {in_room} "
            f"class-{args.label} nodes lost, B says {np.bincount(b[here]).argmax()}; "
            f"{describe(room, area, kept)} | pockets merged: "
            f"{describe(room, area, merged)}"
        )
    print("every room with a labelled node (majority class, nodes):")
    for room in range(1, int(rooms.max()) + 1):
        here = (node_room == room) & (labels >= 0)
        if here.any():
            print(
                f"  room {room:3d}: class {np.bincount(labels[here]).argmax()}, "
                f"{here.sum():3d} nodes; {describe(room, area, kept)} | merged: "
                f"{describe(room, area, merged)}"
            )


if __name__ == "__main__":
    main()
