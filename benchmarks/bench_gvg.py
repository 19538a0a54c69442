"""Benchmark of the GVG extraction on a 100 m x 100 m office map at 0.05 m.

Run with ``python benchmarks/bench_gvg.py``. Builds an office-like map in the
script (a grid of 2.4 m corridors, rooms of 3-12 m along them with 1 m doors,
desks, one-cell specks), times :func:`sklearn_gvgplace.gvg.extract_gvg` (best
of 3, after one warm-up call that loads the compiled kernel), prints the node
and edge counts and the time of each stage, and compares the skeleton-to-graph
part with a reference that uses skan's own high-level API (``skan.Skeleton``,
``skan.summarize``, ``Skeleton.prune_paths`` and a Python loop over paths),
timed in the same process on the same skeleton. Target: <= 2 s.
"""

import argparse
import os
import time

import numpy as np
from scipy import ndimage

from sklearn_gvgplace.gvg._extract import _extract
from sklearn_gvgplace.gvg._skeleton_graph import (
    merge_junctions,
    prune_spurs,
    sample_nodes,
)

TARGET_S = 2.0
DESIGN_REFERENCE_S = 1.9  # DESIGN.md, measured on this kind of machine


def make_office_map(size_m=100.0, res=0.05, seed=0):
    """Occupied mask (True = obstacle) and label raster (1 room, 2 lab, 3 corridor)."""
    rng = np.random.default_rng(seed)
    n = int(round(size_m / res))
    occ = np.ones((n, n), dtype=bool)
    labels = np.zeros((n, n), dtype=np.int64)

    def c(m):
        return int(round(m / res))

    pitch, cw, wt = 20.0, 2.4, 0.15
    centres = np.arange(10.0, size_m, pitch)
    for cc in centres:
        occ[c(cc - cw / 2) : c(cc + cw / 2), c(0.2) : c(size_m - 0.2)] = False
        occ[c(0.2) : c(size_m - 0.2), c(cc - cw / 2) : c(cc + cw / 2)] = False
    labels[~occ] = 3
    bounds = np.r_[-cw / 2 + 0.05, centres, size_m + cw / 2 - 0.05]
    for i in range(len(bounds) - 1):
        y0, y1 = bounds[i] + cw / 2 + wt, bounds[i + 1] - cw / 2 - wt
        ymid = 0.5 * (y0 + y1)
        for j in range(len(bounds) - 1):
            x0, x1 = bounds[j] + cw / 2 + wt, bounds[j + 1] - cw / 2 - wt
            for top in (True, False):
                ra, rb = (y0, ymid - wt / 2) if top else (ymid + wt / 2, y1)
                on_corridor = (i > 0) if top else (i < len(bounds) - 2)
                x = x0
                while x < x1 - 2.0:
                    big = rng.random() < 0.2
                    w = rng.uniform(8.0, 12.0) if big else rng.uniform(3.0, 6.0)
                    xe = min(x + w, x1)
                    if x1 - xe < 2.5:
                        xe = x1
                    occ[c(ra) : c(rb), c(x) : c(xe)] = False
                    labels[c(ra) : c(rb), c(x) : c(xe)] = 2 if big else 1
                    dx = rng.uniform(x + 0.2, xe - 1.2)
                    if on_corridor:  # door onto the corridor
                        d0 = ra - wt - 0.05 if top else rb - 0.05
                    else:  # door through the middle wall
                        d0 = ymid - wt / 2 - 0.05
                    occ[c(d0) : c(d0 + wt + 0.1), c(dx) : c(dx + 1.0)] = False
                    for _ in range(rng.integers(0, 3)):  # desks
                        if xe - x > 2.6 and rb - ra > 2.6:
                            dy0 = rng.uniform(ra + 0.8, rb - 1.6)
                            dx0 = rng.uniform(x + 0.8, xe - 1.8)
                            occ[c(dy0) : c(dy0 + 0.7), c(dx0) : c(dx0 + 1.0)] = True
                    x = xe + wt
    occ[:3] = occ[-3:] = True
    occ[:, :3] = occ[:, -3:] = True
    occ |= rng.random((n, n)) < 0.0005  # one-cell specks
    labels[occ] = 0
    return occ, labels


