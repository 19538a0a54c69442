"""Benchmark of the synthetic office buildings.

Prints, for the buildings of ``make_buildings()`` (default arguments unless
given on the command line): the footprint, the grid size, the node, edge and
class counts, and the generation time, split into the floor plan (layout,
doors, rasterising, furniture, noise) and the whole call (GVG extraction and
scan simulation included). Then the floor-plan rasteriser against a naive
reference in the same process: a full-grid point-in-rectangle test per space
and per door, which must give the same free-space mask. Then the buildings of
``make_buildings(variety="realistic")`` (all eight styles, empty to packed
furniture, scanned-map artefacts, 0.025-0.1 m cells): their time per building,
serial and with ``n_jobs`` processes (which must give the same buildings).

Usage::

    python benchmarks/bench_synthetic.py [--n-buildings 6] [--scale 1.0]
        [--seed 0] [--png buildings.png] [--n-realistic 12] [--n-jobs 2]

``--png`` also writes a figure of the buildings with their labelled GVGs
(needs matplotlib).
"""

import argparse
import time

import numpy as np
from scipy import ndimage
from sklearn.utils import check_random_state

from sklearn_gvgplace.datasets import (
    BUILDING_STYLES,
    make_buildings,
    make_office_building,
)
from sklearn_gvgplace.datasets._synthetic._buildings import _SEED_MAX, _generate
from sklearn_gvgplace.datasets._synthetic._floorplan import rasterise


def reference_free(plan, margin):
    """Free space of a plan (spaces and doors, exterior wall), cell by cell.

    Every rectangle is tested against the centres of all cells of the grid
    (``O(n_shapes x n_cells)``), the way a straightforward rasteriser would.
    """
    ni, nj = plan.size
    h, w = nj + 2 * margin, ni + 2 * margin
    # Building cell coordinates of every array cell.
    jj, ii = np.mgrid[0:h, 0:w]
    i = ii - margin
    j = (h - 1 - jj) - margin

    def inside(rect):
        i0, j0, i1, j1 = rect
        return (i >= i0) & (i < i1) & (j >= j0) & (j < j1)

    free = np.zeros((h, w), dtype=bool)
    for s in plan.spaces:
        if not s.solid:
            free |= inside(s.interior())
    for d in plan.doors:
        free |= inside(d.rect())
    known = np.zeros((h, w), dtype=bool)
    for r in plan.footprint:
        known |= inside(r)
    # Cells farther than the exterior wall from the outside (Chebyshev).
    k = plan.exterior_wall
    outside_dist = ndimage.distance_transform_cdt(known, metric="chessboard")
    return free & (outside_dist > k)


