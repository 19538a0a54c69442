"""Benchmark: the whole method on one big floor, 50 to 300 m a side at 0.05 m.

Run with ``PYTHONPATH=. python benchmarks/bench_big_map.py`` (default sides
50 100 200 300 m; ``--sides 50 100`` for fewer). Each side runs in its own
subprocess, so that its peak resident memory (``ru_maxrss``) is its own; a
watchdog in the parent stops a run whose resident memory passes
``--limit-gb`` (default 10).

The floor is built here from public pieces: office buildings of
:func:`sklearn_gvgplace.datasets.make_office_building` (a pool of different
styles and seeds, flipped at random) packed in rows on a free campus, 4 m of
walkway between them, each joined to the walkway by a 1.2 m opening cut from
its left edge to the first corridor cell. The walkways are labelled corridor.
Then, per stage, the wall time and the peak resident memory so far:

1. ``extract_gvg`` (with the label raster), and the time of its sub-stages;
2. ``simulate_scans`` at the nodes (180 beams, 30 m);
3. ``MultiLayerGVGTransformer`` of the pretrained pipeline (3 layers,
   ``--n-jobs`` threads, default 1);
4. ``predict`` of its ``ConfidenceTreeFuser``.

It prints cells, nodes, the time of each stage, the peak RSS so far and the
RSS after it, the baseline (imports, the loaded model, a warm-up run on one
building), the peak of ``extract_gvg`` per cell above the floor it is given,
the resident memory the layers keep per node, and the share of the labelled
nodes the pretrained model gets right (a sanity check, not a score: the campus
is synthetic). Timings are wall times on a shared machine.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import threading
import time

import numpy as np

RES = 0.05
WALKWAY_M = 4.0
DOOR_M = 1.2
POOL_STYLES = ("corridor", "loop", "open_lab", "double_loaded", "ring", "L", "T")
TARGET_GB = 8.0


def _peak_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _rss_mb():
    import psutil

    return psutil.Process().memory_info().rss / 2**20


def _building_pool(seed, size=14):
    """Obstacle masks and label rasters (int8) of a few different buildings."""
    from sklearn_gvgplace.datasets import make_office_building

    pool = []
    for k in range(size):
        style = POOL_STYLES[k % len(POOL_STYLES)]
        # Half and full size: small ones fill the gaps between large ones.
        scale = 0.5 if k % 2 else 1.0
        g = make_office_building(style, scale=scale, random_state=seed + k)
        occupied = g.grid.obstacle_mask("occupied")
        labels = np.asarray(g.label_raster, dtype=np.int8)
        pool.append((occupied, labels))
    return pool


def _open_left_door(occupied, labels, door):
    """Cut an opening of ``door`` rows from the left edge to the first corridor.

    Looks for ``door`` consecutive rows whose first free cell from the left
    is a corridor cell and frees those rows up to it. Returns whether it found
    one.
    """
    free = ~occupied
    has_free = free.any(axis=1)
    first = np.argmax(free, axis=1)
    ok = has_free & (labels[np.arange(labels.shape[0]), first] == 3)
    run = np.convolve(ok.astype(int), np.ones(door, dtype=int), mode="valid")
    starts = np.flatnonzero(run == door)
    if starts.size == 0:
        return False
    r0 = starts[starts.size // 2]
    for r in range(r0, r0 + door):
        occupied[r, : first[r]] = False
        labels[r, : first[r]] = 3
    return True


def make_campus_floor(side_m, seed=0):
    """Obstacle mask (True = obstacle) and int8 label raster of a square floor."""
    rng = np.random.default_rng(seed)
    n = int(round(side_m / RES))
    gap = int(round(WALKWAY_M / RES))
    door = int(round(DOOR_M / RES))
    occupied = np.zeros((n, n), dtype=bool)
    labels = np.full((n, n), 3, dtype=np.int8)  # walkways: corridor
    occupied[:3] = occupied[-3:] = True  # the campus fence
    occupied[:, :3] = occupied[:, -3:] = True
    pool = _building_pool(seed)
    n_buildings = n_joined = 0
    top = gap
    while True:
        x = gap
        row_height = 0
        while True:
            # The first building, in a random order, that still fits the row.
            for k in rng.permutation(len(pool)):
                h, w = pool[k][0].shape
                if top + h <= n - gap and x + w <= n - gap:
                    break
            else:
                break
            occ, lab = pool[k]
            if rng.random() < 0.5:
                occ, lab = occ[::-1], lab[::-1]
            occ, lab = occ.copy(), lab.copy()
            n_joined += _open_left_door(occ, lab, door)
            occupied[top : top + h, x : x + w] = occ
            labels[top : top + h, x : x + w] = lab
            n_buildings += 1
            row_height = max(row_height, h)
            x += w + gap
        if row_height == 0:
            break
        top += row_height + gap
    labels[occupied] = 0
    return occupied, labels, n_buildings, n_joined


def run_one(side_m, seed, n_jobs):
    """Every stage on one floor; a dict of figures."""
    # The subpackages are imported before the model is loaded: the model
    # file's allowlist only knows classes of modules imported already.
    import sklearn_gvgplace.fusion  # noqa: F401
    import sklearn_gvgplace.multilayer  # noqa: F401
    import sklearn_gvgplace.neural_network  # noqa: F401
    from sklearn_gvgplace import NodeTable
    from sklearn_gvgplace.gvg._extract import _extract
    from sklearn_gvgplace.pretrained import load_pretrained
    from sklearn_gvgplace.raycast import simulate_scans

    model = load_pretrained()
    model.set_params(gvg__n_jobs=n_jobs)
    out = {"side_m": side_m, "n_jobs": n_jobs, "stages": {}, "gvg_stages": {}}
    # Warm the compiled kernels on one building, so no stage pays compilation.
    occ, lab = _building_pool(seed, size=1)[0]
    g = simulate_scans(_extract(occ, RES, labels=lab)[0], random_state=0)
    model.predict(NodeTable.from_graphs([g]))
    del occ, lab, g
    out["baseline_mb"] = _peak_mb()
    out["baseline_rss_mb"] = _rss_mb()

    def stage(title, fn, *args, **kwargs):
        tic = time.perf_counter()
        result = fn(*args, **kwargs)
        out["stages"][title] = (time.perf_counter() - tic, _peak_mb(), _rss_mb())
        return result

    occ, lab, n_buildings, n_joined = stage(
        "build floor", make_campus_floor, side_m, seed
    )
    out.update(cells=int(occ.size), buildings=n_buildings, joined=n_joined)
    graph, gvg_times = stage(
        "extract_gvg", _extract, occ, RES, labels=lab, name="campus"
    )
    out["gvg_stages"] = gvg_times
    del occ, lab
    graph = stage("simulate_scans", simulate_scans, graph, random_state=0)
    out.update(nodes=graph.n_nodes, edges=int(graph.edges.shape[0]))
    table = NodeTable.from_graphs([graph])
    layered = stage("layers", model.named_steps["gvg"].transform, table)
    pred = stage("predict", model.named_steps["fuse"].predict, layered)
    labelled = graph.labels > 0
    out["agreement"] = float(np.mean(pred[labelled] == graph.labels[labelled]))
    return out


def _watch(proc, limit_mb, state):
    import psutil

    p = psutil.Process(proc.pid)
    while proc.poll() is None:
        try:
            rss = p.memory_info().rss / 2**20
        except psutil.NoSuchProcess:
            return
        if rss > limit_mb:
            state["killed"] = rss
            proc.kill()
            return
        time.sleep(0.2)


def _print_run(r):
    base = r["baseline_mb"]
    stages = r["stages"]
    peak = max(mb for _, mb, _ in stages.values())
    gvg_peak = stages["extract_gvg"][1] - stages["build floor"][2]
    layers_kept = stages["layers"][2] - stages["simulate_scans"][2]
    print(
        f"\n== {r['side_m']:.0f} m x {r['side_m']:.0f} m: {r['cells'] / 1e6:.1f} M "
        f"cells, n_jobs={r['n_jobs']}, {r['buildings']} buildings "
        f"({r['joined']} joined to the walkways), {r['nodes']} nodes, "
        f"{r['edges']} edges"
    )
    print(
        f"   {'stage':<16}{'time (s)':>10}{'peak RSS so far (MB)':>22}{'RSS after':>11}"
    )
    for name, (t, mb, rss) in stages.items():
        print(f"   {name:<16}{t:>10.2f}{mb:>22.0f}{rss:>11.0f}")
    slow = sorted(r["gvg_stages"].items(), key=lambda kv: -kv[1])[:4]
    print("   extract_gvg sub-stages: " + ", ".join(f"{k} {v:.2f} s" for k, v in slow))
    print(
        f"   baseline (imports, model, warm-up) {base:.0f} MB, peak {peak:.0f} MB; "
        f"extract_gvg peaks {gvg_peak * 2**20 / r['cells']:.1f} B/cell above the "
        f"floor it gets; the layers keep {layers_kept * 2**10 / r['nodes']:.1f} "
        f"KiB/node; the pretrained labels agree on {100 * r['agreement']:.1f} % "
        "of the labelled nodes"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sides", type=float, nargs="+", default=[50, 100, 200, 300])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--limit-gb", type=float, default=10.0)
    parser.add_argument(
        "--n-jobs", type=int, default=1, help="threads of the layers (one map)"
    )
    parser.add_argument("--one", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(run_one(args.one, args.seed, args.n_jobs)))
        return

    rows = []
    for side in args.sides:
        cmd = [sys.executable, __file__, "--one", str(side)]
        cmd += ["--seed", str(args.seed), "--n-jobs", str(args.n_jobs)]
        env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
        tic = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, env=env)
        state = {}
        watchdog = threading.Thread(
            target=_watch, args=(proc, args.limit_gb * 1024, state), daemon=True
        )
        watchdog.start()
        stdout, _ = proc.communicate()
        watchdog.join()
        if "killed" in state:
            print(f"\n== {side:.0f} m: stopped at {state['killed']:.0f} MB RSS")
            break
        if proc.returncode != 0:
            print(f"\n== {side:.0f} m: failed (exit code {proc.returncode})")
            break
        r = json.loads(stdout.strip().splitlines()[-1])
        r["wall_s"] = time.perf_counter() - tic
        _print_run(r)
        rows.append(r)

    if not rows:
        return
    stages = list(rows[0]["stages"])
    print("\nside (m) | M cells | nodes | " + " | ".join(stages) + " | peak RSS (GB)")
    for r in rows:
        peak = max(mb for _, mb, _ in r["stages"].values()) / 1024
        times = " | ".join(f"{r['stages'][s][0]:.1f} s" for s in stages)
        print(
            f"{r['side_m']:.0f} | {r['cells'] / 1e6:.1f} | {r['nodes']} | {times} | "
            f"{peak:.2f}"
        )
    big = rows[-1]
    peak_gb = max(mb for _, mb, _ in big["stages"].values()) / 1024
    verdict = "within" if peak_gb <= TARGET_GB else "ABOVE"
    print(
        f"\n{big['side_m']:.0f} m floor end to end: peak {peak_gb:.2f} GB, {verdict} "
        f"the {TARGET_GB:.0f} GB target."
    )


if __name__ == "__main__":
    main()