def reference_graph(skel, res, spur_length=0.5, rounds=3, spacing=0.5):
    """Skeleton -> sampled graph with skan's high-level API and Python loops."""
    import skan

    sk = skan.Skeleton(skel, spacing=res)
    for _ in range(rounds):
        summ = skan.summarize(sk, separator="_")
        spurs = np.flatnonzero(
            (summ["branch_type"] == 1).to_numpy()
            & (summ["branch_distance"] < spur_length).to_numpy()
        )
        if spurs.size == 0:
            break
        sk = sk.prune_paths(spurs)
    n_nodes, n_edges = 0, 0
    for i in range(sk.n_paths):
        pts = sk.path_coordinates(i)
        steps = np.hypot(*np.diff(pts, axis=0).T) * res
        n_seg = max(1, int(round(steps.sum() / spacing)))
        n_nodes += n_seg - 1
        n_edges += n_seg
    return sk, n_nodes, n_edges


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=float, default=100.0, help="map side (m)")
    parser.add_argument("--resolution", type=float, default=0.05)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-reference", action="store_true")
    args = parser.parse_args()

    tic = time.perf_counter()
    occ, labels = make_office_map(args.size, args.resolution)
    print(
        f"map: {args.size:g} m x {args.size:g} m at {args.resolution} m = "
        f"{occ.shape[0]} x {occ.shape[1]} cells, {100 * (~occ).mean():.1f} % free "
        f"(built in {time.perf_counter() - tic:.2f} s)"
    )

    tic = time.perf_counter()
    _extract(occ, args.resolution, labels=labels)
    print(
        "first call (imports skan and scikit-image, loads the compiled kernel): "
        f"{time.perf_counter() - tic:.3f} s"
    )

    # Wall time is the figure; process CPU time is printed beside it because the
    # machine is shared (the pipeline is single-threaded, so on an idle machine
    # both agree, and under contention CPU time is the steadier of the two).
    best, best_cpu, best_timings, graph = np.inf, np.inf, None, None
    for _ in range(args.repeat):
        tic, cpu = time.perf_counter(), time.process_time()
        graph, timings = _extract(occ, args.resolution, labels=labels)
        elapsed = time.perf_counter() - tic
        best_cpu = min(best_cpu, time.process_time() - cpu)
        if elapsed < best:
            best, best_timings = elapsed, timings
    deg = np.bincount(graph.degree())
    codes, counts = np.unique(graph.labels, return_counts=True)
    label_counts = dict(zip(codes.tolist(), counts.tolist()))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"machine: {os.cpu_count()} cores, load average {load:.1f}; "
        f"extract_gvg CPU time best of {args.repeat}: {best_cpu:.3f} s"
    )
    print(
        f"extract_gvg: best of {args.repeat}: {best:.3f} s wall "
        f"(target <= {TARGET_S} s: {'met' if best <= TARGET_S else 'MISSED'}; "
        f"DESIGN.md reference {DESIGN_REFERENCE_S} s, ratio "
        f"{DESIGN_REFERENCE_S / best:.2f}x)"
    )
    print(
        f"graph: {graph.n_nodes} nodes, {graph.n_edges} edges, degree histogram "
        f"{deg.tolist()}, median edge {np.median(graph.edge_lengths()):.3f} m, "
        f"labels {label_counts}"
    )
    print("stages of the best run:")
    for stage, t in best_timings.items():
        print(f"  {stage:<22s} {t:7.3f} s  {100 * t / best:5.1f} %")
    graph_stages = ("pixel graph (skan)", "prune spurs", "merge junctions", "sample")
    ours = sum(t for s, t in best_timings.items() if s.startswith(graph_stages))
    print(f"  skeleton -> graph total {ours:.3f} s")

    if args.no_reference:
        return
    # The reference works on the same skeleton (same speck removal and
    # clearance core as extract_gvg).
    obst = occ.copy()
    comp, n_comp = ndimage.label(obst, structure=np.ones((3, 3), dtype=bool))
    speck = np.bincount(comp.ravel()) * args.resolution**2 < 0.01
    speck[0] = False
    obst &= ~speck[comp]
    free = np.pad(~obst, 1, constant_values=False)
    dist = ndimage.distance_transform_edt(free) * args.resolution
    from skimage.morphology import skeletonize

    skel = skeletonize(free & (dist >= 0.25))

    def ours_graph():
        from skan.csr import skeleton_to_csgraph

        adj, (r, c) = skeleton_to_csgraph(skel, spacing=args.resolution)
        coords, clear = np.column_stack([r, c]), dist[r, c]
        adj, coords, clear, _ = prune_spurs(adj, coords, clear, 0.5, 3)
        adj, coords, clear, _ = merge_junctions(
            adj, coords, clear, 0.2, args.resolution
        )
        return sample_nodes(adj, 0.5)

    tic = time.perf_counter()
    reference_graph(skel, args.resolution)
    cold = time.perf_counter() - tic
    ref_wall, ref_cpu = _best_of(lambda: reference_graph(skel, args.resolution), 3)
    our_wall, our_cpu = _best_of(ours_graph, 3)
    _, ref_nodes, ref_edges = reference_graph(skel, args.resolution)
    nodes, edges = ours_graph()
    print(
        "skeleton -> sampled graph on the same skeleton, best of 3 (wall / CPU):\n"
        f"  ours (skan pixel graph + vectorised prune/merge/sample): "
        f"{our_wall:.3f} / {our_cpu:.3f} s, {len(nodes)} nodes, {len(edges)} edges\n"
        f"  reference (skan.Skeleton + summarize + prune_paths + loop over "
        f"paths): {ref_wall:.3f} / {ref_cpu:.3f} s, ~{ref_nodes} interior "
        f"nodes, {ref_edges} edges; its first call {cold:.3f} s (numba JIT of "
        f"skan's path kernels, cache=False)"
    )
    print(
        f"  speed-up: {ref_wall / our_wall:.1f}x wall, {ref_cpu / our_cpu:.1f}x CPU, "
        f"{cold / our_wall:.1f}x against the reference's first call"
    )


def _best_of(func, repeat):
    wall, cpu = np.inf, np.inf
    for _ in range(repeat):
        tic, tcpu = time.perf_counter(), time.process_time()
        func()
        wall = min(wall, time.perf_counter() - tic)
        cpu = min(cpu, time.process_time() - tcpu)
    return wall, cpu


if __name__ == "__main__":
    main()
