"""Benchmark of the dataset cache: making 100 buildings against loading them.

Runs ``make_buildings(100, variety="realistic", scale=0.8, cache_dir=...)``
twice in the same process on an empty cache folder: the first run makes
every building and stores it (the first run of a user), the second loads
them all. Prints both times, their ratio (the target of issue 14: loading
at least 20 times faster than making), the size of the cache on disk, the
share of the first run spent writing the files, and checks that the loaded
buildings are the made ones bit for bit.

Usage::

    PYTHONPATH=. python benchmarks/bench_cache.py [--buildings 100] [--scale 0.8]
        [--n-jobs 1] [--cache-dir DIR]
"""

import argparse
import hashlib
import tempfile
import time
from pathlib import Path

from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.datasets._graph_npz import graph_to_npz_bytes


def _fingerprint(graphs):
    h = hashlib.sha256()
    for g in graphs:
        arrays = [g.positions, g.edges, g.headings, g.scans, g.beam_angles, g.labels]
        arrays += [g.grid.data, g.label_raster, *g.node_attrs.values()]
        for a in arrays:
            h.update(f"{a.dtype}{a.shape}".encode())
            h.update(a.tobytes())
    return h.hexdigest()


def _run(folder, args):
    start = time.perf_counter()
    graphs = make_buildings(
        args.buildings,
        variety="realistic",
        scale=args.scale,
        random_state=args.seed,
        n_jobs=args.n_jobs,
        cache_dir=folder,
    )
    return time.perf_counter() - start, graphs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--buildings", type=int, default=100)
    parser.add_argument("--scale", type=float, default=0.8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--n-jobs", type=int, default=1)
    parser.add_argument(
        "--cache-dir", help="an empty folder to use (default: a temporary one)"
    )
    args = parser.parse_args()
    print(
        f"make_buildings({args.buildings}, variety='realistic', scale={args.scale}, "
        f"random_state={args.seed}, n_jobs={args.n_jobs}, cache_dir=...)"
    )
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(args.cache_dir or tmp)
        if folder.exists() and any(folder.iterdir()):
            parser.error(f"{folder} is not empty; the first run must make everything")
        made_time, made = _run(folder, args)
        load_time, loaded = _run(folder, args)
        files = list(folder.glob("*.npz"))
        size = sum(f.stat().st_size for f in files)
        start = time.perf_counter()
        for g in loaded:
            graph_to_npz_bytes(g)
        encode_time = time.perf_counter() - start
        same = _fingerprint(made) == _fingerprint(loaded)

    nodes = sum(g.n_nodes for g in made)
    cells = sum(g.grid.data.size for g in made)
    print(f"buildings: {len(made)}, {nodes} nodes, {cells / 1e6:.1f} M grid cells")
    print(f"first run (make + store): {made_time:8.2f} s")
    print(f"  of which encoding the files (npz): {encode_time:.2f} s")
    print(f"second run (load):        {load_time:8.2f} s")
    print(f"ratio make / load:        {made_time / load_time:8.1f}x (target >= 20x)")
    print(f"cache on disk: {len(files)} files, {size / 1e6:.1f} MB")
    print(f"loaded buildings bit-identical to the made ones: {same}")


if __name__ == "__main__":
    main()