def building_seeds(n, seed):
    """The per-building seeds ``make_buildings(n, random_state=seed)`` uses."""
    return check_random_state(seed).randint(_SEED_MAX, size=n).tolist()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-buildings", type=int, default=6)
    parser.add_argument("--scale", type=float, default=1.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--png", default=None)
    parser.add_argument(
        "--n-realistic",
        type=int,
        default=12,
        help="buildings of variety='realistic' to time (0 skips)",
    )
    parser.add_argument("--n-jobs", type=int, default=2)
    args = parser.parse_args(argv)

    # Warm-up: numba kernels of the ray caster load from their cache.
    make_office_building("corridor", scale=0.2, random_state=0)

    seeds = building_seeds(args.n_buildings, args.seed)
    header = (
        f"{'building':20s} {'footprint m':>13s} {'grid':>11s} {'nodes':>6s} "
        f"{'edges':>6s} {'class 1':>7s} {'class 2':>7s} {'class 3':>7s} "
        f"{'unlab.':>6s} {'plan s':>7s} {'total s':>7s}"
    )
    print(
        f"make_buildings({args.n_buildings}, scale={args.scale}, "
        f"random_state={args.seed})"
    )
    print(header)
    print("-" * len(header))
    graphs, total_time, plan_time = [], 0.0, 0.0
    for i, seed in enumerate(seeds):
        style = BUILDING_STYLES[i % len(BUILDING_STYLES)]
        name = f"office-{i}-{style}"
        t0 = time.perf_counter()
        g = make_office_building(style, scale=args.scale, random_state=seed, name=name)
        t_total = time.perf_counter() - t0
        # The floor plan alone, with the seed make_office_building draws.
        plan_seed = check_random_state(seed).randint(_SEED_MAX, size=2)[0]
        t0 = time.perf_counter()
        plan, grid, *_ = _generate(
            style,
            np.random.default_rng(plan_seed),
            scale=args.scale,
            resolution=0.05,
            clutter=1.0,
            noise=1.0,
        )
        t_plan = time.perf_counter() - t0
        counts = g.class_counts()
        xmin, xmax, ymin, ymax = g.grid.extent
        fp = f"{xmax - xmin - 2:.0f} x {ymax - ymin - 2:.0f}"
        shape = f"{g.grid.shape[0]}x{g.grid.shape[1]}"
        print(
            f"{name:20s} {fp:>13s} {shape:>11s} {g.n_nodes:6d} {g.n_edges:6d} "
            f"{counts.get(1, 0):7d} {counts.get(2, 0):7d} {counts.get(3, 0):7d} "
            f"{counts.get(-1, 0):6d} {t_plan:7.2f} {t_total:7.2f}"
        )
        graphs.append(g)
        total_time += t_total
        plan_time += t_plan
    n = sum(g.n_nodes for g in graphs)
    print("-" * len(header))
    print(
        f"total: {n} nodes, {total_time:.2f} s ({total_time / len(graphs):.2f} s "
        f"per building, of which {plan_time / len(graphs):.2f} s floor plan)"
    )

    # Rasteriser against the naive reference, on the first building's plan.
    plan_seed = check_random_state(seeds[0]).randint(_SEED_MAX, size=2)[0]
    plan, *_ = _generate(
        BUILDING_STYLES[0],
        np.random.default_rng(plan_seed),
        scale=args.scale,
        resolution=0.05,
        clutter=0.0,
        noise=0.0,
    )
    margin = 20
    reps = 5
    t0 = time.perf_counter()
    for _ in range(reps):
        fast = rasterise(plan, margin).free
    t_fast = (time.perf_counter() - t0) / reps
    t0 = time.perf_counter()
    ref = reference_free(plan, margin)
    t_ref = time.perf_counter() - t0
    same = np.array_equal(fast, ref)
    print(
        f"\nrasterising {len(plan.spaces)} spaces + {len(plan.doors)} doors on a "
        f"{fast.shape[0]}x{fast.shape[1]} grid: slicing {t_fast * 1e3:.1f} ms, "
        f"per-cell reference {t_ref * 1e3:.1f} ms, ratio {t_ref / t_fast:.1f}x, "
        f"identical: {same}"
    )

    if args.n_realistic > 0:
        _realistic(args)

    if args.png:
        _figure(graphs, args.png)
        print(f"wrote {args.png}")


def _realistic(args):
    """Time per building of ``make_buildings(variety="realistic")``."""
    from sklearn_gvgplace.datasets._synthetic._buildings import _plan_buildings

    n = args.n_realistic
    seeds = building_seeds(n, args.seed)
    jobs = _plan_buildings(n, seeds, "realistic", args.scale, {})
    print(
        f"\nmake_buildings({n}, variety='realistic', scale={args.scale}, "
        f"random_state={args.seed})"
    )
    header = (
        f"{'building':26s} {'res m':>6s} {'furn.':>5s} {'artef.':>6s} "
        f"{'grid':>11s} {'nodes':>6s} {'class 1':>7s} {'class 2':>7s} "
        f"{'class 3':>7s} {'s':>6s}"
    )
    print(header)
    print("-" * len(header))
    graphs, times = [], []
    for style, params in jobs:
        t0 = time.perf_counter()
        g = make_office_building(style, **params)
        times.append(time.perf_counter() - t0)
        graphs.append(g)
        counts = g.class_counts()
        art = np.mean(list(params["artefacts"].values()))
        shape = f"{g.grid.shape[0]}x{g.grid.shape[1]}"
        print(
            f"{g.name:26s} {params['resolution']:6.3f} {params['furniture']:5.2f} "
            f"{art:6.2f} {shape:>11s} {g.n_nodes:6d} {counts.get(1, 0):7d} "
            f"{counts.get(2, 0):7d} {counts.get(3, 0):7d} {times[-1]:6.2f}"
        )
    by_res = {}
    for (_, params), t in zip(jobs, times):
        by_res.setdefault(params["resolution"], []).append(t)
    print("-" * len(header))
    print(
        f"realistic variety: {sum(times):.2f} s serial, {np.mean(times):.2f} s per "
        f"building ("
        + ", ".join(
            f"{r:g} m: {np.mean(ts):.2f} s x {len(ts)}"
            for r, ts in sorted(by_res.items())
        )
        + ")"
    )
    t0 = time.perf_counter()
    same = make_buildings(
        n, variety="realistic", scale=args.scale, random_state=args.seed
    )
    t_serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    par = make_buildings(
        n,
        variety="realistic",
        scale=args.scale,
        random_state=args.seed,
        n_jobs=args.n_jobs,
    )
    t_par = time.perf_counter() - t0
    identical = all(
        np.array_equal(a.scans, b.scans)
        and np.array_equal(a.grid.data, b.grid.data)
        and np.array_equal(a.labels, b.labels)
        for a, b in zip(graphs, same)
    ) and all(
        np.array_equal(a.scans, b.scans) and np.array_equal(a.grid.data, b.grid.data)
        for a, b in zip(same, par)
    )
    print(
        f"make_buildings: serial {t_serial:.2f} s ({t_serial / n:.2f} s per "
        f"building), n_jobs={args.n_jobs} {t_par:.2f} s ({t_par / n:.2f} s per "
        f"building, process start-up included); identical: {identical}"
    )


def _figure(graphs, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {1: (0.75, 0.87, 1.0), 2: (1.0, 0.85, 0.65), 3: (0.8, 1.0, 0.8)}
    node_colours = {-1: "m", 1: "tab:blue", 2: "tab:orange", 3: "tab:green"}
    cols = 2
    rows = (len(graphs) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(8 * cols, 5 * rows), squeeze=False)
    for ax, g in zip(axes.ravel(), graphs):
        img = np.ones(g.grid.shape + (3,))
        for c, v in colours.items():
            img[g.label_raster == c] = v
        img[g.grid.occupied] = 0.0
        img[g.grid.unknown] = 0.6
        ax.imshow(img, extent=g.grid.extent, interpolation="nearest")
        p = g.positions
        seg = p[g.edges]
        ax.plot(seg[:, :, 0].T, seg[:, :, 1].T, "k-", lw=0.3)
        ax.scatter(
            p[:, 0], p[:, 1], s=2, c=[node_colours[v] for v in g.labels], zorder=3
        )
        ax.set_title(f"{g.name}: {g.n_nodes} nodes")
        ax.set_aspect("equal")
    for ax in axes.ravel()[len(graphs) :]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
