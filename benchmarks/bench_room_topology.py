"""Time of :func:`~sklearn_gvgplace.gvg.room_topology` on the real maps, every
region kept against the pockets under 4 m2 merged (the default pipeline's).

The segmentation is made once per map and not timed; each call is timed
as the best of ``--repeats`` in this process, and the ratio merged / kept
printed beside it.

Run: ``python benchmarks/bench_room_topology.py [--data-dir ../shared/data]
[--min-area 4] [--repeats 5]``
"""

import argparse
import time
from functools import partial

from _run_files import DEFAULT_DATA

from sklearn_gvgplace.experiments import load_real_maps
from sklearn_gvgplace.gvg import room_topology, segment_rooms


def best_time(call, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        best = min(best, time.perf_counter() - start)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", default=DEFAULT_DATA)
    parser.add_argument("--min-area", type=float, default=4.0)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    for name, graph in load_real_maps(args.data_dir, ipa_classes="paper").items():
        rooms = segment_rooms(graph.grid, door_width=0.9)
        kept = best_time(partial(room_topology, rooms), args.repeats)
        merged = best_time(
            partial(
                room_topology,
                rooms,
                resolution=graph.grid.resolution,
                min_area=args.min_area,
            ),
            args.repeats,
        )
        print(
            f"{name:18s} {int(rooms.max()):4d} regions: kept {kept * 1000:6.1f} ms, "
            f"merged {merged * 1000:6.1f} ms (ratio {merged / kept:.2f})",
            flush=True,
        )


if __name__ == "__main__":
    main()
