"""Benchmark of MultiLayerGVGTransformer on make_buildings().

Prints the transform time per node per layer (target <= 2 ms), the time for the
whole set with 3 layers (target < 30 s), the node counts per layer, the ratio
against a reference that allocates a fresh grid per node and calls the public
``integrate_scans`` / ``cast_rays`` functions (same results), and the peak
traced memory for growing numbers of buildings (it should grow linearly).

Run: ``python benchmarks/bench_multilayer.py [--n-jobs 2]``
"""

import argparse
import math
import time
import tracemalloc

import numpy as np

from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.multilayer import coarsen_graph, neighbor_lists
from sklearn_gvgplace.multilayer._virtual_scan import fuse_virtual_scans
from sklearn_gvgplace.raycast import cast_rays, integrate_scans


def reference_virtual_scans(positions, ranges, angles, centres, indptr, indices, res):
    """One new grid per node, built and cast with the public functions."""
    lo, hi = math.log(0.7 / 0.3), math.log(0.4 / 0.6)
    virtual_angles = 2 * np.pi * np.arange(360) / 360
    out = np.empty((len(centres), 360))
    for row, i in enumerate(centres):
        members = np.r_[indices[indptr[i] : indptr[i + 1]], i]
        hit = np.isfinite(ranges[members])
        ends = positions[members][:, None, :] + ranges[members][..., None] * np.stack(
            [np.cos(angles[members]), np.sin(angles[members])], axis=-1
        )
        pts = np.vstack([positions[members], ends[hit]])
        lo_xy = np.maximum(pts.min(axis=0), positions[i] - 30.0) - 2 * res
        hi_xy = np.minimum(pts.max(axis=0), positions[i] + 30.0) + 2 * res
        w, h = np.ceil((hi_xy - lo_xy) / res).astype(int)
        grid = np.zeros((h, w), dtype=np.float32)
        integrate_scans(
            grid,
            res,
            tuple(lo_xy),
            positions[members],
            angles[members],
            ranges[members],
            30.0,
            l_occ=lo,
            l_free=hi,
            l_min=math.log(0.12 / 0.88),
            l_max=math.log(0.97 / 0.03),
        )
        out[row] = cast_rays(
            grid > 0, res, tuple(lo_xy), positions[i : i + 1], virtual_angles, 30.0
        )[0]
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-jobs", type=int, default=2)
    args = parser.parse_args()

    graphs = make_buildings(random_state=0)
    X = NodeTable.from_graphs(graphs)
    trans = MultiLayerGVGTransformer(n_layers=3, n_jobs=args.n_jobs)
    trans.fit_transform(NodeTable.from_graphs([graphs[0].subgraph(np.arange(50))]))
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        layered = trans.fit_transform(X)
        best = min(best, time.perf_counter() - start)
    sizes = [layer.n_nodes for layer in layered.layers]
    fused = sum(sizes[1:])
    print(f"make_buildings(): {len(graphs)} maps, nodes per layer {sizes}")
    for g in graphs:
        one = trans.fit_transform(NodeTable.from_graphs([g]))
        print(f"  {g.name:24s} {[layer.n_nodes for layer in one.layers]}")
    print(
        f"whole set, 3 layers, n_jobs={args.n_jobs}: {best:.2f} s (target < 30 s); "
        f"{1e3 * best / fused:.2f} ms per fused node (layers 2-3; target <= 2 ms); "
        f"{1e3 * best / sum(sizes):.2f} ms per node per layer over all layers"
    )

    # Kernel against the per-node-allocation reference on one map's layer 2.
    g = graphs[1]
    n = g.n_nodes
    kept, _, _ = coarsen_graph(n, g.edges)
    indptr, indices = neighbor_lists(n, g.edges)
    ranges = np.where(g.scans <= 30.0, g.scans, np.inf)
    angles = g.headings[:, None] + g.beam_angles[None, :]
    centres = kept[:200]
    args_ = (g.positions, ranges, angles, centres, indptr, indices)
    fuse_virtual_scans(*args_, free_on_no_return=True)
    start = time.perf_counter()
    fast = fuse_virtual_scans(*args_, free_on_no_return=True)
    t_fast = time.perf_counter() - start
    reference_virtual_scans(*args_[:3], centres[:2], indptr, indices, 0.05)
    start = time.perf_counter()
    slow = reference_virtual_scans(*args_[:3], centres, indptr, indices, 0.05)
    t_slow = time.perf_counter() - start
    same = np.mean(
        np.isclose(fast, slow, atol=1e-9) | (np.isinf(fast) & np.isinf(slow))
    )
    print(
        f"fused scans of {centres.size} nodes: kernel {1e3 * t_fast / centres.size:.2f}"
        f" ms/node, reference (grid per node) {1e3 * t_slow / centres.size:.2f} "
        f"ms/node, ratio {t_slow / t_fast:.1f}x; identical beams {100 * same:.1f}%"
    )

    # Peak traced memory against the number of nodes.
    trans1 = MultiLayerGVGTransformer(n_layers=3, n_jobs=1)
    for k in (1, 2, 4, 6):
        Xk = NodeTable.from_graphs(graphs[:k])
        tracemalloc.start()
        trans1.fit_transform(Xk)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        print(
            f"  {k} maps, {len(Xk):5d} nodes: peak {peak / 2**20:6.1f} MiB "
            f"({peak / len(Xk) / 1024:.1f} KiB per node)"
        )


if __name__ == "__main__":
    main()
